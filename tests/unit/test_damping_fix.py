"""The local damping's velocity: LAMMPS's half-step (default) or Yade's predicted one (plugin fix eild/damping)."""

import pytest

from eild_lmp.errors import InputError
from eild_lmp.lammps.deck import damping_fix
from eild_lmp.plan import make_plan
from eild_lmp.model.specimen import build_specimen
from eild_lmp.scene import scene_from_dict


def _plan(scene_dict):
    scene = scene_from_dict(scene_dict)
    return make_plan(scene, build_specimen(scene))


def test_default_is_lammps_fix_damping_cundall(scene_dict):
    assert damping_fix("all", _plan(scene_dict)) == "fix             damp all damping/cundall 0.2 0.2"


def test_predicted_uses_the_plugin_fix(scene_dict):
    scene_dict.setdefault("solver", {})["damping_velocity"] = "predicted"
    scene_dict["solver"]["damping"] = 0.3
    assert damping_fix("mobile", _plan(scene_dict)) == "fix             damp mobile eild/damping 0.3 0.3"


def test_an_unknown_velocity_is_named(scene_dict):
    scene_dict.setdefault("solver", {})["damping_velocity"] = "full_step"
    with pytest.raises(InputError) as info:
        scene_from_dict(scene_dict)
    assert "damping_velocity" in str(info.value)
