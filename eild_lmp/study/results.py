"""Read a study directory into its cases' tables (for the report, notebooks, figures).

>>> st = load_study("runs/study")                          # doctest: +SKIP
>>> st.replicate(0)["4"].summary["peak_load_N"]; st.by_shape()["2"]   # doctest: +SKIP
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from eild_lmp.errors import InputError
from eild_lmp.run.results import RunResults, load_run
from eild_lmp.rundir import run_status


@dataclass
class StudyResults:
    """The completed cases of a study directory.

    Attributes
    ----------
    path
        The study directory.
    meta
        ``study.json`` (the resolved study).
    cases
        ``{(replicate, shape label): RunResults}`` of the completed cases.
    statuses
        ``{case key: status}`` of every case of the study (``"completed"``, ``"failed"``, ...).
    """

    path: Path
    meta: dict
    cases: dict[tuple[int, str], RunResults]
    statuses: dict[str, str]

    @property
    def shapes(self) -> list[str]:
        """Shape labels of the study, increasing (``"inf"`` last)."""
        return sorted(self.meta["study"]["shapes"], key=lambda k: float("inf") if k == "inf" else float(k))

    @property
    def replicates(self) -> list[int]:
        return sorted({r for r, _ in self.cases})

    def replicate(self, r: int) -> dict[str, RunResults]:
        """``{shape: RunResults}`` of one replicate's completed cases, by increasing shape."""
        return {k: self.cases[(r, k)] for k in self.shapes if (r, k) in self.cases}

    def by_shape(self) -> dict[str, list[RunResults]]:
        """``{shape: [RunResults of each completed replicate]}``."""
        return {k: [self.cases[(r, k)] for r in self.replicates if (r, k) in self.cases] for k in self.shapes}

    def figure_replicate(self) -> int:
        """The first replicate with every shape completed (else the one with most): the figures draw it."""
        return max(self.replicates, key=lambda r: (len(self.replicate(r)), -r))


def load_study(path: str | Path) -> StudyResults:
    """The cases of a study directory written by ``eild-lmp study``.

    Raises
    ------
    InputError
        Not a study directory.
    """
    path = Path(path)
    meta_p = path / "study.json"
    if not meta_p.is_file():
        raise InputError(f"{path} is not a study directory (no study.json)")
    meta = json.loads(meta_p.read_text())
    cases, statuses = {}, {}
    for key in meta["cases"]:
        rd = path / "cases" / key
        statuses[key] = run_status(rd)
        if statuses[key] == "completed":
            rep, shape = key.split("/")
            cases[(int(rep[3:]), shape[len("shape_"):])] = load_run(rd)
    return StudyResults(path=path, meta=meta, cases=cases, statuses=statuses)
