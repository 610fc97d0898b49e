"""The shape study: cases and replicates, the MPI split, resumability, the report and its claims."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from eild_lmp.study.claims import evaluate_claims, interval_stats, load_claims
from eild_lmp.errors import InputError
from eild_lmp.run.results import RunResults
from eild_lmp.study.results import load_study
from eild_lmp.study.cases import Study, assign_cases, shape_label

from .conftest import INPUTS, run_cli

FIGURES = ["fig03_alpha_pdfs.png", "fig04_bond_strengths.png", "fig06a_load_deflection.png", "fig07_load_ae_count.png",
           "fig08_magnitudes.png", "fig09_ae_locations.png", "fig10_magnitude_map.png", "claims_intervals.png"]


def test_study_file_resolves_cases_with_paired_replicates():
    st = Study(INPUTS / "paper_study.toml", scale=0.25, replicates=3)
    assert [c.key for c in st.cases[:4]] == ["rep00/shape_2", "rep00/shape_4", "rep00/shape_6", "rep00/shape_inf"]
    assert len(st.cases) == 12
    for r in range(3):
        seeds = {(c.scene.specimen.seed, c.scene.heterogeneity.seed) for c in st.cases if c.replicate == r}
        assert seeds == {(st.base.specimen.seed + r, st.base.heterogeneity.seed + r)}  # shared by the shapes
    assert math.isinf(st.cases[3].scene.heterogeneity.weibull_shape)
    assert st.cases[0].scene.specimen.length_mm == pytest.approx(60.0)
    assert shape_label(6.0) == "6" and shape_label(2.5) == "2.5"


def test_cases_are_dealt_costliest_shapes_first():
    st = Study(INPUTS / "paper_study.toml", scale=0.25, replicates=2)
    groups = assign_cases(st.cases, 2)
    assert [c.key for c in groups[0]] == ["rep00/shape_2", "rep00/shape_4", "rep00/shape_6", "rep00/shape_inf"]
    assert sorted(c.key for g in groups for c in g) == sorted(c.key for c in st.cases)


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


def test_ranks_per_case_must_divide_the_world(tmp_path):
    proc = run_cli("study", INPUTS / "paper_study.toml", "--out", tmp_path / "s", "--scale", "0.25",
                   "--ranks-per-case", "3", ranks=2, check=False)
    assert proc.returncode == 2 and "--ranks-per-case" in proc.stderr
    assert not (tmp_path / "s" / "cases").exists() or not any((tmp_path / "s" / "cases").iterdir())


def test_quick_study_writes_cases_claims_report_and_figures(quick_study):
    out, proc = quick_study
    st = load_study(out)
    assert set(st.cases) == {(r, k) for r in (0, 1) for k in ("2", "4", "6", "inf")}
    assert "group 1/2" in proc.stdout  # two one-rank cases at a time
    # one packing per replicate, shared by its shapes; another packing for the other replicate
    for r in (0, 1):
        p0 = st.cases[(r, "2")].particles
        assert all(st.cases[(r, k)].particles.equals(p0) for k in ("4", "6", "inf"))
    assert not st.cases[(0, "2")].particles.equals(st.cases[(1, "2")].particles)
    c = st.cases
    assert c[(0, "inf")].bonds["alpha"].eq(1.0).all() and c[(0, "2")].bonds["alpha"].std() > 0.3
    for f in FIGURES + [f"fig11-13_rupture_shape{k}.png" for k in ("2", "4", "6", "inf")]:
        assert (out / "figures" / f).stat().st_size > 5000, f
    md = (out / "report.md").read_text()
    assert "Scaled by 0.25" in md and (out / "report.html").read_text().count("<table>") >= 3
    cl = json.loads((out / "claims.json").read_text())
    n_claims = len(load_claims(INPUTS / "claims.toml").claim)
    entries = cl["claims"]
    assert sum(e["primary"] for e in entries) == n_claims
    for e in entries:
        assert set(e) >= {"id", "claim", "paper", "definition", "variant", "primary", "per_shape", "holds"}
        for s in e["per_shape"].values():
            assert set(s) >= {"mean", "ci95", "pi95", "n"}
    # every case's validity is in the cases table; an invalid one is flagged in red
    for (r, k), run in st.cases.items():
        assert f"rep{r:02d}/shape_{k}" in md
        if not run.summary["validity"]["valid"]:
            assert "INVALID" in md


def test_quick_study_is_resumable_and_guards_its_directory(quick_study):
    out, _ = quick_study
    stamp = {p: p.stat().st_mtime_ns for p in out.glob("cases/*/*/summary.json")}
    assert len(stamp) == 8
    proc = run_cli("study", INPUTS / "paper_study.toml", "--out", out, "--scale", "0.25", "--replicates", "2",
                   "--no-progress", "--no-report")
    assert proc.stdout.count("completed earlier, skipped") == 8
    assert {p: p.stat().st_mtime_ns for p in out.glob("cases/*/*/summary.json")} == stamp
    other = run_cli("study", INPUTS / "paper_study.toml", "--out", out, "--scale", "0.3", check=False)
    assert other.returncode == 2 and "another study" in other.stderr
    assert {p: p.stat().st_mtime_ns for p in out.glob("cases/*/*/summary.json")} == stamp


# ---------------------------------------------------------------------- claims on made-up runs

def _fake(shape, strength, stiff_slope, valid=True):
    summ = {"deflection_at_peak_mm": 0.17, "tensile_strength_MPa": strength, "peak_load_N": 100.0,
            "step_at_peak": 100, "validity": {"valid": valid}}
    d = np.linspace(0.0, 0.1, 11)
    load = pd.DataFrame({"step": np.arange(11) * 10, "deflection_mm": d, "load_N": stiff_slope * d})
    summ["peak_load_N"] = float(load["load_N"].iloc[-1])
    return RunResults(path=None, summary=summ, scene={"heterogeneity": {"weibull_shape": shape}}, load=load,
                      breaks=pd.DataFrame({"step": [], "x_m": [], "z_m": []}), events=None, ae_summary=None)


CLAIMS = '''
version = 1
registered = "2026-12-16"
[[claim]]
id = "strength"
claim = "strength 7-8"
source = "test"
kind = "range"
metric = "strength_MPa"
paper = [7.0, 8.0]
shapes = ["2", "4"]
primary = "raw"
[claim.variants.raw]
definition = "raw"
[[claim]]
id = "softest"
claim = "shape 2 softest"
source = "test"
kind = "direction"
metric = "stiffness_N_mm"
direction = ">"
pairs = [["2", "4"]]
primary = "band"
[claim.variants.band]
definition = "band"
'''


def test_claims_verdicts_follow_the_numbers(tmp_path):
    f = tmp_path / "claims.toml"
    f.write_text(CLAIMS)
    cf = load_claims(f)
    runs = {(r, "2"): _fake(2.0, 7.4 + 0.1 * r, 1000.0 + r) for r in range(4)}
    runs.update({(r, "4"): _fake(4.0, 7.6 + 0.1 * r, 1200.0 + 3 * r) for r in range(4)})
    by = {e["id"]: e for e in evaluate_claims(cf, runs)}
    assert by["strength"]["holds"] is True and by["softest"]["holds"] is True
    assert by["softest"]["pairs"]["4 - 2"]["n"] == 4
    # far from the paper's range, or the effect reversed: the claim fails
    runs.update({(r, "4"): _fake(4.0, 12.0 + 0.1 * r, 900.0 - r) for r in range(4)})
    by = {e["id"]: e for e in evaluate_claims(cf, runs)}
    assert by["strength"]["holds"] is False and by["softest"]["holds"] is False
    # an invalid case is left out, and one replicate decides nothing
    runs = {(0, "2"): _fake(2.0, 7.5, 1000.0), (0, "4"): _fake(4.0, 7.5, 1200.0),
            (1, "2"): _fake(2.0, 7.5, 1000.0, valid=False)}
    by = {e["id"]: e for e in evaluate_claims(cf, runs)}
    assert by["strength"]["per_shape"]["2"]["n"] == 1 and by["strength"]["holds"] is None
    assert by["strength"]["n_excluded_invalid"] == {"2": 1, "4": 0}
    assert evaluate_claims(cf, runs, cases="all")[0]["per_shape"]["2"]["n"] == 2


def test_interval_stats_are_student_t():
    st = interval_stats([1.0, 2.0, 3.0, None])
    assert st["n"] == 3 and st["mean"] == pytest.approx(2.0)
    from scipy.stats import t

    q = t.ppf(0.975, 2)
    assert st["ci95"] == pytest.approx([2 - q / math.sqrt(3), 2 + q / math.sqrt(3)])
    assert st["pi95"] == pytest.approx([2 - q * math.sqrt(4 / 3), 2 + q * math.sqrt(4 / 3)])
    assert interval_stats([5.0])["pi95"] is None


def test_claims_file_is_checked(tmp_path):
    cf = load_claims(INPUTS / "claims.toml")
    assert len(cf.claim) >= 19 and all(c.primary in c.variants for c in cf.claim)
    bad = tmp_path / "bad.toml"
    bad.write_text(CLAIMS.replace('metric = "strength_MPa"', 'metric = "strength_GPa"'))
    with pytest.raises(InputError, match="unknown metric"):
        load_claims(bad)
    bad.write_text(CLAIMS.replace('primary = "raw"', 'primary = "smooth"'))
    with pytest.raises(InputError, match="primary"):
        load_claims(bad)


def test_paraview_export_reads_back(quick_study):
    import xml.etree.ElementTree as ET

    import meshio

    out, _ = quick_study
    case = out / "cases" / "rep00" / "shape_2"
    run_cli("paraview", case)
    pv = case / "paraview"
    r = load_study(out).cases[(0, "2")]
    for kind in ("particles", "broken_bonds", "ae_events"):
        files = [d.get("file") for d in ET.parse(pv / f"{kind}.pvd").getroot().iter("DataSet")]
        assert len(files) >= 2 and all((pv / f).is_file() for f in files)
    last = sorted(pv.glob("particles_*.vtu"))[-1]
    step = int(last.stem.split("_")[1])
    assert step == r.summary["steps"]  # the run ends with a frame, whatever the dump interval
    m = meshio.read(last)
    assert len(m.points) == len(r.particles)
    assert set(m.point_data) >= {"radius", "displacement", "broken_bonds", "id"}
    np.testing.assert_allclose(m.point_data["radius"], r.particles["r_m"], rtol=1e-9)
    gone = r.breaks[r.breaks.step <= step]
    assert m.point_data["broken_bonds"].sum() == 2 * len(gone)
    first = meshio.read(sorted(pv.glob("particles_*.vtu"))[0])
    assert np.abs(first.point_data["displacement"]).max() < 1e-8  # frame 0 is the initial packing
    lines = meshio.read(pv / last.name.replace("particles", "broken_bonds"))
    assert len(lines.cells_dict.get("line", [])) == len(gone)
    again = run_cli("paraview", case, check=False)
    assert again.returncode == 2 and "exists" in again.stderr
