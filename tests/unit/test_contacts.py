"""The sphere-sphere contacts: JCFpm's (spring and Coulomb friction) by default, rolling and twisting
resistance on request (issue 28)."""

import pytest

from eild_lmp.errors import InputError
from eild_lmp.lammps.deck import setup_script
from eild_lmp.model.specimen import build_specimen
from eild_lmp.plan import make_plan
from eild_lmp.scene import load_scene

from ..conftest import INPUTS


def _pair_coeff(scene):
    spec = build_specimen(scene)
    plan = make_plan(scene, spec)
    lines = [ln for ln in setup_script(scene, spec, plan).splitlines() if ln.startswith("pair_coeff")]
    assert len(lines) == 1
    return plan, lines[0]


def test_the_contacts_resist_neither_rolling_nor_twisting_unless_asked():
    plan, line = _pair_coeff(load_scene(INPUTS / "three_point_bending_small.toml"))
    # the Yade-parity line: nothing after the damping model
    assert line.endswith("damping mass_velocity")
    assert "rolling" not in line and "twisting" not in line


def test_rolling_resistance_follows_ai_et_al_and_twisting_is_marshalls():
    scene = load_scene(INPUTS / "three_point_bending_small.toml")
    plan, line = _pair_coeff(scene.with_updates({"material": {"rolling_friction": 0.2}}))
    k = 2.25 * 0.2 ** 2 * plan.contact_kn
    assert plan.contact_roll_k == pytest.approx(k, rel=1e-15)
    assert line.endswith(f"damping mass_velocity rolling sds {k!r} 0.0 0.2")
    _, line = _pair_coeff(scene.with_updates({"material": {"rolling_friction": 0.2, "twisting_resistance": True}}))
    assert line.endswith("rolling sds " + f"{k!r} 0.0 0.2 twisting marshall")
    _, line = _pair_coeff(scene.with_updates({"material": {"twisting_resistance": True}}))
    assert line.endswith("damping mass_velocity twisting marshall")


@pytest.mark.parametrize("value", [-0.1, 1.5])
def test_a_rolling_friction_out_of_range_is_refused_by_name(value):
    scene = load_scene(INPUTS / "three_point_bending_small.toml")
    with pytest.raises(InputError, match="rolling_friction"):
        scene.with_updates({"material": {"rolling_friction": value}})
