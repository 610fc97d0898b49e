"""Checkpoint and resume: on one rank a run killed with SIGKILL and resumed (checkpoints on) gives
the same files as the same run without checkpoints; on two ranks a killed and
resumed run gives the files of the run left alone with the same checkpoint interval. The killed
run's directory has white space, '#', '$', quotes and '&' in its name."""

import json
import os
import signal
import subprocess
import time

import pytest

from ..conftest import SMALL_SCENE, bin_path, run_cli, scene_variant

EVERY = 1000
KILL_AFTER = 6000  # steps: the small scene peaks near 9000 and stops near 16000


def _run_and_kill(scene, out, kill_after=KILL_AFTER, timeout=120.0, ranks=1):
    """Start a checkpointed run, SIGKILL it once a checkpoint at >= kill_after is on disk."""
    cmd = [bin_path("eild-lmp"), "run", str(scene), "--out", str(out), "--no-progress",
           "--checkpoint-every", str(EVERY)]
    if ranks > 1:
        cmd = [bin_path("mpirun"), "-np", str(ranks), *cmd]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    latest = out / "checkpoint" / "latest.json"
    t0 = time.monotonic()
    try:
        while time.monotonic() - t0 < timeout:
            if proc.poll() is not None:
                pytest.fail(f"the run ended (rc {proc.returncode}) before it could be killed: "
                            f"{proc.stderr.read().decode()[-2000:]}")
            try:
                step = json.loads(latest.read_text())["step"]
            except (FileNotFoundError, json.JSONDecodeError, KeyError):
                step = -1
            if step >= kill_after:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                return step
            time.sleep(0.002)
        pytest.fail("no checkpoint appeared in time")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.mark.parametrize("law,ae_mode,ranks", [("jcfpm", "record", 1),
                                               pytest.param("bpm_rotational", "record", 1, marks=pytest.mark.slow),
                                               pytest.param("jcfpm", "online", 1, marks=pytest.mark.slow),
                                               pytest.param("jcfpm", "online", 2, marks=pytest.mark.mpi)])
def test_killed_run_resumes_to_identical_outputs(tmp_path, request, law, ae_mode, ranks):
    if law == "jcfpm":
        from eild_lmp.lammps import plugin as jcfpm_plugin

        if not jcfpm_plugin.available():
            pytest.skip("jcfpm plugin not built")
    if (law, ae_mode, ranks) == ("jcfpm", "record", 1):
        # the small scene itself, whose run without checkpoints the session has: checkpointing is
        # invisible when a run checkpointed, killed and resumed gives its files
        scene, ref = SMALL_SCENE, request.getfixturevalue("small_run")
    else:
        scene = scene_variant(tmp_path, {"solver": {"bond_law": law}, "ae": {"mode": ae_mode}}, f"small_{law}")
        ref = tmp_path / "ref"
        run_cli("run", scene, "--out", ref, "--no-progress", "--checkpoint-every", EVERY, ranks=ranks)

    # in a directory whose name LAMMPS would split and cut (the engine gives it a link of a plain name)
    out = tmp_path / "killed run #1 $x 'q' & y"
    killed_at = _run_and_kill(scene, out, ranks=ranks)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] != "completed"
    # the killed run can be neither re-run in place nor left half-finished silently
    again = run_cli("run", scene, "--out", out, "--no-progress", check=False)
    assert again.returncode == 2 and "exists" in again.stderr

    run_cli("resume", out, "--no-progress", "--checkpoint-every", EVERY, ranks=ranks)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed" and s["resumed_from_step"] >= killed_at
    for f in ("load.csv", "breaks.csv", "ae_events.csv"):
        assert (out / f).read_bytes() == (ref / f).read_bytes(), f
    # a finished run has nothing to resume
    done = run_cli("resume", out, "--no-progress", check=False)
    assert done.returncode == 2 and "already completed" in done.stderr


def test_resume_without_checkpoint_is_refused(tmp_path):
    out = tmp_path / "plain"
    run_cli("deck", SMALL_SCENE, "--out", out)
    proc = run_cli("resume", out, check=False)
    assert proc.returncode == 2 and "no checkpoint" in proc.stderr


@pytest.mark.parametrize("every", [0, 1500])
def test_checkpoint_every_must_be_a_positive_multiple_of_the_grain(tmp_path, every):
    proc = run_cli("run", SMALL_SCENE, "--out", tmp_path / "x", "--checkpoint-every", every, check=False)
    assert proc.returncode == 2 and "checkpoint-every" in proc.stderr and "1000" in proc.stderr
    assert not (tmp_path / "x").exists()
