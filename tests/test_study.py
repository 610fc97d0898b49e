"""The shape study: cases, resumability, the report and its claims table."""

import json
import math

import pandas as pd
import pytest

from eild_lmp.report import claims
from eild_lmp.results import RunResults, load_study
from eild_lmp.study import Study, shape_label

from .conftest import INPUTS, run_cli

FIGURES = ["fig03_alpha_pdfs.png", "fig04_bond_strengths.png", "fig06a_load_deflection.png", "fig07_load_ae_count.png",
           "fig08_magnitudes.png", "fig09_ae_locations.png", "fig10_magnitude_map.png"]


def test_study_file_resolves_four_cases_on_one_packing():
    st = Study(INPUTS / "paper_study.toml", scale=0.25)
    assert list(st.scenes) == ["2", "4", "6", "inf"]
    seeds = {(s.specimen.seed, s.heterogeneity.seed) for s in st.scenes.values()}
    assert len(seeds) == 1
    assert math.isinf(st.scenes["inf"].heterogeneity.weibull_shape)
    assert st.scenes["2"].specimen.length_mm == pytest.approx(60.0)
    assert shape_label(6.0) == "6" and shape_label(2.5) == "2.5"


@pytest.mark.parametrize("text,message", [
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2, 0]\n', "> 0"),
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2, 2]\n', "repeat"),
    ('[study]\nname = "s"\nbase_scene = "nowhere.toml"\nshapes = [2]\nfigure_shape = 2\n', "not found"),
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2]\n', "figure_shape"),
    ('[study]\nname = "s"\nbase_scene = "three_point_bending_small.toml"\nshapes = [2]\nfigure_shape = 2\n'
     'colour = "red"\n', "unknown key"),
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


def test_quick_study_writes_cases_report_and_figures(quick_study):
    out, proc = quick_study
    cases = load_study(out)
    assert list(cases) == ["2", "4", "6", "inf"]
    # same packing in every case, alpha_w per shape
    p0 = cases["2"].particles
    for r in cases.values():
        assert r.particles.equals(p0)
    assert cases["inf"].bonds["alpha"].eq(1.0).all() and cases["2"].bonds["alpha"].std() > 0.3
    for f in FIGURES + [f"fig11-13_rupture_shape{k}.png" for k in cases]:
        assert (out / "figures" / f).stat().st_size > 5000, f
    md = (out / "report.md").read_text()
    assert "Scaled by 0.25" in md and (out / "report.html").read_text().count("<table>") >= 2
    rows = [l for l in md.splitlines() if l.startswith("| ") and l.rstrip().endswith(("holds |", "differs** |", "n/a |"))]
    assert len(rows) == 13


def test_quick_study_is_resumable_and_guards_its_directory(quick_study):
    out, _ = quick_study
    stamp = {p: p.stat().st_mtime_ns for p in out.glob("cases/*/summary.json")}
    proc = run_cli("study", INPUTS / "paper_study.toml", "--out", out, "--scale", "0.25", "--no-progress")
    assert proc.stdout.count("completed earlier, skipped") == 4
    assert {p: p.stat().st_mtime_ns for p in out.glob("cases/*/summary.json")} == stamp
    other = run_cli("study", INPUTS / "paper_study.toml", "--out", out, "--scale", "0.3", check=False)
    assert other.returncode == 2 and "another study" in other.stderr
    assert {p: p.stat().st_mtime_ns for p in out.glob("cases/*/summary.json")} == stamp


def _fake(shape, n_events, peak_defl=0.17, strength=7.5, frac=(0.35, 0.65), ipz=None, mag=(-12.0, -6.9), b=0.8):
    summ = {"deflection_at_peak_mm": peak_defl, "tensile_strength_MPa": strength, "peak_load_N": 100.0,
            "step_at_peak": 100}
    load = pd.DataFrame({"step": [0, 50, 100], "deflection_mm": [0.0, 0.05, 0.1], "load_N": [0.0, 40.0, 100.0]})
    ae = {"magnitude_mean": mag[0], "magnitude_max": mag[1], "b_value": {"aki": {"b": b}},
          "frac_90_95": frac[0], "frac_95_100": frac[1], "n_at_90_100": 10, "ipz_width_mm": ipz,
          "rupture": {"r2": None}, "n_rupture_events": 0}
    ev = pd.DataFrame({"n_breaks": [1] * n_events, "x_m": [0.0] * n_events})
    return RunResults(path=None, summary=summ, scene={"heterogeneity": {"weibull_shape": shape}}, load=load,
                      breaks=pd.DataFrame({"step": [], "x_m": []}), events=ev, ae_summary=ae)


def test_claims_verdicts_follow_the_numbers():
    cases = {"2": _fake(2.0, 30, ipz=35.0), "4": _fake(4.0, 20), "6": _fake(6.0, 10), "inf": _fake("inf", 5, ipz=4.0)}
    by = {c.claim: c for c in claims(cases)}
    assert by["Peak load at 0.15-0.2 mm deflection"].verdict == "holds"
    assert by["AE count falls as the shape parameter grows"].verdict == "holds"
    assert by["IPZ width 30-40 mm for shape 2"].verdict == "holds"
    assert by["IPZ width <= 5 mm for shape inf"].verdict == "holds"
    assert by["b-value (shape 4)"].verdict == "holds"
    cases["6"] = _fake(6.0, 25, peak_defl=0.3, strength=9.5, frac=(0.8, 0.2))
    cases["4"] = _fake(4.0, 20, b=0.5, mag=(-10.0, -5.0))
    by = {c.claim: c for c in claims(cases)}
    for name in ("Peak load at 0.15-0.2 mm deflection", "Tensile strength 7-8 MPa for all shapes",
                 "AE count falls as the shape parameter grows", "b-value (shape 4)",
                 "Mean AE magnitude (shape 4)", "Maximum AE magnitude (shape 4)"):
        assert by[name].verdict == "differs", name
    assert "6: 80 / 20 %" in by["Of the AE at 90-100 % of the peak load: 30-40 % at 90-95 %, 60-70 % at 95-100 %"].ours


def test_paraview_export_reads_back(quick_study):
    import xml.etree.ElementTree as ET

    import meshio
    import numpy as np

    out, _ = quick_study
    case = out / "cases" / "shape_2"
    run_cli("paraview", case)
    pv = case / "paraview"
    r = load_study(out)["2"]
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
