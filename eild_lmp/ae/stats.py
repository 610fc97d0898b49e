"""Statistics of an AE catalogue (pure functions).

* :func:`b_value`: the Gutenberg-Richter b-value of a catalogue by one of
  four estimators, in natural-log (Yade's) or log10 magnitude units, with a
  bootstrap confidence interval: Aki-Utsu maximum likelihood with Tinti and
  Mulargia's (1987) binning correction above Mc by maximum curvature + 0.2
  (Wiemer and Wyss 2000; Woessner and Wiemer 2005), van der Elst's (2021)
  b-positive, and a least-squares fit of the cumulative curve.
* :func:`load_window_fractions`: among the pre-peak events at >= 90 % of the
  peak load, the shares in 90-95 % and 95-100 %.
* :func:`ipz_width`: width along the beam axis of the shortest interval
  holding a given share (90 %) of the events at >= 95 % of the peak load.
* :func:`rupture_fit`: magnitude against log10(number of breaks) for the
  events with many breaks.

The maximum-likelihood estimators are written here, not imported from
SeismoStats: importing that package loads statsmodels, cartopy and
matplotlib.pyplot (about 2 s, a sixth of a medium beam's whole run), for four
closed-form estimators. tests/unit/test_ae_stats.py checks them bit for bit
against SeismoStats' ``bin_to_precision``, ``estimate_mc_maxc``,
``ClassicBValueEstimator`` and ``BPositiveBValueEstimator`` where it is
installed (the ``test`` extra).

b-values depend on the magnitude scale: with Yade's natural-log magnitudes
they are ln(10) = 2.3 times smaller than with log10 magnitudes
(:func:`log10_magnitudes` converts).
"""

from __future__ import annotations

import decimal
import math

import numpy as np


#: magnitude bin of the b-value estimators (both magnitude units)
DELTA_M = 0.1
#: b-value estimators of :func:`b_value`
B_METHODS = ("aki_utsu", "b_positive", "lsq", "aki_utsu_mc_min")


def log10_magnitudes(m_ln: np.ndarray) -> np.ndarray:
    """Magnitudes ``(2/3) log10(dE) - 3.2`` from Yade's ``(2/3) ln(dE) - 3.2``."""
    return (np.asarray(m_ln, float) + 3.2) / math.log(10.0) - 3.2


#: guard of the half-up rounding to a bin: a value a round-off below a bin's half rounds up
_ROUND_GUARD = 1e-12


def bin_magnitudes(m: np.ndarray, delta_m: float = DELTA_M) -> np.ndarray:
    """Magnitudes rounded half up to the nearest multiple of ``delta_m``.

    Each value goes to ``k delta_m`` with ``k = floor(m / delta_m + 1/2)``
    (a value within 1e-12 of a bin's half rounds up), then to the decimals of
    ``delta_m``, so that equal bins are equal floats. SeismoStats'
    ``bin_to_precision`` rule.
    """
    if not delta_m > _ROUND_GUARD:
        raise ValueError(f"delta_m must be larger than {_ROUND_GUARD}, got {delta_m}")
    m = np.asarray(m, float)
    decimals = abs(decimal.Decimal(str(delta_m)).as_tuple().exponent)
    scale = 10 ** decimals
    k = np.floor(m / delta_m + 0.5 + _ROUND_GUARD)
    return np.floor(k * delta_m * scale + 0.5 + _ROUND_GUARD) / scale


def completeness_magnitude(m: np.ndarray, delta_m: float = DELTA_M, correction: float = 0.2) -> float:
    """Mc by maximum curvature plus ``correction``.

    The most frequent bin of the binned magnitudes (the lowest of equally
    frequent ones) plus ``correction`` (Wiemer and Wyss 2000; +0.2 after
    Woessner and Wiemer 2005). NaN without magnitudes.
    """
    m = bin_magnitudes(np.asarray(m, float), delta_m)
    m = m[~np.isnan(m)]
    if len(m) == 0:
        return math.nan
    bins, counts = np.unique(m, return_counts=True)
    return float(bins[int(np.argmax(counts))] + correction)


def _mle_b(m: np.ndarray, mc: float, delta_m: float) -> float:
    """Aki-Utsu b of binned magnitudes ``m >= mc``, with Tinti and Mulargia's binning correction.

    ``beta = ln(1 + delta_m / mean(m - mc)) / delta_m`` and ``b = beta / ln 10``
    (Aki 1965; Tinti and Mulargia 1987); NaN without magnitudes.
    """
    if len(m) == 0:
        return math.nan
    with np.errstate(divide="ignore", invalid="ignore"):
        # 1 / delta_m first, as SeismoStats: the same operations in the same order give the same bits
        beta = 1 / delta_m * np.log(1 + delta_m / np.mean(m - mc))
    return float(beta / np.log(10))


def _estimate(method: str, m: np.ndarray, mc: float, delta_m: float) -> float:
    """The b-value of binned magnitudes in time order, Mc given."""
    if method == "lsq":
        return b_value_lsq(m, mc, delta_m)["b"]
    m = m[m >= mc - delta_m / 2]
    if method == "b_positive":
        # van der Elst (2021): the positive differences between successive events, at least
        # dmc = delta_m; their distribution is exponential with the same beta, whatever the
        # catalogue's completeness at the time
        diffs = np.diff(m)
        m, mc = bin_magnitudes(diffs, delta_m)[diffs >= delta_m - delta_m / 2], delta_m
    b = _mle_b(m, mc, delta_m)
    return b if np.isfinite(b) else math.nan


def b_value(magnitudes: np.ndarray, method: str = "aki_utsu", units: str = "ln", times: np.ndarray | None = None,
            delta_m: float = DELTA_M, bootstrap: int = 0, seed: int = 0) -> dict:
    """The b-value of a catalogue, with a bootstrap 95 % interval.

    Parameters
    ----------
    magnitudes
        Event magnitudes in Yade's natural-log units, ``(2/3) ln(dE) - 3.2``.
    method
        ``"aki_utsu"``: Aki-Utsu maximum likelihood over ``M >= Mc``, Mc by
        maximum curvature + 0.2; ``"b_positive"``: van der Elst's b-positive
        over the whole catalogue in time order (differences ``>= delta_m``,
        insensitive to incompleteness); ``"lsq"``: least-squares slope of the
        cumulative curve over ``M >= Mc``; ``"aki_utsu_mc_min"``: Aki-Utsu with
        Mc = the smallest magnitude (the Yade reference's analyze_3pb.py).
    units
        ``"ln"`` (the magnitudes as given) or ``"log10"`` (converted first).
    times
        Event times (b-positive orders by them; default: the given order).
    delta_m
        Magnitude bin; magnitudes are binned to it.
    bootstrap
        Resamples of the catalogue (with replacement, Mc kept) for the interval; 0: none.
    seed
        Seed of the resampling.

    Returns
    -------
    dict
        ``b``, ``ci95`` ([lo, hi] or None), ``mc``, ``n`` (events used), ``method``, ``units``,
        ``delta_m``; ``b`` is NaN with fewer than 2 usable events.
    """
    if method not in B_METHODS:
        raise ValueError(f"unknown b-value method {method!r}; one of {B_METHODS}")
    if units not in ("ln", "log10"):
        raise ValueError(f"units must be 'ln' or 'log10', got {units!r}")
    m = np.asarray(magnitudes, float)
    if times is not None:  # stable: events of one step keep the catalogue's order, on every CPU
        m = m[np.argsort(np.asarray(times, float), kind="stable")]
    if units == "log10":
        m = log10_magnitudes(m)
    out = {"b": math.nan, "ci95": None, "mc": None, "n": 0, "method": method, "units": units, "delta_m": delta_m}
    if len(m) < 2:
        return out
    # b is shift invariant: bin the magnitudes shifted by a whole number to just above 0, where
    # the bins' round-off is that of numbers of order 1, not of M ~ -12
    shift = math.floor(float(m.min()))
    m = bin_magnitudes(m - shift, delta_m)
    if method in ("aki_utsu", "lsq"):
        mc = completeness_magnitude(m, delta_m)
    else:
        mc = float(m.min())
    used = int(np.sum(m >= mc - delta_m / 2))
    out.update(mc=float(bin_magnitudes(np.array([mc + shift]), delta_m)[0]), n=used)
    if used < 2:
        return out
    out["b"] = _estimate(method, m, mc, delta_m)
    if bootstrap:
        rng = np.random.default_rng(seed)
        bs = []
        for _ in range(bootstrap):
            idx = np.sort(rng.integers(0, len(m), len(m)))  # sorted: b-positive keeps the time order
            if np.sum(m[idx] >= mc - delta_m / 2) >= 2:
                bs.append(_estimate(method, m[idx], mc, delta_m))
        bs = np.array([b for b in bs if np.isfinite(b)])
        if len(bs) >= 10:
            out["ci95"] = [float(np.percentile(bs, 2.5)), float(np.percentile(bs, 97.5))]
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
