"""The loading tests' registry, scene rules and pure parts (no LAMMPS)."""

import tomllib

import numpy as np
import pandas as pd
import pytest

from eild_lmp.errors import InputError
from eild_lmp.loadings import TESTS, loading_test
from eild_lmp.loadings.base import find_peak, id_group, trailing_mean
from eild_lmp.loadings.direct_tension import Grips
from eild_lmp.loadings.platens import Platens, distance_to_platens
from eild_lmp.loadings.ucs import end_validity
from eild_lmp.scene import load_scene, scene_from_dict

from ..conftest import INPUTS

LAB = {"ucs": "ucs_cylinder.toml", "triaxial": "triaxial_cylinder.toml", "brazilian": "brazilian_disc.toml",
       "direct_tension": "direct_tension_prism.toml"}


def _dict(name):
    return tomllib.loads((INPUTS / name).read_text())


def _error(data) -> str:
    with pytest.raises(InputError) as info:
        scene_from_dict(data)
    return str(info.value)


def test_registry_matches_the_scene_and_the_examples():
    # each test's [loading] model is the scene's for that test
    assert all(cls.config.model_fields["test"].annotation.__args__ == (name,) for name, cls in TESTS.items())
    for test, name in LAB.items():
        assert test in name and load_scene(INPUTS / name).loading.test == test
    for name, cls in TESTS.items():
        t = loading_test(name)
        assert t.name == name and t.load_columns and t.summary_keys and t.curves
    with pytest.raises(ValueError, match="unknown loading test"):
        loading_test("true_triaxial")


@pytest.mark.parametrize("test,shape", [("ucs", "disc"), ("brazilian", "box"), ("three_point_bending", "cylinder")])
def test_a_test_refuses_a_shape_it_cannot_load(test, shape):
    data = _dict(LAB.get(test, "three_point_bending_small.toml"))
    data["specimen"]["shape"] = shape
    if shape != "box":  # keep the diameters equal so that only the test's rule fails
        data["specimen"]["depth_mm" if shape == "cylinder" else "height_mm"] = data["specimen"]["length_mm"]
    msg = _error(data)
    assert f"test = '{test}' needs [specimen] shape" in msg and repr(shape) in msg


def test_a_cylinder_needs_equal_diameters():
    data = _dict("ucs_cylinder.toml")
    data["specimen"]["depth_mm"] = 39.0
    msg = _error(data)
    assert "length_mm and depth_mm are both its diameter" in msg and "39.0" in msg


def test_keys_of_another_test_are_refused():
    data = _dict("ucs_cylinder.toml")
    data["loading"]["bearing_pad_radii"] = 2.0
    msg = _error(data)
    assert "test = 'ucs' has no bearing_pad_radii" in msg and "three_point_bending" in msg
    data = _dict("three_point_bending_small.toml")
    data["loading"]["end_zone_mm"] = 2.0
    assert "has no end_zone_mm" in _error(data)
    data = _dict("three_point_bending_small.toml")
    data["loading"]["grip_length_mm"] = 5.0
    assert "has no grip_length_mm" in _error(data)


def test_each_test_checks_what_its_keys_cannot_check_alone():
    """The test's own class refuses what needs the specimen too (direct tension's gauge length)."""
    data = _dict("direct_tension_prism.toml")
    data["loading"]["grip_length_mm"] = data["specimen"]["height_mm"] / 2 - 1.0
    msg = _error(data)
    assert "leaves a gauge length" in msg and "grip_length_mm" in msg
    data["loading"]["grip_length_mm"] = "auto"
    scene_from_dict(data)    # the default grips leave a gauge length


def test_caps_and_the_lateral_condition_are_their_tests_settings():
    data = _dict("three_point_bending_small.toml")
    data["loading"]["lateral"] = "free"
    assert "has no lateral (keys of test = 'ucs' or 'brazilian')" in _error(data)
    data = _dict("ucs_cylinder.toml")
    data["loading"]["lateral"] = "free"
    assert 'set platens = "capped"' in _error(data)
    data["loading"]["platens"] = "capped"
    data["loading"]["cap_thickness_mm"] = 30.0
    assert "less than half" in _error(data)
    data = _dict("brazilian_disc.toml")
    data["loading"].update(lateral="free", jaw_arc_deg=0.0)
    assert "set jaw_arc_deg" in _error(data)


@pytest.mark.parametrize("lateral, push, load, integrated", [
    ("fixed", "push cap_hi move linear 0.0 0.0 -0.03", "c_f_hi", "mobile"),
    ("free", "push cap_hi setforce NULL NULL 0.0", "f_push[3]", "all")])
def test_a_capped_ucs_moves_its_end_layers_with_the_platens(lateral, push, load, integrated):
    """The caps are the end spheres within the cap thickness of each end, moved rigidly (out of the
    integration) or along z only (integrated, z force taken off); the load is the upper cap's z force."""
    from types import SimpleNamespace

    from eild_lmp.model.specimen import build_specimen

    data = _dict("ucs_cylinder.toml")
    data["specimen"].update(length_mm=20.0, depth_mm=20.0, height_mm=40.0)
    data["loading"].update(platens="capped", lateral=lateral)
    scene = scene_from_dict(data, base=INPUTS)
    sp = build_specimen(scene)
    test = loading_test("ucs")
    g = test.geometry(scene, sp)
    x, r = sp.packing.positions, sp.packing.radii
    low, up = g.cap_members(x, r)
    assert g.cap_thickness == pytest.approx(2 * r.max())
    assert np.all(x[low, 2] - r[low] <= g.z_bottom + g.cap_thickness) and np.all(x[up, 2] + r[up] >= g.z_top - g.cap_thickness)
    assert not set(low) & set(up) and 0 < len(low) < 0.3 * len(x)
    plan = SimpleNamespace(geometry=g, piston_velocity=0.03)
    assert test.integrate_group(plan) == integrated
    deck = test.deck_section(sp, plan)
    assert f"fix             {push}" in deck and "w_top" not in deck
    assert f"variable        pload equal {load}" in deck
    assert "group           mobile subtract all caps" in test.system_section(sp, plan)


def test_a_triaxial_test_needs_a_confinement_and_loads_between_flat_platens():
    data = _dict("triaxial_cylinder.toml")
    data["loading"]["confining_MPa"] = 0.0
    assert "needs confining_MPa > 0" in _error(data)
    data = _dict("triaxial_cylinder.toml")
    data["loading"]["platens"] = "capped"
    assert "test = 'triaxial' has no platens" in _error(data)
    data = _dict("ucs_cylinder.toml")
    data["loading"]["confining_MPa"] = 5.0
    assert "test = 'ucs' has no confining_MPa" in _error(data)


def test_a_triaxial_deck_confines_before_the_platen_moves():
    """The hydrostatic stage: the jacket on the mantle's outermost spheres, the upper platen servo-held at
    p A until the confinement ends; the load is the platen's force beyond p A, the displacement counts from then."""
    from eild_lmp.model.specimen import build_specimen
    from eild_lmp.plan import make_plan

    data = _dict("triaxial_cylinder.toml")
    data["specimen"].update(length_mm=20.0, depth_mm=20.0, height_mm=40.0)
    scene = scene_from_dict(data, base=INPUTS)
    sp = build_specimen(scene)
    plan = make_plan(scene, sp)
    g, test = plan.geometry, plan.loading
    period = test.period(g, 50e9, 5000.0)
    assert g.ramp_time == pytest.approx(10 * period) and g.hold_time == pytest.approx(5 * period)
    # the step limit holds the travel to the maximum deflection after the confinement
    ucs = make_plan(scene.with_updates({"loading": {"test": "ucs", "confining_MPa": None,
                                                   "confining_ramp_periods": None, "confining_hold_periods": None}}), sp)
    assert plan.max_steps - ucs.max_steps == int(np.ceil(15 * period / plan.dt))
    x, r = sp.packing.positions, sp.packing.radii
    mantle = test.jacket(sp, g)
    assert len(mantle) > 0.2 * len(x)
    rho = np.hypot(x[:, 0] - g.xc, x[:, 1] - g.yc) + r
    assert rho[mantle].min() >= 0.5 * g.diameter - 2 * r.max()
    # loose spheres too: the membrane presses on whatever it touches, bonded or not
    nb = np.bincount(np.concatenate([sp.bonds.id1, sp.bonds.id2]), minlength=len(r))
    assert (nb[mantle] < 3).any()
    deck = test.deck_section(sp, plan)
    assert test.displacement(plan) == f"-v_pz-{0.03 * g.confinement_time!r}"
    assert f"fix             jacket jacket eild/jacket {g.xc!r} {g.yc!r} pconf " in deck
    assert f"servo ftarget 1.0 {g.confinement_time!r} {g.confining * g.area!r}" in deck
    assert f"variable        ftarget equal v_pconf*{g.area!r}" in deck
    assert deck.index("variable        pload equal f_w_top[3]-v_ftarget") > deck.index("variable        pload equal f_w_top[3]\n")
    assert "group           jacket id" in test.system_section(sp, plan)


def test_triaxial_results_count_from_the_end_of_the_confinement():
    """E and nu of the confined rock: strains referenced at the platen's arrival, stress the deviatoric."""
    from types import SimpleNamespace

    from eild_lmp.loadings.triaxial import Triaxial, TriaxialGeometry

    g = TriaxialGeometry(xc=0, yc=0, z_bottom=0, z_top=0.08, half_width=0.03, y_lo=0, y_hi=0, height=0.08,
                         width=0.04, depth=0.04, area=np.pi * 0.02 ** 2, diameter=0.04, confining=5e6,
                         ramp_time=1e-3, hold_time=1e-3)
    plan = SimpleNamespace(geometry=g, smooth_records=3, dt=1e-7)
    e_mod, nu, n = 40e9, 0.25, 400
    t = np.linspace(0, 6e-3, n + 1)
    start = int(np.searchsorted(t, 2e-3))
    conf = np.minimum(t / 1e-3, 1.0) * 5e6
    hydro = -conf * (1 - 2 * nu) / e_mod                      # the hydrostatic strain (extension negative)
    dev_strain = np.where(t > 2e-3, 0.03 * (t - 2e-3) / 0.08, 0.0)
    dev = np.minimum(e_mod * dev_strain, 60e6)                # elastic to 60 MPa, then flat
    raw = pd.DataFrame({"step": np.arange(n + 1) * 150, "time_s": t, "deflection_m": 0.03 * (t - 2e-3),
                        "load_N": dev * g.area, "reaction_N": dev * g.area + conf * g.area,
                        "lateral_extension": -hydro + nu * dev / e_mod, "gauge_strain": -hydro + dev / e_mod,
                        "confining_Pa": conf, "jacket_released": np.zeros(n + 1, int)})
    test = Triaxial()
    load = test.load_frame(raw, np.zeros(n + 1, int), np.zeros(n + 1, int), plan)
    assert test.loading_start(raw, plan) == start
    assert load["axial_strain"].iloc[start] == 0 and load["lateral_strain"].iloc[start] == pytest.approx(0, abs=1e-15)
    assert load["axial_stress_MPa"].to_numpy() == pytest.approx(load["deviatoric_stress_MPa"] + conf / 1e6)
    breaks = pd.DataFrame({"step": [10, 200 * 150, 210 * 150], "z_m": [0.04, 0.04, 0.04]})
    out = test.results(load, breaks, plan, None)
    assert out["deviatoric_peak_MPa"] == pytest.approx(60.0, rel=1e-6)
    assert out["sigma1_peak_MPa"] == pytest.approx(65.0, rel=1e-6) and out["confining_MPa"] == 5.0
    assert out["young_modulus_GPa"] == pytest.approx(40.0, rel=1e-3)
    assert out["poisson_ratio"] == pytest.approx(nu, rel=1e-3)
    assert out["jacket_released_max_pre_peak"] == 0
    assert out["confinement_breaks"] == 1 and out["validity"]["confinement_break_fraction"] == pytest.approx(1 / 3)
    assert not out["validity"]["valid"] and "hydrostatic stage" in out["validity"]["reasons"][0]


def test_a_lab_scene_survives_updates():
    # a study dumps and validates again: every key is then given, none away from its default
    s = load_scene(INPUTS / "direct_tension_prism.toml")
    assert s.with_updates({"heterogeneity": {"weibull_shape": 6.0}}).loading.grip_length_mm == 10.0


def test_trailing_mean_peak():
    p = np.array([0, 1, 5, 2, 2, 2, 1.0])
    pk = find_peak(p, 3)
    assert (pk.peak, pk.i_peak) == (5.0, 2)
    assert pk.peak_smoothed == pytest.approx(trailing_mean(p, 3)[2:].max())
    # from record 3 on (a stage before the loading not a candidate): its window counts from record 5
    late = find_peak(p, 3, start=3)
    assert (late.peak, late.i_peak) == (2.0, 3) and late.i_peak_smoothed == 5
    assert late.peak_smoothed == pytest.approx(trailing_mean(p, 3)[5])


def test_id_group_is_one_based_and_wraps():
    text = id_group("g", np.arange(40), per_line=16)
    assert text.startswith("group           g id 1 2 ") and text.count("&\n") == 2 and " 40\n" in text
    with pytest.raises(ValueError):
        id_group("g", np.empty(0, int))


def _platens():
    return Platens(xc=0.0, yc=0.0, z_bottom=0.0, z_top=0.08, half_width=0.03, y_lo=-0.03, y_hi=0.03, height=0.08,
                   width=0.04, depth=0.04)


def test_distance_to_platens():
    pts = np.array([[0, 0, 0.001], [0, 0, 0.04], [0, 0, 0.079]])
    assert distance_to_platens(pts, _platens()) == pytest.approx([0.001, 0.04, 0.001])


def test_end_validity_flags_crushed_ends_only():
    g = _platens()
    uniform = pd.DataFrame({"step": np.arange(100), "z_m": np.linspace(0.0005, 0.0795, 100)})
    v = end_validity(uniform, 99, g)
    assert v.valid and v.shares["end_break_fraction"] == pytest.approx(0.2, abs=0.02)
    ends = pd.DataFrame({"step": np.arange(100), "z_m": np.r_[np.full(60, 0.002), np.linspace(0.01, 0.07, 40)]})
    v = end_validity(ends, 99, g)
    assert not v.valid and "the ends crushed" in v.reasons[0]
    # breaks after the peak do not count
    assert end_validity(ends, 10, g).shares["end_break_fraction"] == 1.0


def test_grips_members_and_gauge():
    g = Grips(z_bottom=0.0, z_top=0.08, grip_length=0.01, gauge_length=0.06, height=0.08, area=1.6e-3,
              clearance=0.00375)
    low, up = g.grip_members(np.array([0.005, 0.01, 0.04, 0.07, 0.075]))
    assert list(low) == [0, 1] and list(up) == [3, 4]
    d = loading_test("direct_tension").loader_distance(np.array([[0, 0, 0.01], [0, 0, 0.04]]), g)
    assert d == pytest.approx([0.0, 0.03])


def test_a_lab_study_reports_its_macros_per_shape(tmp_path):
    from types import SimpleNamespace

    from eild_lmp.study.macros import macro_table, write_macro_report

    def run(value, valid=True):
        return SimpleNamespace(summary={"test": "direct_tension", "tensile_strength_MPa": value,
                                        "young_modulus_GPa": 30.0, "validity": {"valid": valid, "reasons":
                                                                                [] if valid else ["at a grip"]}})

    cases = {(0, "4"): run(5.0), (1, "4"): run(6.0), (2, "4"): run(9.0, valid=False), (0, "inf"): run(7.0)}
    t = macro_table(cases, "direct_tension", valid_only=True)
    row = t[(t["shape"] == "4") & (t["key"] == "tensile_strength_MPa")].iloc[0]
    assert row["n"] == 2 and row["mean"] == 5.5 and row["sd"] == pytest.approx(0.7071, 1e-3)
    every = macro_table(cases, "direct_tension", valid_only=False)
    assert every[(every["shape"] == "4") & (every["key"] == "tensile_strength_MPa")].iloc[0]["n"] == 3
    st = SimpleNamespace(cases=cases, meta={"study": {"name": "m", "base_scene": "dt.toml"}})
    text = write_macro_report(tmp_path, st).read_text()
    assert "| valid cases | 2 of 3 | 1 of 1 |" in text and "5.5 +- 0.707 (n 2)" in text
    assert "replicate 2 shape 4: at a grip" in text  # an invalid case is named, never dropped silently


def test_jaws_hold_the_rim_spheres_of_their_arc():
    from eild_lmp.loadings.brazilian import BrazilianGeometry

    g = BrazilianGeometry(xc=0.0, yc=0.0, z_bottom=-0.02, z_top=0.02, half_width=0.03, y_lo=-0.01, y_hi=0.01,
                          height=0.04, width=0.04, depth=0.02, diameter=0.04, thickness=0.02, zc=0.0,
                          jaw_arc_deg=10.0, rim=0.003)
    pts = np.array([[0, 0, 0.019], [0, 0, -0.019], [0.019 * np.sin(np.radians(4)), 0, 0.019 * np.cos(np.radians(4))],
                    [0.019 * np.sin(np.radians(6)), 0, 0.019 * np.cos(np.radians(6))], [0, 0, 0.01], [0.019, 0, 0]])
    low, up = g.jaw_members(pts)
    assert list(low) == [1] and list(up) == [0, 2]  # 6 degrees off the axis is outside a 10-degree arc; 10 mm is inside
