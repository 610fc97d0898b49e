"""Results of a run from its load and break tables (pure functions).

Definitions (as the Yade reference's analyze_3pb.py, unless stated):

* ``peak_load_N``: the largest raw load record; the test is dynamic at
  0.03 m/s and the raw load oscillates, so the smoothed peak is reported too.
* ``peak_load_smoothed_N``: the largest trailing moving average of the load
  over ``smooth_records`` records, counted only once the window is full (the
  same average the stop rule uses).
* ``tensile_strength_MPa``: ``3 P S / (2 B H^2)`` with the raw peak, span S,
  thickness B and height H of the specimen's bounding box.
* break counts ``*_at_peak``: breaks at or before the step of the raw peak.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from eild_lmp.loadings.base import peak_summary, trailing_mean
from eild_lmp.model.loading import ThreePointBending

__all__ = ["trailing_mean", "load_results", "break_results", "cumulative_modes", "break_modes"]


def load_results(load: pd.DataFrame, geometry: ThreePointBending, smooth_records: int) -> dict:
    """Peak loads, deflections and strength from ``load.csv``-style columns.

    Parameters
    ----------
    load
        Columns ``step, time_s, deflection_mm, load_N``.
    geometry
        Loader geometry (span, height, depth).
    smooth_records
        Moving-average window [records].
    """
    pk = peak_summary(load, smooth_records, "deflection_mm")
    if len(load) == 0:
        return pk
    # the order summary.json has always had
    return {
        "peak_load_N": pk["peak_load_N"],
        "step_at_peak": pk["step_at_peak"],
        "time_at_peak_s": pk["time_at_peak_s"],
        "deflection_at_peak_mm": pk["deflection_at_peak_mm"],
        "tensile_strength_MPa": geometry.flexural_strength(pk["peak_load_N"]) / 1e6,
        "peak_load_smoothed_N": pk["peak_load_smoothed_N"],
        "deflection_at_smoothed_peak_mm": pk["deflection_at_smoothed_peak_mm"],
        "tensile_strength_smoothed_MPa": geometry.flexural_strength(pk["peak_load_smoothed_N"]) / 1e6,
        "final_load_N": pk["final_load_N"],
        "final_deflection_mm": float(load["deflection_mm"].iloc[-1]),
    }


def break_results(breaks: pd.DataFrame, step_at_peak: int | None) -> dict:
    """Break counts by mode, in total and up to the peak."""
    mode = breaks["mode"].to_numpy(str) if len(breaks) else np.empty(0, str)
    step = breaks["step"].to_numpy() if len(breaks) else np.empty(0)
    out = {
        "broken_tensile": int(np.sum(mode == "tensile")),
        "broken_shear": int(np.sum(mode == "shear")),
        "broken_total": int(len(breaks)),
    }
    if step_at_peak is not None:
        pre = step <= step_at_peak
        out["broken_tensile_at_peak"] = int(np.sum((mode == "tensile") & pre))
        out["broken_shear_at_peak"] = int(np.sum((mode == "shear") & pre))
    return out


def cumulative_modes(load_steps: np.ndarray, breaks: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Cumulative tensile and shear break counts at each load record step."""
    if len(breaks) == 0:
        z = np.zeros(len(load_steps), np.int64)
        return z, z.copy()
    out = []
    for m in ("tensile", "shear"):
        s = np.sort(breaks.loc[breaks["mode"] == m, "step"].to_numpy())
        out.append(np.searchsorted(s, load_steps, side="right"))
    return out[0], out[1]


def break_modes(fn: np.ndarray, fs: np.ndarray, fn_max: np.ndarray, fs_max: np.ndarray,
                law_mode: np.ndarray | None = None) -> np.ndarray:
    """The mode of each break: the bond law's word where it gave one, else the dominant term.

    Parameters
    ----------
    fn, fs : ndarray
        Force state that broke each bond [N] (tension +); NaN where unknown.
    fn_max, fs_max : ndarray
        Its tensile and cohesive strength [N].
    law_mode : ndarray of int, optional
        1 tensile, 2 shear where the bond law said, 0 where it did not.

    Returns
    -------
    ndarray of str
        ``"tensile"`` when ``fn/fn_max >= fs/fs_max`` (bpm/rotational's combined
        criterion ``fn/Fcr + fs/Fcs >= 1`` has no other split), ``"shear"`` otherwise,
        ``"unknown"`` without a state; the law's mode wins where given.
    """
    fn, fs = np.asarray(fn, float), np.asarray(fs, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        tensile = fn / fn_max >= fs / fs_max
    mode = np.where(np.isnan(fn), "unknown", np.where(tensile, "tensile", "shear")).astype(object)
    if law_mode is not None:
        law_mode = np.asarray(law_mode)
        mode[law_mode == 1] = "tensile"
        mode[law_mode == 2] = "shear"
    return mode
