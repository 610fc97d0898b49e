"""The analysis notebooks run without edits on the small scene and the quick study."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _execute(name: str, env: dict, tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(ROOT / "analysis" / name, as_version=4)
    old = {k: os.environ.get(k) for k in env}
    os.environ.update({k: str(v) for k, v in env.items()})
    try:
        nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                resources={"metadata": {"path": str(ROOT / "analysis")}}).execute()
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    nbformat.write(nb, tmp_path / name)  # executed copy, for a look when a test fails
    return nb, outputs


@pytest.mark.slow
def test_run_overview(small_run, tmp_path):
    nb, outputs = _execute("run_overview.ipynb", {"EILD_RUN": small_run}, tmp_path)
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 3
    text = "".join(o.get("text", "") for o in outputs)
    assert "events from" in text and "Aki b" in text


@pytest.mark.slow
def test_study_figures(quick_study, tmp_path):
    out, _ = quick_study
    nb, outputs = _execute("study_figures.ipynb", {"EILD_STUDY": out}, tmp_path)
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 10
    html = "".join(o.get("data", {}).get("text/html", "") for o in outputs)
    assert "holds" in html or "differs" in html


def test_trajectory(quick_study, tmp_path):
    out, _ = quick_study
    nb, outputs = _execute("trajectory.ipynb", {"EILD_RUN": out / "cases" / "rep00" / "shape_4"}, tmp_path)
    text = "".join(o.get("text", "") for o in outputs) + "".join(
        str(o.get("data", {}).get("text/plain", "")) for o in outputs)
    assert "spheres" in text and "particles.pvd" in text


@pytest.mark.slow
def test_tutorial_runs_a_scene_from_python(tmp_path):
    nb, outputs = _execute("tutorial.ipynb", {"EILD_TUTORIAL_DIR": tmp_path / "runs"}, tmp_path)
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 3
    assert (tmp_path / "runs" / "small_homogeneous" / "summary.json").is_file()
    text = "".join(o.get("text", "") for o in outputs)
    assert "events; Aki b" in text
