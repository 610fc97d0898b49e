"""The AE analyzer on the small scene's run directory (no new simulation)."""

import json

import numpy as np
import pandas as pd
import pytest

from eild_lmp.ae.analysis import EVENT_COLUMNS, AEAnalysis

from .conftest import run_cli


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
