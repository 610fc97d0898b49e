"""The run directory: the contract between a run and everything that reads it.

Layout (all CSV are comma separated with a header; SI units in column names)::

    scene.toml        the resolved scene (every default filled in): `eild-lmp run` on it repeats the run
    summary.json      status, results, validity and provenance (eild_lmp.run.summary, the test's results and validity in eild_lmp.loadings)
    load.csv          step,time_s,deflection_mm,load_N,broken_tensile,broken_shear,reaction1_N,reaction2_N
    breaks.csv        step,time_s,bond_id,id1,id2,x_m,y_m,z_m,mode,fn_N,fs_N,state_step
    bonds.csv         bond_id,id1,id2,r1_m,r2_m,d0_m,kn_N_m,ks_N_m,alpha,area_m2,fn_max_N,fs_max_N
    particles.csv     id,x_m,y_m,z_m,r_m (initial)
    loader_zone.csv   would-be breaks of the bonds kept elastic near the loaders (loader_contact = "elastic_zone")
    deck/             specimen.data, bond_coeffs.lmp, setup.lmp, resume.lmp, in.eild (runs without eild-lmp)
    load.raw          LAMMPS's own load record (fix ave/time)
    log.lammps        the LAMMPS log (log.resume.STEP.lammps after a resume)
    traj.lammpstrj    positions every [output] dump_every steps (when asked)
    ae/               in-run AE records: nearby.npz + energy_NNNNN.npz (mode "record") or
                      online_events.csv (mode "online"), and recording.json
    ae_events.csv     the AE events of the analysis after the run, ae_summary.json its statistics
    checkpoint/       restart files and reporter states (--checkpoint-every), for `eild-lmp resume`

Every file is written to a temporary name and renamed when complete
(:mod:`eild_lmp._io`), so a killed run never leaves a truncated CSV that
looks complete; summary.json says "running" until the run ends.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from eild_lmp._io import claim_output_dir, clear_output_dir, lock_output_dir, write_text
from eild_lmp.errors import InputError

#: files whose presence marks a directory as an eild-lmp run or deck directory
MARKERS = ("scene.toml", "deck")


class RunDirectory:
    """Paths of one run directory.

    Parameters
    ----------
    path
        The directory.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path).resolve()

    def __truediv__(self, name: str) -> Path:
        return self.path / name

    scene = property(lambda self: self.path / "scene.toml")
    summary = property(lambda self: self.path / "summary.json")
    load = property(lambda self: self.path / "load.csv")
    bonds = property(lambda self: self.path / "bonds.csv")
    breaks = property(lambda self: self.path / "breaks.csv")
    particles = property(lambda self: self.path / "particles.csv")
    deck = property(lambda self: self.path / "deck")
    log = property(lambda self: self.path / "log.lammps")
    ae = property(lambda self: self.path / "ae")

    def exists(self) -> bool:
        return self.path.exists() and any(self.path.iterdir())

    def is_run_directory(self) -> bool:
        return any((self.path / m).exists() for m in MARKERS)

    def read_summary(self) -> dict[str, Any]:
        """The summary of a run that has ended and written its outputs (completed, failed or interrupted).

        Raises
        ------
        InputError
            No summary, a summary torn by a crash, or a run that has not ended (``"running"``:
            still running, or killed before it could write its outputs).
        """
        if not self.summary.is_file():
            raise InputError(f"not a finished run directory (no summary.json): {self.path}")
        try:
            summary = json.loads(self.summary.read_text(encoding="utf-8"))
        except ValueError as err:
            raise InputError(f"{self.summary} is damaged ({err}): the run was killed while writing it; "
                             f"`eild-lmp resume {self.path}` continues it where a checkpoint allows") from None
        if summary.get("status") == "running":
            more = (f"`eild-lmp resume {self.path}` continues it from its last checkpoint"
                    if (self.path / "checkpoint" / "latest.json").is_file() else "it has no checkpoint to resume from")
            raise InputError(f"{self.path}: the run has not ended (summary.json says 'running': still running, or "
                             f"killed before it wrote its outputs); {more}")
        return summary


def run_status(path: str | os.PathLike) -> str:
    """What a run directory says of its run, from its summary and checkpoints.

    Returns
    -------
    str
        ``"missing"`` (no directory), ``"completed"``, ``"failed"``, ``"resumable"`` (not
        finished, with a checkpoint) or ``"incomplete"`` (not finished, none). A summary torn
        by a crash counts as not finished.
    """
    path = Path(path)
    if not path.exists():
        return "missing"
    try:
        status = json.loads((path / "summary.json").read_text()).get("status")
    except (OSError, ValueError, AttributeError):
        status = None
    if status in ("completed", "failed"):
        return status
    return "resumable" if (path / "checkpoint" / "latest.json").is_file() else "incomplete"


def ended_summary(path: str | os.PathLike) -> dict[str, Any] | None:
    """The summary of a run that has ended (completed, failed or interrupted), else None (missing,
    still running, killed, or a summary torn by a crash)."""
    try:
        return RunDirectory(path).read_summary()
    except InputError:
        return None


def prepare_output(path: str | os.PathLike, force: bool = False) -> RunDirectory:
    """Check that ``path`` may be written, before any expensive work.

    Parameters
    ----------
    path
        Output directory.
    force
        Replace an existing eild-lmp run/deck directory. A non-empty directory
        that is not one is never removed, even with ``force``.

    Raises
    ------
    OutputExistsError
        ``path`` exists and is not empty (and ``force`` is not set, or it is
        not an eild-lmp directory), or another running process holds it
        (:func:`eild_lmp._io.lock_output_dir`).
    InputError
        ``path`` is empty or white space.
    """
    rd = RunDirectory(path)
    claim_output_dir(rd.path, force, MARKERS, "an eild-lmp run or deck directory")
    # taken at once (created if missing, then locked), so that a second command started alongside
    # into the same directory is refused here rather than both writing it; released at the end
    lock_output_dir(rd.path)
    return rd


def clear_for_writing(rd: RunDirectory, force: bool) -> None:
    """Create the directory, removing an old run there when ``force`` allows it."""
    clear_output_dir(rd.path, force, MARKERS)


def write_scene(path: Path, scene) -> None:
    """Write the resolved scene as TOML."""
    import tomli_w

    header = (
        "# Resolved scene written by eild-lmp: every default filled in.\n"
        "# `eild-lmp run` on this file repeats the run.\n"
    )
    write_text(path, header + tomli_w.dumps(scene.to_toml_dict()))
