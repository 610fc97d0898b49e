"""The laboratory tests end to end, on small versions of the shipped examples (dense packings)."""

import json
import math
import tomllib

import numpy as np
import pandas as pd
import pytest
import tomli_w

from eild_lmp.study.claims import interval_stats

from ..conftest import INPUTS, roundoff_ensemble, run_cli
from .test_checkpoint import _run_and_kill

SMALL = {  # the examples at half size: the same physics, a tenth of the spheres
    "ucs": ("ucs_cylinder.toml", {"length_mm": 20.0, "depth_mm": 20.0, "height_mm": 40.0}, {}),
    "brazilian": ("brazilian_disc.toml", {"length_mm": 30.0, "height_mm": 30.0, "depth_mm": 15.0},
                  {"jaw_arc_deg": 20.0}),  # 10 degrees of a 30 mm disc hold no rim sphere
    "direct_tension": ("direct_tension_prism.toml", {"length_mm": 20.0, "depth_mm": 20.0, "height_mm": 40.0},
                       {"grip_length_mm": 5.0}),
}


def small_scene(tmp_path, test, **extra_loading):
    name, spec, load = SMALL[test]
    data = tomllib.loads((INPUTS / name).read_text())
    data["name"] = f"{test}_small"
    data["specimen"].update(spec)
    data["loading"].update({**load, **extra_loading})
    path = tmp_path / f"{test}_small.toml"
    path.write_text(tomli_w.dumps(data))
    return path


@pytest.fixture(scope="module")
def lab_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("lab")
    out = {}
    for test in SMALL:
        out[test] = d / test
        proc = run_cli("run", small_scene(d, test), "--out", out[test], "--no-progress")
        out[test + "_stdout"] = proc.stdout
    return out


def _summary(run):
    return json.loads((run / "summary.json").read_text())


def test_every_lab_test_writes_its_run_directory(lab_runs):
    from eild_lmp.loadings import loading_test

    for test in SMALL:
        run = lab_runs[test]
        s = _summary(run)
        assert s["status"] == "completed" and s["test"] == test and s["stopped_by"] == "stop_rule", test
        load = pd.read_csv(run / "load.csv")
        assert list(load.columns) == ["step", "time_s", *loading_test(test).load_columns]
        for f in ("breaks.csv", "ae_events.csv", "ae_summary.json", "record.png", "ae_map.png"):
            assert (run / f).is_file(), (test, f)
        # it failed: the smoothed load fell below half its peak, with breaks
        assert load["load_N"].iloc[-1] < 0.5 * s["peak_load_N"] and s["broken_total"] > 10
        assert "validity" in s


def test_ucs_numbers_follow_from_the_record(lab_runs):
    run, s = lab_runs["ucs"], _summary(lab_runs["ucs"])
    for k in ("ucs_MPa", "young_modulus_GPa", "poisson_ratio", "sigma_ci_MPa", "sigma_cd_MPa"):
        assert s.get(k) is not None and math.isfinite(s[k]), k
    assert s["ucs_MPa"] == pytest.approx(s["peak_load_N"] / (math.pi * 0.02**2 / 4) / 1e6, rel=1e-9)
    assert 0.0 < s["poisson_ratio"] < 0.5 and 5.0 < s["young_modulus_GPa"] < 50.0
    assert s["sigma_cd_MPa"] < s["ucs_MPa"]
    load = pd.read_csv(run / "load.csv")
    pre = load[load["step"] <= s["step_at_peak"]]
    # quasi-static: near the peak the lower platen carries what the upper one pushes
    near = pre[pre["load_N"] >= 0.8 * s["peak_load_N"]]
    assert near["reaction_N"].mean() == pytest.approx(near["load_N"].mean(), rel=0.1)
    assert (pre["lateral_strain"].iloc[-5:] < 0).all()  # it bulges
    assert "UCS" in lab_runs["ucs_stdout"] and "Poisson" in lab_runs["ucs_stdout"]


def test_brazilian_strength_is_two_p_over_pi_d_t(lab_runs):
    s = _summary(lab_runs["brazilian"])
    assert s["bts_MPa"] == pytest.approx(2 * s["peak_load_N"] / (math.pi * 0.03 * 0.015) / 1e6, rel=1e-9)
    v = s["validity"]
    assert set(v) >= {"central_share", "platen_break_fraction", "diametral_break_fraction", "valid", "reasons"}
    assert v["valid"] == (not v["reasons"])


def test_tension_and_compression_see_the_same_elastic_solid(lab_runs):
    # the same packing type, size and bonds: the moduli in tension and in compression agree
    e_t = _summary(lab_runs["direct_tension"])["young_modulus_GPa"]
    e_c = _summary(lab_runs["ucs"])["young_modulus_GPa"]
    assert e_t == pytest.approx(e_c, rel=0.25)
    s = _summary(lab_runs["direct_tension"])
    assert s["tensile_strength_MPa"] == pytest.approx(s["peak_load_N"] / 400e-6 / 1e6, rel=1e-9)
    # a rock is several times stronger in compression than in tension
    assert _summary(lab_runs["ucs"])["ucs_MPa"] > 3 * s["tensile_strength_MPa"]


def test_capped_ends_load_a_rough_ended_cylinder_over_its_whole_section(tmp_path, lab_runs):
    """A cylinder cut from a yade_like packing has rough ends: flat platens load the few spheres that
    stand out (docs/labtests.md: 3.2 MPa on this size, 0.13 of the 24 MPa of a flat-ended cylinder).
    Capped ends free across the load (Yade's blockedDOFs "z") load the whole section: the gauge
    sees the flat-ended cylinder's stiffness, and the strength is of its order (measured 0.72 of it:
    free ends do not confine the specimen as the platens' friction does)."""
    data = tomllib.loads(small_scene(tmp_path, "ucs", platens="capped", lateral="free").read_text())
    data["specimen"]["packing"] = "yade_like"
    path = tmp_path / "capped.toml"
    path.write_text(tomli_w.dumps(data))
    run_cli("run", path, "--out", tmp_path / "capped", "--no-progress")
    s, flat_ends = _summary(tmp_path / "capped"), _summary(lab_runs["ucs"])
    assert s["status"] == "completed" and s["validity"]["valid"], s["validity"]
    assert s["ucs_MPa"] > 0.5 * flat_ends["ucs_MPa"]
    assert s["young_modulus_GPa"] == pytest.approx(flat_ends["young_modulus_GPa"], rel=0.25)
    assert 0.0 < s["poisson_ratio"] < 0.5


@pytest.mark.slow
def test_grips_resume_after_a_kill(tmp_path):
    scene = small_scene(tmp_path, "direct_tension")
    ref = tmp_path / "ref"
    run_cli("run", scene, "--out", ref, "--no-progress", "--checkpoint-every", 1000)
    plain = tmp_path / "plain"
    run_cli("run", scene, "--out", plain, "--no-progress")
    out = tmp_path / "killed"
    _run_and_kill(scene, out, kill_after=2000)
    run_cli("resume", out, "--no-progress", "--checkpoint-every", 1000)
    for f in ("load.csv", "breaks.csv"):
        assert (plain / f).read_bytes() == (ref / f).read_bytes(), f
        assert (out / f).read_bytes() == (ref / f).read_bytes(), f


def test_bad_lab_geometry_is_refused_before_any_file(tmp_path):
    scene = small_scene(tmp_path, "direct_tension", grip_length_mm=19.0)
    proc = run_cli("run", scene, "--out", tmp_path / "x", "--no-progress", check=False)
    assert proc.returncode == 2 and "grip_length_mm" in proc.stderr
    assert not (tmp_path / "x").exists()
    scene = small_scene(tmp_path, "brazilian", jaw_arc_deg=4.0)
    proc = run_cli("run", scene, "--out", tmp_path / "y", "--no-progress", check=False)
    assert proc.returncode == 2 and "jaw_arc_deg = 4 holds no rim sphere" in proc.stderr
    assert not (tmp_path / "y").exists()


@pytest.mark.slow
@pytest.mark.mpi
def test_ucs_on_two_ranks(tmp_path, lab_runs):
    out = tmp_path / "ucs2"
    run_cli("run", small_scene(tmp_path, "ucs"), "--out", out, "--no-progress", ranks=2)
    s2 = _summary(out)
    assert s2["n_ranks"] == 2
    # another summation order: one more member of the one-rank round-off ensemble (the
    # strength scatters by several per cent with a 1e-12 change of the platen speed; the
    # modulus, measured before the damage, by a few parts in a thousand)
    ens = [_summary(lab_runs["ucs"])] + [_summary(r) for r in roundoff_ensemble(
        small_scene(tmp_path, "ucs"), tmp_path, "piston_velocity_m_s")]
    for key in ("ucs_MPa", "young_modulus_GPa"):
        lo, hi = interval_stats([e[key] for e in ens], level=0.99)["pi95"]
        assert np.isfinite(s2[key]) and lo <= s2[key] <= hi, (key, s2[key], lo, hi, [e[key] for e in ens])
