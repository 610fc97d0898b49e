"""Validity of a three-point bending run: the pure criteria, Yade's paper-size run, the scene's rules."""

import json

import numpy as np
import pandas as pd
import pytest

from eild_lmp.loadings.beam_geometry import BeamGeometry, distance_to_loaders, loader_contact_lines
from eild_lmp.loadings.flexural_validity import ValidityCriteria, flexural_validity, support_reaction_min_share

from ..conftest import SHARED, requires_shared

GEOM = BeamGeometry(loader_radius=5e-3, support_x=(10e-3, 230e-3), support_z=(-5e-3, -5e-3), piston_x=120e-3,
                         piston_z=85e-3, y_lo=-4e-3, y_hi=44e-3, span=220e-3, height=80e-3, depth=40e-3)


def _load(n=400, peak_at=300, r2_drop=False):
    step = np.arange(1, n + 1) * 10
    p = np.where(np.arange(n) <= peak_at, np.linspace(0, 4000, n)[np.minimum(np.arange(n), peak_at)], 1000.0)
    r1 = 0.5 * p.copy()
    r2 = 0.5 * p.copy()
    if r2_drop:  # support 2 unloads before the peak, support 1 takes the rest
        k = np.arange(n)
        fall = (k > 200) & (k <= peak_at)
        r2[fall] = 0.5 * p[fall] * np.linspace(1.0, 0.1, fall.sum())
        r1[fall] = p[fall] - r2[fall]
    return pd.DataFrame({"step": step, "load_N": p, "reaction1_N": r1, "reaction2_N": r2}), int(step[peak_at])


def _breaks(step_at_peak, x_post, x_pre=(), z_pre=()):
    x_pre = list(x_pre) or [120e-3] * 20
    z_pre = list(z_pre) or [10e-3] * len(x_pre)
    return pd.DataFrame({
        "step": [step_at_peak - 100] * len(x_pre) + [step_at_peak + 50] * len(x_post),
        "x_m": list(x_pre) + list(x_post),
        "z_m": list(z_pre) + [20e-3] * len(x_post),
    })


def test_a_flexural_failure_is_valid():
    load, peak = _load()
    v = flexural_validity(load, _breaks(peak, [118e-3, 121e-3, 125e-3] * 5), GEOM, peak, smooth_records=10)
    assert v.valid and not v.reasons
    assert v.shares["midspan_break_fraction"] == 1.0 and v.shares["loader_zone_break_fraction"] == 0.0
    assert v.shares["support_reaction_min_share"] == pytest.approx(1.0)


def test_a_support_that_unloads_fails_the_test():
    load, peak = _load(r2_drop=True)
    assert support_reaction_min_share(load, peak, 10) < 0.3
    v = flexural_validity(load, _breaks(peak, [120e-3] * 10), GEOM, peak, smooth_records=10)
    assert not v.valid and "unloaded" in " ".join(v.reasons)


def test_a_rupture_off_mid_span_and_damage_at_a_loader_fail():
    load, peak = _load()
    # post-peak breaks at the support end; pre-peak breaks just above support 2's contact line
    x_pre, z_pre = [230e-3] * 5 + [120e-3] * 5, [1e-3] * 5 + [10e-3] * 5
    v = flexural_validity(load, _breaks(peak, [225e-3] * 8 + [120e-3] * 2, x_pre, z_pre), GEOM, peak, 10)
    assert v.shares["midspan_break_fraction"] == pytest.approx(0.2)
    assert v.shares["loader_zone_break_fraction"] == pytest.approx(0.5)
    assert not v.valid and len(v.reasons) == 2
    # the thresholds are the scene's to set
    lax = ValidityCriteria(midspan_min_fraction=0.1, loader_zone_max_fraction=0.6)
    assert flexural_validity(load, _breaks(peak, [225e-3] * 8 + [120e-3] * 2, x_pre, z_pre), GEOM, peak, 10,
                             lax).valid


def test_no_break_after_the_peak_cannot_be_valid():
    load, peak = _load()
    v = flexural_validity(load, _breaks(peak, []), GEOM, peak, 10)
    assert v.shares["midspan_break_fraction"] is None and not v.valid


def test_loader_contact_lines_touch_the_beam_faces():
    lines = loader_contact_lines(GEOM)
    assert np.allclose(lines[:, 1], [0.0, 0.0, 80e-3])
    assert distance_to_loaders(np.array([10e-3]), np.array([3e-3]), GEOM)[0] == pytest.approx(3e-3)


@requires_shared()
def test_yade_paper_size_reference_is_invalid_for_the_reasons_findings_gives():
    """FINDINGS.md section 12: support 2 unloads and cracks gather above it before the peak."""
    from eild_lmp.run.yade_runs import read_yade_3pb

    y = read_yade_3pb(SHARED / "paper_size" / "runs" / "shape4")
    v = flexural_validity(y.load, y.breaks, y.geometry, y.step_at_peak, y.smooth_records)
    assert not v.valid
    assert v.shares["support_reaction_min_share"] < 0.8
    assert v.shares["loader_zone_break_fraction"] > 0.1
    assert v.shares["midspan_break_fraction"] < 0.8
    assert len(v.reasons) == 3


def test_engagement_and_pads_need_polygon_loaders(scene_dict):
    from eild_lmp.errors import InputError
    from eild_lmp.scene import scene_from_dict

    for key in ({"support_engagement": True}, {"bearing_pad_radii": 2.0}):
        d = json.loads(json.dumps(scene_dict))
        d["loading"].update(key)
        with pytest.raises(InputError, match="polygon"):
            scene_from_dict(d)
