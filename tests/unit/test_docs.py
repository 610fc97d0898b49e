from pathlib import Path

from eild_lmp.scene_doc import render

ROOT = Path(__file__).resolve().parents[2]


def test_scene_reference_is_current():
    assert (ROOT / "docs" / "scene.md").read_text() == render(), "run: python -m eild_lmp.scene_doc > docs/scene.md"


