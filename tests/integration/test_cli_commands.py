"""The command line end to end, in subprocesses as a user runs it: EILD, Weibull and heterogeneity
figures, the AE replay, bad study files, the documentation site (moved from tests/unit, which stays
pure: no subprocess, no site build)."""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from ..conftest import INPUTS, SHARED, run_cli

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted(p.parent for p in (SHARED / "replay").glob("*/replay.npz")) if SHARED.is_dir() else []


@pytest.mark.slow
def test_gravel_photograph_end_to_end(tmp_path):
    from skimage import data, io

    img = tmp_path / "gravel.png"
    io.imsave(img, data.gravel())
    out = tmp_path / "eild"
    run_cli("eild", img, "--pixel-size-um", "10", "--out", out, "--bootstrap", "100")
    r = json.loads((out / "eild.json").read_text())
    assert r["n_grains"] > 300 and r["n_edges"] > r["n_grains"]
    assert 1.0 < r["shape"] < 4.0 and r["ks_statistic"] < 0.1
    lo, hi = r["shape_ci95"]
    assert lo < r["shape"] < hi
    for f in ("grains.csv", "edges.csv", "overlay.png", "histogram.png"):
        assert (out / f).stat().st_size > 0
    assert len(r["edge_lengths_um"]) == r["n_edges"]
    # the output is kept unless asked, and --force replaces it (it is an EILD directory)
    again = ("eild", img, "--pixel-size-um", "10", "--out", out, "--bootstrap", "10")
    assert run_cli(*again, check=False).returncode == 2
    run_cli(*again, "--force")
    assert json.loads((out / "eild.json").read_text())["n_grains"] == r["n_grains"]


def test_bad_images_exit_2(tmp_path):
    blank = tmp_path / "blank.png"
    from skimage import io

    io.imsave(blank, np.full((50, 50), 128, np.uint8), check_contrast=False)
    for path, msg in ((blank, "no contrast"), (tmp_path / "missing.png", "not found")):
        proc = run_cli("eild", path, "--pixel-size-um", "1", "--out", tmp_path / "o", check=False)
        assert proc.returncode == 2 and msg in proc.stderr
        assert not (tmp_path / "o").exists()
    junk = tmp_path / "junk.png"
    junk.write_text("not an image")
    proc = run_cli("eild", junk, "--pixel-size-um", "1", "--out", tmp_path / "o", check=False)
    assert proc.returncode == 2 and "cannot read image" in proc.stderr


def test_weibull_command(tmp_path):
    f = tmp_path / "x.txt"
    np.savetxt(f, stats.weibull_min(c=2.0).rvs(200, random_state=np.random.default_rng(0)))
    proc = run_cli("weibull", f, "--bootstrap", "50")
    assert "shape" in proc.stdout and "scale" in proc.stdout


def test_heterogeneity_figures(tmp_path):
    proc = run_cli("plot-heterogeneity", "--out", tmp_path / "h", "--shapes", "2,4,inf")
    assert (tmp_path / "h" / "alpha_pdfs.png").is_file() and (tmp_path / "h" / "bond_strengths.png").is_file()
    assert "alpha_pdfs.png" in proc.stdout


def test_cli_writes_events_and_report(tmp_path):
    if not SCENES:
        pytest.skip("no shared replay scenes")
    out = tmp_path / "events.csv"
    proc = run_cli("ae-replay", SCENES[0], "--order", "yade", "--out", out)
    assert out.is_file() and "exact" in proc.stdout
    assert (tmp_path / "events.match.json").is_file()


@pytest.mark.parametrize("text,message", [
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2, 0]\n', "> 0"),
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2, 2]\n', "repeat"),
    ('[study]\nname = "s"\nbase_scene = "nowhere.toml"\nshapes = [2]\nfigure_shape = 2\n', "not found"),
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2]\n', "figure_shape"),
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2]\nfigure_shape = 2\n'
     'colour = "red"\n', "unknown key"),
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2]\nfigure_shape = 2\n'
     'replicates = 0\n', "replicates"),
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2]\nfigure_shape = 2\n'
     'claims = "nowhere_claims.toml"\n', "claims file not found"),
])
def test_bad_study_files(tmp_path, text, message):
    p = INPUTS / f"_bad_study_{abs(hash(text))}.toml"
    try:
        p.write_text(text)
        proc = run_cli("study", p, "--out", tmp_path / "s", check=False)
    finally:
        p.unlink()
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert not (tmp_path / "s").exists()


def test_the_docs_site_builds_with_warnings_as_errors(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
                           "-d", str(tmp_path / "site")], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    api = (tmp_path / "site" / "api" / "index.html").read_text()
    assert "run_scene" in api and "estimate_resources" in api  # generated from the docstrings
