"""What a loading test declares: its geometry, its LAMMPS commands, its results.

A loading test is one class (as a bond law is, :mod:`eild_lmp.laws`): the plan asks it
for the loaders' geometry and the stop rule's period, the deck writer for its LAMMPS
lines, the runner for the columns of ``load.csv``, the summary numbers, the validity
and the lines of the one-screen summary. Nothing else in the package branches on the
test's name. The classes write LAMMPS input as text and read tables with numpy and
pandas; they never import LAMMPS.

To add a test: one module with a subclass of :class:`LoadingTest` (its name, the specimen
shapes it loads, its own ``[loading]`` keys) and one entry in :data:`eild_lmp.loadings.TESTS`;
the scene accepts it from there.

Every test loads along z: something (a piston, a platen, a grip) moves at
``[loading] piston_velocity_m_s`` from step 0 while the other side is held, and the
deck defines the LAMMPS variables the measurements and the stop rule read:

``v_pload``
    The load [N], positive in the test's sense (compression for the compression
    tests, tension for direct tension).
``v_defl``
    The displacement of the moving side [m] (for three-point bending, the deflection).
the record's extra columns
    :meth:`LoadingTest.record_columns` (two per test, e.g. the support reactions).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from eild_lmp.loadings.config import LoadingBase
from eild_lmp.loadings.validity import Validity


def repr_float(v: float) -> str:
    """Exact, locale-free float text for LAMMPS."""
    return repr(float(v))


def id_group(name: str, ids: np.ndarray, per_line: int = 16) -> str:
    """A ``group NAME id ...`` command over 0-based sphere indices (LAMMPS ids are 1-based)."""
    ids = np.asarray(ids, np.int64) + 1
    if not len(ids):
        raise ValueError(f"group {name} would be empty")
    chunks = [" ".join(str(int(i)) for i in ids[k:k + per_line]) for k in range(0, len(ids), per_line)]
    return f"group           {name} id " + " &\n    ".join(chunks) + "\n"


#: the summary keys of every test's peak (:func:`peak_summary`), documented once
PEAK_KEYS: dict[str, str] = {
    "peak_load_N": "largest raw load record [N]",
    "peak_load_smoothed_N": "largest trailing mean of the load over the stop rule's window [N]",
    "step_at_peak": "step of the raw peak",
}


def trailing_mean(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average over ``window`` samples (fewer at the start).

    This is what LAMMPS ``fix ave/time ... ave window M`` outputs.
    """
    values = np.asarray(values, float)
    c = np.concatenate([[0.0], np.cumsum(values)])
    idx = np.arange(1, len(values) + 1)
    lo = np.maximum(0, idx - window)
    return (c[idx] - c[lo]) / (idx - lo)


def value_formatter(s: dict):
    """``f(key, fmt, unit)``: a summary value as text, ``n/a`` where missing."""

    def f(key, fmt="{:.4g}", unit=""):
        v = s.get(key)
        return "n/a" if v is None else (fmt.format(v) + unit)

    return f


@dataclass(frozen=True)
class PeakResults:
    """The peak of a load record (raw and smoothed as the stop rule smooths it)."""

    peak: float
    i_peak: int
    peak_smoothed: float
    i_peak_smoothed: int


def find_peak(load_N: np.ndarray, smooth_records: int, start: int = 0) -> PeakResults:
    """The raw peak and the peak of the trailing mean, counted once its window is full, from record ``start`` on.

    Records before ``start`` (a stage before the loading, e.g. the triaxial confinement) are not
    candidates; the trailing mean counts once its window lies after ``start``.
    """
    p = np.asarray(load_N, float)
    start = min(max(int(start), 0), len(p) - 1)
    i = start + int(np.nanargmax(p[start:]))
    sm = trailing_mean(p, smooth_records)
    full = np.arange(len(p)) >= start + smooth_records - 1
    j = int(np.argmax(np.where(full, sm, -np.inf))) if np.any(full) else start + int(np.argmax(sm[start:]))
    return PeakResults(float(p[i]), i, float(sm[j]), j)


def peak_summary(load: pd.DataFrame, smooth_records: int, displacement: str, start: int = 0) -> dict:
    """Peak load (raw and smoothed), its step, time and displacement; with ``axial_stress_MPa``, the peak stress.

    The peak is sought from record ``start`` on (:func:`find_peak`).
    """
    if len(load) == 0:
        return {"peak_load_N": float("nan")}
    pk = find_peak(load["load_N"].to_numpy(float), smooth_records, start)
    i, j = pk.i_peak, pk.i_peak_smoothed
    out = {
        "peak_load_N": pk.peak,
        "step_at_peak": int(load["step"].iloc[i]),
        "time_at_peak_s": float(load["time_s"].iloc[i]),
        f"{displacement.removesuffix('_mm')}_at_peak_mm": float(load[displacement].iloc[i]),
        "peak_load_smoothed_N": pk.peak_smoothed,
        f"{displacement.removesuffix('_mm')}_at_smoothed_peak_mm": float(load[displacement].iloc[j]),
        "final_load_N": float(load["load_N"].iloc[-1]),
    }
    if "axial_stress_MPa" in load:
        out["peak_stress_MPa"] = float(load["axial_stress_MPa"].iloc[i])
    return out


class LoadingTest:
    """A loading test as the plan, the deck and the runner see it (subclasses fill every part).

    Attributes
    ----------
    name : str
        The scene's ``[loading] test``.
    load_columns : tuple of str
        The columns of ``load.csv`` after ``step, time_s``.
    summary_keys : dict
        The test's own ``summary.json`` keys and their meaning (docs/scene.md is made from them).
    curves, axis_labels, marks
        The record's figure: (x column, y column, label) per curve, the axes' labels, and
        (summary key, label) of horizontal lines.
    scaled_lengths : tuple of str
        ``[loading]`` keys that are lengths of the loaders: a study's ``--scale`` scales them
        with the specimen (when they hold a number).
    study_report : str
        What a shape study of this test reports: ``"claims"`` (the paper's claims on strength
        and AE) or ``"macros"`` (the macro-properties per shape).
    specimen_shapes : tuple of str
        The ``[specimen] shape``s the test can load.
    config : type
        The test's ``[loading]`` model: :class:`~eild_lmp.loadings.config.LoadingBase` with the
        test's own keys and their checks (the scene reads ``[loading]`` as the model of its test).
    validity_labels : tuple of (str, str)
        The shares of the test's :class:`~eild_lmp.loadings.validity.Validity` the summary shows,
        each with what it counts.
    """

    name = ""
    specimen_shapes: tuple[str, ...] = ()
    config: type[LoadingBase] = LoadingBase
    scaled_lengths: tuple[str, ...] = ("end_zone_mm",)
    study_report = "macros"
    load_columns: tuple[str, ...] = ()
    summary_keys: dict[str, str] = {}
    curves: tuple[tuple[str, str, str], ...] = ()
    axis_labels: tuple[str, str] = ("", "")
    marks: tuple[tuple[str, str], ...] = ()
    validity_labels: tuple[tuple[str, str], ...] = ()

    # ---- scene
    @classmethod
    def own_keys(cls) -> tuple[str, ...]:
        """The test's ``[loading]`` keys beyond every test's (another test refuses them set away from their
        defaults)."""
        return tuple(k for k in cls.config.model_fields if k not in LoadingBase.model_fields)

    def check_specimen(self, loading, specimen) -> None:
        """Refuse a ``[specimen]`` this test's loaders cannot hold (ValueError), beyond its shape."""

    # ---- plan
    def geometry(self, scene, specimen):
        """The loaders' positions for a built specimen (a frozen dataclass, SI units)."""
        raise NotImplementedError

    def period(self, geometry, young: float, density: float) -> float:
        """The slowest elastic period of the loaded specimen [s]: the stop rule's smoothing window."""
        raise NotImplementedError

    #: the run also stops once the moving side has travelled this many times as far as it had at the smoothed
    #: peak (None: only the load's drop below ``post_peak_fraction`` of the peak stops it)
    stop_travel_factor: float | None = None

    def approach_time(self, geometry) -> float:
        """Time from step 0 before the loading starts [s] (a stage before it, e.g. the triaxial test's
        confinement; the run's step limit adds it to the travel's)."""
        return 0.0

    def loader_motion(self, loading) -> dict:
        """How the loaders move beyond the piston speed: ``ramp_periods`` (the piston's speed rises over this many
        of the test's periods), ``engagement_velocity`` (the supports' largest engagement speed [m/s]; 0: none),
        ``supports_roll``, ``piston_rolls`` (loaders without friction). None of these by default."""
        return {"ramp_periods": 0.0, "engagement_velocity": 0.0, "supports_roll": False, "piston_rolls": False}

    def box_z(self, geometry) -> tuple[float, float] | None:
        """A z range the simulation box must hold besides the spheres (None: the spheres' margin is enough)."""
        return None

    def facet_contacts(self, loading) -> bool:
        """Loaders touch a sphere once per triangular facet, as Yade's facets (``polygon_contacts``)."""
        return loading.polygon_contacts == "facets"

    def elastic_zone_radius(self, geometry, loading) -> float:
        """Bonds this close to a loader stay elastic [m] (0: none); :meth:`loader_distance` measures it."""
        return float(loading.end_zone_mm) * 1e-3

    def loader_distance(self, points: np.ndarray, geometry) -> np.ndarray:
        """Distance of points (n, 3) from the nearest loader's face [m]."""
        raise NotImplementedError

    def resolution(self, scene) -> tuple[str | None, str | None]:
        """How finely the specimen resolves the test, from the scene alone: a line for ``eild-lmp plan`` and a
        warning where the measurements show a valid test cannot be expected (None: nothing to say)."""
        return None, None

    # ---- deck
    def integrate_group(self, plan) -> str:
        """The LAMMPS group that is integrated and damped: ``all`` unless some spheres are moved rigidly (grips)."""
        return "all"

    def system_section(self, specimen, plan) -> str:
        """LAMMPS lines of the system part (kept by a restart file: groups of spheres)."""
        return ""

    def deck_section(self, specimen, plan) -> str:
        """The loaders and the variables ``v_pload`` and the record's extra columns."""
        raise NotImplementedError

    def displacement(self, plan) -> str:
        """The LAMMPS expression of ``v_defl`` [m]."""
        return "-v_pz"

    def record_columns(self, plan) -> tuple[str, str]:
        """The record's two extra variables and their column titles (after ``load_N``)."""
        raise NotImplementedError

    # ---- results
    def record_frame(self, raw: pd.DataFrame, tensile, shear, **own) -> pd.DataFrame:
        """``load.csv`` in the order of :attr:`load_columns`: ``own`` columns, the rest from the record."""
        common = {"load_N": raw["load_N"], "displacement_mm": raw["deflection_m"] * 1e3,
                  "reaction_N": raw.get("reaction_N"), "broken_tensile": tensile, "broken_shear": shear}
        return pd.DataFrame({"step": raw["step"].astype(np.int64), "time_s": raw["time_s"],
                             **{c: own[c] if c in own else common[c] for c in self.load_columns}})

    def load_frame(self, raw: pd.DataFrame, tensile: np.ndarray, shear: np.ndarray, plan) -> pd.DataFrame:
        """``load.csv`` from LAMMPS's record (columns named by its title line) and the break counts."""
        raise NotImplementedError

    def results(self, load: pd.DataFrame, breaks: pd.DataFrame, plan, scene) -> dict:
        """The summary's numbers of this test (peak, strengths, moduli, validity, geometry) [units in keys]."""
        raise NotImplementedError

    def summary_lines(self, s: dict) -> list[str]:
        """The test's lines of the one-screen summary."""
        raise NotImplementedError

    def validity_lines(self, s: dict) -> list[str]:
        """The summary's validity line and its reasons (none when the run has no verdict)."""
        v = Validity.of(s)
        return v.lines(self.validity_labels) if v else []

    def figures(self, run_dir) -> list:
        """The test's own figures written into the run directory (paths)."""
        return []
