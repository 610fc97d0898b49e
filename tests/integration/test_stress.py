"""Stress cases: each runs to its end or fails with a clear message and a failed
summary; none hangs, crashes or ends in a Python traceback."""

import json

import pytest

from ..conftest import run_cli, scene_variant

GAMMA_LIMIT = (1.125 + 1.875) / 1.875

CASES = {
    "shape 1": {"heterogeneity": {"weibull_shape": 1.0}},
    "cutoffs 0.01-100, shape 2": {"heterogeneity": {"weibull_shape": 2.0, "cutoff_min": 0.01, "cutoff_max": 100.0}},
    "very weak bonds": {"material": {"tensile_MPa": 0.01, "cohesion_MPa": 0.04}},
    "very strong bonds": {"material": {"tensile_MPa": 9000.0, "cohesion_MPa": 40000.0},
                          "loading": {"stop": {"max_deflection_mm": 0.1}}},
    "gamma_int at its limit": {"material": {"interaction_range": GAMMA_LIMIT - 1e-9}},
    "tiny specimen": {"specimen": {"length_mm": 16.0, "height_mm": 6.0, "depth_mm": 4.0}},
    "fast piston 1 m/s": {"loading": {"piston_velocity_m_s": 1.0}},
    "dt 3 x critical": {"solver": {"dt_s": 9.4e-7}},
}
#: how each case ends, measured (2026-12-21): a change of outcome is a change of behaviour to look at
FAILS = {"dt 3 x critical"}


@pytest.mark.parametrize("case", list(CASES))
def test_stress_case_runs_or_fails_clearly(tmp_path, case):
    scene = scene_variant(tmp_path, CASES[case], "stress")
    out = tmp_path / "run"
    proc = run_cli("run", scene, "--out", out, "--no-progress", check=False, timeout=300)
    assert proc.returncode == (1 if case in FAILS else 0), (case, proc.returncode, proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    if proc.returncode == 0:
        assert s["status"] == "completed" and s["steps"] > 0
        assert (out / "load.csv").is_file() and (out / "breaks.csv").is_file()
    else:
        assert s["status"] == "failed" and s["failure"]
        assert "run failed:" in proc.stderr and "partial outputs kept" in proc.stderr
        assert (out / "load.csv").is_file()  # what was computed is kept
    if case == "very weak bonds":
        assert s["broken_total"] > 0.5 * s["n_bonds"]
    if case == "very strong bonds":
        assert proc.returncode == 0 and s["broken_total"] == 0 and s["stopped_by"] == "max_deflection"
    if case == "tiny specimen":
        assert s["n_particles"] < 60
    if case == "dt 3 x critical":
        # the stability guard: what went wrong, at which step, dt and the critical dt
        assert proc.returncode == 1
        assert "unstable" in s["failure"] and "step" in s["failure"]
        assert "dt = 9.4e-07 s" in s["failure"] and "critical step" in s["failure"]
        assert s["warnings"] and "critical step" in s["warnings"][0]
        assert "warning: dt" in proc.stderr
    if case == "gamma_int at its limit":
        assert proc.returncode == 0 and s["n_bonds"] > 0
