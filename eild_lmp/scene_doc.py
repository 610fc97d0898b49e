"""Markdown reference of every scene key, generated from the pydantic models.

    python -m eild_lmp.scene_doc > docs/scene.md

``tests/unit/test_docs.py`` checks that docs/scene.md is up to date.
"""

from __future__ import annotations

import typing

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from eild_lmp import scene as sc
from eild_lmp.loadings import TESTS
from eild_lmp.loadings.config import LoadingBase, StopConfig
from eild_lmp.loadings.three_point_bending import ValidityConfig

SECTIONS = [
    ("specimen", sc.SpecimenConfig),
    ("material", sc.MaterialConfig),
    ("heterogeneity", sc.HeterogeneityConfig),
    ("loading", LoadingBase),
    ("loading.stop", StopConfig),
    ("loading.validity", ValidityConfig),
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


def _table(model, keys) -> list[str]:
    """The markdown table of a model's keys (sub-tables left to their own sections)."""
    rows = ["| key | type | default | meaning |", "|---|---|---|---|"]
    for key in keys:
        f = model.model_fields[key]
        if isinstance(f.annotation, type) and issubclass(f.annotation, BaseModel):
            continue
        default = "required" if f.default is PydanticUndefined else repr(f.default)
        rows.append(f"| `{key}` | {_type(f.annotation)} | {default} | {f.description or ''} |")
    return rows + [""]


def render() -> str:
    out = [
        "# Scene file reference",
        "",
        "Generated from the models of `eild_lmp/scene.py` and of each test in `eild_lmp/loadings/` by",
        "`python -m eild_lmp.scene_doc`; do not edit by hand.",
        "A key without a default is required. Units are in the key names; paths are relative to the scene file.",
        "",
        "Top level: `name` (required; letters, digits, `_.-`), `description` (default empty).",
        "",
    ]
    for name, model in SECTIONS:
        out += [f"## [{name}]", "", (model.__doc__ or "").strip().splitlines()[0], ""]
        out += _table(model, list(model.model_fields))
        if model is LoadingBase:
            for test, cls in TESTS.items():
                out += [f"### [loading] test = \"{test}\"", "",
                        "The keys of this test besides the ones above; it loads `[specimen] shape` "
                        + " or ".join(f"`{s!r}`" for s in cls.specimen_shapes) + ".", ""]
                out += _table(cls.config, list(cls.own_keys()))
    out += [
        "Checks across keys: `radius_max_mm >= radius_min_mm`; the smallest dimension holds a sphere;",
        "`interaction_range < (radius_min + radius_max) / radius_max`; exactly one of `weibull_shape`,",
        "`alpha_file`, `eild`; `cutoff_max > cutoff_min`; `sampling = \"empirical\"` needs `eild`.",
        "Another test's `[loading]` key is refused when set away from its default (at its default it is",
        "ignored: a scene written for another test, or by an earlier version, may hold it).",
        "",
    ]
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
