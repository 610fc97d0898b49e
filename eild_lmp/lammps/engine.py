"""The engine: a LAMMPS instance running a deck, and the hooks its reporters take.

An :class:`Engine` executes ``setup.lmp`` of a deck and then the loading run.
Reporters (:class:`eild_lmp.lammps.reporter.Reporter`) say what they need and
when; the engine computes nothing nobody asked for: the per-step
``fix external`` callback runs at the interval the reporters need (a reporter
with a break trigger can instead have it called from C++ at the steps with
breaks), the break buffer is read only then, and bond forces are evaluated
(:class:`eild_lmp.lammps.probe.BondProbe`) only for the bonds some reporter
watches at that step.

MPI: every rank runs the same callback at the same step. Breaks are read from
each rank's ``store/local`` buffer and merged, so every rank sees the same
global list; bond states are per rank (each bond is counted on the rank that
owns its lower-tag atom) and are merged by the reporters at the end.
"""

from __future__ import annotations

import ctypes
import math
import os
import re
import time
import traceback
from pathlib import Path

import numpy as np

from eild_lmp.errors import RunFailedError
from eild_lmp.lammps import runtime as rt
from eild_lmp.lammps.atoms import AtomLookup, TagSort
from eild_lmp.lammps.breaks import BreakReader
from eild_lmp.lammps.checkpoint import write_checkpoint
from eild_lmp.lammps.deck import CHECKPOINT_GRAIN
from eild_lmp.lammps.paths import LammpsNames
from eild_lmp.lammps.probe import BondProbe
from eild_lmp.lammps.reporter import Breaks, Reporter, overrides
from eild_lmp.laws import BondStates
from eild_lmp.plan import RunPlan
from eild_lmp.model.specimen import Specimen

# what a break trigger calls: (context, step)
_TRIGGER_FUNC = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int64)

#: fix external's force interval for the hook, which sets no forces: never within a run
#: (LAMMPS's int; step 0 is a multiple of it, where the array it adds is all zeros)
NEVER_APPLY = 2**31 - 1
#: setup.lmp's own stop-rule fixes, replaced by the StopRule reporter (their vectors do not
#: survive a restart and are resized wrongly by the init of a mid-run write_restart)
DECK_STOP_FIXES = ("persist", "deflpeak", "brkpeak", "smpeak", "smooth")


class Engine:
    """A LAMMPS run of a deck, with reporters attached.

    Parameters
    ----------
    specimen, plan
        What is simulated and how.
    setup_file
        The deck's ``setup.lmp`` (or ``resume.lmp``).
    outdir
        Where LAMMPS writes ``load.raw``.
    log
        LAMMPS log file path, or None.
    variables
        Extra ``-var`` overrides.
    comm
        The mpi4py communicator LAMMPS runs on (default ``MPI.COMM_WORLD``; a study
        running several cases at once gives each its part of the world).
    """

    def __init__(self, specimen: Specimen, plan: RunPlan, setup_file, outdir, log=None, variables=None, comm=None):
        self.specimen = specimen
        self.plan = plan
        self.law = plan.law
        self.comm = comm if comm is not None else rt.comm()
        self.rank = self.comm.Get_rank()
        self.size = self.comm.Get_size()
        self.reporters: list[Reporter] = []
        self._last_step = -1
        self._error: BaseException | None = None
        self.error_traceback = ""
        self.abort_reason: str | None = None
        #: (signal, step) when SIGINT or SIGTERM stopped the run (lammps.runtime.interrupt_handlers)
        self.interrupted: tuple[int, int] | None = None
        #: the step an interrupted run stops at: the signal's own step, or with checkpoints the
        #: next multiple of the checkpoint grain, so that a last checkpoint can be written there
        self._halt_at: int | None = None
        self._checkpointing = False
        self._hook_every: int | None = None    # the Python hook's interval, once installed
        #: the step of the checkpoint written when the run was interrupted, or None
        self.final_checkpoint: int | None = None
        self.stop_reason: str | None = None
        #: plain names of the paths this instance reads and writes (see :meth:`name`)
        self.names = LammpsNames()
        args = ["-var", "deckdir", self.name(Path(setup_file).parent.resolve()), "-var", "outdir", self.name(outdir)]
        for k, v in (variables or {}).items():
            args += ["-var", k, self.name(v) if isinstance(v, os.PathLike) else str(v)]
        self.lmp = rt.new_lammps(log=log, args=args, world=self.comm)
        try:
            self.lmp.file(str(setup_file))
        except Exception as err:  # the lammps module raises a bare Exception
            self.close()
            raise RunFailedError(f"LAMMPS could not set up the deck {setup_file}: {err}") from err
        # the StopRule reporter decides (its state survives checkpoints); fix halt only acts
        self.lmp.command("variable stopnow equal v_abort>0")
        for fix_id in DECK_STOP_FIXES:
            if self.lmp.has_id("fix", fix_id):    # deflpeak: only a test that stops on the travel has it
                self.lmp.command(f"unfix {fix_id}")
        self.brk_every = int(self.lmp.extract_variable("brk_every"))
        self._breaks = BreakReader(self, self.law, specimen)
        self._probe: BondProbe | None = None
        self._tag_sort = TagSort()
        self._lookup: tuple[int, AtomLookup] | None = None
        # within one hook call, a variable read by several reporters is evaluated once (each
        # evaluation of a fix's global value is a collective reduction)
        self._variables: dict[str, float] | None = None
        self.wall_start = time.perf_counter()
        self.wall_hooks = 0.0  # time spent in the reporters' hook (this rank) [s]

    # ------------------------------------------------------------------ set-up
    def attach(self, *reporters: Reporter) -> None:
        """Register reporters (before :meth:`run`)."""
        for r in reporters:
            if not isinstance(r, Reporter):
                raise TypeError(f"{type(r).__name__} is not a Reporter")
        names = [r.name for r in self.reporters + list(reporters)]
        if len(set(names)) != len(names):
            raise ValueError(f"two reporters share a name (checkpoints key by it): {names}")
        self.reporters.extend(reporters)

    def _install(self) -> None:
        if not self.reporters:
            return
        # the hook runs whenever the breakage buffer is read: a reporter's interval must be a multiple
        every = self.brk_every
        triggers = [r for r in self.reporters if r.break_trigger]
        intervals = [r.every for r in self.reporters if r.every]
        if triggers and every == 1 and intervals:
            # the buffer is filled every step, but a reporter (the plugin's AE fix) calls the
            # hook at the steps with breaks: the per-step hook can wait for the others' intervals
            self._trigger_cfunc = _TRIGGER_FUNC(lambda _ctx, step: self._callback(None, step, 0, None, None, None))
            for r in triggers:
                r.install_break_trigger(self, self._trigger_cfunc)
            every = math.gcd(*intervals)
        bad = [r.name for r in self.reporters if r.every and r.every % every]
        if bad:
            raise ValueError(
                f"reporters {bad} want intervals that are not multiples of the breakage-buffer interval "
                f"{every}: start the engine with brk_every = 1"
            )
        # who takes which hook, looked up once rather than at every step
        self._takes_breaks = [r for r in self.reporters if overrides(r, "on_breaks")]
        self._watchers = [r for r in self.reporters if overrides(r, "watch")]
        self._takes_states = [r for r in self.reporters if overrides(r, "on_states")]
        self._takes_steps = [r for r in self.reporters if overrides(r, "on_step")]
        if self._watchers:
            self._probe = BondProbe(self.lmp, self.law, self.specimen.bonds, self.specimen.n_particles)
        # the hook adds no forces: Napply = NEVER_APPLY keeps fix external from adding its zero
        # force array to every atom at every step (1 % of a paper-size loop; it still does at step 0)
        self.lmp.command(f"fix eild_hook all external pf/callback {every} {NEVER_APPLY}")
        # a bare ctypes callback: the lammps module's own wrapper would build
        # numpy views of tag/x/f at every call, which we do not use
        self._cfunc = self.lmp.FIX_EXTERNAL_CALLBACK_FUNC(self._callback)
        self.lmp.lib.lammps_set_fix_external_callback(self.lmp.lmp, b"eild_hook", self._cfunc, None)
        self._hook_every = every

    # ------------------------------------------------------------------ what reporters read
    def nall(self) -> tuple[int, int]:
        """Local atoms, and local + ghost atoms, on this rank."""
        nlocal = self.lmp.extract_setting("nlocal")
        nghost = self.lmp.extract_setting("nghost")
        return nlocal, nlocal + nghost

    def tags_and_positions(self, ghosts: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Atom tags and positions [m] on this rank (views into LAMMPS: copy to keep)."""
        nlocal, nall = self.nall()
        n = nall if ghosts else nlocal
        return self.lmp.numpy.extract_atom("id", nelem=n), self.lmp.numpy.extract_atom("x", nelem=n, dim=3)

    def velocities(self) -> np.ndarray:
        """Velocities of this rank's local atoms [m/s] (a view)."""
        nlocal, _ = self.nall()
        return self.lmp.numpy.extract_atom("v", nelem=nlocal, dim=3)

    def orientations(self) -> np.ndarray:
        """Orientation quaternions of this rank's local and ghost atoms (a view; bpm atom style)."""
        _, nall = self.nall()
        return self.lmp.numpy.extract_atom("quat", nelem=nall, dim=4)

    def atom_lookup(self) -> AtomLookup:
        """This rank's atoms by tag at the current step (shared by the reporters of a step)."""
        step = self._last_step
        if self._lookup is None or self._lookup[0] != step or step < 0:
            tag, x = self.tags_and_positions()
            self._lookup = (step, AtomLookup(tag, x, self._tag_sort))
        return self._lookup[1]

    def gather(self, *arrays: np.ndarray) -> tuple[np.ndarray, ...]:
        """Concatenate 1-D arrays over ranks in rank order (collective; buffer-based, no pickling)."""
        if self.size == 1:
            return arrays
        counts = np.zeros(self.size, np.int64)
        self.comm.Allgather(np.array([len(arrays[0])], np.int64), counts)
        out = []
        for a in arrays:
            a = np.ascontiguousarray(a)
            buf = np.empty(int(counts.sum()), a.dtype)
            self.comm.Allgatherv(a, (buf, counts))
            out.append(buf)
        return tuple(out)

    def reduce_max(self, value: float) -> float:
        """The largest value over ranks (collective)."""
        return self.comm.allreduce(value, op=rt.mpi().MAX) if self.size > 1 else value

    def reduce_max_array(self, values: np.ndarray) -> np.ndarray:
        """Element-wise largest values over ranks (collective; one buffer reduction, no pickling)."""
        values = np.ascontiguousarray(values, dtype=float)
        if self.size == 1:
            return values
        out = np.empty_like(values)
        self.comm.Allreduce(values, out, op=rt.mpi().MAX)
        return out

    def variable(self, name: str) -> float:
        """An equal-style LAMMPS variable (collective when it reads computes)."""
        if self._variables is None:
            return float(self.lmp.extract_variable(name))
        if name not in self._variables:
            self._variables[name] = float(self.lmp.extract_variable(name))
        return self._variables[name]

    def probe(self, bond_ids: np.ndarray) -> BondStates:
        """Force state at this step of the requested bonds (sorted ids) counted on this rank."""
        if self._probe is None:
            self._probe = BondProbe(self.lmp, self.law, self.specimen.bonds, self.specimen.n_particles)
        return self._probe.states(bond_ids, self.nall()[1])

    # ------------------------------------------------------------------ run
    def _callback(self, caller, step, nlocal, tag_ptr, x_ptr, f_ptr):
        if step == self._last_step or self._error is not None:
            return  # fix setup() calls post_force again at the start of each run command
        self._last_step = step
        t0 = time.perf_counter()
        self._variables = {}
        try:
            sig = rt.signal_seen()
            if self.size > 1:  # a signal may reach one rank only: every rank must stop at the same step
                sig = self.comm.allreduce(sig, op=rt.mpi().MAX)
            if sig and self.interrupted is None:
                self.interrupted = (int(sig), int(step))
                # with checkpoints, run on to the checkpoint grain (where neighbour lists are built
                # anyway) and write one there: a resume then repeats the uninterrupted run exactly
                self._halt_at = -(-int(step) // CHECKPOINT_GRAIN) * CHECKPOINT_GRAIN if self._checkpointing else int(step)
            if self._halt_at is not None and step >= self._halt_at and self.abort_reason is None:
                import signal

                sig, at = self.interrupted
                self.request_abort(f"interrupted by {signal.Signals(sig).name} at step {at}")
                if not self._checkpointing:
                    return    # a run stopped at the signal: this step's hook is not needed
                # with checkpoints the step's reporters still run: the checkpoint follows this step
            self._dispatch(int(step))
        except BaseException as err:  # a ctypes callback cannot raise: stop the run instead
            self._error = err
            self.error_traceback = traceback.format_exc()
            self.request_abort(f"{type(err).__name__} in a reporter at step {step}: {err}")
        finally:
            self._variables = None
        self.wall_hooks += time.perf_counter() - t0

    def _dispatch(self, step: int) -> None:
        # the callback interval equals the breakage-buffer interval, so no break is missed
        breaks = self._breaks.read(step, self.brk_every)
        if len(breaks):
            for r in self._takes_breaks:
                r.on_breaks(self, step, breaks)
        if self._watchers:
            asks = [a for a in (r.watch(self, step) for r in self._watchers if _due(r, step)) if len(a)]
            if asks:
                watched = asks[0] if len(asks) == 1 else np.unique(np.concatenate(asks))
                states = self.probe(watched)
                for r in self._takes_states:
                    if _due(r, step):
                        r.on_states(self, step, states)
        for r in self._takes_steps:
            if _due(r, step):
                r.on_step(self, step)

    def request_abort(self, reason: str) -> None:
        """Stop the run as failed at the next halt check (reporters call this)."""
        if self.abort_reason is None:
            self.abort_reason = reason
        self.lmp.set_internal_variable("abort", 1.0)

    def request_stop(self, reason: str) -> None:
        """End the loading normally at the next halt check (the stop rule calls this)."""
        if self.stop_reason is None:
            self.stop_reason = reason
        self.lmp.set_internal_variable("abort", 1.0)

    def current_step(self) -> int:
        return int(self.lmp.get_thermo("step"))

    def _lammps_failure(self, err: Exception) -> RunFailedError:
        """A LAMMPS error as a run failure; atoms flying out of reach mean an unstable run."""
        text = str(err)
        msg = f"LAMMPS stopped with an error: {text}"
        if re.search(r"atoms? [\d ]*missing|Lost atoms|Out of range atoms|Non-numeric", text):
            first = text.strip().splitlines()[0].replace("ERROR on proc 0: ", "").replace("ERROR: ", "")
            msg = (f"unstable: {first} (a sphere moved farther than the ghost cutoff in one step, or left the box); "
                   f"{self.plan.time_step_note()}")
        return RunFailedError(msg)

    def _run_to(self, target: int) -> None:
        try:
            self.lmp.command(f"run {target} upto")
        except Exception as err:
            raise self._lammps_failure(err) from err
        if self._error is not None:
            raise RunFailedError(f"{self.abort_reason}\n{self.error_traceback}") from self._error

    def run(self, checkpoint_every: int | None = None, checkpoint_dir: Path | None = None,
            checkpoint_meta: dict | None = None) -> dict:
        """Load until the stop rule, then the post steps.

        Parameters
        ----------
        checkpoint_every
            Write a checkpoint every this many steps (None: never).
        checkpoint_dir
            Where checkpoints go.
        checkpoint_meta
            The run's identity, stored with each checkpoint (see :func:`write_checkpoint`).

        Returns
        -------
        dict
            ``stopped_by`` ('stop_rule', 'max_deflection', 'abort'), step counts, wall times
            (``wall_reporters_s``: the part spent in the reporters' hook on this rank,
            ``wall_reporters_min_s``: the least over ranks, i.e. without waits in collectives).
        """
        import gc

        self._install()
        # the hook and the halt check must both fall on the grain's steps; else stop at the signal
        self._checkpointing = (bool(checkpoint_every) and checkpoint_dir is not None
                               and self._hook_every is not None and CHECKPOINT_GRAIN % self._hook_every == 0
                               and CHECKPOINT_GRAIN % self.plan.record_every == 0)
        for r in self.reporters:
            r.start(self)
        # the specimen's arrays and tables are long-lived: keep the collector from re-scanning
        # them on every full collection during the loop (measured: 5 % of a small run)
        gc.collect()
        gc.freeze()
        t0 = time.perf_counter()
        target = self.plan.max_steps
        start = self.current_step()
        while True:
            nxt = target if not checkpoint_every else min(target, (self.current_step() // checkpoint_every + 1) * checkpoint_every)
            self._run_to(nxt)
            now = self.current_step()
            if now < nxt or now >= target or self.stop_reason or self.abort_reason:
                break
            self._checkpoint(checkpoint_dir, checkpoint_meta)
        now = self.current_step()
        if self.interrupted and self._checkpointing and now % CHECKPOINT_GRAIN == 0 and now > start:
            self._checkpoint(checkpoint_dir, checkpoint_meta)    # the interrupted run's last
            self.final_checkpoint = now
        t_load = time.perf_counter() - t0
        stop_step = self.current_step()
        if self.abort_reason is not None:
            stopped_by = "abort"
        elif self.stop_reason is not None:
            stopped_by = self.stop_reason
        elif stop_step >= self.plan.max_steps:
            stopped_by = "max_deflection"
        else:
            stopped_by = "stop_rule"
        post = 0
        if stopped_by != "abort":
            self.lmp.command("unfix halt")
            try:
                self.lmp.command(f"run {self.plan.post_steps}")
            except Exception as err:
                raise self._lammps_failure(err) from err
            post = self.plan.post_steps
            if self._error is not None:
                raise RunFailedError(f"{self.abort_reason}\n{self.error_traceback}") from self._error
        wall = time.perf_counter() - t0
        for r in self.reporters:
            r.finish(self)
        # a rank that reaches a collective first waits there for the others (LAMMPS's work is
        # never perfectly balanced), so the least time over ranks is the hook's own cost
        hooks_min = self.comm.allreduce(self.wall_hooks, op=rt.mpi().MIN) if self.size > 1 else self.wall_hooks
        return {
            "stopped_by": stopped_by,
            "abort_reason": self.abort_reason,
            "stop_step": stop_step,
            "start_step": start,
            "steps": self.current_step(),
            "post_steps": post,
            "wall_loading_s": t_load,
            "wall_run_s": wall,
            "wall_reporters_s": self.wall_hooks,
            "wall_reporters_min_s": hooks_min,
        }

    def _checkpoint(self, directory: Path, meta: dict | None) -> None:
        try:
            write_checkpoint(self, directory, meta)
        except Exception as err:    # a full disk, a quota, a removed directory; LAMMPS raises a bare Exception
            raise RunFailedError(f"the checkpoint at step {self.current_step()} could not be written "
                                 f"({type(err).__name__}: {err})") from err

    def name(self, path: str | os.PathLike) -> str:
        """The name to write for ``path`` in a LAMMPS command (see :mod:`eild_lmp.lammps.paths`)."""
        return self.names(path)

    def close(self) -> None:
        import gc

        gc.unfreeze()  # what run() froze may be garbage now (a study runs several cases in one process)
        try:
            self.lmp.close()
        except Exception:  # pragma: no cover - best effort at shutdown
            pass
        self.names.close()


def _due(r: Reporter, step: int) -> bool:
    return not r.every or step % r.every == 0


__all__ = ["Breaks", "Engine"]
