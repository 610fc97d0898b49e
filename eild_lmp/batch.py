"""A batch of cases on MPI rank groups: the world split, the cases dealt, each run, resumed or skipped.

The studies (:mod:`eild_lmp.study`) and the calibration (:mod:`eild_lmp.calibration`) both run
batches of cases derived from a base scene; this is the one way they do it. Each case is an
ordinary run directory (:mod:`eild_lmp.run`), analysed for AE when it completes.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Sequence, TypeVar

from eild_lmp.errors import EildError, InputError, RunFailedError, RunInterruptedError
from eild_lmp.loadings.validity import Validity
from eild_lmp.rundir import ended_summary, run_status
from eild_lmp.scene import Scene

logger = logging.getLogger(__name__)

T = TypeVar("T")


def offset_seeds(data: dict[str, Any], k: int) -> dict[str, Any]:
    """Replicate ``k`` of a scene dictionary: its packing and alpha_w seeds moved on by ``k`` (in place).

    The seeds' defaults (1 and 12345) are the scene's own (:class:`eild_lmp.scene.SpecimenConfig`,
    :class:`eild_lmp.scene.HeterogeneityConfig`); a resolved scene always holds them.
    """
    data["specimen"]["seed"] = data["specimen"].get("seed", 1) + k
    data["heterogeneity"]["seed"] = data["heterogeneity"].get("seed", 12345) + k
    return data


def deal(items: Sequence[T], groups: int) -> list[list[T]]:
    """The items dealt to ``groups`` rank groups in turn, in their order."""
    out: list[list[T]] = [[] for _ in range(groups)]
    for k, item in enumerate(items):
        out[k % groups].append(item)
    return out


def split_world(ranks_per_case: int):
    """The MPI world split into groups of ``ranks_per_case`` ranks (LAMMPS's own communicator split).

    Returns
    -------
    world, comm, groups, color
        The world, this rank's group communicator (the world itself for one group),
        the number of groups and this rank's group. Free ``comm`` when ``groups > 1``.
    """
    from eild_lmp.lammps import runtime as rt

    world = rt.comm()
    k = ranks_per_case
    if world.Get_size() % k:
        raise InputError(f"{world.Get_size()} MPI ranks cannot be split into cases of {k} ranks "
                         "(--ranks-per-case must divide the rank count)")
    groups = world.Get_size() // k
    color = world.Get_rank() // k
    comm = world.Split(color, world.Get_rank()) if groups > 1 else world
    return world, comm, groups, color


class RankGroups:
    """The MPI world split into groups of ranks for one batch of cases: who runs what, and what came out.

    A context manager: the groups' communicator is freed at its end (a normal one). Every client of the batch
    layer (``eild-lmp batch``, the studies, the calibration) runs its cases through one.

    Parameters
    ----------
    ranks_per_case
        Ranks of one group (it must divide the world's size).
    name
        The batch's name in the log lines (``[name group 0/2] ...``).

    Attributes
    ----------
    world, comm
        The world and this rank's group communicator (the world itself for one group).
    groups, color
        The number of groups and this rank's group.
    head
        Whether this rank is its group's rank 0 (it logs and reports the group's statuses).
    """

    def __init__(self, ranks_per_case: int, name: str):
        self.world, self.comm, self.groups, self.color = split_world(ranks_per_case)
        self.head = self.comm.Get_rank() == 0
        self.prefix = f"[{name}" + (f" group {self.color}/{self.groups}]" if self.groups > 1 else "]")

    def __enter__(self) -> "RankGroups":
        return self

    def __exit__(self, exc_type, *exc) -> None:
        # freeing is collective: after an error on some ranks only, the others would wait in it
        if self.groups > 1 and exc_type is None:
            self.comm.Free()

    def say(self, msg: str) -> None:
        """Log a line of this group (its head only)."""
        if self.head:
            logger.info(f"{self.prefix} {msg}")

    def mine(self, items: Sequence[T]) -> list[T]:
        """This group's share of ``items`` (:func:`deal`)."""
        return deal(items, self.groups)[self.color]

    def gather(self, statuses: dict[str, str]) -> dict[str, str] | None:
        """Every group's statuses, merged on the world's rank 0 (None elsewhere; collective)."""
        parts = self.world.gather(statuses if self.head else {}, root=0)
        if self.world.Get_rank() != 0:
            return None
        return {k: v for p in parts for k, v in p.items()}


def run_case(scene: Scene, rd: Path, comm, say, label: str, checkpoint_every: int | None = None,
             progress: bool = False, retry_failed: bool = False) -> str:
    """Run, resume or skip one case on ``comm`` (every rank of it calls this); its status afterwards.

    A completed run directory is skipped, one with a checkpoint resumed, an
    incomplete one started again; a failed one is run again only with
    ``retry_failed``. ``say`` gets one line per step (rank 0 of ``comm`` prints).
    """
    from eild_lmp.api import analyze_after_run
    from eild_lmp.lammps.runtime import collective
    from eild_lmp.run.runner import resume_run, run_scene

    st = collective(lambda: run_status(rd), comm)
    if st == "completed":
        say(f"{label}: completed earlier, skipped")
    elif st == "failed" and not retry_failed:
        say(f"{label}: failed earlier (see {rd}/summary.json); --retry-failed runs it again")
        return "failed"
    else:
        try:
            if st == "resumable":
                say(f"{label}: resuming from its checkpoint")
                resume_run(rd, progress=progress, checkpoint_every=checkpoint_every, comm=comm)
            else:
                if st == "incomplete":
                    say(f"{label}: an earlier run stopped before its first checkpoint; starting it again")
                say(f"{label}: running {scene.name}")
                run_scene(scene, rd, force=st in ("incomplete", "failed"), progress=progress,
                          checkpoint_every=checkpoint_every, comm=comm)
        except RunInterruptedError:
            raise    # Ctrl-C or SIGTERM stops the study (the case resumes from its checkpoint), not one case
        except RunFailedError as err:  # one failed case must not lose the others
            say(f"{label}: run failed: {err}")
            return "failed"
        except EildError as err:
            say(f"{label}: error: {err}")
            return "failed"
    if comm.Get_rank() == 0 and not (rd / "ae_summary.json").is_file():
        try:
            analyze_after_run(rd)
        except EildError as err:  # the run is complete; its AE analysis can be redone
            logger.warning(f"{label}: AE analysis failed: {err}")
    if comm.Get_rank() == 0:
        s = ended_summary(rd) or {}
        v = Validity.of(s)
        say(f"{label}: completed, peak {s.get('peak_load_N', float('nan')):.1f} N, "
            + (("valid" if v.valid else "INVALID: " + "; ".join(v.reasons)) if v else "INVALID: no validity"))
    return "completed"


def run_batch(scene_files: Sequence[str | Path], out: str | Path, ranks_per_case: int = 1,
              checkpoint_every: int | None = None, retry_failed: bool = False) -> dict[str, str]:
    """Run several scenes in one MPI invocation (``eild-lmp batch``): an ensemble, a sweep.

    Every scene is read and checked before the first case runs (a bad one is refused with its
    file named, nothing run); the world is split into groups of ``ranks_per_case`` ranks, the
    scenes are dealt to them in their order, and each runs into ``out/<its file's stem>`` as
    ``eild-lmp run`` would and is analysed for AE, as a study's cases are (``eild-lmp plot``
    draws its figures). A batch is resumable: a completed case is skipped, one with a checkpoint
    resumed.

    Returns
    -------
    dict
        The status of each case by its directory's name (on every rank).

    Raises
    ------
    InputError
        Two scene files with one stem, a scene that does not validate, or a checkpoint
        interval that is not a multiple of the grain.
    """
    from eild_lmp.run.runner import check_checkpoint_interval
    from eild_lmp.scene import load_scene

    check_checkpoint_interval(checkpoint_every)
    files = [Path(f) for f in scene_files]
    stems = [f.stem for f in files]
    twice = sorted({s for s in stems if stems.count(s) > 1})
    if twice:
        raise InputError(f"two scene files share the name {twice[0]!r}: each case runs into out/<file name>")
    scenes = [load_scene(f) for f in files]
    out = Path(out)
    with RankGroups(ranks_per_case, "batch") as rg:
        statuses = {stem: run_case(scene, out / stem, rg.comm, rg.say, stem, checkpoint_every=checkpoint_every,
                                   retry_failed=retry_failed) for stem, scene in rg.mine(list(zip(stems, scenes)))}
        merged = rg.gather(statuses)
        result = None if merged is None else {stem: merged.get(stem, "missing") for stem in stems}
        return rg.world.bcast(result, root=0)


__all__ = ["offset_seeds", "deal", "split_world", "RankGroups", "run_case", "run_batch"]
