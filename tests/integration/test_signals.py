"""Ctrl-C and SIGTERM stop a run at its next safe point and say so (issue 26)."""

import json
import os
import signal
import subprocess
import time

import pytest

from ..conftest import SMALL_SCENE, bin_path, run_cli


@pytest.mark.parametrize("sig, code, checkpoints", [(signal.SIGINT, 130, True), (signal.SIGTERM, 143, False)])
def test_a_signal_stops_the_run_and_the_summary_says_interrupted(tmp_path, small_run, sig, code, checkpoints):
    """Without checkpoints the run stops at the signal; with them it runs on to the checkpoint grain
    and writes one there, before its first periodic one is due, and a resume from it gives the
    uninterrupted run's files."""
    out = tmp_path / "run"
    extra = ["--checkpoint-every", "50000"] if checkpoints else []    # the small scene ends before 20 000 steps
    p = subprocess.Popen([bin_path("eild-lmp"), "run", str(SMALL_SCENE), "--out", str(out), "--no-progress", "-q",
                          *extra], stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while not ((out / "load.raw").is_file() and (out / "load.raw").stat().st_size > 20000):  # the loop runs
        assert p.poll() is None and time.time() < deadline, "the run ended before it could be interrupted"
        time.sleep(0.1)
    p.send_signal(sig)
    t0 = time.time()
    err = p.communicate(timeout=60)[1]
    assert p.returncode == code, err
    assert time.time() - t0 < 10
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and s["interrupted"]["signal"] == int(sig)
    assert f"interrupted by {sig.name}" in err and "Traceback" not in err
    assert os.path.getsize(out / "load.csv") > 0  # what ran is kept
    at = s["interrupted"]["checkpoint_step"]
    if not checkpoints:
        assert at is None
        return
    assert at % 1000 == 0 and s["interrupted"]["step"] <= at < s["interrupted"]["step"] + 1000, s["interrupted"]
    assert json.loads((out / "checkpoint" / "latest.json").read_text())["step"] == at
    run_cli("resume", out, "--no-progress")
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed" and s["resumed_from_step"] == at
    for f in ("load.csv", "breaks.csv", "ae_events.csv"):
        assert (out / f).read_bytes() == (small_run / f).read_bytes(), f


def test_ctrl_c_to_mpirun_stops_the_whole_study(tmp_path):
    """mpirun passes Ctrl-C to every rank; the interrupted cases stop the study (each resumes from its
    checkpoint later) instead of the study going on to its next cases."""
    out = tmp_path / "study"
    cmd = [bin_path("mpirun"), "-np", "2", bin_path("eild-lmp"), "study", str(SMALL_SCENE.parent / "paper_study_quick.toml"),
           "--out", str(out), "--no-progress", "--replicates", "1"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 300
    while not list(out.glob("cases/*/*/load.raw")):
        assert p.poll() is None and time.time() < deadline, "the study ended before it could be interrupted"
        time.sleep(0.2)
    time.sleep(2.0)
    p.send_signal(signal.SIGINT)
    log = p.communicate(timeout=120)[0]
    assert p.returncode != 0, log
    # the signal came during each group's first case: no group may start another
    assert sum(": running " in line for line in log.splitlines()) <= 2, log
    assert "interrupted" in log and "Traceback" not in log
