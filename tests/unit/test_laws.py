"""The bond-law classes: their coefficient tables, and how they decode what LAMMPS writes (no LAMMPS)."""

import math

import numpy as np
import pytest

from eild_lmp.laws import HUGE, LAWS, BondLaw, bond_law


def test_the_registry_names_every_law_and_refuses_others():
    assert set(LAWS) == {"jcfpm", "bpm_rotational"}
    with pytest.raises(ValueError, match="unknown bond law 'pfc'.*bpm_rotational"):
        bond_law("pfc")


@pytest.mark.parametrize("name", sorted(LAWS))
def test_every_law_declares_what_the_engine_asks(name):
    law = bond_law(name)
    assert isinstance(law, BondLaw) and law.name == name
    assert law.break_columns >= 6 and law.probe_values and law.mode_rule
    assert law.energy_sums in ("plugin", "python")
    assert law.bond_style("7").split()[:1] == ["bond_style"] and " 7" in law.bond_style("7")
    assert "bond_coeffs.lmp" in law.bond_section()
    for line in (law.newton(), law.special_bonds(), law.integrator()):
        assert line.splitlines()[-1].split()[0] in ("newton", "special_bonds", "fix")
    # a law that does not report break states must name a reporter that evaluates them
    assert law.reports_break_state or law.needs_every_step


def test_jcfpm_coefficients_are_one_line_per_bond_with_the_strengths():
    header, rows, fmt = bond_law("jcfpm").coefficient_table(
        np.array([1e7, 2e7]), np.array([3e6, 6e6]), np.array([10.0, 20.0]), np.array([40.0, 80.0]),
        math.tan(math.radians(19)))
    assert header.startswith("# bond_coeff type kn ks Fn_max Fs_max tan_phi")
    assert rows.shape == (2, 6) and list(rows[:, 0]) == [1, 2]
    assert rows[1, 1:5].tolist() == [2e7, 6e6, 20.0, 80.0]
    assert rows[0, 5] == pytest.approx(0.3443, abs=1e-4)
    assert len(fmt) == 6


def test_bpm_coefficients_have_no_bending_and_unreachable_torque_limits():
    _, rows, fmt = bond_law("bpm_rotational").coefficient_table(
        np.array([1e7]), np.array([3e6]), np.array([10.0]), np.array([40.0]), 0.3)
    # type Kr Ks Kt Kb Fcr Fcs Tct Tcb gnorm gslide groll gtwist
    assert rows[0].tolist() == [1, 1e7, 3e6, 0, 0, 10.0, 40.0, HUGE, HUGE, 0, 0, 0, 0]
    assert len(fmt) == 13


def test_jcfpm_breaks_carry_mode_and_force_and_the_contact_point():
    arr = np.array([[120, 5, 9, 0.1, 0.2, 0.3, 2, -1.5, 7.0]])
    got = bond_law("jcfpm").decode_breaks(arr)
    assert got.step.tolist() == [120] and got.tag1.tolist() == [5] and got.tag2.tolist() == [9]
    assert got.point.tolist() == [[0.1, 0.2, 0.3]]
    assert got.mode.tolist() == [2] and got.fn.tolist() == [-1.5] and got.fs.tolist() == [7.0]
    assert bond_law("jcfpm").logs_contact_point


def test_bpm_breaks_leave_mode_and_contact_point_to_the_engine():
    law = bond_law("bpm_rotational")
    got = law.decode_breaks(np.array([[7, 1, 2, 0.0, 0.0, 0.0]]))
    assert got.mode is None and got.fn is None and not law.logs_contact_point


def test_jcfpm_states_come_from_the_bond_and_its_type_is_its_id():
    # engpot, Fn (tension +), |Fs|, bond type
    arr = np.array([[0.5, 2.0, 3.0, 4.0], [0.25, -1.0, 0.0, 1.0]])
    st = bond_law("jcfpm").decode_states(arr, None, None, None)
    assert st.bond_id.tolist() == [3, 0] and st.fn.tolist() == [2.0, -1.0]
    assert st.fs.tolist() == [3.0, 0.0] and st.energy.tolist() == [0.5, 0.25]


def test_bpm_states_split_the_force_on_atom_one_along_the_bond():
    kn, ks = np.array([2.0, 4.0]), np.array([1.0, 1.0])
    # d = x1 - x2 along +x; a force on atom 1 towards atom 2 (-x) is tension; 3 N of shear along z
    arr = np.array([[1e-3, 0.0, 0.0, -6.0, 0.0, 3.0]])
    st = bond_law("bpm_rotational").decode_states(arr, np.array([2.0]), kn, ks)
    assert st.bond_id.tolist() == [1]
    assert st.fn[0] == pytest.approx(6.0) and st.fs[0] == pytest.approx(3.0)
    assert st.energy[0] == pytest.approx(0.5 * (36.0 / 4.0 + 9.0 / 1.0))
    keep = st.select(np.array([False]))
    assert len(keep) == 0


def test_only_bpm_repeats_its_bond_style_after_a_restart():
    assert bond_law("bpm_rotational").resume_keeps("bond_style", "bond_style bpm/rotational ...")
    assert not bond_law("jcfpm").resume_keeps("bond_style", "bond_style jcfpm ...")
