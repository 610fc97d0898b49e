"""The engine: a LAMMPS instance running a deck, and the hooks reporters use.

A :class:`Engine` executes ``setup.lmp`` of a deck and then the loading run.
Reporters (see :mod:`eild_lmp.lammps.reporters`) say what they need and when:

* ``every``: call me every this many steps (1 = every step);
* ``on_breaks(engine, step, breaks)``: the bonds that broke in this step;
* ``watch(engine, step)``: bond ids whose force state I need at this step;
* ``watch_optional(engine, step)``: bond ids I take if a probe runs anyway;
* ``on_states(engine, step, states)``: those states.

The engine computes nothing nobody asked for: the per-step ``fix external``
callback exists only if some reporter wants every step (a reporter with
``install_break_trigger(engine, cfunc)`` can instead have the hook called
at the steps with breaks, from C++), and bond forces are
evaluated (``compute bond/local`` restricted to a group whose mask bits the
engine sets directly) only for the bonds some reporter watches at that step.

MPI: every rank runs the same callback at the same step. Breaks are read from
each rank's ``store/local`` buffer and merged with mpi4py, so every rank sees
the same global list; bond states are per rank (each bond is counted on the
rank that owns its lower-tag atom) and are merged by the reporters at the end.
"""

from __future__ import annotations

import ctypes
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from eild_lmp.lammps import runtime as rt
from eild_lmp.errors import RunFailedError
from eild_lmp.model.plan import RunPlan
from eild_lmp.model.specimen import Specimen


# what a break trigger calls: (context, step)
_TRIGGER_FUNC = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int64)


@dataclass
class Breaks:
    """Bonds that broke in one step (the same on every rank).

    Attributes
    ----------
    step : int
    bond_id : ndarray of int64
        Sorted bond ids.
    contact_point : ndarray (n, 3)
        Contact point of each bond at the break [m].
    """

    step: int
    bond_id: np.ndarray
    contact_point: np.ndarray
    mode: np.ndarray | None = None  # 1 tensile, 2 shear, when the bond law says
    fn: np.ndarray | None = None  # force state that broke the bond [N], tension +
    fs: np.ndarray | None = None
    steps: np.ndarray | None = None  # step of each break; differs from ``step`` when read every N steps

    def __post_init__(self):
        if self.steps is None:
            self.steps = np.full(len(self.bond_id), self.step, np.int64)

    def __len__(self) -> int:
        return len(self.bond_id)


class AtomLookup:
    """Positions of this rank's atoms (local and ghost) by tag, at the current step.

    Sorting the tags is the expensive part: the sort is kept on the engine and
    reused while the atoms stay in the same slots (LAMMPS moves them only when
    it rebuilds its neighbour lists), which a comparison of the tags detects.
    """

    def __init__(self, eng: "Engine"):
        tag, self.x = eng.tags_and_positions()
        cached = getattr(eng, "_tag_sort", None)
        if cached is not None and np.array_equal(cached[0], tag):
            _, self.order, self.sorted_tags = cached
        else:
            self.order = np.argsort(tag, kind="stable")
            self.sorted_tags = tag[self.order]
            eng._tag_sort = (tag.copy(), self.order, self.sorted_tags)

    def where(self, tags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Row in ``x`` of each tag, and whether this rank holds it."""
        st = self.sorted_tags
        p = np.clip(np.searchsorted(st, tags), 0, len(st) - 1)
        return self.order[p], st[p] == tags


@dataclass
class BondStates:
    """Force state of probed bonds at one step (on this rank).

    Attributes
    ----------
    bond_id : ndarray of int64
    fn : ndarray
        Normal force [N], positive in tension.
    fs : ndarray
        Shear force magnitude [N].
    energy : ndarray
        Strain energy ``0.5 (fn^2/kn + fs^2/ks)`` [J].
    """

    bond_id: np.ndarray
    fn: np.ndarray
    fs: np.ndarray
    energy: np.ndarray

    def __len__(self) -> int:
        return len(self.bond_id)

    @staticmethod
    def empty() -> "BondStates":
        e = np.empty(0)
        return BondStates(np.empty(0, np.int64), e, e.copy(), e.copy())


@dataclass
class _Probe:
    """Group-restricted bond/local computes and the group's mask bit."""

    group_bit: int
    current: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))


class Engine:
    """A LAMMPS run of a deck, with reporters attached.

    Parameters
    ----------
    specimen, plan
        What is simulated and how.
    setup_file
        The deck's ``setup.lmp``.
    outdir
        Where LAMMPS writes ``load.raw`` and its log.
    log
        LAMMPS log file path, or None.
    variables
        Extra ``-var`` overrides.
    comm
        The mpi4py communicator LAMMPS runs on (default ``MPI.COMM_WORLD``; a study
        running several cases at once gives each its part of the world).
    """

    def __init__(self, specimen: Specimen, plan: RunPlan, setup_file, outdir, log=None, variables=None,
                 own_stop_rule: bool = True, comm=None):
        self.specimen = specimen
        self.plan = plan
        self.comm = comm if comm is not None else rt.comm()
        self.rank = self.comm.Get_rank()
        self.size = self.comm.Get_size()
        self.reporters: list = []
        self._last_step = -1
        self._error: BaseException | None = None
        self.abort_reason: str | None = None
        self.stop_reason: str | None = None
        deckdir = str(setup_file.parent.resolve())
        args = ["-var", "deckdir", deckdir, "-var", "outdir", str(outdir)]
        for k, v in (variables or {}).items():
            args += ["-var", k, str(v)]
        self.lmp = rt.new_lammps(log=log, args=args, world=self.comm)
        try:
            self.lmp.file(str(setup_file))
        except Exception as err:  # the lammps module raises a bare Exception
            self.close()
            raise RunFailedError(f"LAMMPS could not set up the deck {setup_file}: {err}") from err
        if own_stop_rule:
            # the StopRule reporter decides (its state survives checkpoints); fix halt only
            # acts. The deck's own rule is removed: its fix vectors do not survive restarts and
            # are resized wrongly by the init of a mid-run write_restart.
            self.lmp.command("variable stopnow equal v_abort>0")
            for fix_id in ("persist", "brkpeak", "smpeak", "smooth"):
                self.lmp.command(f"unfix {fix_id}")
        lm = rt.lammps_module()
        self._LOCAL, self._GLOBAL = lm.LMP_STYLE_LOCAL, lm.LMP_STYLE_GLOBAL
        self._ARRAY, self._VECTOR, self._SCALAR = lm.LMP_TYPE_ARRAY, lm.LMP_TYPE_VECTOR, lm.LMP_TYPE_SCALAR
        self._ROWS = lm.LMP_SIZE_ROWS
        b = specimen.bonds
        self._n_particles = specimen.n_particles
        self._bond_keys = b.id1 * self._n_particles + b.id2  # sorted, as bonds are
        self.brk_every = int(self.lmp.extract_variable("brk_every"))
        self._probe: _Probe | None = None
        self._want = np.zeros(len(b), bool)
        # a private prototype of lammps_extract_fix with its own restype: the lammps module
        # reassigns the shared one's before each of its calls, we would have to at every step
        proto = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_void_p, ctypes.c_char_p,
                                 ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int)
        self._extract_fix = proto(("lammps_extract_fix", self.lmp.lib))
        self._no_breaks = Breaks(-1, np.empty(0, np.int64), np.empty((0, 3)))  # shared: never filled
        self._count_mine = np.zeros(1, np.int64)
        self._count_all = np.zeros(1, np.int64)
        self.wall_start = time.perf_counter()
        self.wall_hooks = 0.0  # time spent in the reporters' hook (this rank) [s]

    # ------------------------------------------------------------------ set-up
    def attach(self, *reporters) -> None:
        """Register reporters (before :meth:`run`)."""
        self.reporters.extend(reporters)

    def _install(self) -> None:
        if not self.reporters:
            return
        # the hook runs whenever the breakage buffer is read: a reporter's interval must be a multiple
        every = self.brk_every
        triggers = [r for r in self.reporters if hasattr(r, "install_break_trigger")]
        intervals = [r.every for r in self.reporters if getattr(r, "every", None)]
        if triggers and every == 1 and intervals:
            # the buffer is filled every step, but a reporter (the plugin's AE fix) calls the
            # hook at the steps with breaks: the per-step hook can wait for the others' intervals
            self._trigger_cfunc = _TRIGGER_FUNC(lambda _ctx, step: self._callback(None, step, 0, None, None, None))
            for r in triggers:
                r.install_break_trigger(self, self._trigger_cfunc)
            every = math.gcd(*intervals)
        bad = [type(r).__name__ for r in self.reporters if getattr(r, "every", None) and r.every % every]
        if bad:
            raise ValueError(
                f"reporters {bad} want intervals that are not multiples of the breakage-buffer interval "
                f"{every}: start the engine with brk_every = 1"
            )
        if any(hasattr(r, "watch") for r in self.reporters):
            self._make_probe()
        # who takes which hook, looked up once rather than at every step
        self._takes_breaks = [r for r in self.reporters if hasattr(r, "on_breaks")]
        self.lmp.command(f"fix eild_hook all external pf/callback {every} 1")
        # a bare ctypes callback: the lammps module's own wrapper would build
        # numpy views of tag/x/f at every call, which we do not use
        self._cfunc = self.lmp.FIX_EXTERNAL_CALLBACK_FUNC(self._callback)
        self.lmp.lib.lammps_set_fix_external_callback(self.lmp.lmp, b"eild_hook", self._cfunc, None)
        self._hook_every = every

    def _make_probe(self) -> None:
        self.lmp.command("group eild_watch empty")
        names = list(self.lmp.available_ids("group"))
        bit = 1 << names.index("eild_watch")
        # bpm/rotational: dx dy dz = x1 - x2, b5..b7 = bond force on atom 1 (normal + shear);
        # jcfpm: engpot = strain energy, b1 = Fn (tension +), b2 = |Fs|, stored by the bond, and
        # b10 = the bond type, i.e. which bond (bpm needs a second compute for it).
        # These computes run only when extracted, i.e. when a reporter asks.
        values = "engpot b1 b2 b10" if self.plan.bond_law == "jcfpm" else "dx dy dz b5 b6 b7"
        for cid, group in (("eild_w", "eild_watch"), ("eild_a", "all")):
            self.lmp.command(f"compute {cid} {group} bond/local {values}")
            if self.plan.bond_law != "jcfpm":
                self.lmp.command(f"compute {cid}t {group} property/local btype")
        self._probe = _Probe(group_bit=bit)

    # ------------------------------------------------------------------ queries
    def nall(self) -> tuple[int, int]:
        nlocal = self.lmp.extract_setting("nlocal")
        nghost = self.lmp.extract_setting("nghost")
        return nlocal, nlocal + nghost

    def tags_and_positions(self):
        """Atom tags and positions of local + ghost atoms on this rank."""
        _, nall = self.nall()
        tag = self.lmp.numpy.extract_atom("id", nelem=nall)
        x = self.lmp.numpy.extract_atom("x", nelem=nall, dim=3)
        return tag, x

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

    def global_scalar(self, compute_id: str) -> float:
        """A global scalar compute (collective: call on every rank)."""
        return float(self.lmp.extract_compute(compute_id, self._GLOBAL, self._SCALAR))

    def variable(self, name: str) -> float:
        return float(self.lmp.extract_variable(name))

    def bond_ids(self, tag1: np.ndarray, tag2: np.ndarray) -> np.ndarray:
        """Bond ids of pairs given by LAMMPS tags (1-based), -1 if not a bond."""
        a = np.minimum(tag1, tag2).astype(np.int64) - 1
        b = np.maximum(tag1, tag2).astype(np.int64) - 1
        keys = a * self._n_particles + b
        pos = np.searchsorted(self._bond_keys, keys)
        pos = np.clip(pos, 0, len(self._bond_keys) - 1)
        return np.where(self._bond_keys[pos] == keys, pos, -1)

    # ------------------------------------------------------------------ breaks
    def _read_breaks(self, step: int) -> Breaks:
        p = self._extract_fix(self.lmp.lmp, b"brk", self._LOCAL, self._ROWS, 0, 0)
        rows = ctypes.cast(p, ctypes.POINTER(ctypes.c_int))[0] if p else 0
        jcfpm = self.plan.bond_law == "jcfpm"
        local = np.empty((0, 8 if jcfpm else 5))
        if rows:
            arr = self.lmp.numpy.extract_fix("brk", self._LOCAL, self._ARRAY, nrow=rows)
            arr = np.array(arr[:rows], copy=True)
            if self.brk_every == 1 and np.any(arr[:, 0] != step):
                # the break log's post_force must run before this callback's
                raise RunFailedError(
                    f"internal: at step {step} the break log holds breaks of step {int(arr[0, 0])} "
                    "(fix order: the break log must be defined before the eild-lmp hook)")
            t1, t2 = arr[:, 1].astype(np.int64), arr[:, 2].astype(np.int64)
            bid = self.bond_ids(t1, t2)
            if jcfpm:  # step id1 id2 contact point, mode fn fs: all from the bond law
                local = np.column_stack([bid, arr[:, 3:9], arr[:, 0]])
            else:  # step id1 id2 x y z (centre of mass): the contact point is computed here
                local = np.column_stack([bid, self._contact_points(t1, t2, arr[:, 3:6]), arr[:, 0]])
        if self.size > 1:
            # most steps break nothing: a buffer reduction is ten times cheaper than a pickled gather
            mine, total = self._count_mine, self._count_all
            mine[0] = len(local)
            self.comm.Allreduce(mine, total)
            if total[0]:
                parts = self.comm.allgather(local)
                local = np.vstack([p for p in parts if len(p)])
        if len(local) == 0:
            return self._no_breaks  # most steps: reporters are not called with it
        bid = local[:, 0].astype(np.int64)
        uniq, first = np.unique(bid, return_index=True)
        rows_ = local[first]
        steps = rows_[:, -1].astype(np.int64)
        if jcfpm:
            return Breaks(step, uniq, rows_[:, 1:4], rows_[:, 4].astype(int), rows_[:, 5], rows_[:, 6], steps)
        return Breaks(step, uniq, rows_[:, 1:4], steps=steps)

    def _contact_points(self, t1, t2, fallback):
        atoms = AtomLookup(self)
        i1, ok1 = atoms.where(t1)
        i2, ok2 = atoms.where(t2)
        r = self.specimen.packing.radii
        x1, x2 = atoms.x[i1], atoms.x[i2]
        d = x2 - x1
        dist = np.linalg.norm(d, axis=1)
        r1, r2 = r[t1 - 1], r[t2 - 1]
        cp = x1 + d * ((dist + r1 - r2) / (2 * dist))[:, None]
        ok = ok1 & ok2
        return np.where(ok[:, None], cp, fallback)

    # ------------------------------------------------------------------ probe
    def _set_watch(self, bond_ids: np.ndarray) -> None:
        probe = self._probe
        if np.array_equal(bond_ids, probe.current):
            return
        _, nall = self.nall()
        mask = self.lmp.numpy.extract_atom("mask", nelem=nall)
        mask &= ~probe.group_bit
        if len(bond_ids):
            b = self.specimen.bonds
            watched_atom = np.zeros(self._n_particles + 1, bool)
            watched_atom[b.id1[bond_ids] + 1] = True
            watched_atom[b.id2[bond_ids] + 1] = True
            tag = self.lmp.numpy.extract_atom("id", nelem=nall)
            mask[watched_atom[tag]] |= probe.group_bit
        probe.current = bond_ids

    def _local(self, cid: bytes, ncols: int) -> np.ndarray:
        """Zero-copy view of a local compute (C API directly: the numpy
        wrapper costs several library calls per access)."""
        lib, h = self.lmp.lib, self.lmp.lmp
        # the lammps module reassigns restype before each of its own calls
        lib.lammps_extract_compute.restype = ctypes.c_void_p
        p = lib.lammps_extract_compute(h, cid, self._LOCAL, self._ROWS)  # invokes the compute
        rows = ctypes.cast(p, ctypes.POINTER(ctypes.c_int))[0] if p else 0
        if rows == 0:
            return np.empty((0, ncols))
        if ncols == 0:
            data = ctypes.cast(lib.lammps_extract_compute(h, cid, self._LOCAL, self._VECTOR),
                               ctypes.POINTER(ctypes.c_double))
            return np.ctypeslib.as_array(data, shape=(rows,))
        data = ctypes.cast(lib.lammps_extract_compute(h, cid, self._LOCAL, self._ARRAY),
                           ctypes.POINTER(ctypes.POINTER(ctypes.c_double)))
        return np.ctypeslib.as_array(data[0], shape=(rows, ncols))

    def _states(self, cid: str, restrict: np.ndarray | None) -> BondStates:
        jcfpm = self.plan.bond_law == "jcfpm"
        arr = self._local(cid.encode(), 4 if jcfpm else 6)
        rows = len(arr)
        if rows == 0:
            return BondStates.empty()
        # one type per bond: type - 1 is the bond id
        types = arr[:, 3] if jcfpm else self._local((cid + "t").encode(), 0)[:rows]
        bid = types.astype(np.int64) - 1
        if restrict is not None:
            # the group also holds bonds between two watched atoms nobody asked for
            want = self._want
            want[restrict] = True
            keep = want[bid]
            want[restrict] = False
            arr, bid = arr[keep], bid[keep]
        if jcfpm:
            return BondStates(bid, arr[:, 1].copy(), arr[:, 2].copy(), arr[:, 0].copy())
        d = arr[:, 0:3]
        f = arr[:, 3:6]
        inv = 1.0 / np.sqrt(np.einsum("ij,ij->i", d, d))
        fdot = np.einsum("ij,ij->i", f, d) * inv
        fn = -fdot  # in tension the force on atom 1 points to atom 2, along -d
        fs2 = np.maximum(np.einsum("ij,ij->i", f, f) - fdot * fdot, 0.0)
        b = self.specimen.bonds
        energy = 0.5 * (fn * fn / b.kn[bid] + fs2 / b.ks[bid])
        return BondStates(bid, fn, np.sqrt(fs2), energy)

    def probe(self, bond_ids: np.ndarray) -> BondStates:
        """Force state at this step of the requested bonds (sorted ids) counted on this rank."""
        self._set_watch(bond_ids)
        if not len(bond_ids):
            return BondStates.empty()
        return self._states("eild_w", bond_ids)

    def probe_all(self) -> BondStates:
        """Force state at this step of every intact bond counted on this rank."""
        return self._states("eild_a", None)

    # ------------------------------------------------------------------ run
    def _callback(self, caller, step, nlocal, tag_ptr, x_ptr, f_ptr):
        if step == self._last_step or self._error is not None:
            return  # fix setup() calls post_force again at the start of each run command
        self._last_step = step
        t0 = time.perf_counter()
        try:
            self._dispatch(int(step))
        except BaseException as err:  # a ctypes callback cannot raise: stop the run instead
            import traceback

            self._error = err
            self.error_traceback = traceback.format_exc()
            self.request_abort(f"{type(err).__name__} in a reporter at step {step}: {err}")
        self.wall_hooks += time.perf_counter() - t0

    def _dispatch(self, step: int) -> None:
        # the callback interval equals the breakage-buffer interval, so no break is missed
        breaks = self._read_breaks(step)
        if len(breaks):
            for r in self._takes_breaks:
                r.on_breaks(self, step, breaks)
        due = [r for r in self.reporters if not getattr(r, "every", None) or step % r.every == 0]
        if self._probe is not None:
            asks = [a for a in (r.watch(self, step) for r in due if hasattr(r, "watch")) if len(a)]
            if asks:
                # a probe runs anyway: add what reporters take when it is free
                asks += [r.watch_optional(self, step) for r in due if hasattr(r, "watch_optional")]
                asks = [a for a in asks if len(a)]
                watched = asks[0] if len(asks) == 1 else np.unique(np.concatenate(asks))
                states = self.probe(watched)
                for r in due:
                    if hasattr(r, "on_states"):
                        r.on_states(self, step, states)
        for r in due:
            if hasattr(r, "on_step"):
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
        import re

        if re.search(r"atoms? [\d ]*missing|Lost atoms|Out of range atoms|Non-numeric", text):
            p = self.plan
            first = text.strip().splitlines()[0].replace("ERROR on proc 0: ", "").replace("ERROR: ", "")
            msg = (f"unstable: {first} (particles moved farther in one step than the ghost cutoff); "
                   f"dt = {p.dt:.4g} s, critical step {p.dt_critical:.4g} s (dt/dt_crit = {p.dt / p.dt_critical:.3g}); "
                   "reduce [solver] dt_s or timestep_fraction")
        return RunFailedError(msg)

    def _run_to(self, target: int) -> None:
        try:
            self.lmp.command(f"run {target} upto")
        except Exception as err:
            raise self._lammps_failure(err) from err
        if self._error is not None:
            raise RunFailedError(f"{self.abort_reason}\n{self.error_traceback}") from self._error

    def checkpoint(self, directory: Path) -> None:
        """Write a restart file and every reporter's state (collective).

        ``restart.STEP.lmp`` and ``state.STEP.pkl`` are complete before
        ``latest.json`` names them; the two previous pairs are removed.
        """
        import json
        import pickle

        from eild_lmp._io import atomic_write

        step = self.current_step()
        states = {type(r).__name__: r.checkpoint(self) for r in self.reporters if hasattr(r, "checkpoint")}
        restart = directory / f"restart.{step}.lmp"
        tmp = directory / f".restart.{step}.part"
        if self.rank == 0:
            directory.mkdir(parents=True, exist_ok=True)
        self.comm.Barrier()
        self.lmp.command(f"write_restart {tmp}")
        if self.rank == 0:
            os.replace(tmp, restart)
            atomic_write(directory / f"state.{step}.pkl", lambda t: Path(t).write_bytes(pickle.dumps(
                {"step": step, "states": states, "n_ranks": self.size})))
            old = json.loads((directory / "latest.json").read_text()) if (directory / "latest.json").is_file() else None
            if old:
                old.pop("previous", None)
            atomic_write(directory / "latest.json", lambda t: Path(t).write_text(json.dumps(
                {"step": step, "restart": restart.name, "state": f"state.{step}.pkl", "previous": old})))
            # keep the newest two checkpoints
            for f in directory.glob("state.*.pkl"):
                if int(f.name.split(".")[1]) not in (step, old["step"] if old else step):
                    f.unlink(missing_ok=True)
                    (directory / f"restart.{f.name.split('.')[1]}.lmp").unlink(missing_ok=True)
        self.comm.Barrier()

    def restore(self, states: dict) -> None:
        """Give each reporter its checkpointed state (after :meth:`attach`)."""
        for r in self.reporters:
            if hasattr(r, "restore") and type(r).__name__ in states:
                r.restore(self, states[type(r).__name__])

    def run(self, checkpoint_every: int | None = None, checkpoint_dir: Path | None = None) -> dict:
        """Load until the stop rule, then the post steps.

        Parameters
        ----------
        checkpoint_every
            Write a checkpoint every this many steps (None: never).
        checkpoint_dir
            Where checkpoints go.

        Returns
        -------
        dict
            ``stopped_by`` ('stop_rule', 'max_deflection', 'abort'), step counts, wall times
            (``wall_reporters_s``: the part spent in the reporters' hook on this rank,
            ``wall_reporters_min_s``: the least over ranks, i.e. without waits in collectives).
        """
        import gc

        self._install()
        for r in self.reporters:
            if hasattr(r, "start"):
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
            self.checkpoint(checkpoint_dir)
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
            if hasattr(r, "finish"):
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

    def close(self) -> None:
        import gc

        gc.unfreeze()  # what run() froze may be garbage now (a study runs several cases in one process)
        try:
            self.lmp.close()
        except Exception:  # pragma: no cover - best effort at shutdown
            pass
