"""Statistics of an AE catalogue (pure functions).

* :func:`completeness_max_curvature`: the magnitude of completeness Mc as the
  lower edge of the most populated magnitude bin (maximum curvature).
* :func:`b_value_aki`: Aki's maximum-likelihood b-value,
  ``b = log10(e) / (mean(M) - (Mc - dM/2))`` over ``M >= Mc`` (``dM`` the bin
  width, 0 for continuous magnitudes), with Shi and Bolt's standard error.
* :func:`b_value_lsq`: the least-squares slope of the cumulative
  Gutenberg-Richter curve ``log10 N(>= M) = a - b M`` over ``M >= Mc``.
* :func:`load_window_fractions`: among the pre-peak events at >= 90 % of the
  peak load, the shares in 90-95 % and 95-100 %.
* :func:`ipz_width`: width along the beam axis of the shortest interval
  holding a given share (90 %) of the events at >= 95 % of the peak load.
* :func:`rupture_fit`: magnitude against log10(number of breaks) for the
  events with many breaks.

b-values depend on the magnitude scale: with Yade's natural-log magnitudes
they are about ln(10) = 2.3 times smaller than with log10 magnitudes.
"""

from __future__ import annotations

import math

import numpy as np


def completeness_max_curvature(m: np.ndarray, bin_width: float = 0.1) -> float:
    """Mc by maximum curvature: lower edge of the most populated bin."""
    m = np.asarray(m, float)
    if len(m) == 0:
        return math.nan
    lo = math.floor(m.min() / bin_width) * bin_width
    edges = np.arange(lo, m.max() + 2 * bin_width, bin_width)
    counts, edges = np.histogram(m, bins=edges)
    return float(edges[int(np.argmax(counts))])


def b_value_aki(m: np.ndarray, mc: float, bin_width: float = 0.0) -> dict:
    """Aki (1965) maximum-likelihood b-value over ``M >= mc``.

    Returns
    -------
    dict
        ``b``, ``b_std`` (Shi and Bolt 1982), ``mc``, ``n``; ``b`` is NaN with
        fewer than 2 events or no spread.
    """
    m = np.asarray(m, float)
    sel = m[m >= mc - 1e-12]
    n = len(sel)
    out = {"b": math.nan, "b_std": math.nan, "mc": float(mc), "n": int(n), "bin_width": bin_width}
    if n < 2:
        return out
    mean = sel.mean()
    denom = mean - (mc - 0.5 * bin_width)
    if denom <= 0:
        return out
    b = math.log10(math.e) / denom
    out["b"] = b
    out["b_std"] = 2.3 * b * b * math.sqrt(np.sum((sel - mean) ** 2) / (n * (n - 1)))
    return out


def b_value_lsq(m: np.ndarray, mc: float, bin_width: float = 0.1) -> dict:
    """Least-squares slope of ``log10 N(>= M)`` against M over ``M >= mc``."""
    m = np.asarray(m, float)
    sel = np.sort(m[m >= mc - 1e-12])
    out = {"b": math.nan, "a": math.nan, "mc": float(mc), "n": int(len(sel)), "bin_width": bin_width}
    if len(sel) < 2:
        return out
    grid = np.arange(mc, sel.max() + 0.5 * bin_width, bin_width)
    cum = len(sel) - np.searchsorted(sel, grid - 1e-12, side="left")
    ok = cum > 0
    if ok.sum() < 2:
        return out
    slope, intercept = np.polyfit(grid[ok], np.log10(cum[ok]), 1)
    out["b"], out["a"] = float(-slope), float(intercept)
    return out


def load_window_fractions(load_fraction: np.ndarray, pre_peak: np.ndarray) -> dict:
    """Shares of the pre-peak events at >= 90 % of the peak load in 90-95 % and 95-100 %."""
    lf = np.asarray(load_fraction, float)
    pre = np.asarray(pre_peak, bool)
    hi = pre & (lf >= 0.90)
    n = int(hi.sum())
    if n == 0:
        return {"n_at_90_100": 0, "frac_90_95": None, "frac_95_100": None}
    return {
        "n_at_90_100": n,
        "frac_90_95": float(np.sum(hi & (lf < 0.95)) / n),
        "frac_95_100": float(np.sum(hi & (lf >= 0.95)) / n),
    }


def shortest_interval(x: np.ndarray, share: float = 0.9) -> tuple[float, float] | None:
    """The shortest interval holding ``ceil(share n)`` of the values."""
    x = np.sort(np.asarray(x, float))
    n = len(x)
    if n < 2:
        return None
    k = max(1, int(math.ceil(share * n)))
    widths = x[k - 1:] - x[: n - k + 1]
    i = int(np.argmin(widths))
    return float(x[i]), float(x[i + k - 1])


def ipz_width(x: np.ndarray, load_fraction: np.ndarray, pre_peak: np.ndarray, threshold: float = 0.95,
              share: float = 0.9) -> dict:
    """Width of the band holding ``share`` of the pre-peak events at >= ``threshold`` of the peak load."""
    sel = np.asarray(pre_peak, bool) & (np.asarray(load_fraction) >= threshold)
    band = shortest_interval(np.asarray(x)[sel], share)
    return {
        "ipz_width_mm": None if band is None else (band[1] - band[0]) * 1e3,
        "ipz_band_mm": None if band is None else [band[0] * 1e3, band[1] * 1e3],
        "ipz_n_events": int(sel.sum()),
        "ipz_method": (
            f"shortest interval along the beam axis holding {share:.0%} of the pre-peak events "
            f"at >= {threshold:.0%} of the peak load"
        ),
    }


def rupture_fit(magnitudes: np.ndarray, n_breaks: np.ndarray, min_breaks: int = 10) -> dict:
    """Fit ``M = a + s log10(n_breaks)`` over events with at least ``min_breaks`` breaks."""
    m = np.asarray(magnitudes, float)
    nb = np.asarray(n_breaks, float)
    sel = nb >= min_breaks
    out = {"n_rupture_events": int(sel.sum()), "rupture_min_breaks": int(min_breaks), "slope": None,
           "intercept": None, "r2": None}
    if sel.sum() >= 3 and np.ptp(np.log10(nb[sel])) > 0:  # two points always fit a line
        xs, ys = np.log10(nb[sel]), m[sel]
        slope, intercept = np.polyfit(xs, ys, 1)
        pred = intercept + slope * xs
        ss = np.sum((ys - ys.mean()) ** 2)
        out.update(slope=float(slope), intercept=float(intercept),
                   r2=float(1 - np.sum((ys - pred) ** 2) / ss) if ss > 0 else None)
    return out
