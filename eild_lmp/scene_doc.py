"""Markdown reference of every scene key, generated from the pydantic models.

    python -m eild_lmp.scene_doc > docs/scene.md

``tests/unit/test_docs.py`` checks that docs/scene.md is up to date.
"""

from __future__ import annotations

import typing

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from eild_lmp import scene as sc

SECTIONS = [
    ("specimen", sc.SpecimenConfig),
    ("material", sc.MaterialConfig),
    ("heterogeneity", sc.HeterogeneityConfig),
    ("loading", sc.LoadingConfig),
    ("loading.stop", sc.StopConfig),
    ("loading.validity", sc.ValidityConfig),
    ("solver", sc.SolverConfig),
    ("ae", sc.AEConfig),
    ("output", sc.OutputConfig),
]


def _type(t) -> str:
    """A readable type name (Annotated stripped, unions as 'a or b')."""
    import types
    from pathlib import Path

    origin, args = typing.get_origin(t), typing.get_args(t)
    if origin is typing.Annotated:
        return _type(args[0])
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type(a) for a in args)
    if origin is typing.Literal:
        return " or ".join(repr(a) for a in args)
    if origin is tuple:
        return "[" + ", ".join(_type(a) for a in args) + "]"
    if t is type(None):
        return "none"
    if t is Path:
        return "path"
    return getattr(t, "__name__", str(t))


def render() -> str:
    out = [
        "# Scene file reference",
        "",
        "Generated from `eild_lmp/scene.py` by `python -m eild_lmp.scene_doc`; do not edit by hand.",
        "A key without a default is required. Units are in the key names; paths are relative to the scene file.",
        "",
        "Top level: `name` (required; letters, digits, `_.-`), `description` (default empty).",
        "",
    ]
    for name, model in SECTIONS:
        out += [f"## [{name}]", "", (model.__doc__ or "").strip().splitlines()[0], "",
                "| key | type | default | meaning |", "|---|---|---|---|"]
        for key, f in model.model_fields.items():
            if isinstance(f.annotation, type) and issubclass(f.annotation, BaseModel):
                continue
            default = "required" if f.default is PydanticUndefined else repr(f.default)
            out.append(f"| `{key}` | {_type(f.annotation)} | {default} | {f.description or ''} |")
        out.append("")
    out += [
        "Checks across keys: `radius_max_mm >= radius_min_mm`; the smallest dimension holds a sphere;",
        "`interaction_range < (radius_min + radius_max) / radius_max`; exactly one of `weibull_shape`,",
        "`alpha_file`, `eild`; `cutoff_max > cutoff_min`; `sampling = \"empirical\"` needs `eild`.",
        "`[loading] test` accepts the `[specimen] shape`s "
        + "; ".join(f"`{t}`: {', '.join(repr(x) for x in shapes)}" for t, shapes in sc.TEST_SHAPES.items())
        + "; a key of some tests only is refused by the others when set away from its default ("
        + "; ".join(f"`{t}`: " + ", ".join(f"`{k}`" for k, ts in sc.TEST_ONLY_KEYS.items() if t in ts)
                    for t in sc.TESTS if any(t in ts for ts in sc.TEST_ONLY_KEYS.values())) + ").",
        "",
    ]
    from eild_lmp.loadings import TESTS

    out += ["# What a run writes, per test", "",
            "Every run directory holds `summary.json`, `load.csv` (the test's record: `step`, `time_s`, then the",
            "columns below), `breaks.csv`, `bonds.csv`, `particles.csv`, the deck and, with `[ae] analyze`, the AE",
            "catalogue and figures; `record.png` plots the record. Common summary keys: `status`, `test`,",
            "`n_particles`, `n_bonds`, `dt_s`, `steps`, `stopped_by`, `broken_tensile`, `broken_shear` (and",
            "`*_at_peak`), `wall_s`, `plan` (the resolved numbers, the loaders' geometry under `plan.geometry`).", ""]
    for name, cls in TESTS.items():
        import sys

        out += [f"## test = \"{name}\"", "", (sys.modules[cls.__module__].__doc__ or "").strip(), "",
                "`load.csv`: " + ", ".join(f"`{c}`" for c in cls.load_columns), "",
                "| summary key | meaning |", "|---|---|"]
        out += [f"| `{k}` | {v} |" for k, v in cls.summary_keys.items()]
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover
    print(render(), end="")
