"""Output directories are claimed before any work; what eild-lmp did not write is never replaced."""

import pytest

from eild_lmp._io import claim_output_dir, clear_output_dir
from eild_lmp.errors import OutputExistsError

MARK = ("eild.json",)


def test_a_new_or_empty_directory_is_free(tmp_path):
    assert claim_output_dir(tmp_path / "new", False, MARK, "an EILD output directory") == (tmp_path / "new")
    (tmp_path / "empty").mkdir()
    claim_output_dir(tmp_path / "empty", False, MARK, "an EILD output directory")


def test_a_used_directory_needs_force_and_the_right_kind(tmp_path):
    d = tmp_path / "out"
    d.mkdir()
    (d / "notes.txt").write_text("mine")
    with pytest.raises(OutputExistsError, match="not empty.*--force"):
        claim_output_dir(d, False, MARK, "an EILD output directory")
    with pytest.raises(OutputExistsError, match="refusing to replace .*not an EILD output directory"):
        claim_output_dir(d, True, MARK, "an EILD output directory")
    clear_output_dir(d, True, MARK)
    assert (d / "notes.txt").read_text() == "mine"  # never removed
    (d / "eild.json").write_text("{}")
    claim_output_dir(d, True, MARK, "an EILD output directory")
    clear_output_dir(d, True, MARK)
    assert d.is_dir() and not any(d.iterdir())


def test_a_file_is_not_a_directory(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(OutputExistsError, match="not a directory"):
        claim_output_dir(f, True, MARK, "an EILD output directory")
