"""Is a three-point bending run a valid flexural test? (pure functions)

A 3PB test measures the flexural strength only when the beam fails in
flexure: the crack runs through mid-span, both supports carry their half of
the load up to the peak, and the loaders do not crush the specimen first.
Yade's paper-size reference fails the last two (FINDINGS.md section 12): the
reaction of one support falls from 1618 N to 247 N before the peak while
bonds above it break. These definitions are fixed before any study is run
(docs/study.md); their thresholds are scene keys (``[loading.validity]``).

``midspan_break_fraction``
    Of the breaks after the raw peak, the share whose contact point lies
    within ``H/2`` of mid-span along the beam (``H`` the beam height).
``support_reaction_min_share``
    Up to the raw peak, the smallest ratio of a support's reaction to half
    the piston load, both averaged over the stop rule's smoothing window
    (one flexural period: the test is dynamic and the raw signals
    oscillate), over the records whose averaged load is at least
    ``support_from_load_fraction`` of its pre-peak maximum (before that the
    beam is still being set in motion and the reactions are zero by inertia).
    A support that unloads fails the test.
``loader_zone_break_fraction``
    Of the breaks up to the raw peak, the share whose contact point lies
    within ``loader_zone_radii`` loader radii of a loader's contact line
    (the line where the loader touches the beam face), in the x-z plane.

A run is valid when the first two are at least their minimum and the third
at most its maximum; ``reasons`` names each failed criterion with its value.
A criterion that cannot be evaluated (no breaks after the peak, no record
above the load threshold) fails, with that reason.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from eild_lmp.loadings.beam_geometry import BeamGeometry, distance_to_loaders
from eild_lmp.loadings.base import trailing_mean
from eild_lmp.loadings.validity import Validity


@dataclass(frozen=True)
class ValidityCriteria:
    """Thresholds of a valid test (defaults: the issue's, documented in docs/study.md).

    Attributes
    ----------
    midspan_min_fraction : float
        Least share of the post-peak breaks within H/2 of mid-span.
    support_min_share : float
        Least ratio of a support's (averaged) reaction to half the (averaged) load up to the peak.
    loader_zone_max_fraction : float
        Largest share of the pre-peak breaks near a loader.
    loader_zone_radii : float
        "Near a loader": within this many loader radii of its contact line.
    support_from_load_fraction : float
        The reaction ratio is checked from this share of the pre-peak averaged load on.
    """

    midspan_min_fraction: float = 0.8
    support_min_share: float = 0.8
    loader_zone_max_fraction: float = 0.1
    loader_zone_radii: float = 2.0
    support_from_load_fraction: float = 0.5


def support_reaction_min_share(load: pd.DataFrame, step_at_peak: int, smooth_records: int,
                               from_fraction: float = 0.5) -> float | None:
    """Smallest (averaged) support reaction over half the (averaged) load, up to the peak.

    Parameters
    ----------
    load
        ``load.csv`` columns ``step, load_N, reaction1_N, reaction2_N``.
    step_at_peak
        Step of the raw peak.
    smooth_records
        Records in the averaging window.
    from_fraction
        Only records whose averaged load is at least this share of its pre-peak maximum.

    Returns
    -------
    float or None
        None when no record qualifies.
    """
    p = trailing_mean(load["load_N"].to_numpy(float), smooth_records)
    r1 = trailing_mean(load["reaction1_N"].to_numpy(float), smooth_records)
    r2 = trailing_mean(load["reaction2_N"].to_numpy(float), smooth_records)
    pre = load["step"].to_numpy() <= step_at_peak
    if not pre.any():
        return None
    sel = pre & (p >= from_fraction * p[pre].max()) & (p > 0)
    if not sel.any():
        return None
    return float(np.min(np.minimum(r1[sel], r2[sel]) / (0.5 * p[sel])))


def flexural_validity(load: pd.DataFrame, breaks: pd.DataFrame, geometry: BeamGeometry,
                      step_at_peak: int, smooth_records: int,
                      criteria: ValidityCriteria = ValidityCriteria()) -> Validity:
    """The validity of a three-point bending run (see the module docstring).

    Parameters
    ----------
    load
        ``load.csv``: ``step, load_N, reaction1_N, reaction2_N``.
    breaks
        ``breaks.csv``: ``step, x_m, z_m`` (contact points of the broken bonds).
    geometry
        Loader positions and the beam's height.
    step_at_peak
        Step of the raw peak load.
    smooth_records
        The stop rule's averaging window [records].
    criteria
        Thresholds.

    Returns
    -------
    dict
        ``midspan_break_fraction``, ``support_reaction_min_share``,
        ``loader_zone_break_fraction`` (None where not computable), ``valid``,
        ``reasons``, the counts behind the fractions and the criteria.
    """
    c = criteria
    step = breaks["step"].to_numpy() if len(breaks) else np.empty(0, np.int64)
    x = breaks["x_m"].to_numpy(float) if len(breaks) else np.empty(0)
    z = breaks["z_m"].to_numpy(float) if len(breaks) else np.empty(0)
    post, pre = step > step_at_peak, step <= step_at_peak
    n_post, n_pre = int(post.sum()), int(pre.sum())
    midspan = None
    if n_post:
        midspan = float(np.mean(np.abs(x[post] - geometry.piston_x) <= 0.5 * geometry.height))
    near = distance_to_loaders(x[pre], z[pre], geometry) <= c.loader_zone_radii * geometry.loader_radius
    loader_zone = float(near.mean()) if n_pre else 0.0
    support = support_reaction_min_share(load, step_at_peak, smooth_records, c.support_from_load_fraction)

    reasons = []
    if midspan is None:
        reasons.append("no break after the peak: the rupture cannot be located")
    elif midspan < c.midspan_min_fraction:
        reasons.append(f"only {midspan:.1%} of the post-peak breaks lie within H/2 of mid-span "
                       f"(at least {c.midspan_min_fraction:.0%} required): the beam did not rupture in flexure")
    if support is None:
        reasons.append("no load record before the peak to check the support reactions")
    elif support < c.support_min_share:
        reasons.append(f"a support carried only {support:.1%} of half the load before the peak "
                       f"(at least {c.support_min_share:.0%} required): it unloaded")
    if loader_zone > c.loader_zone_max_fraction:
        reasons.append(f"{loader_zone:.1%} of the pre-peak breaks lie within {c.loader_zone_radii:g} loader radii "
                       f"of a loader (at most {c.loader_zone_max_fraction:.0%} allowed): damage at the loaders")
    return Validity(
        {"midspan_break_fraction": midspan, "support_reaction_min_share": support,
         "loader_zone_break_fraction": loader_zone},
        tuple(reasons),
        {"n_breaks_post_peak": n_post, "n_breaks_pre_peak": n_pre, "n_breaks_pre_peak_near_loaders": int(near.sum())},
        asdict(c),
    )
