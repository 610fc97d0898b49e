"""Failure envelopes (Mohr-Coulomb, Hoek-Brown) and the triaxial jacket's membrane, on data with known answers."""

import math

import numpy as np
import pytest

from eild_lmp.errors import InputError
from eild_lmp.labtests.envelope import fit_hoek_brown, fit_mohr_coulomb
from eild_lmp.loadings.triaxial import membrane_patches


def _mc_sigma1(s3, phi_deg, c):
    k = (1 + math.sin(math.radians(phi_deg))) / (1 - math.sin(math.radians(phi_deg)))
    return 2 * c * math.sqrt(k) + k * np.asarray(s3, float)


def test_mohr_coulomb_of_exact_points_is_the_envelope_they_lie_on():
    s3 = np.array([0.0, 5e6, 10e6, 20e6])
    fit = fit_mohr_coulomb(s3, _mc_sigma1(s3, 35.0, 12e6))
    assert fit.friction_deg == pytest.approx(35.0, abs=1e-9)
    assert fit.cohesion_Pa == pytest.approx(12e6, rel=1e-9)
    assert fit.r2 == pytest.approx(1.0)
    assert fit.friction_se_deg == pytest.approx(0.0, abs=1e-6)
    assert fit.n == 4


def test_mohr_coulomb_standard_error_grows_with_scatter_and_is_unknown_from_two_points():
    rng = np.random.default_rng(3)
    s3 = np.repeat([0.0, 5e6, 10e6, 20e6], 3)
    s1 = _mc_sigma1(s3, 30.0, 10e6)
    small = fit_mohr_coulomb(s3, s1 + rng.normal(0, 0.5e6, len(s3)))
    large = fit_mohr_coulomb(s3, s1 + rng.normal(0, 5e6, len(s3)))
    assert 0 < small.friction_se_deg < large.friction_se_deg
    assert abs(small.friction_deg - 30.0) < 3 * small.friction_se_deg + 1e-9
    two = fit_mohr_coulomb([0.0, 10e6], _mc_sigma1([0.0, 10e6], 30.0, 10e6))
    assert two.friction_deg == pytest.approx(30.0) and math.isnan(two.friction_se_deg)


def test_hoek_brown_of_exact_points_gives_m_i_and_sigma_ci():
    sci, mi = 200e6, 28.0
    s3 = np.array([0.0, 5e6, 10e6, 20e6, 40e6])
    s1 = s3 + sci * np.sqrt(mi * s3 / sci + 1.0)
    fit = fit_hoek_brown(s3, s1)
    assert fit.m_i == pytest.approx(mi, rel=1e-9)
    assert fit.sigma_ci_Pa == pytest.approx(sci, rel=1e-9)
    assert fit.sigma1(s3) == pytest.approx(s1, rel=1e-12)


@pytest.mark.parametrize("s3, s1, what", [
    ([5e6, 5e6], [30e6, 31e6], "two confinements"),
    ([0.0, 10e6], [30e6, 8e6], "sigma_1 > sigma_3"),
    ([0.0, 10e6], [30e6, 35e6], "positive friction angle"),
])
def test_envelopes_refuse_points_that_define_none(s3, s1, what):
    with pytest.raises(InputError, match=what):
        fit_mohr_coulomb(s3, s1)


def test_membrane_presses_on_the_outermost_sphere_within_reach_of_each_patch():
    patch = np.array([0, 0, 0, 1, 1, 2])
    height = np.array([1.0, 3.0, 2.0, 5.0, 4.0, 1.0])
    assert membrane_patches(patch, height).tolist() == [1, 3, 5]
    reach = np.array([True, False, True, False, True, True])
    assert membrane_patches(patch, height, reach).tolist() == [2, 4, 5]
    # a patch without a sphere within reach is a hollow the membrane spans
    assert membrane_patches(np.array([0, 1, 2]), np.ones(3), np.array([True, True, False])).tolist() == [0, 1]


def test_an_envelope_derives_a_ucs_case_at_zero_and_triaxial_cases_elsewhere(tmp_path):
    from eild_lmp.errors import OutputExistsError
    from eild_lmp.scene import load_scene
    from eild_lmp.study.envelope import envelope_cases, prepare_envelope_dir

    from ..conftest import INPUTS

    scene = load_scene(INPUTS / "triaxial_cylinder.toml")
    cases = envelope_cases(scene, [10, 0, 5], replicates=2)
    assert list(cases) == ["p0_rep00", "p5_rep00", "p10_rep00", "p0_rep01", "p5_rep01", "p10_rep01"]
    ucs, tx = cases["p0_rep00"], cases["p10_rep01"]
    assert ucs.loading.test == "ucs" and "confining_MPa" not in ucs.loading.model_dump()
    assert tx.loading.test == "triaxial" and tx.loading.confining_MPa == 10.0
    assert tx.specimen.seed == scene.specimen.seed + 1 and ucs.specimen.seed == scene.specimen.seed
    assert tx.heterogeneity.seed == scene.heterogeneity.seed + 1
    for bad in ([5.0], [0, 0], [-1, 5]):
        with pytest.raises(InputError, match="two or more distinct confinements"):
            envelope_cases(scene, bad)
    with pytest.raises(InputError, match="not 'ucs'|not 'brazilian'"):
        envelope_cases(load_scene(INPUTS / "brazilian_disc.toml"), [0, 5])
    out = tmp_path / "env"
    prepare_envelope_dir(out, cases)
    prepare_envelope_dir(out, envelope_cases(scene, [0, 5, 10, 20]))   # more confinements extend it
    # a directory of an earlier version, whose scenes lack a key added since, is the same envelope
    import json

    marker = out / "envelope_cases.json"
    old = json.loads(marker.read_text())
    for case in old.values():
        case["loading"].pop("polygon_contacts")    # a key of today's schema, at its default
    marker.write_text(json.dumps(old))
    prepare_envelope_dir(out, cases)
    with pytest.raises(OutputExistsError, match="another envelope"):
        prepare_envelope_dir(out, envelope_cases(scene.with_updates({"material": {"tensile_MPa": 8.0}}), [0, 5]))
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(OutputExistsError, match="not an envelope directory"):
        prepare_envelope_dir(other, cases)
    assert (other / "notes.txt").read_text() == "mine"


def test_two_rank_groups_share_every_confinement_costliest_first():
    from eild_lmp.batch import deal
    from eild_lmp.scene import load_scene
    from eild_lmp.study.envelope import cost_order, envelope_cases

    from ..conftest import INPUTS

    cases = envelope_cases(load_scene(INPUTS / "triaxial_cylinder.toml"), [0, 5, 10, 20], replicates=3)
    order = [label for label, _ in cost_order(cases)]
    assert order[:3] == ["p20_rep00", "p20_rep01", "p20_rep02"] and order[-1] == "p0_rep02"
    groups = deal(order, 2)
    # in replicate order one group got every 5 and 20 MPa case; dealt costliest first each gets some
    for p in ("p20", "p10", "p5", "p0"):
        assert all(any(label.startswith(p + "_") for label in g) for g in groups)


def test_the_envelope_fits_the_valid_runs_only():
    from eild_lmp.study.envelope import envelope_lines, fit_envelope

    ok = {"valid": True, "reasons": []}
    s1 = _mc_sigma1([0.0, 5e6, 10e6], 40.0, 8e6) / 1e6
    summaries = {
        "p0_rep00": {"status": "completed", "ucs_MPa": s1[0], "validity": ok},
        "p5_rep00": {"status": "completed", "sigma1_peak_MPa": s1[1], "confining_MPa": 5.0, "validity": ok},
        "p10_rep00": {"status": "completed", "sigma1_peak_MPa": s1[2], "confining_MPa": 10.0, "validity": ok},
        "p20_rep00": {"status": "completed", "sigma1_peak_MPa": 500.0, "confining_MPa": 20.0,
                      "validity": {"valid": False, "reasons": ["the ends crushed"]}},
        "p30_rep00": {"status": "failed"},
        "p40_rep00": None,
    }
    env = fit_envelope(summaries)
    assert [p["case"] for p in env["points"]] == ["p0_rep00", "p10_rep00", "p5_rep00"]
    assert env["excluded"] == {"p20_rep00": "invalid: the ends crushed", "p30_rep00": "failed", "p40_rep00": "missing"}
    assert env["mohr_coulomb"]["friction_deg"] == pytest.approx(40.0) and env["mohr_coulomb"]["cohesion_MPa"] == pytest.approx(8.0)
    assert env["hoek_brown"]["n"] == 3
    text = "\n".join(envelope_lines(env))
    assert "phi 40.00 deg" in text and "excluded: failed" in text
    from eild_lmp.viz.plots import envelope

    ax = envelope(env).axes[0]
    assert len(ax.lines) == 3 and "phi 40.0 deg" in ax.get_legend().get_texts()[1].get_text()
    one = fit_envelope({"p0_rep00": summaries["p0_rep00"]})
    assert "two confinements" in one["mohr_coulomb"]["error"] and "two confinements" in one["hoek_brown"]["error"]
