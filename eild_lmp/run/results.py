"""Read a finished run directory into tables (for notebooks, figures, the report).

>>> r = load_run("runs/small")                      # doctest: +SKIP
>>> r.load.plot("deflection_mm", "load_N")           # doctest: +SKIP
>>> r.events.magnitude.describe(); r.ae_summary["b_value"]   # doctest: +SKIP
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from eild_lmp.errors import InputError
from eild_lmp.rundir import RunDirectory


@dataclass
class RunResults:
    """The tables of one run directory; bonds and particles are read on first use.

    Attributes
    ----------
    path
        The run directory.
    summary
        ``summary.json``.
    scene
        The resolved scene (``scene.toml``) as a dictionary.
    load
        ``load.csv`` (step, time_s, deflection_mm, load_N, broken_tensile, broken_shear, ...).
    breaks
        ``breaks.csv`` (one row per broken bond; SI units).
    events
        ``ae_events.csv`` or None when the run has no AE analysis.
    ae_summary
        ``ae_summary.json`` or None.
    """

    path: Path
    summary: dict
    scene: dict
    load: pd.DataFrame
    breaks: pd.DataFrame
    events: pd.DataFrame | None = None
    ae_summary: dict | None = None
    extra: dict = field(default_factory=dict)

    @cached_property
    def bonds(self) -> pd.DataFrame:
        return pd.read_csv(self.path / "bonds.csv")

    @cached_property
    def particles(self) -> pd.DataFrame:
        return pd.read_csv(self.path / "particles.csv")

    @property
    def name(self) -> str:
        return str(self.summary.get("scene", self.path.name))

    @property
    def weibull_shape(self) -> float:
        s = self.scene.get("heterogeneity", {}).get("weibull_shape")
        return float("inf") if s in (None, "inf") else float(s)

    def initial_stiffness_N_mm(self, lo: float = 0.2, hi: float = 0.6) -> float:
        """Slope of load against deflection between ``lo`` and ``hi`` of the peak, before it [N/mm].

        A least-squares line through the pre-peak records whose load lies in
        that band: the seating at the start and the damage near the peak are
        left out.
        """
        return loading_stiffness(self.load, float(self.summary["peak_load_N"]), int(self.summary["step_at_peak"]),
                                 lo, hi)


def loading_stiffness(load: pd.DataFrame, peak: float, step_at_peak: int, lo: float = 0.2, hi: float = 0.6) -> float:
    """Slope [N/mm] of ``load_N`` against ``deflection_mm`` for pre-peak records in [lo, hi] x peak."""
    pre = load[load["step"] <= step_at_peak]
    band = pre[(pre["load_N"] >= lo * peak) & (pre["load_N"] <= hi * peak)]
    if len(band) < 3:
        return float("nan")
    return float(np.polyfit(band["deflection_mm"], band["load_N"], 1)[0])


def load_run(path: str | Path, require_ae: bool = False) -> RunResults:
    """Read a run directory written by ``eild-lmp run``.

    Parameters
    ----------
    path
        The run directory.
    require_ae
        Fail when it has no AE analysis (``ae_events.csv``).

    Raises
    ------
    InputError
        Not a run directory, the run has not completed, or (with
        ``require_ae``) no AE analysis.
    """
    rd = RunDirectory(path)
    if not rd.summary.is_file():
        raise InputError(f"{rd.path} is not a run directory (no summary.json)")
    summary = rd.read_summary()
    if summary.get("status") != "completed":
        raise InputError(f"{rd.path}: the run has status {summary.get('status')!r}, not 'completed'")
    scene = tomllib.loads(rd.scene.read_text())
    ev_p, ae_p = rd / "ae_events.csv", rd / "ae_summary.json"
    if require_ae and not ev_p.is_file():
        raise InputError(f"{rd.path} has no AE analysis (run `eild-lmp ae {rd.path}`)")
    return RunResults(
        path=rd.path,
        summary=summary,
        scene=scene,
        load=pd.read_csv(rd.load),
        breaks=pd.read_csv(rd.breaks),
        events=pd.read_csv(ev_p) if ev_p.is_file() else None,
        ae_summary=json.loads(ae_p.read_text()) if ae_p.is_file() else None,
    )
