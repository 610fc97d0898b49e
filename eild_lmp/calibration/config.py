"""The calibration file: targets, free micro-parameters, the tests that measure them.

A calibration file is TOML::

    [calibration]
    name = "granite"
    seeds = 2              # specimens (packing and alpha_w seeds) per evaluation
    trials = 60            # the most evaluations
    sampler = "tpe"        # optuna's TPE; "cmaes" or "random"

    [tests]                # a base scene per test the targets need (paths relative to this file)
    ucs = "ucs_cylinder.toml"
    direct_tension = { scene = "direct_tension_prism.toml", overrides = { specimen = { height_mm = 60.0 } } }

    [overrides]            # applied to every test's scene
    heterogeneity = { weibull_shape = 4.0 }

    [parameters]           # free micro-parameters: [low, high], or { low, high, log }
    young_GPa = [10.0, 150.0]
    tensile_MPa = [2.0, 30.0]

    [start]                # optional: the first trial (with cmaes also the centre of the search)
    young_GPa = 120.0

    [reference]            # optional: the micro-parameters a round trip should recover
    young_GPa = 50.0

    [[target]]
    key = "young_modulus_GPa"   # a summary.json key of the test
    test = "ucs"
    value = 30.0
    tolerance = 0.05            # relative: |mean - value| <= tolerance |value|

Bad files raise :class:`~eild_lmp.errors.InputError` naming the key, before any run.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, PositiveInt, field_validator, model_validator

from eild_lmp.errors import InputError

#: the micro-parameters a calibration may free, by scene section
PARAMETER_SECTIONS: dict[str, str] = {
    "young_GPa": "material", "ks_over_kn": "material", "friction_deg": "material", "cohesion_MPa": "material",
    "tensile_MPa": "material", "interaction_range": "material", "weibull_shape": "heterogeneity",
}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Parameter(_Strict):
    """A free micro-parameter: its range and whether it is searched on a log scale."""

    low: float
    high: float
    log: bool | None = Field(None, description="log-scale search; default: when high / low >= 4")

    @model_validator(mode="after")
    def _range(self) -> "Parameter":
        if not self.high > self.low:
            raise ValueError(f"high = {self.high} must exceed low = {self.low}")
        if self.log and self.low <= 0:
            raise ValueError("a log-scale parameter needs low > 0")
        return self

    @property
    def is_log(self) -> bool:
        return self.log if self.log is not None else (self.low > 0 and self.high / self.low >= 4)


class TestEntry(_Strict):
    scene: str
    overrides: dict[str, dict[str, Any]] = Field(default_factory=dict)


class Target(_Strict):
    key: str = Field(description="summary.json key of the test (e.g. ucs_MPa, young_modulus_GPa)")
    test: str = Field(description="the test of [tests] that measures it")
    value: float
    tolerance: Annotated[float, Field(gt=0, lt=1)] = Field(0.05, description="relative tolerance")


class CalibrationSection(_Strict):
    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.\-]+$")]
    description: str = ""
    seeds: PositiveInt = Field(1, description="specimens per evaluation (packing seed and alpha seed + k)")
    trials: PositiveInt = Field(60, description="the most evaluations")
    batch: Union[Literal["auto"], PositiveInt] = Field("auto", description="trials asked at once; auto = the "
                                                                            "number of rank groups")
    sampler: Literal["tpe", "cmaes", "random"] = "tpe"
    sampler_seed: int = 1
    ranks_per_case: PositiveInt = 1


class CalibrationConfig(_Strict):
    calibration: CalibrationSection
    tests: dict[str, Union[str, TestEntry]]
    overrides: dict[str, dict[str, Any]] = Field(default_factory=dict)
    parameters: dict[str, Union[tuple[float, float], Parameter]]
    start: dict[str, float] = Field(default_factory=dict)
    reference: dict[str, float] = Field(default_factory=dict)
    target: Annotated[list[Target], Field(min_length=1)]

    @field_validator("parameters", mode="after")
    @classmethod
    def _known(cls, v):
        bad = sorted(set(v) - set(PARAMETER_SECTIONS))
        if bad:
            raise ValueError(f"cannot calibrate {bad}; free parameters are {sorted(PARAMETER_SECTIONS)}")
        if not v:
            raise ValueError("give at least one free parameter")
        return {k: p if isinstance(p, Parameter) else Parameter(low=p[0], high=p[1]) for k, p in v.items()}

    @model_validator(mode="after")
    def _consistent(self) -> "CalibrationConfig":
        from eild_lmp.loadings import TESTS

        for name in self.tests:
            if name not in TESTS:
                raise ValueError(f"[tests] {name}: unknown test; one of {sorted(TESTS)}")
        seen: dict[tuple[str, str], int] = {}
        for k, t in enumerate(self.target):
            if (t.test, t.key) in seen:
                raise ValueError(f"[[target]] {k + 1}: {t.key!r} of test {t.test!r} is already target "
                                 f"{seen[t.test, t.key]}; give each measured value one target")
            seen[t.test, t.key] = k + 1
            if t.test not in self.tests:
                raise ValueError(f"[[target]] {k + 1} ({t.key}): test {t.test!r} is not in [tests]")
            keys = TESTS[t.test].summary_keys
            flat = {x.strip() for key in keys for x in key.split(",")}
            if t.key not in flat:
                raise ValueError(f"[[target]] {k + 1}: {t.key!r} is not a summary key of test {t.test!r} "
                                 f"({', '.join(sorted(flat))})")
            if t.value == 0:
                raise ValueError(f"[[target]] {k + 1} ({t.key}): a relative tolerance needs a value other than 0")
        for table in ("start", "reference"):
            for k, v in getattr(self, table).items():
                if k not in self.parameters and table == "start":
                    raise ValueError(f"[start] {k} is not a free parameter")
                p = self.parameters.get(k)
                if p is not None and not (p.low <= v <= p.high):
                    raise ValueError(f"[{table}] {k} = {v} lies outside its range [{p.low}, {p.high}]")
        return self


def load_calibration(path: str | Path) -> tuple[CalibrationConfig, Path]:
    """Read and validate a calibration file; the scenes it names must exist and be valid."""
    from eild_lmp.scene import load_validated

    path = Path(path)
    cfg = load_validated(path, "calibration file", CalibrationConfig)
    for name, entry in cfg.tests.items():
        scene = path.parent / (entry if isinstance(entry, str) else entry.scene)
        if not scene.is_file():
            raise InputError(f"[tests] {name}: scene file {scene} not found", str(path))
    return cfg, path


def finite(v) -> bool:
    return v is not None and isinstance(v, (int, float)) and math.isfinite(v)
