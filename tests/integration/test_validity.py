"""Validity in runs: the runner's summary, the elastic zone near the loaders, engaging supports."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ..conftest import run_cli, scene_variant


def test_the_runner_writes_and_prints_validity(small_run):
    s = json.loads((small_run / "summary.json").read_text())
    v = s["validity"]
    assert set(v) >= {"midspan_break_fraction", "support_reaction_min_share", "loader_zone_break_fraction",
                      "valid", "reasons"}
    assert v["criteria"]["midspan_min_fraction"] == 0.8
    from eild_lmp.run.runner import format_summary

    assert "validity" in format_summary(s)


def test_elastic_zone_bonds_never_break_and_their_would_be_breaks_are_counted(tmp_path):
    # a wide zone (3 loader radii) on the small beam: the bonds around the piston and the supports
    scene = scene_variant(tmp_path, {"loading": {"loader_contact": "elastic_zone", "elastic_zone_radii": 3.0}},
                          "small_zone")
    out = tmp_path / "run"
    proc = run_cli("run", scene, "--out", out, "--no-progress")
    assert "elastic zone" in proc.stdout
    s = json.loads((out / "summary.json").read_text())
    z = s["elastic_zone"]
    assert z["n_bonds"] > 10 and z["radius_mm"] == pytest.approx(3 * s["plan"]["geometry"]["loader_radius"] * 1e3)
    from eild_lmp.plan import make_plan, elastic_zone_bonds
    from eild_lmp.scene import load_scene
    from eild_lmp.model.specimen import build_specimen

    sc = load_scene(out / "scene.toml")
    sp = build_specimen(sc)
    zone = elastic_zone_bonds(sp, make_plan(sc, sp))
    assert len(zone) == z["n_bonds"]
    breaks = pd.read_csv(out / "breaks.csv")
    assert not np.isin(breaks["bond_id"], zone).any()
    # the deck gives them strengths nothing reaches; bonds.csv keeps their true ones
    coeffs = np.loadtxt(out / "deck" / "bond_coeffs.lmp", comments="#", usecols=range(2, 7))  # kn ks Fn_max Fs_max tan_phi
    assert np.all(coeffs[zone, 2] == 1e30) and np.all(coeffs[np.setdiff1d(np.arange(len(coeffs)), zone), 2] < 1e6)
    bonds = pd.read_csv(out / "bonds.csv")
    assert bonds["fn_max_N"].max() < 1e6
    would = pd.read_csv(out / "loader_zone.csv")
    assert len(would) == z["n_would_break"] and np.isin(would["bond_id"], zone).all()
    if len(would):  # each recorded exceedance really exceeds the bond's true strength
        b = bonds.set_index("bond_id").loc[would["bond_id"]]
        t = would["mode"].eq("tensile").to_numpy()
        assert np.all(would["fn_N"].to_numpy()[t] > b["fn_max_N"].to_numpy()[t])


def test_engaging_supports_move_and_add_their_travel_to_the_deflection(tmp_path):
    scene = scene_variant(tmp_path, {"loading": {"loader_shape": "polygon", "support_engagement": True},
                                     "solver": {"max_steps": 6000}, "ae": {"enabled": False}}, "small_engage")
    out = tmp_path / "run"
    run_cli("run", scene, "--out", out, "--no-progress")
    load = pd.read_csv(out / "load.csv")
    s = json.loads((out / "summary.json").read_text())
    assert s["plan"]["engagement_velocity"] == pytest.approx(0.01)
    piston = 0.03 * load["time_s"].to_numpy() * 1e3  # mm
    travel = load["deflection_mm"].to_numpy() - piston
    # the supports start unloaded, so they first move up towards the beam (at most 0.01 m/s)
    assert travel[-1] > 0 and np.all(np.diff(travel) <= 0.01 * 10 * s["dt_s"] * 1e3 * 1.000001)
    assert "engage w_pist 0.01" in (out / "deck" / "setup.lmp").read_text()




@pytest.mark.slow
def test_the_paper_scene_at_half_size_is_a_valid_flexural_test(tmp_path):
    """The loader treatment the paper scenes use (docs/study.md) gives a valid test on our own packing."""
    import tomllib

    import tomli_w

    from eild_lmp.scene import merge_updates

    from ..conftest import INPUTS

    data = tomllib.loads((INPUTS / "three_point_bending_paper.toml").read_text())
    sp = data["specimen"]
    data = merge_updates(data, {"name": "paper_half", "specimen": {
        k: sp[k] * 0.5 for k in ("length_mm", "height_mm", "depth_mm")}})
    scene = tmp_path / "paper_half.toml"
    scene.write_text(tomli_w.dumps(data))
    run_cli("run", scene, "--out", tmp_path / "run", "--no-progress", timeout=1800)
    v = json.loads((tmp_path / "run" / "summary.json").read_text())["validity"]
    assert v["valid"], v["reasons"]


DATA = Path(__file__).resolve().parent.parent / "data"


@pytest.mark.slow
def test_the_paper_configuration_is_valid_on_a_held_out_yade_beam(tmp_path):
    """A packing the set-up was not chosen on (docs/study.md, "Valid by design"): Yade's randomDensePack of
    the 40 x 120 x 20 mm beam, `make_packing.py 40 120 20 4000 31` (2 701 spheres), shape 4, the paper
    configuration unchanged: a valid flexural test."""
    import tomllib

    import tomli_w

    from eild_lmp.scene import merge_updates

    from ..conftest import INPUTS

    data = tomllib.loads((INPUTS / "three_point_bending_paper.toml").read_text())
    del data["specimen"]["packing"], data["specimen"]["seed"]
    data = merge_updates(data, {"name": "yade_medium_seed31", "specimen": {
        "length_mm": 120.0, "height_mm": 40.0, "depth_mm": 20.0, "packing_axes": ["height", "length", "depth"],
        "packing_file": str(DATA / "yade_medium_seed31.txt")}, "output": {"figures": False}})
    scene = tmp_path / "heldout.toml"
    scene.write_text(tomli_w.dumps(data))
    run_cli("run", scene, "--out", tmp_path / "run", "--no-progress", timeout=1800)
    v = json.loads((tmp_path / "run" / "summary.json").read_text())["validity"]
    assert v["valid"], v["reasons"]
