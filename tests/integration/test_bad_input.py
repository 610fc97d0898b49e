"""The bad-input battery: every malformed scene, file or argument gets a specific
message naming the key or line, exit status 2, and nothing on disk changes."""

import copy
import hashlib
import tomllib

import numpy as np
import pytest
import tomli_w

from eild_lmp import cli

from ..conftest import SMALL_SCENE

BASE = tomllib.loads(SMALL_SCENE.read_text())


def _set(path, value):
    def edit(d, tmp):
        sec, key = path.split(".")
        d[sec][key] = value
    return edit


def _del(path):
    def edit(d, tmp):
        sec, key = path.split(".")
        del d[sec][key]
    return edit


def _packing(text):
    def edit(d, tmp):
        (tmp / "pack.txt").write_text(text)
        d["specimen"]["packing_file"] = str(tmp / "pack.txt")
    return edit


def _alpha(text):
    """An alpha file for a 3-sphere packing (pairs 0-1, 1-2 bonded)."""
    def edit(d, tmp):
        _packing("0.000 0.000 0.000 0.0015\n0.000 0.003 0.000 0.0015\n0.000 0.006 0.000 0.0015\n")(d, tmp)
        (tmp / "alpha.txt").write_text(text)
        het = d["heterogeneity"]
        for k in ("weibull_shape", "weibull_scale", "seed"):
            het.pop(k, None)
        het["alpha_file"] = str(tmp / "alpha.txt")
    return edit


def _both(*edits):
    def edit(d, tmp):
        for e in edits:
            e(d, tmp)
    return edit


SCENES = [
    # (case, edit, what the message must name)
    ("missing key", _del("specimen.length_mm"), "[specimen] length_mm: required key is missing"),
    ("missing section", lambda d, t: d.pop("material"), "[material]: required key is missing"),
    ("unknown key", _set("specimen.lenght_mm", 60.0), "[specimen] lenght_mm: unknown key"),
    ("wrong type", _set("material.young_GPa", "fifty"), "[material] young_GPa"),
    ("units: GPa given in Pa", _set("material.young_GPa", 50e9), "[material] young_GPa"),
    ("piston too fast to be quasi-static", _set("loading.piston_velocity_m_s", 300.0), "piston_velocity_m_s"),
    ("negative size", _set("specimen.height_mm", -20.0), "[specimen] height_mm"),
    ("zero depth", _set("specimen.depth_mm", 0.0), "[specimen] depth_mm"),
    ("radius range inverted", _both(_set("specimen.radius_min_mm", 2.0), _set("specimen.radius_max_mm", 1.0)),
     "radius_min_mm"),
    ("specimen thinner than a sphere", _set("specimen.depth_mm", 2.0), "depth_mm"),
    ("gamma_int violates the limit", _set("material.interaction_range", 1.7), "gamma_int < (Rmin+Rmax)/Rmax"),
    ("gamma_int below 1", _set("material.interaction_range", 0.9), "interaction_range"),
    ("shape zero", _set("heterogeneity.weibull_shape", 0.0), "weibull_shape"),
    ("shape negative", _set("heterogeneity.weibull_shape", -2.0), "weibull_shape"),
    ("shape a word", _set("heterogeneity.weibull_shape", "big"), "weibull_shape"),
    ("cutoffs inverted", _both(_set("heterogeneity.cutoff_min", 5.0), _set("heterogeneity.cutoff_max", 0.5)),
     "cutoffs inverted"),
    ("friction out of range", _set("material.friction_deg", 95.0), "friction_deg"),
    ("dt negative", _set("solver.dt_s", -1e-7), "[solver] dt_s"),
    ("damping 1", _set("solver.damping", 1.0), "[solver] damping"),
    ("unknown bond law", _set("solver.bond_law", "hooke"), "[solver] bond_law"),
    ("loader with 2 sides", lambda d, t: d["loading"].update(loader_shape="polygon", loader_segments=2),
     "loader_segments"),
    ("AE lambda above what is recorded", lambda d, t: d.setdefault("ae", {}).update(lambda_analysis=6.0),
     "lambda_analysis"),
    ("unknown test", _set("loading.test", "true_triaxial"), "[loading] test: unknown test; one of"),
    ("test missing", lambda d, t: d["loading"].pop("test"), "[loading] test: required key is missing"),
    ("another test's key", _set("loading.confining_MPa", 5.0),
     "[loading]: Value error, test = 'three_point_bending' has no confining_MPa (keys of test = 'triaxial')"),
    ("a test's key out of range", _set("loading.loader_segments", 2), "[loading] loader_segments"),
    ("bad scene name", lambda d, t: d.update(name="my beam"), "name"),
    ("packing file missing", lambda d, t: d["specimen"].update(packing_file=str(t / "nowhere.txt")),
     "packing_file: file not found"),
    ("packing NaN", _packing("0 0 0 0.0015\n0 0.003 nan 0.0015\n"), "line 2: non-finite"),
    ("packing short line", _packing("0 0 0 0.0015\n0 0.003 0.0015\n"), "line 2: expected 4 numbers"),
    ("packing negative radius", _packing("0 0 0 0.0015\n0 0.003 0 -0.0015\n"), "line 2: radius must be > 0"),
    ("packing overlap beyond tolerance", _packing("0 0 0 0.0015\n0 0.001 0 0.0015\n0 0.004 0 0.0015\n"),
     "overlap"),
    ("alpha unknown pair", _alpha("0 1 1.0\n1 2 1.0\n0 2 1.0\n"), "line 3: pair (0, 2) is not a bond"),
    ("alpha missing bonds", _alpha("0 1 1.0\n"), "have no alpha"),
    ("alpha not a number", _alpha("0 1 1.0\n1 2 big\n"), "line 2"),
    ("beam too big for this machine's memory",
     _both(_set("specimen.length_mm", 24000.0), _both(_set("specimen.height_mm", 8000.0),
                                                      _set("specimen.depth_mm", 4000.0))),
     "of memory; this machine has"),
    ("dt too small for LAMMPS to count", _set("solver.dt_s", 1e-30), "more than LAMMPS can count"),
    ("a boolean for a number", _set("material.young_GPa", True), "a boolean where a number"),
    ("alpha pair given twice", _alpha("0 1 1.0\n1 2 1.0\n1 0 2.0\n"),
     "line 3: pair (1, 0) is given again (first on line 1)"),
    ("alpha absurdly large", _alpha("0 1 1.0\n1 2 1e300\n"), "line 2: alpha = 1e+300 is above 1000"),
    ("eild summary missing", lambda d, t: (d["heterogeneity"].pop("weibull_shape"),
                                           d["heterogeneity"].update(eild=str(t / "eild.json"))),
     "eild: file not found"),
]


def _snapshot(*roots):
    out = {}
    for root in roots:
        for p in sorted(root.rglob("*")):
            if p.is_file():
                out[p] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.fixture
def existing_run(tmp_path):
    """A directory that looks like an earlier run, with a result that must survive."""
    d = tmp_path / "existing"
    (d / "deck").mkdir(parents=True)
    (d / "scene.toml").write_text('name = "earlier"\n')
    (d / "summary.json").write_text('{"status": "completed", "peak_load_N": 123.0}\n')
    return d


def _main(capsys, *args) -> tuple[int, str]:
    code = cli.main([str(a) for a in args])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("case,edit,expect", SCENES, ids=[c[0] for c in SCENES])
def test_bad_scene(tmp_path, capsys, existing_run, case, edit, expect):
    data = copy.deepcopy(BASE)
    edit(data, tmp_path)
    scene = tmp_path / "bad.toml"
    scene.write_text(tomli_w.dumps(data))
    before = _snapshot(tmp_path, SMALL_SCENE.parent)
    for args in (["run", scene, "--out", tmp_path / "new"], ["deck", scene, "--out", tmp_path / "new"],
                 ["run", scene, "--out", existing_run, "--force"]):
        code, err = _main(capsys, *args)
        assert code == 2, (case, err)
        assert expect in err, (case, err)
        assert not (tmp_path / "new").exists()
        assert _snapshot(tmp_path, SMALL_SCENE.parent) == before


def test_not_toml_and_missing_scene(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[specimen\nlength_mm = 1\n")
    code, err = _main(capsys, "run", bad, "--out", tmp_path / "o")
    assert code == 2 and "not valid TOML" in err and "line 1" in err
    code, err = _main(capsys, "run", tmp_path / "none.toml", "--out", tmp_path / "o")
    assert code == 2 and "scene file not found" in err
    assert not (tmp_path / "o").exists()


def test_existing_output_is_never_overwritten(tmp_path, capsys, existing_run):
    before = _snapshot(existing_run)
    for cmd in (["run", SMALL_SCENE, "--out", existing_run], ["deck", SMALL_SCENE, "--out", existing_run]):
        code, err = _main(capsys, *cmd)
        assert code == 2 and "exists" in err and "--force" in err
    assert _snapshot(existing_run) == before
    # a non-empty directory that is not a run is refused even with --force
    other = tmp_path / "thesis"
    other.mkdir()
    (other / "chapter1.tex").write_text("precious")
    code, err = _main(capsys, "run", SMALL_SCENE, "--out", other, "--force")
    assert code == 2 and (other / "chapter1.tex").read_text() == "precious"
    # a file in the way
    f = tmp_path / "afile"
    f.write_text("x")
    code, err = _main(capsys, "deck", SMALL_SCENE, "--out", f)
    assert code == 2 and f.read_text() == "x"


@pytest.mark.parametrize("args,expect", [
    (["run", SMALL_SCENE, "--out", "{tmp}/o", "--checkpoint-every", "-5"], "checkpoint-every"),
    (["resume", "{tmp}"], "no checkpoint"),
    (["ae", "{tmp}"], "no summary.json"),
    (["ae", "{tmp}", "--lambda", "-1"], "lam (--lambda) must be > 0"),
    (["paraview", "{tmp}"], "not a run directory"),
    (["report", "{tmp}"], "not a study directory"),
    (["eild", "{tmp}/none.png", "--pixel-size-um", "1", "--out", "{tmp}/e"], "not found"),
    (["eild", "{img}", "--pixel-size-um", "0", "--out", "{tmp}/e"], "pixel_size_um (--pixel-size-um) must be > 0"),
    (["eild", "{img}", "--pixel-size-um", "1", "--threshold", "1.5", "--out", "{tmp}/e"], "--threshold"),
    (["eild", "{img}", "--pixel-size-um", "1", "--s", "-0.2", "--out", "{tmp}/e"], "s (--s, the interaction factor"),
    (["weibull", "{tmp}/none.txt"], "cannot read"),
    (["plot-heterogeneity", "--shapes", "2,-1", "--out", "{tmp}/h"], "--shapes"),
    (["batch", SMALL_SCENE, SMALL_SCENE, "--out", "{tmp}/b"], "two scene files share the name"),
    (["batch", SMALL_SCENE, "{tmp}/none.toml", "--out", "{tmp}/b"], "scene file not found"),
    (["batch", SMALL_SCENE, "--out", "{tmp}/b", "--checkpoint-every", "1500"], "checkpoint-every"),
    (["study", SMALL_SCENE.parent / "paper_study.toml", "--out", "{tmp}/s", "--scale", "2"], "--scale"),
    (["envelope", SMALL_SCENE.parent / "triaxial_cylinder.toml", "--confining", "5", "--out", "{tmp}/e"],
     "two or more distinct confinements"),
    (["envelope", SMALL_SCENE, "--confining", "0,5", "--out", "{tmp}/e"], "an envelope runs a triaxial scene"),
])
def test_bad_arguments(tmp_path, capsys, args, expect):
    from skimage import io

    img = tmp_path / "img.png"
    io.imsave(img, (np.random.default_rng(0).random((40, 40)) * 255).astype(np.uint8), check_contrast=False)
    before = _snapshot(tmp_path)
    code, err = _main(capsys, *[str(a).format(tmp=tmp_path, img=img) for a in args])
    assert code == 2 and expect in err, err
    assert _snapshot(tmp_path) == before


def test_a_confinement_that_is_not_a_number_is_an_argument_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["envelope", str(SMALL_SCENE.parent / "triaxial_cylinder.toml"), "--confining", "0,x",
                  "--out", str(tmp_path / "e")])
    assert info.value.code == 2 and "a comma-separated list of confinements in MPa, got '0,x'" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_empty_and_unreadable_images(tmp_path, capsys):
    from skimage import io

    black = tmp_path / "black.png"
    io.imsave(black, np.zeros((60, 60), np.uint8), check_contrast=False)
    junk = tmp_path / "junk.tif"
    junk.write_bytes(b"\x00\x01 definitely not a tiff")
    for img, expect in ((black, "no contrast"), (junk, "cannot read image")):
        code, err = _main(capsys, "eild", img, "--pixel-size-um", "2", "--out", tmp_path / "e")
        assert code == 2 and expect in err, err
        assert not (tmp_path / "e").exists()


def test_plan_prints_the_estimate_and_refuses_what_does_not_fit(tmp_path, capsys):
    code = cli.main(["plan", str(SMALL_SCENE)])
    out = capsys.readouterr().out
    assert code == 0 and "spheres       about" in out and "this machine" in out
    data = copy.deepcopy(BASE)
    data["specimen"].update(length_mm=24000.0, height_mm=8000.0, depth_mm=4000.0)
    (tmp_path / "big.toml").write_text(tomli_w.dumps(data))
    code, err = _main(capsys, "plan", tmp_path / "big.toml")
    assert code == 2 and "big.toml" in err and "GiB of memory" in err


def test_a_deck_lammps_refuses_leaves_the_run_failed(tmp_path, monkeypatch):
    """A failure before step 0 (LAMMPS refusing the deck) is written down, not left as "running"."""
    import json

    from eild_lmp.errors import RunFailedError
    from eild_lmp.run import runner
    from eild_lmp.scene import load_scene

    def refuse(*args, **kwargs):
        raise RunFailedError("LAMMPS could not set up the deck: ERROR: (a test's refusal)")

    monkeypatch.setattr(runner, "Engine", refuse)
    with pytest.raises(RunFailedError):
        runner.run_scene(load_scene(SMALL_SCENE), tmp_path / "r", progress=False)
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["status"] == "failed" and "a test's refusal" in summary["failure"]


def test_two_commands_into_one_output_one_wins(tmp_path):
    """Two `deck` commands started together into the same --out: one writes it, the other is refused
    (the directory is taken atomically with a lock; it used to be checked seconds before it was made)."""
    import subprocess
    import sys

    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "eild_lmp", "deck", str(SMALL_SCENE), "--out", str(out)]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = sorted((p.wait(timeout=300), p.stderr.read()) for p in procs)
    assert [code for code, _ in results] == [0, 2], results
    assert "being written by another process" in results[1][1] or "exists and is not empty" in results[1][1]
    assert (out / "deck" / "in.eild").is_file() and not (out / ".eild-lmp.lock").exists()


def test_a_lock_left_by_a_killed_process_is_taken_over(tmp_path):
    import json
    import socket

    from eild_lmp._io import LOCK_NAME, lock_output_dir, release_output_dir
    from eild_lmp.errors import OutputExistsError

    d = tmp_path / "r"
    d.mkdir()
    (d / LOCK_NAME).write_text(json.dumps({"pid": 2**22 + 12345, "host": socket.gethostname(), "since": "then"}))
    lock_output_dir(d)    # no such process: taken over
    with pytest.raises(OutputExistsError, match="being written by another process"):
        (d / LOCK_NAME).write_text(json.dumps({"pid": 1, "host": socket.gethostname(), "since": "now"}))
        lock_output_dir(d)    # process 1 runs: held
    (d / LOCK_NAME).unlink()
    lock_output_dir(d)
    release_output_dir(d)
    assert not (d / LOCK_NAME).exists() and d.is_dir()    # not made by this process: kept


def test_a_full_disk_is_one_line_not_a_traceback(tmp_path, capsys, monkeypatch):
    import errno

    from eild_lmp.run import runner

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "o" / "bonds.csv"))

    monkeypatch.setattr(runner, "write_outputs_of_specimen", full)
    code, err = _main(capsys, "deck", SMALL_SCENE, "--out", tmp_path / "o")
    lines = [line for line in err.splitlines() if "warning:" not in line]    # the small beam's resolution warning
    assert code == 1 and len(lines) == 1, err
    assert "the disk is full" in err and "bonds.csv" in err and "Traceback" not in err
    assert not (tmp_path / "o" / ".eild-lmp.lock").exists()    # the lock is given back
    with pytest.raises(OSError):
        cli.main(["deck", str(SMALL_SCENE), "--out", str(tmp_path / "o2"), "-v"])    # -v: the traceback


@pytest.mark.parametrize("where", ["outputs", "checkpoint"])
def test_a_disk_that_fills_during_the_run_leaves_a_failed_summary(tmp_path, capsys, monkeypatch, where):
    """The run sets room aside at its start (.eild-lmp.reserve): when the disk fills while it writes
    its outputs or a checkpoint, summary.json still says "failed", with the reason."""
    import errno
    import json

    from eild_lmp.lammps import checkpoint
    from eild_lmp.run import runner

    def full(*args, **kwargs):
        assert (tmp_path / "o" / ".eild-lmp.reserve").stat().st_size > 0    # set aside before the run
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "o" / "load.csv"))

    monkeypatch.setattr(*((runner, "_finish", full) if where == "outputs" else (checkpoint, "_write_files", full)))
    data = copy.deepcopy(BASE)
    data["specimen"].update(length_mm=16.0, height_mm=6.0, depth_mm=4.0)    # a few dozen spheres: quick
    (tmp_path / "tiny.toml").write_text(tomli_w.dumps(data))
    code, err = _main(capsys, "run", tmp_path / "tiny.toml", "--out", tmp_path / "o", "--no-progress",
                      "--checkpoint-every", "1000")
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert code == 1 and s["status"] == "failed", (err, s)
    assert ("disk filled" if where == "outputs" else "checkpoint at step 1000 could not be written") in s["failure"]
    assert "Traceback" not in err
    assert not list((tmp_path / "o").glob(".eild-lmp.*"))    # the reserve and the lock are given back
