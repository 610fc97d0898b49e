"""The AE analyzer on the small scene's run directory (no new simulation)."""

import json

import numpy as np
import pandas as pd
import pytest

from eild_lmp.ae.analysis import EVENT_COLUMNS, AEAnalysis

from ..conftest import run_cli


@pytest.fixture(scope="module")
def analysed(small_run):
    run_cli("ae", small_run, "--lambda", "3", "--force")
    return small_run


def test_outputs_and_columns(analysed):
    ev = pd.read_csv(analysed / "ae_events.csv")
    s = json.loads((analysed / "ae_summary.json").read_text())
    assert list(ev.columns) == EVENT_COLUMNS
    assert s["n_events"] == len(ev) > 5 and s["n_events_started"] >= s["n_events"]
    for k in ("magnitude_min", "magnitude_mean", "magnitude_max", "b_value", "frac_90_95", "frac_95_100",
              "ipz_width_mm", "n_rupture_events", "magnitude_log"):
        assert k in s, k
    assert s["magnitude_log"] == "ln"
    assert np.allclose(ev["magnitude"], (2 / 3) * np.log(ev["delta_e_J"]) - 3.2)
    assert (ev["delta_e_J"] > 0).all()
    assert ev["n_breaks"].sum() <= s["n_breaks"]
    assert (analysed / "ae_magnitudes.png").stat().st_size > 10000 and (analysed / "ae_map.png").is_file()


def test_other_lambda_without_a_new_simulation(analysed):
    small = AEAnalysis(analysed, lam=1.5).run().results
    big = AEAnalysis(analysed, lam=5.0).run().results
    # a larger window clusters more breaks per event
    assert big.summary["n_events_started"] <= small.summary["n_events_started"]
    assert big.events["n_breaks"].mean() >= small.events["n_breaks"].mean()
    alone = AEAnalysis(analysed, lam=3.0, cluster=False).run().results
    assert alone.summary["n_events_started"] == alone.summary["n_breaks"]
    assert (alone.events["n_breaks"] == 1).all()
    ten = AEAnalysis(analysed, lam=3.0, log_base="log10").run().results
    assert np.allclose(ten.events["magnitude"], (2 / 3) * np.log10(ten.events["delta_e_J"]) - 3.2)


def test_lambda_above_what_was_recorded_is_refused(analysed):
    proc = run_cli("ae", analysed, "--lambda", "6", check=False)
    assert proc.returncode == 2 and "lambda_max" in proc.stderr


def test_an_analysis_with_other_options_is_not_replaced(analysed):
    before = (analysed / "ae_summary.json").read_bytes()
    proc = run_cli("ae", analysed, "--lambda", "2", check=False)
    assert proc.returncode == 2 and "--suffix" in proc.stderr
    assert (analysed / "ae_summary.json").read_bytes() == before
    run_cli("ae", analysed, "--lambda", "2", "--suffix", "lam2", "--no-plots")
    assert json.loads((analysed / "ae_summary_lam2.json").read_text())["lambda"] == 2.0


@pytest.fixture(scope="module")
def online_run(tmp_path_factory):
    from ..conftest import scene_variant

    d = tmp_path_factory.mktemp("online")
    scene = scene_variant(d, {"ae": {"mode": "online"}}, "small_online")
    run_cli("run", scene, "--out", d / "run", "--no-progress")
    return d / "run"


def test_online_detection_equals_the_recorded_analysis(online_run, small_run):
    """Events detected during the run equal the analyzer's on a recording of the same run."""
    assert (online_run / "breaks.csv").read_bytes() == (small_run / "breaks.csv").read_bytes()
    rec = json.loads((online_run / "ae" / "recording.json").read_text())
    assert rec["mode"] == "online" and not list((online_run / "ae").glob("energy_*.npz"))
    a = pd.read_csv(online_run / "ae_events.csv")
    b = AEAnalysis(small_run, lam=3.0).run().results.events
    assert len(a) > 5
    pd.testing.assert_frame_equal(a, b, check_exact=True, check_dtype=False)


def test_online_run_refuses_other_analysis_settings(online_run):
    proc = run_cli("ae", online_run, "--lambda", "2", "--suffix", "l2", check=False)
    assert proc.returncode == 2 and 'mode = "record"' in proc.stderr
    # the magnitude base is not a detection setting: it can change afterwards
    run_cli("ae", online_run, "--log", "log10", "--suffix", "log10")
    ev = pd.read_csv(online_run / "ae_events_log10.csv")
    assert np.allclose(ev["magnitude"], (2 / 3) * np.log10(ev["delta_e_J"]) - 3.2)


def test_b_values_need_enough_events(analysed):
    s = json.loads((analysed / "ae_summary.json").read_text())
    n = s["n_events"]
    assert n < 50  # the small scene's catalogue
    assert set(s["b_value"]) == {"skipped", "min_events"} and s["b_value"]["min_events"] == 50
    few = AEAnalysis(analysed, lam=3.0, b_min_events=n).run().results.summary["b_value"]
    assert np.isfinite(few["aki_utsu"]["b"]) and few["aki_utsu"]["n"] <= n
    proc = run_cli("ae", analysed, "--b-min-events", "1", check=False)
    assert proc.returncode == 2 and "--b-min-events" in proc.stderr


@pytest.mark.slow
def test_figures_off_then_drawn_later(online_run, tmp_path):
    """[output] figures = false changes no result and draws nothing; `eild-lmp plot` draws them afterwards."""
    from ..conftest import scene_variant

    from eild_lmp.viz.plots import FIGURES

    scene = scene_variant(tmp_path, {"ae": {"mode": "online"}, "output": {"figures": False}}, "small_online_nofig")
    run = tmp_path / "run"
    run_cli("run", scene, "--out", run, "--no-progress")
    for f in ("breaks.csv", "load.csv", "ae_events.csv"):
        assert (run / f).read_bytes() == (online_run / f).read_bytes(), f
    assert not list(run.glob("*.png"))
    out = run_cli("plot", run).stdout
    for f in FIGURES:
        assert (run / f).stat().st_size > 10000 and f in out, f
    again = run_cli("plot", run, check=False)
    assert again.returncode == 2 and "--force" in again.stderr
    run_cli("plot", run, "--force")
    nothing = run_cli("plot", tmp_path, check=False)
    assert nothing.returncode == 2 and "summary.json" in nothing.stderr
