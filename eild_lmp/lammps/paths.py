"""File names LAMMPS can read, for any path a user may give.

LAMMPS reads a file name as a word of an input line: it splits the line at white space, starts a
comment at ``#``, substitutes variables at ``$`` and takes quotes and ``&`` as its own. A deck
cannot quote a path it receives in a variable either (LAMMPS does not substitute inside quotes).
So a run directory such as ``~/My Runs/beam #2`` would be split or cut by LAMMPS, and a path is
given to it through a symbolic link of a plain name instead, made in a private temporary
directory for the life of one LAMMPS instance. A plain path is passed unchanged, so a run in a
plain directory sees exactly the deck it saw before this module existed.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

#: what LAMMPS's input parser splits at or alters
UNSAFE = frozenset(" \t\n\r#$\"'&")


def is_plain(name: str) -> bool:
    """Whether LAMMPS reads ``name`` as one word, unchanged."""
    return not (set(name) & UNSAFE)


class LammpsNames:
    """Plain names for the paths one LAMMPS instance reads or writes.

    Each process keeps its own links (on a cluster, another node's temporary directory is not
    this one's). :meth:`close` removes them; a killed process leaves a directory of dangling
    links in the temporary directory, nothing else.
    """

    def __init__(self):
        self._dir: Path | None = None
        self._links: dict[Path, Path] = {}    # real directory or file -> its link

    def __call__(self, path: str | os.PathLike) -> str:
        """A name of ``path`` that LAMMPS reads as one word (``path`` itself when it is plain).

        A path below a linked directory goes through that link, so that files a run creates
        later in its directory (checkpoints) need no link of their own.

        Raises
        ------
        eild_lmp.errors.InputError
            No temporary directory with a plain name to hold the link (set TMPDIR).
        """
        name = str(path)
        if is_plain(name):
            return name
        full = Path(os.path.abspath(name))
        for real, link in self._links.items():
            if full == real or real in full.parents:
                via = link / full.relative_to(real)
                if is_plain(str(via)):
                    return str(via)
        # link the directory when the rest is plain (later files below it are covered), else the path
        real = full if full.is_dir() or not is_plain(full.name) else full.parent
        link = self._directory() / f"p{len(self._links)}"
        os.symlink(real, link)
        self._links[real] = link
        return str(link / full.relative_to(real)) if real != full else str(link)

    def _directory(self) -> Path:
        if self._dir is None:
            from eild_lmp.errors import InputError

            for base in (tempfile.gettempdir(), "/tmp"):
                if is_plain(base) and os.path.isdir(base):
                    self._dir = Path(tempfile.mkdtemp(prefix="eild-lmp-names-", dir=base))
                    break
            else:
                raise InputError(f"the temporary directory {tempfile.gettempdir()!r} has a name LAMMPS would split: "
                                 "set TMPDIR to a directory without white space or any of # $ \" ' &")
        return self._dir

    def close(self) -> None:
        """Remove the links (the files they name are untouched)."""
        if self._dir is not None:
            for link in self._links.values():
                try:
                    link.unlink()
                except OSError:
                    pass
            shutil.rmtree(self._dir, ignore_errors=True)
        self._dir, self._links = None, {}


__all__ = ["UNSAFE", "LammpsNames", "is_plain"]
