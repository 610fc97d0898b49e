"""Break counts and modes of a run, whatever its test (pure functions).

* break counts ``*_at_peak``: breaks at or before the step of the raw peak.

The load results are each test's (:meth:`eild_lmp.loadings.base.LoadingTest.results`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["break_results", "cumulative_modes", "break_modes"]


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
