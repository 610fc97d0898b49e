"""Outputs: files written whole or not at all, and output directories claimed before any work.

Every output file of eild-lmp goes through :func:`atomic_write` (a temporary
name beside the target, renamed when complete), so that a killed process never
leaves a truncated file that looks complete; every output directory through
:func:`claim_output_dir`, so that nothing already written is overwritten
unless asked, and a directory eild-lmp did not write is never replaced.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

import pandas as pd


def atomic_write(path: Path, write) -> None:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it to ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _numeric_csv(frame: pd.DataFrame) -> str | None:
    """``frame.to_csv(index=False)``'s text for a frame of finite floats and integers; None otherwise.

    Python's float repr is the shortest round-trip form, which is what pandas writes
    (numpy's ``astype(str)``), but about twice as fast on large tables (bonds.csv of the
    paper beam: 125 687 rows). Anything else (NaN, strings, a name that needs quoting) is
    left to pandas.
    """
    import numpy as np

    cols = []
    for name in frame.columns:
        if not isinstance(name, str) or any(c in name for c in ',"\n\r'):
            return None
        v = frame[name].to_numpy()
        if v.dtype.kind == "f" and v.dtype.itemsize == 8 and np.isfinite(v).all():
            cols.append(map(repr, v.tolist()))
        elif v.dtype.kind in "iu":
            cols.append(map(str, v.tolist()))
        else:
            return None
    if not cols:
        return None
    return ",".join(frame.columns) + "\n" + "".join(",".join(row) + "\n" for row in zip(*cols))


def data_lines(path: Path, what: str):
    """``(line number, text)`` of each line of a text data file that has data, comment and edges stripped.

    ``#`` starts a comment; blank and comment-only lines are skipped. Raises
    :class:`~eild_lmp.errors.InputError` (``cannot read WHAT: ...``) when the file cannot be read.
    """
    from eild_lmp.errors import InputError

    try:
        # utf-8-sig: a byte-order mark (Windows editors write one) is not data
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"cannot read {what}: {err}", str(path)) from None
    for lineno, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0].strip()
        if body:
            yield lineno, body


def write_rows(f, rows, fmt) -> None:
    """Write a 2-D array as ``np.savetxt(f, rows, fmt=fmt)`` does (space-separated), formatted from Python numbers.

    The same bytes (``%`` formatting of the same doubles) in about half the time: savetxt formats
    NumPy scalars row by row (the paper beam's data file and bond coefficients: 250 000 rows).
    """
    import numpy as np

    rows = np.asarray(rows)
    fmts = [fmt] * rows.shape[1] if isinstance(fmt, str) and fmt.count("%") == 1 else fmt
    line = (fmts if isinstance(fmts, str) else " ".join(fmts)) + "\n"
    f.write("".join(line % tuple(r) for r in rows.tolist()))


def write_csv(path: Path, frame: pd.DataFrame) -> None:
    """Write a CSV atomically, floats with full round-trip precision (pandas' format)."""
    text = _numeric_csv(frame)

    def write(tmp):
        if text is None:
            frame.to_csv(tmp, index=False)
        else:
            with open(tmp, "w", encoding="utf-8", newline="") as f:
                f.write(text)

    atomic_write(path, write)


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write JSON atomically (NaN/inf become null / strings)."""

    def clean(v):
        if isinstance(v, float):
            if v != v:
                return None
            if v in (float("inf"), float("-inf")):
                return str(v)
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if hasattr(v, "item") and callable(v.item):  # numpy scalars
            return clean(v.item())
        if isinstance(v, Path):
            return str(v)
        return v

    atomic_write(path, lambda tmp: Path(tmp).write_text(json.dumps(clean(data), indent=1), encoding="utf-8"))


def write_text(path: Path, text: str) -> None:
    """Write a text file atomically."""
    atomic_write(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))




#: the file by which a process holds an output directory while it writes it
LOCK_NAME = ".eild-lmp.lock"
#: room a run sets aside at its start, so that a disk that fills during the run still lets
#: summary.json say "failed" (:func:`reserve_space`)
RESERVE_NAME = ".eild-lmp.reserve"
RESERVE_BYTES = 1 << 20    # a failed summary is a few kB; a file system's block, a few kB more
_CREATED: set[Path] = set()    # directories this process made when it took them


def _contents(path: Path) -> list[Path]:
    return [p for p in path.iterdir() if p.name not in (LOCK_NAME, RESERVE_NAME)]


def _holder_alive(info: dict) -> bool:
    import socket

    if info.get("host") != socket.gethostname():
        return True    # another machine's process: cannot tell, so it holds
    try:
        os.kill(int(info["pid"]), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, KeyError, ValueError, TypeError):
        return True
    return True


def lock_output_dir(path: str | os.PathLike) -> Path:
    """Take an output directory for this process, atomically: create it if it is missing, then its lock
    file (create-exclusive, holding the process id and host).

    A lock left by a process of this host that no longer runs (killed) is taken over.

    Raises
    ------
    OutputExistsError
        Another running process holds the directory (the lock file and the process are named).
    """
    import socket

    from eild_lmp.errors import OutputExistsError

    path = Path(path).resolve()
    try:
        path.mkdir(parents=True)
        _CREATED.add(path)
    except FileExistsError:
        pass
    lock = path / LOCK_NAME
    for _ in range(3):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                info = json.loads(lock.read_text())
            except (OSError, ValueError):
                info = {}    # being written this instant, or torn: held
            if info and not _holder_alive(info):
                lock.unlink(missing_ok=True)    # its process was killed
                continue
            raise OutputExistsError(
                f"{path} is being written by another process ({info.get('pid', '?')} on {info.get('host', '?')}, "
                f"since {info.get('since', '?')}); wait for it, or choose another output. If no such process "
                f"runs, delete {lock}") from None
        with os.fdopen(fd, "w") as f:
            json.dump({"pid": os.getpid(), "host": socket.gethostname(),
                       "since": time.strftime("%Y-%m-%d %H:%M:%S")}, f)
        return path
    raise OutputExistsError(f"could not take {path}: its lock {lock} keeps reappearing")


def release_output_dir(path: str | os.PathLike) -> None:
    """Give an output directory back: remove this process's lock, and the directory if this process
    made it and left it empty (a run refused before it wrote anything)."""
    path = Path(path).resolve()
    lock = path / LOCK_NAME
    try:
        if json.loads(lock.read_text()).get("pid") == os.getpid():
            (path / RESERVE_NAME).unlink(missing_ok=True)
            lock.unlink()
    except (OSError, ValueError):
        pass
    if path in _CREATED:
        _CREATED.discard(path)
        try:
            path.rmdir()    # only if empty
        except OSError:
            pass


def reserve_space(path: str | os.PathLike) -> None:
    """Set aside :data:`RESERVE_BYTES` in an output directory for a run's last words.

    Written, not allocated sparsely, so that the blocks are really taken;
    :func:`free_reserve` gives them back when the disk fills, and
    :func:`release_output_dir` at the end. A disk already too full for it is
    left to the run's own writes to report.
    """
    reserve = Path(path) / RESERVE_NAME
    try:
        with open(reserve, "wb") as f:
            f.write(bytes(RESERVE_BYTES))
            f.flush()
            os.fsync(f.fileno())
    except OSError:
        reserve.unlink(missing_ok=True)


def free_reserve(path: str | os.PathLike) -> None:
    """Give back the room :func:`reserve_space` set aside (the disk is full: the summary needs it)."""
    (Path(path) / RESERVE_NAME).unlink(missing_ok=True)


def is_disk_full(err: BaseException) -> bool:
    """Whether an error is a full disk or an exceeded quota."""
    import errno

    return isinstance(err, OSError) and err.errno in (errno.ENOSPC, errno.EDQUOT)


def claim_output_dir(path: str | os.PathLike, force: bool, markers: tuple[str, ...], kind: str) -> Path:
    """Check that an output directory may be written, before any expensive work.

    Parameters
    ----------
    path
        The directory.
    force
        Allow replacing an existing directory of this kind.
    markers
        Names whose presence marks a directory as one of this kind.
    kind
        What such a directory is, for the messages ("an eild-lmp run or deck directory").

    Returns
    -------
    Path
        The resolved path.

    Raises
    ------
    OutputExistsError
        ``path`` is a file; or a non-empty directory and ``force`` is not set; or a
        non-empty directory that is not of this kind (never replaced, even with ``force``).
    """
    from eild_lmp.errors import InputError, OutputExistsError

    if not str(path).strip():
        # Path("") is the current directory: an unset shell variable in --out "$OUT" must not name it
        raise InputError("the output path is empty (an unset variable?): name the directory to write")
    path = Path(path).resolve()
    if force and path.is_dir() and (path == Path.cwd().resolve() or path in Path.cwd().resolve().parents):
        raise OutputExistsError(f"refusing to replace {path}: it is the current directory or one of its parents "
                                "(run from elsewhere, or name another output)")
    if path.exists() and not path.is_dir():
        raise OutputExistsError(f"output path exists and is not a directory: {path}")
    if path.is_dir() and _contents(path):
        if not force:
            raise OutputExistsError(f"output directory exists and is not empty: {path} "
                                    "(choose another output, or replace it with force=True / --force)")
        if not any((path / m).exists() for m in markers):
            raise OutputExistsError(f"refusing to replace {path}: it is not {kind}")
    return path


def clear_output_dir(path: Path, force: bool, markers: tuple[str, ...]) -> None:
    """Create a claimed directory, first removing the old one of its kind when ``force`` allows it
    (its contents, not the lock by which this process holds it)."""
    if force and path.is_dir() and any((path / m).exists() for m in markers):
        for p in _contents(path):
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p)
            else:
                p.unlink()
    path.mkdir(parents=True, exist_ok=True)
