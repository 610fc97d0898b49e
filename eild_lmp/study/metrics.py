"""Measures of one three-point bending run that the paper's claims are tested on (pure functions).

Each metric takes a :class:`~eild_lmp.run.results.RunResults` and keyword
parameters and returns a float, or None when the run has too little to
measure it (for example no event in a load window). :data:`METRICS` maps
the names used in ``inputs/claims.toml`` to the functions; the claim file
says which metric and parameters define each claim, before any result is
seen (:mod:`eild_lmp.study.claims`).

Shared notions, fixed here once:

rupture band
    The shortest interval along the beam holding 90 % of the breaks after
    the raw peak (all breaks if fewer than 10 come after it).
rupture trace
    The least-squares line ``x = a + b z`` through the post-peak breaks in
    the band: where the macro-crack runs on the beam face.
diameter ``d``
    Twice the mean sphere radius of the specimen.
near a loader
    Within two loader radii of a loader's contact line (as the validity check).
IPZ events
    Events whose first break came while the raw load was at least 95 % of
    its peak: before the peak (``events = "pre_peak"``, figure 9 of the
    paper) or at any time (``"all"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pandas as pd

from eild_lmp.ae.stats import b_value as _b_value
from eild_lmp.ae.stats import shortest_interval
from eild_lmp.loadings.beam_geometry import BeamGeometry, distance_to_loaders
from eild_lmp.run.results import RunResults


@dataclass(frozen=True)
class Trace:
    """A rupture: the band along x and the line ``x = a + b z`` [m]."""

    band: tuple[float, float]
    a: float
    b: float

    def x_at(self, z):
        return self.a + self.b * np.asarray(z, float)

    def distance(self, x, z) -> np.ndarray:
        """Perpendicular distance of points of the beam face from the trace [m]."""
        return np.abs(np.asarray(x, float) - self.x_at(z)) / math.sqrt(1.0 + self.b**2)


def geometry(r: RunResults) -> BeamGeometry:
    return BeamGeometry(**{k: tuple(v) if isinstance(v, list) else v
                                for k, v in r.summary["plan"]["geometry"].items()})


def diameter(r: RunResults) -> float:
    """Twice the mean sphere radius [m]."""
    return 2.0 * float(r.particles["r_m"].mean())


def rupture_trace(r: RunResults) -> Trace | None:
    """The rupture band and trace of a run (module docstring), None without breaks."""
    br = r.breaks
    post = br[br["step"] > int(r.summary["step_at_peak"])]
    use = post if len(post) >= 10 else br
    if len(use) < 2:
        return None
    band = shortest_interval(use["x_m"].to_numpy(), 0.9)
    sel = use[(use["x_m"] >= band[0]) & (use["x_m"] <= band[1])]
    z, x = sel["z_m"].to_numpy(float), sel["x_m"].to_numpy(float)
    if len(sel) >= 2 and np.ptp(z) > 0:
        b, a = np.polyfit(z, x, 1)
    else:
        a, b = float(np.median(x)), 0.0
    return Trace(band=band, a=float(a), b=float(b))


def _events(r: RunResults) -> pd.DataFrame:
    if r.events is None:
        return pd.DataFrame(columns=["x_m", "z_m", "magnitude", "n_breaks", "load_fraction", "pre_peak",
                                     "load_fraction_smoothed", "time_s", "delta_e_J"])
    return r.events


def _away_from_loaders(r: RunResults, ev: pd.DataFrame) -> np.ndarray:
    g = geometry(r)
    return distance_to_loaders(ev["x_m"].to_numpy(float), ev["z_m"].to_numpy(float), g) > 2.0 * g.loader_radius


def ipz_events(r: RunResults, events: str = "pre_peak", loaders: str = "exclude", threshold: float = 0.95,
               load: str = "raw") -> pd.DataFrame:
    """The events of the IPZ (module docstring)."""
    ev = _events(r)
    lf = ev["load_fraction" if load == "raw" else "load_fraction_smoothed"].to_numpy(float)
    sel = lf >= threshold
    if events == "pre_peak":
        sel &= ev["pre_peak"].to_numpy(bool)
    elif events != "all":
        raise ValueError(f"events must be 'pre_peak' or 'all', got {events!r}")
    if loaders == "exclude":
        sel &= _away_from_loaders(r, ev)
    elif loaders != "include":
        raise ValueError(f"loaders must be 'exclude' or 'include', got {loaders!r}")
    return ev[sel]


# ---------------------------------------------------------------------- the load curve
def deflection_at_peak_mm(r: RunResults, peak: str = "raw") -> float | None:
    """Deflection at the raw or smoothed peak load [mm]."""
    key = "deflection_at_peak_mm" if peak == "raw" else "deflection_at_smoothed_peak_mm"
    return r.summary.get(key)


def strength_MPa(r: RunResults, peak: str = "raw") -> float | None:
    """Flexural strength ``3 P S / (2 B H^2)`` of the raw or smoothed peak [MPa]."""
    key = "tensile_strength_MPa" if peak == "raw" else "tensile_strength_smoothed_MPa"
    return r.summary.get(key)


def stiffness_N_mm(r: RunResults, lo: float = 0.2, hi: float = 0.6) -> float | None:
    """Slope of load against deflection between ``lo`` and ``hi`` of the peak, before it [N/mm]."""
    k = r.initial_stiffness_N_mm(lo, hi)
    return None if not np.isfinite(k) else float(k)


def secant_ratio(r: RunResults) -> float | None:
    """Secant stiffness at the raw peak over the stiffness between 20 and 60 % of it (1: linear to the peak)."""
    k = stiffness_N_mm(r)
    d = r.summary.get("deflection_at_peak_mm")
    if not k or not d:
        return None
    return float(r.summary["peak_load_N"] / d / k)


# ---------------------------------------------------------------------- AE counts and magnitudes
def n_events(r: RunResults, pre_peak_only: bool = False) -> float | None:
    """Number of AE events (before the peak only, if asked)."""
    ev = _events(r)
    return float(ev["pre_peak"].astype(bool).sum() if pre_peak_only else len(ev))


def n_pre_peak_events_90(r: RunResults) -> float | None:
    """Events before the peak whose first break came at >= 90 % of the raw peak load."""
    ev = _events(r)
    return float(np.sum(ev["pre_peak"].to_numpy(bool) & (ev["load_fraction"].to_numpy(float) >= 0.90)))


def magnitude_mean(r: RunResults) -> float | None:
    ev = _events(r)
    return float(ev["magnitude"].mean()) if len(ev) else None


def magnitude_max(r: RunResults) -> float | None:
    ev = _events(r)
    return float(ev["magnitude"].max()) if len(ev) else None


def b_value(r: RunResults, method: str = "aki_utsu", units: str = "ln") -> float | None:
    """The catalogue's b-value (:func:`eild_lmp.ae.stats.b_value`), in ln or log10 magnitude units."""
    ev = _events(r)
    if len(ev) < 2:
        return None
    m_ln = (2.0 / 3.0) * np.log(ev["delta_e_J"].to_numpy(float)) - 3.2
    b = _b_value(m_ln, method, units, times=ev["time_s"].to_numpy(float))["b"]
    return float(b) if np.isfinite(b) else None


def share_90_95(r: RunResults, load: str = "raw") -> float | None:
    """Of the pre-peak events at >= 90 % of the peak load, the share at 90-95 %."""
    ev = _events(r)
    lf = ev["load_fraction" if load == "raw" else "load_fraction_smoothed"].to_numpy(float)
    hi = ev["pre_peak"].to_numpy(bool) & (lf >= 0.90)
    if not hi.any():
        return None
    return float(np.sum(hi & (lf < 0.95)) / hi.sum())


# ---------------------------------------------------------------------- the intrinsic process zone
def ipz_width_mm(r: RunResults, measure: str = "trace68", events: str = "pre_peak",
                 loaders: str = "exclude") -> float | None:
    """Width of the IPZ event cloud along the beam [mm].

    ``measure``: ``"shortest90"``, the shortest interval along x holding 90 %
    of the IPZ events; ``"trace68"``, twice the 68th percentile of their
    distance from the rupture trace; ``"fwhm"``, the full width at half
    maximum of their density along x (Gaussian kernel, Scott's bandwidth),
    the contiguous stretch around the highest density.
    """
    ev = ipz_events(r, events, loaders)
    x = ev["x_m"].to_numpy(float)
    if measure == "shortest90":
        band = shortest_interval(x, 0.9)
        return None if band is None else (band[1] - band[0]) * 1e3
    if measure == "trace68":
        tr = rupture_trace(r)
        if tr is None or len(ev) < 2:
            return None
        return 2.0 * float(np.percentile(tr.distance(x, ev["z_m"]), 68)) * 1e3
    if measure == "fwhm":
        if len(x) < 5 or np.ptp(x) == 0:
            return None
        from scipy.stats import gaussian_kde

        kde = gaussian_kde(x)
        grid = np.linspace(x.min() - 3 * kde.factor * x.std(), x.max() + 3 * kde.factor * x.std(), 2000)
        dens = kde(grid)
        top = int(np.argmax(dens))
        above = dens >= 0.5 * dens[top]
        lo, hi = top, top
        while lo > 0 and above[lo - 1]:
            lo -= 1
        while hi < len(grid) - 1 and above[hi + 1]:
            hi += 1
        return float(grid[hi] - grid[lo]) * 1e3
    raise ValueError(f"unknown IPZ measure {measure!r}")


def concentration_ratio(r: RunResults, measure: str = "trace") -> float | None:
    """Spread of the 95-100 % events over that of the 90-95 % events (pre-peak; < 1: they concentrate).

    ``measure``: ``"trace"``, the median distance from the rupture trace;
    ``"iqr"``, the interquartile range along x.
    """
    ev = _events(r)
    lf, pre = ev["load_fraction"].to_numpy(float), ev["pre_peak"].to_numpy(bool)
    late, early = ev[pre & (lf >= 0.95)], ev[pre & (lf >= 0.90) & (lf < 0.95)]
    if len(late) < 3 or len(early) < 3:
        return None
    if measure == "trace":
        tr = rupture_trace(r)
        if tr is None:
            return None
        a, b = np.median(tr.distance(late["x_m"], late["z_m"])), np.median(tr.distance(early["x_m"], early["z_m"]))
    elif measure == "iqr":
        a, b = (np.subtract(*np.percentile(e["x_m"], [75, 25])) for e in (late, early))
    else:
        raise ValueError(f"unknown measure {measure!r}")
    return float(a / b) if b > 0 else None


def ipz_rupture_offset(r: RunResults, units: str = "ipz_half_width") -> float | None:
    """How far the rupture trace passes from the centre of the IPZ cloud.

    The centre is the median x of the IPZ events (pre-peak, loaders
    excluded); the offset is measured at their median height, in half IPZ
    widths (``"ipz_half_width"``, the shortest-90 % width) or in diameters.
    """
    ev = ipz_events(r)
    tr = rupture_trace(r)
    if tr is None or len(ev) < 3:
        return None
    off = abs(float(np.median(ev["x_m"])) - float(tr.x_at(np.median(ev["z_m"]))))
    if units == "diameters":
        return off / diameter(r)
    width = ipz_width_mm(r, "shortest90")
    return None if not width else off / (0.5 * width * 1e-3)


# ---------------------------------------------------------------------- rupture events
def _in_band(r: RunResults, ev: pd.DataFrame) -> np.ndarray:
    tr = rupture_trace(r)
    if tr is None:
        return np.zeros(len(ev), bool)
    d = diameter(r)
    x = ev["x_m"].to_numpy(float)
    return (x >= tr.band[0] - d) & (x <= tr.band[1] + d)


def n_rupture_events(r: RunResults, min_breaks: int = 10, where: str = "band") -> float | None:
    """Events with at least ``min_breaks`` breaks, inside the rupture band (+- d) or anywhere."""
    ev = _events(r)
    big = ev["n_breaks"].to_numpy() >= min_breaks
    if where == "band":
        big &= _in_band(r, ev)
    elif where != "anywhere":
        raise ValueError(f"where must be 'band' or 'anywhere', got {where!r}")
    return float(big.sum())


def rupture_on_plane_share(r: RunResults, min_breaks: int = 10) -> float | None:
    """Share of the events with >= ``min_breaks`` breaks that lie in the rupture band (+- d)."""
    ev = _events(r)
    big = ev["n_breaks"].to_numpy() >= min_breaks
    return float(_in_band(r, ev)[big].mean()) if big.any() else None


def rupture_damage_separation(r: RunResults, min_breaks: int = 10) -> float | None:
    """In-band share of the events with >= ``min_breaks`` breaks minus that of the smaller events."""
    ev = _events(r)
    big = ev["n_breaks"].to_numpy() >= min_breaks
    if not big.any() or big.all():
        return None
    inside = _in_band(r, ev)
    return float(inside[big].mean() - inside[~big].mean())


def rupture_slope(r: RunResults, min_breaks: int = 10) -> float | None:
    """Slope of magnitude against ln(number of breaks) over the events with >= ``min_breaks`` breaks.

    Energy proportional to the breaks predicts 2/3 (M = (2/3) ln dE - 3.2).
    """
    ev = _events(r)
    big = ev[ev["n_breaks"] >= min_breaks]
    lnn = np.log(big["n_breaks"].to_numpy(float))
    if len(big) < 3 or np.ptp(lnn) == 0:
        return None
    return float(np.polyfit(lnn, big["magnitude"].to_numpy(float), 1)[0])


def largest_event_offset(r: RunResults, to: str = "trace") -> float | None:
    """Distance of the largest-magnitude event from the rupture [diameters].

    ``to``: ``"trace"``, the perpendicular distance from the rupture trace;
    ``"centre"``, from the trace's point at mid-height of the beam.
    """
    ev = _events(r)
    tr = rupture_trace(r)
    if not len(ev) or tr is None:
        return None
    top = ev.iloc[int(np.argmax(ev["magnitude"].to_numpy()))]
    if to == "trace":
        return float(tr.distance([top["x_m"]], [top["z_m"]])[0] / diameter(r))
    g = geometry(r)
    zc = float((r.particles["z_m"] - r.particles["r_m"]).min() + 0.5 * g.height)
    return float(math.hypot(top["x_m"] - float(tr.x_at(zc)), top["z_m"] - zc) / diameter(r))


def magnitude_distance_rho(r: RunResults) -> float | None:
    """Spearman correlation of magnitude with the distance from the rupture trace (all events)."""
    from scipy.stats import spearmanr

    ev = _events(r)
    tr = rupture_trace(r)
    if tr is None or len(ev) < 5:
        return None
    rho = spearmanr(ev["magnitude"].to_numpy(float), tr.distance(ev["x_m"], ev["z_m"])).statistic
    return float(rho) if np.isfinite(rho) else None


#: the metrics the claim file may name
METRICS: dict[str, Callable[..., float | None]] = {f.__name__: f for f in (
    deflection_at_peak_mm, strength_MPa, stiffness_N_mm, secant_ratio, n_events, n_pre_peak_events_90,
    magnitude_mean, magnitude_max, b_value, share_90_95, ipz_width_mm, concentration_ratio, ipz_rupture_offset,
    n_rupture_events, rupture_on_plane_share, rupture_damage_separation, rupture_slope, largest_event_offset,
    magnitude_distance_rho,
)}
