"""Checkpoints: a LAMMPS restart file and the reporters' states, keyed by reporter name.

A checkpoint directory holds ``restart.STEP.lmp`` and ``state.STEP.pkl`` for
the newest two checkpoints and ``latest.json`` naming the newest; a file is
complete before ``latest.json`` names it, so a run killed while writing one
resumes from the one before. ``state.STEP.pkl`` records the format and the
eild-lmp version that wrote it: a checkpoint of another format or version is
refused (a reporter's state is its private layout; reading another version's
would resume a different run without saying so).
"""

from __future__ import annotations

import json
import os
import pickle
from dataclasses import dataclass
from pathlib import Path

from eild_lmp import __version__
from eild_lmp._io import atomic_write
from eild_lmp.errors import InputError
from eild_lmp.lammps.reporter import overrides

#: layout of state.STEP.pkl; a change of it or of any reporter's state bumps it
FORMAT = 2


@dataclass(frozen=True)
class Checkpoint:
    """A checkpoint as read back.

    Attributes
    ----------
    step : int
        Step the checkpoint was written at.
    restart : Path
        The LAMMPS restart file.
    states : dict
        Reporter name -> state.
    n_ranks : int
        Ranks of the run that wrote it.
    """

    step: int
    restart: Path
    states: dict
    n_ranks: int


def write_checkpoint(eng, directory: Path) -> None:
    """Write a restart file and every reporter's state (collective)."""
    step = eng.current_step()
    # collective for some reporters: every rank calls them
    states = {r.name: r.checkpoint(eng) for r in eng.reporters if overrides(r, "checkpoint")}
    restart = directory / f"restart.{step}.lmp"
    tmp = directory / f".restart.{step}.part"
    if eng.rank == 0:
        directory.mkdir(parents=True, exist_ok=True)
    eng.comm.Barrier()
    eng.lmp.command(f"write_restart {tmp}")
    if eng.rank == 0:
        os.replace(tmp, restart)
        payload = {"format": FORMAT, "eild_lmp_version": __version__, "step": step, "states": states,
                   "n_ranks": eng.size}
        atomic_write(directory / f"state.{step}.pkl", lambda t: Path(t).write_bytes(pickle.dumps(payload)))
        latest = directory / "latest.json"
        old = json.loads(latest.read_text()) if latest.is_file() else None
        if old:
            old.pop("previous", None)
        atomic_write(latest, lambda t: Path(t).write_text(json.dumps(
            {"step": step, "restart": restart.name, "state": f"state.{step}.pkl", "previous": old})))
        keep = {step, old["step"] if old else step}
        for f in directory.glob("state.*.pkl"):
            if int(f.name.split(".")[1]) not in keep:
                f.unlink(missing_ok=True)
                (directory / f"restart.{f.name.split('.')[1]}.lmp").unlink(missing_ok=True)
    eng.comm.Barrier()


def read_checkpoint(directory: Path) -> Checkpoint:
    """The newest checkpoint of a run, refused if another format or eild-lmp version wrote it.

    Raises
    ------
    InputError
        No checkpoint, a missing file, or an incompatible checkpoint.
    """
    latest = directory / "latest.json"
    if not latest.is_file():
        raise InputError(f"{directory.parent} has no checkpoint (run it with checkpoint_every, --checkpoint-every N)")
    info = json.loads(latest.read_text())
    state_file, restart = directory / info["state"], directory / info["restart"]
    for f in (state_file, restart):
        if not f.is_file():
            raise InputError(f"checkpoint file {f} is missing")
    payload = pickle.loads(state_file.read_bytes())
    fmt, version = payload.get("format", 1), payload.get("eild_lmp_version")
    if fmt != FORMAT or version != __version__:
        raise InputError(
            f"checkpoint {state_file} was written by eild-lmp {version or '(unrecorded)'} (format {fmt}); "
            f"this is eild-lmp {__version__} (format {FORMAT}): resume it with that version, or run the scene again")
    return Checkpoint(step=int(payload["step"]), restart=restart, states=payload["states"],
                      n_ranks=int(payload["n_ranks"]))


def restore_reporters(eng, checkpoint: Checkpoint) -> None:
    """Give each attached reporter its checkpointed state.

    Raises
    ------
    InputError
        A reporter that keeps state has none in the checkpoint (the run's reporters
        differ from the checkpointed run's, e.g. another AE setting).
    """
    keeping = [r for r in eng.reporters if overrides(r, "checkpoint")]
    missing = [r.name for r in keeping if r.name not in checkpoint.states]
    if missing:
        raise InputError(f"the checkpoint has no state for {missing}: it was written by a run with other reporters")
    for r in keeping:
        r.restore(eng, checkpoint.states[r.name])


__all__ = ["FORMAT", "Checkpoint", "read_checkpoint", "restore_reporters", "write_checkpoint"]
