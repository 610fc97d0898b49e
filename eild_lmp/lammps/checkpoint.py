"""Checkpoints: a LAMMPS restart file and the reporters' states, keyed by reporter name.

A checkpoint directory holds ``restart.STEP.lmp`` and ``state.STEP.pkl`` for
the newest two checkpoints and ``latest.json`` naming the newest; a file is
complete before ``latest.json`` names it, so a run killed while writing one
resumes from the one before. ``state.STEP.pkl`` records the format and the
eild-lmp version that wrote it: a checkpoint of another format or version is
refused (a reporter's state is its private layout; reading another version's
would resume a different run without saying so). It also records the SHA-256 of
its restart file and what the caller gives as the run's identity (``meta``: the
resolved scene, the plugin's fingerprint), which the resume compares.

A damaged checkpoint (a truncated or unreadable state or restart file, a
``latest.json`` that does not parse) is passed over for the newest complete one
before it, with a warning naming what was wrong; only when none is complete is
the resume refused.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import pickle
from dataclasses import dataclass, field, replace
from pathlib import Path

from eild_lmp import __version__
from eild_lmp._io import atomic_write
from eild_lmp.errors import InputError
from eild_lmp.lammps.reporter import overrides

#: layout of state.STEP.pkl; a change of it or of any reporter's state bumps it
FORMAT = 3

logger = logging.getLogger("eild_lmp")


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
    meta : dict
        The identity of the run that wrote it, as given to :func:`write_checkpoint`.
    passed_over : list of str
        Newer checkpoints found damaged and skipped, each with the reason.
    """

    step: int
    restart: Path
    states: dict
    n_ranks: int
    meta: dict = field(default_factory=dict)
    passed_over: list = field(default_factory=list)


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _write_files(directory: Path, tmp: Path, restart: Path, step: int, states: dict, n_ranks: int,
                meta: dict | None) -> None:
    """Rank 0's part of a checkpoint: the restart file renamed, the state file, ``latest.json``, the
    older checkpoints removed (the newest two kept)."""
    os.replace(tmp, restart)
    payload = {"format": FORMAT, "eild_lmp_version": __version__, "step": step, "states": states,
               "n_ranks": n_ranks, "restart_sha256": _sha256(restart), "meta": meta or {}}
    atomic_write(directory / f"state.{step}.pkl", lambda t: Path(t).write_bytes(pickle.dumps(payload)))
    latest = directory / "latest.json"
    try:
        old = json.loads(latest.read_text()) if latest.is_file() else None
        old_step = int(old["step"]) if old else None
    except (ValueError, KeyError, TypeError):
        old = old_step = None    # torn (a resume passed over it): keep the newest state before this one
    if old_step is None:
        earlier = [int(f.name.split(".")[1]) for f in directory.glob("state.*.pkl")
                   if f.name.split(".")[1].isdigit() and int(f.name.split(".")[1]) < step]
        old_step = max(earlier, default=step)
    else:
        old.pop("previous", None)
    atomic_write(latest, lambda t: Path(t).write_text(json.dumps(
        {"step": step, "restart": restart.name, "state": f"state.{step}.pkl", "previous": old})))
    keep = {step, old_step}
    for f in directory.glob("state.*.pkl"):
        if int(f.name.split(".")[1]) not in keep:
            f.unlink(missing_ok=True)
            (directory / f"restart.{f.name.split('.')[1]}.lmp").unlink(missing_ok=True)


def write_checkpoint(eng, directory: Path, meta: dict | None = None) -> None:
    """Write a restart file and every reporter's state (collective); ``meta`` is stored with them."""
    step = eng.current_step()
    # collective for some reporters: every rank calls them
    states = {r.name: r.checkpoint(eng) for r in eng.reporters if overrides(r, "checkpoint")}
    restart = directory / f"restart.{step}.lmp"
    tmp = directory / f".restart.{step}.part"
    if eng.rank == 0:
        directory.mkdir(parents=True, exist_ok=True)
    eng.comm.Barrier()
    eng.lmp.command(f"write_restart {eng.name(tmp)}")
    failed = None
    if eng.rank == 0:
        try:
            _write_files(directory, tmp, restart, step, states, eng.size, meta)
        except OSError as err:    # a full disk: every rank must hear of it, or the others wait at the barrier
            failed = err
    failed = eng.comm.bcast(failed, root=0) if eng.size > 1 else failed
    if failed is not None:
        raise failed
    eng.comm.Barrier()


def _load(directory: Path, step: int) -> Checkpoint:
    """The checkpoint of ``step``, or ValueError saying why it cannot be used."""
    state_file, restart = directory / f"state.{step}.pkl", directory / f"restart.{step}.lmp"
    for f in (state_file, restart):
        if not f.is_file():
            raise ValueError(f"{f.name} is missing")
    try:
        payload = pickle.loads(state_file.read_bytes())
    except Exception as err:    # a truncated or overwritten pickle raises any of several errors
        raise ValueError(f"{state_file.name} does not read ({type(err).__name__}: {err})") from None
    if not isinstance(payload, dict):
        raise ValueError(f"{state_file.name} is not a checkpoint state")
    fmt, version = payload.get("format", 1), payload.get("eild_lmp_version")
    if fmt != FORMAT or version != __version__:
        raise InputError(
            f"checkpoint {state_file} was written by eild-lmp {version or '(unrecorded)'} (format {fmt}); "
            f"this is eild-lmp {__version__} (format {FORMAT}): resume it with that version, or run the scene again")
    if _sha256(restart) != payload.get("restart_sha256"):
        raise ValueError(f"{restart.name} is not the file its checkpoint wrote (truncated or changed since)")
    return Checkpoint(step=int(payload["step"]), restart=restart, states=payload["states"],
                      n_ranks=int(payload["n_ranks"]), meta=payload.get("meta", {}))


def read_checkpoint(directory: Path) -> Checkpoint:
    """The newest complete checkpoint of a run.

    Checkpoints are tried newest first (the one ``latest.json`` names, then any other
    state file in the directory); a damaged one is passed over with a warning.

    Raises
    ------
    InputError
        No checkpoint, none complete (the message lists what is wrong with each),
        or a checkpoint of another eild-lmp version or format.
    """
    latest = directory / "latest.json"
    steps: set[int] = set()
    for f in directory.glob("state.*.pkl") if directory.is_dir() else []:
        try:
            steps.add(int(f.name.split(".")[1]))
        except ValueError:
            pass
    named = None
    problems = []
    if latest.is_file():
        try:
            named = int(json.loads(latest.read_text())["step"])
            steps.add(named)
        except (ValueError, KeyError, TypeError) as err:
            problems.append(f"latest.json does not read ({type(err).__name__})")
    if not steps:
        raise InputError(f"{directory.parent} has no checkpoint (run it with checkpoint_every, --checkpoint-every N)")
    for step in sorted(steps, reverse=True):
        if named is not None and step > named:
            continue    # written after latest.json was last updated: may be incomplete
        try:
            cp = _load(directory, step)
        except ValueError as err:
            problems.append(f"step {step}: {err}")
            continue
        if problems:
            logger.warning("checkpoint of %s: passed over %s; resuming from step %d",
                           directory.parent, "; ".join(problems), cp.step)
        return replace(cp, passed_over=problems)
    raise InputError(f"{directory.parent} has no complete checkpoint: " + "; ".join(problems))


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
