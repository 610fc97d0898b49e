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


def test_fast_writers_give_the_bytes_of_pandas_and_savetxt(tmp_path):
    """write_csv's numeric path and write_rows are byte-for-byte what pandas / np.savetxt write."""
    import io

    import numpy as np
    import pandas as pd

    from eild_lmp._io import _numeric_csv, write_csv, write_rows

    rng = np.random.default_rng(7)
    x = np.concatenate([10.0 ** rng.uniform(-300, 300, 3000) * rng.choice([-1, 1], 3000),
                        [0.0, -0.0, 1e16, 1e15, 1e-5, 1e-4, 0.1, 1 / 3, 5e-324, 1.7976931348623157e308]])
    frame = pd.DataFrame({"id": np.arange(len(x)), "x": x, "u": np.arange(len(x), dtype=np.uint16), "y": x[::-1]})
    assert _numeric_csv(frame) == frame.to_csv(index=False)
    write_csv(tmp_path / "a.csv", frame)
    assert (tmp_path / "a.csv").read_text() == frame.to_csv(index=False)
    # what the fast path leaves to pandas: missing values, text, names that need quoting
    assert _numeric_csv(frame.assign(x=np.where(x > 0, x, np.nan))) is None
    assert _numeric_csv(frame.assign(s="a")) is None
    assert _numeric_csv(frame.rename(columns={"x": "x,1"})) is None
    rows = np.column_stack([np.arange(1, len(x) + 1), x, x])
    for fmt in (["bond_coeff %d", "%.17g", "%.17g"], "%.17g", "%d"):
        a, b = io.StringIO(), io.StringIO()
        np.savetxt(a, rows if fmt != "%d" else rows[:, :1], fmt=fmt)
        write_rows(b, rows if fmt != "%d" else rows[:, :1], fmt)
        assert a.getvalue() == b.getvalue(), fmt


def test_an_empty_output_path_or_the_current_directory_is_never_replaced(tmp_path, monkeypatch):
    from eild_lmp.errors import InputError

    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text("{}")  # an eild-lmp run directory
    monkeypatch.chdir(run)
    for empty in ("", "   "):
        with pytest.raises(InputError, match="empty"):
            claim_output_dir(empty, True, ("summary.json",), "a run")
    # --force naming the current directory, or a parent of it, is refused and nothing is removed
    for where in (".", run, tmp_path):
        (tmp_path / "summary.json").write_text("{}")
        with pytest.raises(OutputExistsError, match="current directory"):
            claim_output_dir(where, True, ("summary.json",), "a run")
    assert (run / "summary.json").is_file()


@pytest.mark.parametrize("name", ["a b", "tab\there", "x#1", "cost$", 'q"uote', "it's", "a&b"])
def test_a_path_lammps_would_misread_gets_a_plain_name_for_the_same_file(tmp_path, name):
    import os
    from pathlib import Path

    from eild_lmp.lammps.paths import LammpsNames, is_plain

    run = tmp_path / name / "run"
    run.mkdir(parents=True)
    names = LammpsNames()
    given = names(run)
    assert given != str(run) and is_plain(given)
    # files made later below the linked directory (checkpoints) go through the same link
    (run / "checkpoint").mkdir()
    later = names(run / "checkpoint" / "restart.1000.lmp")
    assert is_plain(later) and later.startswith(given + os.sep)
    Path(later).write_text("x")
    assert (run / "checkpoint" / "restart.1000.lmp").read_text() == "x"
    # a file whose own name is not plain gets a link of its own
    odd = run / name
    odd.write_text("y")
    assert is_plain(names(odd)) and Path(names(odd)).read_text() == "y"
    # a plain path is passed as it is: the deck of a plain run directory is unchanged
    assert names(tmp_path / "plain-name_1.2+x") == str(tmp_path / "plain-name_1.2+x")
    link_dir = Path(given).parent
    names.close()
    assert not link_dir.exists() and (run / "checkpoint" / "restart.1000.lmp").is_file()


def test_a_run_that_has_not_ended_or_a_torn_summary_is_named_not_read(tmp_path):
    """`eild-lmp ae`, `plot` and `load_run` read a run through read_summary: a killed run is named as one."""
    from eild_lmp.errors import InputError
    from eild_lmp.rundir import RunDirectory, run_status

    rd = RunDirectory(tmp_path / "r")
    rd.path.mkdir()
    (rd / "scene.toml").write_text("")
    rd.summary.write_text('{"status": "running"}')
    with pytest.raises(InputError, match="has not ended .*no checkpoint to resume from"):
        rd.read_summary()
    (rd / "checkpoint").mkdir()
    (rd / "checkpoint" / "latest.json").write_text("{}")
    with pytest.raises(InputError, match="eild-lmp resume .* continues it from its last checkpoint"):
        rd.read_summary()
    assert run_status(rd.path) == "resumable"
    rd.summary.write_text('{"status": "compl')
    with pytest.raises(InputError, match="summary.json is damaged"):
        rd.read_summary()
    assert run_status(rd.path) == "resumable"    # a torn summary is a run not finished
    rd.summary.write_text('{"status": "failed", "failure": "x"}')
    assert rd.read_summary()["status"] == "failed" and run_status(rd.path) == "failed"
