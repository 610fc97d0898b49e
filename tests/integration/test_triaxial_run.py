"""The triaxial test and the failure envelope end to end, on a half-size triaxial example (slow: two runs)."""

import json
import shutil
import subprocess
import tomllib

import numpy as np
import pandas as pd
import pytest
import tomli_w

from eild_lmp import cli

from ..conftest import INPUTS, bin_path


@pytest.mark.slow
def test_an_envelope_runs_ucs_and_triaxial_on_one_specimen_and_resumes(tmp_path, capsys):
    data = tomllib.loads((INPUTS / "triaxial_cylinder.toml").read_text())
    data["name"] = "triaxial_small"
    data["specimen"].update(length_mm=20.0, depth_mm=20.0, height_mm=40.0)
    scene = tmp_path / "triaxial_small.toml"
    scene.write_text(tomli_w.dumps(data))
    out = tmp_path / "env"
    assert cli.main(["envelope", str(scene), "--confining", "0,5", "--out", str(out)]) == 0
    env = json.loads((out / "envelope.json").read_text())
    assert env["statuses"] == {"p0_rep00": "completed", "p5_rep00": "completed"}
    ucs = json.loads((out / "p0_rep00" / "summary.json").read_text())
    tx = json.loads((out / "p5_rep00" / "summary.json").read_text())
    # the same specimen, unconfined and confined: the confinement raises the peak, not the stiffness
    assert ucs["n_particles"] == tx["n_particles"]
    assert tx["confining_MPa"] == 5.0 and tx["sigma1_peak_MPa"] == pytest.approx(tx["deviatoric_peak_MPa"] + 5.0)
    assert tx["sigma1_peak_MPa"] > ucs["ucs_MPa"] + 5.0
    assert tx["young_modulus_GPa"] == pytest.approx(ucs["young_modulus_GPa"], rel=0.2)
    assert tx["validity"]["valid"] and tx["confinement_breaks"] <= 0.02 * tx["n_bonds"]
    load = pd.read_csv(out / "p5_rep00" / "load.csv")
    # the hydrostatic stage: the servo holds the upper platen at p A, so the deviatoric load stays near 0 while
    # the pressure rises and settles to it in the hold; the displacement counts from the stage's end
    stage = load["displacement_mm"] < 0
    pa = 5e6 * tx["area_mm2"] * 1e-6
    assert stage.sum() > 20 and load["displacement_mm"].iloc[0] < 0
    assert (load["load_N"][stage].abs() < 0.1 * pa).all() and abs(load["load_N"][stage].iloc[-1]) < 0.01 * pa
    assert (load["confining_MPa"][~stage] == 5.0).all() and tx["stopped_by"] == "stop_rule"
    assert [p["case"] for p in env["points"]] == ["p0_rep00", "p5_rep00"]
    mc = env["mohr_coulomb"]
    assert mc["n"] == 2 and mc["sigma_c_MPa"] == pytest.approx(ucs["ucs_MPa"]) and mc["friction_deg"] > 0
    assert (out / "envelope.png").is_file()
    # plain LAMMPS runs the triaxial deck to the same record, its own stop rule included (the travel beyond the peak)
    shutil.copytree(out / "p5_rep00" / "deck", tmp_path / "plain" / "deck")
    proc = subprocess.run([bin_path("lmp"), "-in", "deck/in.eild", "-log", "log.lammps"], cwd=tmp_path / "plain",
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr
    a = np.loadtxt(tmp_path / "plain" / "load.raw", comments="#")
    b = np.loadtxt(out / "p5_rep00" / "load.raw", comments="#")
    assert a.shape == b.shape and np.array_equal(a, b)
    capsys.readouterr()
    # a second call runs nothing and fits the same envelope
    assert cli.main(["envelope", str(scene), "--confining", "0,5", "--out", str(out)]) == 0
    assert json.loads((out / "envelope.json").read_text())["mohr_coulomb"] == mc


@pytest.mark.slow
def test_a_triaxial_run_killed_in_its_confinement_resumes_to_identical_outputs(tmp_path):
    """The servo's state (its travel and speed) and the jacket survive a checkpoint taken in the hydrostatic stage."""
    from ..conftest import run_cli
    from .test_checkpoint import _run_and_kill

    data = tomllib.loads((INPUTS / "triaxial_cylinder.toml").read_text())
    data["name"] = "triaxial_small"
    data["specimen"].update(length_mm=20.0, depth_mm=20.0, height_mm=40.0)
    scene = tmp_path / "triaxial_small.toml"
    scene.write_text(tomli_w.dumps(data))
    ref, plain, out = tmp_path / "ref", tmp_path / "plain", tmp_path / "killed"
    run_cli("run", scene, "--out", ref, "--no-progress", "--checkpoint-every", 1000)
    run_cli("run", scene, "--out", plain, "--no-progress")
    step = _run_and_kill(scene, out, kill_after=2000, timeout=300.0)
    assert step < 3795    # in the hydrostatic stage: 15 axial periods of 25.3 us at dt = 1e-7 s
    run_cli("resume", out, "--no-progress", "--checkpoint-every", 1000)
    for f in ("load.csv", "breaks.csv"):
        assert (plain / f).read_bytes() == (ref / f).read_bytes(), f
        assert (out / f).read_bytes() == (ref / f).read_bytes(), f
