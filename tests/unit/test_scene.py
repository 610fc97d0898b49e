import math

import pytest

from eild_lmp.errors import InputError
from eild_lmp.scene import load_scene, scene_from_dict

from ..conftest import INPUTS, SHARED


def test_small_scene_loads_with_defaults(small_scene):
    s = small_scene
    assert s.specimen.length_mm == 60 and s.specimen.height_mm == 20 and s.specimen.depth_mm == 10
    assert s.heterogeneity.weibull_shape == 4.0
    assert s.heterogeneity.area_rule == "radius"  # Yade's rule is the default
    assert s.solver.damping == 0.2 and s.loading.stop.post_peak_fraction == 0.5
    assert s.ae.lambda_max == 5.0


SHIPPED = sorted(INPUTS.rglob("*.toml"))


def test_scenes_are_shipped():
    assert len(SHIPPED) >= 10


@pytest.mark.parametrize("f", SHIPPED, ids=[str(f.relative_to(INPUTS)) for f in SHIPPED])
def test_every_shipped_scene_is_valid(f):
    from eild_lmp.study.cases import Study

    text = f.read_text()
    if "shared/reference" in text and not SHARED.is_dir():
        pytest.skip("a scene on the shared Yade reference needs ../shared beside the project")
    if text.lstrip().startswith("#") and "[study]" in text:
        Study(f)  # a study file: its base scene and every case must be valid
    elif "[[claim]]" in text:
        from eild_lmp.study.claims import load_claims

        load_claims(f)
    elif "\n[calibration]" in text:
        from eild_lmp.calibration.config import load_calibration

        load_calibration(f)  # a calibration file: its targets, ranges and test scenes
    else:
        load_scene(f)


@pytest.mark.parametrize("value", ["inf", math.inf, "Infinity"])
def test_infinite_shape_spellings(scene_dict, value):
    scene_dict["heterogeneity"]["weibull_shape"] = value
    assert math.isinf(scene_from_dict(scene_dict).heterogeneity.weibull_shape)


def _error(scene_dict) -> str:
    with pytest.raises(InputError) as info:
        scene_from_dict(scene_dict)
    return str(info.value)


def test_unknown_key_is_named(scene_dict):
    scene_dict["material"]["youngs_GPa"] = 50
    msg = _error(scene_dict)
    assert "[material] youngs_GPa" in msg and "unknown key" in msg


def test_missing_key_is_named(scene_dict):
    del scene_dict["material"]["tensile_MPa"]
    msg = _error(scene_dict)
    assert "[material] tensile_MPa" in msg and "missing" in msg


def test_negative_size(scene_dict):
    scene_dict["specimen"]["height_mm"] = -20
    assert "[specimen] height_mm" in _error(scene_dict)


def test_inverted_radius_range(scene_dict):
    scene_dict["specimen"]["radius_min_mm"] = 2.0
    assert "radius range inverted" in _error(scene_dict)


def test_interaction_range_limit(scene_dict):
    # (Rmin + Rmax)/Rmax = 1.6 for [1.125, 1.875]
    scene_dict["material"]["interaction_range"] = 1.61
    msg = _error(scene_dict)
    assert "interaction_range" in msg and "1.6" in msg


def test_shape_must_be_positive(scene_dict):
    scene_dict["heterogeneity"]["weibull_shape"] = 0
    assert "[heterogeneity] weibull_shape" in _error(scene_dict)


def test_cutoffs_inverted(scene_dict):
    scene_dict["heterogeneity"]["cutoff_min"] = 5
    scene_dict["heterogeneity"]["cutoff_max"] = 1
    assert "cutoffs inverted" in _error(scene_dict)


def test_wrong_type(scene_dict):
    scene_dict["specimen"]["seed"] = "one"
    assert "[specimen] seed" in _error(scene_dict)


def test_missing_file(scene_dict, tmp_path):
    scene_dict["heterogeneity"] = {"alpha_file": "no_such_file.txt"}
    with pytest.raises(InputError, match="file not found"):
        scene_from_dict(scene_dict, base=tmp_path)


def test_not_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[specimen\nlength_mm = 3")
    with pytest.raises(InputError, match="not valid TOML"):
        load_scene(p)


def test_resolved_scene_round_trips(small_scene, tmp_path):
    from eild_lmp.rundir import write_scene

    p = tmp_path / "scene.toml"
    write_scene(p, small_scene)
    again = load_scene(p)
    assert again == small_scene


@pytest.mark.parametrize("section, key, value, match", [
    ("material", "young_GPa", True, "young_GPa = true: a boolean"),
    ("solver", "dt_s", math.inf, "finite"),
    ("solver", "dt_s", math.nan, "finite"),
    ("loading", "piston_velocity_m_s", False, "piston_velocity_m_s = false"),
])
def test_booleans_and_non_finite_numbers_are_refused(scene_dict, section, key, value, match):
    scene_dict[section][key] = value
    with pytest.raises(InputError, match=match):
        scene_from_dict(scene_dict)


def test_an_earlier_resolved_scene_without_a_new_key_is_the_same_scene(small_scene, tmp_path):
    """A key added to the schema since a checkpoint or a study was written takes its default: the
    resume and the study go on; a changed value is still named."""
    import copy

    from eild_lmp.lammps.checkpoint import Checkpoint
    from eild_lmp._plugin_sources import fingerprint
    from eild_lmp.rundir import RunDirectory
    from eild_lmp.run.runner import check_resumable
    from eild_lmp.scene import as_resolved_now

    now = small_scene.to_toml_dict()
    earlier = copy.deepcopy(now)
    del earlier["loading"]["cap_width_diameters"]    # as if written before the key existed (its default is 1)
    assert earlier != now and as_resolved_now(earlier) == now
    # written when every test's [loading] keys were every scene's: another test's keys at their defaults
    flat = copy.deepcopy(now)
    flat["loading"].update(jaw_arc_deg=0.0, platens="flat", confining_MPa=0.0, end_zone_mm=0.0)
    assert as_resolved_now(flat) == now
    cp = Checkpoint(step=1000, restart=tmp_path / "r", states={}, n_ranks=1,
                    meta={"scene": earlier, "plugin": fingerprint()})
    check_resumable(RunDirectory(tmp_path), cp, small_scene, 1)
    changed = copy.deepcopy(earlier)
    changed["material"]["tensile_MPa"] = 1.0
    cp = Checkpoint(step=1000, restart=tmp_path / "r", states={}, n_ranks=1,
                    meta={"scene": changed, "plugin": fingerprint()})
    with pytest.raises(InputError, match="material.tensile_MPa: 1.0 -> 9.0"):
        check_resumable(RunDirectory(tmp_path), cp, small_scene, 1)
    # a key that today's scene does not know is not quietly dropped
    unknown = copy.deepcopy(now)
    unknown["material"]["a_removed_key"] = 1.0
    assert as_resolved_now(unknown) == unknown
