"""Stress cases: each runs to its end or fails with a clear message and a failed
summary; none hangs, crashes or ends in a Python traceback."""

import json

import pytest

from ..conftest import run_cli, scene_variant

pytestmark = [pytest.mark.mpi, pytest.mark.slow]    # the cases run as one batch under mpirun -np 2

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


def _stem(case: str) -> str:
    return "stress_" + "".join(c if c.isalnum() else "_" for c in case)


@pytest.fixture(scope="module")
def stress_runs(tmp_path_factory):
    """Every case in one `mpirun -np 2 eild-lmp batch` (two one-rank cases at a time)."""
    d = tmp_path_factory.mktemp("stress")
    files = [scene_variant(d, CASES[case], _stem(case)) for case in CASES]
    proc = run_cli("batch", *files, "--out", d / "runs", ranks=2, check=False, timeout=1800)
    return d / "runs", proc


@pytest.mark.parametrize("case", list(CASES))
def test_stress_case_runs_or_fails_clearly(stress_runs, case):
    runs, proc = stress_runs
    out, log = runs / _stem(case), proc.stdout + proc.stderr
    status = {line.split(":")[0].strip(): line.split(":")[1].strip() for line in proc.stdout.splitlines() if ":" in line}
    assert status[_stem(case)] == ("failed" if case in FAILS else "completed"), (case, log[-3000:])
    assert proc.returncode == (1 if FAILS else 0)
    assert "Traceback" not in log, log[-3000:]
    s = json.loads((out / "summary.json").read_text())
    if case not in FAILS:
        assert s["status"] == "completed" and s["steps"] > 0
        assert (out / "load.csv").is_file() and (out / "breaks.csv").is_file()
    else:
        assert s["status"] == "failed" and s["failure"]
        assert f"{_stem(case)}: run failed:" in log and "partial outputs kept" in log
        assert (out / "load.csv").is_file()  # what was computed is kept
    if case == "very weak bonds":
        assert s["broken_total"] > 0.5 * s["n_bonds"]
    if case == "very strong bonds":
        assert s["broken_total"] == 0 and s["stopped_by"] == "max_deflection"
    if case == "tiny specimen":
        assert s["n_particles"] < 60
    if case == "dt 3 x critical":
        # the stability guard: what went wrong, at which step, dt and the critical dt
        assert "unstable" in s["failure"] and "step" in s["failure"]
        assert "dt = 9.4e-07 s" in s["failure"] and "critical step" in s["failure"]
        assert s["warnings"] and "critical step" in s["warnings"][0]
        assert "warning: dt" in log
    if case == "gamma_int at its limit":
        assert s["n_bonds"] > 0
