"""A resume continues the checkpointed run as it was, or refuses: damaged checkpoints and torn
records are passed over for the newest complete state (and the outputs are those of the run
left alone), an edited scene, another rank count or other plugin sources are refused with
exit 2 and nothing changed."""

import json
import shutil

import pytest

from ..conftest import run_cli, scene_variant
from .test_checkpoint import EVERY, _run_and_kill

pytestmark = pytest.mark.skipif(
    not __import__("eild_lmp.lammps.plugin", fromlist=["available"]).available(), reason="jcfpm plugin not built")


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """A reference run with checkpoints, and the same run killed after its checkpoint at >= 6000 steps."""
    tmp = tmp_path_factory.mktemp("resume_guards")
    scene = scene_variant(tmp, {"ae": {"mode": "online"}}, "small_guards")
    ref = tmp / "ref"
    run_cli("run", scene, "--out", ref, "--no-progress", "--checkpoint-every", EVERY)
    out = tmp / "killed"
    _run_and_kill(scene, out)
    return ref, out


def _copy(killed, tmp_path):
    dst = tmp_path / "run"
    shutil.copytree(killed[1], dst)
    return dst


def _newest(run):
    return json.loads((run / "checkpoint" / "latest.json").read_text())


def _snapshot(run):
    return {p.relative_to(run): p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()}


def _assert_same_outputs(run, ref):
    for f in ("load.csv", "breaks.csv", "ae_events.csv"):
        assert (run / f).read_bytes() == (ref / f).read_bytes(), f


def test_a_truncated_newest_state_and_a_torn_record_resume_from_the_checkpoint_before(killed, tmp_path):
    run = _copy(killed, tmp_path)
    newest = _newest(run)
    state = run / "checkpoint" / newest["state"]
    state.write_bytes(state.read_bytes()[: len(state.read_bytes()) // 2])
    with open(run / "load.raw", "a") as f:
        f.write("123456 0.0123 1.5e-0")    # a crash in mid-line
    proc = run_cli("resume", run, "--no-progress", "--checkpoint-every", EVERY)
    assert "passed over" in proc.stderr and f"step {newest['step']}" in proc.stderr
    s = json.loads((run / "summary.json").read_text())
    assert s["status"] == "completed" and s["resumed_from_step"] == newest["previous"]["step"]
    _assert_same_outputs(run, killed[0])


def test_an_unreadable_latest_json_and_a_truncated_restart_are_passed_over(killed, tmp_path):
    run = _copy(killed, tmp_path)
    newest = _newest(run)
    restart = run / "checkpoint" / newest["restart"]
    restart.write_bytes(restart.read_bytes()[:1000])
    (run / "checkpoint" / "latest.json").write_text('{"step": ')
    proc = run_cli("resume", run, "--no-progress", "--checkpoint-every", EVERY)
    assert "latest.json does not read" in proc.stderr and "is not the file its checkpoint wrote" in proc.stderr
    assert json.loads((run / "summary.json").read_text())["resumed_from_step"] == newest["previous"]["step"]
    _assert_same_outputs(run, killed[0])


def test_no_complete_checkpoint_is_refused_naming_each(killed, tmp_path):
    run = _copy(killed, tmp_path)
    states = list((run / "checkpoint").glob("state.*.pkl"))
    for f in states:
        f.write_bytes(b"\x80\x04")
    # the newest two, or a third when the kill came while a checkpoint was being written
    tried = [f for f in states if int(f.name.split(".")[1]) <= _newest(run)["step"]]
    before = _snapshot(run)
    proc = run_cli("resume", run, "--no-progress", check=False)
    assert proc.returncode == 2 and "no complete checkpoint" in proc.stderr
    assert len(tried) >= 2 and proc.stderr.count("does not read") == len(tried) and "Traceback" not in proc.stderr
    assert _snapshot(run) == before


@pytest.mark.parametrize("section,key,value", [("loading", "piston_velocity_m_s", 0.05),
                                                ("material", "tensile_MPa", 12.0)])
def test_a_scene_edited_since_the_checkpoint_is_refused(killed, tmp_path, section, key, value):
    import tomllib

    import tomli_w

    run = _copy(killed, tmp_path)
    text = (run / "scene.toml").read_text()
    data = tomllib.loads(text)
    old = data[section][key]
    data[section][key] = value
    (run / "scene.toml").write_text(tomli_w.dumps(data))
    before = _snapshot(run)
    proc = run_cli("resume", run, "--no-progress", check=False)
    assert proc.returncode == 2, proc.stderr
    assert f"{section}.{key}: {old!r} -> {value!r}" in proc.stderr and "Traceback" not in proc.stderr
    assert _snapshot(run) == before


def test_a_changed_output_section_still_resumes(killed, tmp_path):
    import tomllib

    import tomli_w

    run = _copy(killed, tmp_path)
    data = tomllib.loads((run / "scene.toml").read_text())
    data.setdefault("output", {})["figures"] = False
    (run / "scene.toml").write_text(tomli_w.dumps(data))
    run_cli("resume", run, "--no-progress", "--checkpoint-every", EVERY)
    _assert_same_outputs(run, killed[0])


@pytest.mark.mpi
def test_a_resume_on_another_number_of_ranks_is_refused(killed, tmp_path):
    run = _copy(killed, tmp_path)
    before = _snapshot(run)
    proc = run_cli("resume", run, "--no-progress", ranks=2, check=False)
    assert proc.returncode == 2
    assert "written on 1 rank(s)" in proc.stderr and "runs on 2" in proc.stderr and "Traceback" not in proc.stderr
    assert _snapshot(run) == before
