from pathlib import Path

from eild_lmp.scene_doc import render

ROOT = Path(__file__).resolve().parents[2]


def test_scene_reference_is_current():
    assert (ROOT / "docs" / "scene.md").read_text() == render(), "run: python -m eild_lmp.scene_doc > docs/scene.md"


def test_the_docs_site_builds_with_warnings_as_errors(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
                           "-d", str(tmp_path / "site")], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    api = (tmp_path / "site" / "api" / "index.html").read_text()
    assert "run_scene" in api and "estimate_resources" in api  # generated from the docstrings
