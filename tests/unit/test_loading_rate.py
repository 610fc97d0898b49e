"""The piston speed of three-point bending at the reference beam's strain rate (`[loading] rate_reference_mm`)."""

import tomllib

import pytest

from eild_lmp.errors import InputError
from eild_lmp.model.specimen import build_specimen
from eild_lmp.plan import make_plan
from eild_lmp.scene import merge_updates, scene_from_dict

from ..conftest import INPUTS, SMALL_SCENE


def _paper(scale=1.0, **loading):
    data = tomllib.loads((INPUTS / "three_point_bending_paper.toml").read_text())
    sp = data["specimen"]
    return scene_from_dict(merge_updates(data, {"specimen": {k: sp[k] * scale for k in ("length_mm", "height_mm", "depth_mm")},
                                                "loading": loading}), base=INPUTS)


def _strain_rate(scene):
    """The outer-fibre strain rate 6 H v / S^2 of the nominal beam [1/s]."""
    sp, load = scene.specimen, scene.loading
    span = load.nominal_span_mm(sp.length_mm, sp.height_mm, sp.radius_max_mm) * 1e-3
    return 6.0 * sp.height_mm * 1e-3 * load.piston_speed(sp) / span**2


def test_the_reference_beam_is_driven_at_the_given_speed_to_the_bit():
    scene = _paper()
    assert scene.loading.rate_reference_mm == (240.0, 80.0)
    assert scene.loading.piston_speed(scene.specimen) == 0.03


@pytest.mark.parametrize("scale", [0.25, 0.375, 0.5, 2.0])
def test_a_scaled_beam_keeps_the_reference_strain_rate(scale):
    scene = _paper(scale)
    assert scene.loading.piston_speed(scene.specimen) == pytest.approx(0.03 * scale, rel=1e-12)
    assert _strain_rate(scene) == pytest.approx(_strain_rate(_paper()), rel=1e-12)


def test_a_beam_of_other_proportions_keeps_the_strain_rate_not_the_speed_ratio():
    data = tomllib.loads((INPUTS / "three_point_bending_paper.toml").read_text())
    scene = scene_from_dict(merge_updates(data, {"specimen": {"length_mm": 120.0, "height_mm": 20.0}}), base=INPUTS)
    # S = 120 - 4 * 20 / 15 mm: the speed is not 0.03 * 20 / 80, but the one of the paper's strain rate
    s, s0 = 120.0 - 4.0 * 20.0 / 15.0, 240.0 - 4.0 * 80.0 / 15.0
    assert scene.loading.piston_speed(scene.specimen) == pytest.approx(0.03 * (s * s / 20.0) / (s0 * s0 / 80.0), rel=1e-12)
    assert _strain_rate(scene) == pytest.approx(_strain_rate(_paper()), rel=1e-12)


def test_without_a_reference_every_beam_has_the_given_speed():
    scene = _paper(0.5, rate_reference_mm=None)
    assert scene.loading.piston_speed(scene.specimen) == 0.03


def test_a_reference_without_a_span_is_refused_naming_the_key():
    with pytest.raises(InputError, match=r"rate_reference_mm = \[10.0, 80.0\] leaves no span"):
        _paper(rate_reference_mm=[10.0, 80.0])
    with pytest.raises(InputError, match="rate_reference_mm"):
        _paper(rate_reference_mm=[240.0, -80.0])


def test_the_plan_drives_the_piston_at_the_resolved_speed_and_counts_its_steps_with_it():
    data = tomllib.loads(SMALL_SCENE.read_text())
    plain = scene_from_dict(data, base=SMALL_SCENE.parent)
    specimen = build_specimen(plain)
    rated = scene_from_dict(merge_updates(data, {"loading": {"rate_reference_mm": [240.0, 80.0]}}), base=SMALL_SCENE.parent)
    a, b = make_plan(plain, specimen), make_plan(rated, specimen)
    # the small beam (60 x 20 mm) is a quarter of the paper's: a quarter of its speed, four times the steps
    assert a.piston_velocity == 0.03 and b.piston_velocity == pytest.approx(0.0075, rel=1e-12)
    assert b.max_steps == pytest.approx(4 * a.max_steps, abs=4)
