"""Ctrl-C and SIGTERM stop a run at its next safe point and say so (issue 26)."""

import json
import os
import signal
import subprocess
import time

import pytest

from ..conftest import SMALL_SCENE, bin_path


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_the_run_and_the_summary_says_interrupted(tmp_path, sig, code):
    out = tmp_path / "run"
    p = subprocess.Popen([bin_path("eild-lmp"), "run", str(SMALL_SCENE), "--out", str(out), "--no-progress", "-q"],
                         stderr=subprocess.PIPE, text=True)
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
