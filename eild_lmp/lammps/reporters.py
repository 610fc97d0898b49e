"""The run's reporters: break log, break states, stop rule, stability guard, progress, elastic zone.

Each is a :class:`~eild_lmp.lammps.reporter.Reporter` (see there for the hooks);
the AE reporters live in :mod:`eild_lmp.ae.live`. Reporters own their results;
the runner reads them after the run.
"""

from __future__ import annotations

import collections
import math
import time

import numpy as np

from eild_lmp._arrays import sorted_lookup
from eild_lmp.lammps.engine import Engine
from eild_lmp.lammps.reporter import Breaks, BreakState, Reporter
from eild_lmp.model.bpm_force import elastic_state


class BreakLog(Reporter):
    """Collects every break: step, bond and contact point (identical on all ranks)."""

    def __init__(self):
        self.steps: list[np.ndarray] = []
        self.bonds: list[np.ndarray] = []
        self.points: list[np.ndarray] = []
        self.states: list[np.ndarray] = []  # mode, fn, fs when the bond law reports them
        self.count = 0

    def on_breaks(self, eng: Engine, step: int, breaks: Breaks) -> None:
        self.steps.append(np.asarray(breaks.steps, np.int64))
        self.bonds.append(breaks.bond_id)
        self.points.append(breaks.contact_point)
        if breaks.mode is not None:
            self.states.append(np.column_stack([breaks.mode, breaks.fn, breaks.fs]))
        self.count += len(breaks)

    def checkpoint(self, eng: Engine):
        return {"steps": self.steps, "bonds": self.bonds, "points": self.points, "states": self.states,
                "count": self.count}

    def restore(self, eng: Engine, state) -> None:
        self.steps, self.bonds, self.points = state["steps"], state["bonds"], state["points"]
        self.states, self.count = state["states"], state["count"]

    def law_states(self) -> dict[int, BreakState] | None:
        """The force state and mode of each break as the bond law reported them, or None."""
        if not self.states:
            return None
        steps, bonds, _ = self.arrays()
        st = np.vstack(self.states)
        return {int(b): BreakState(float(r[1]), float(r[2]), int(s), int(r[0])) for b, s, r in zip(bonds, steps, st)}

    def arrays(self):
        if not self.bonds:
            return np.empty(0, np.int64), np.empty(0, np.int64), np.empty((0, 3))
        return np.concatenate(self.steps), np.concatenate(self.bonds), np.vstack(self.points)


class BpmBreakState(Reporter):
    """The force state that broke each bpm/rotational bond, and its mode.

    bpm/rotational breaks a bond when ``Fr/Fcr + |Fs|/Fcs >= 1`` and does not
    say which term dominated. At the step of a break the positions and
    orientations are still those the break was computed from, so the
    reporter evaluates the bond's elastic force for that state
    (:func:`eild_lmp.model.bpm_force.elastic_state`): the mode is the dominant
    term, exactly, and ``fn_N``/``fs_N`` in ``breaks.csv`` are the force that
    broke the bond. Nothing is computed in steps without breaks.

    Parameters
    ----------
    specimen
        Bond table (Kr = kn, Ks = ks) and initial positions (reference vectors).
    """

    every = 1

    def __init__(self, specimen):
        b = specimen.bonds
        x0 = specimen.packing.positions
        self.id1, self.id2, self.kn, self.ks = b.id1, b.id2, b.kn, b.ks
        # LAMMPS stores the reference vector x_low_tag - x_high_tag; id1 < id2
        self.r0 = x0[b.id1] - x0[b.id2]
        self.records: list[tuple[int, float, float, int]] = []  # bond, fn, fs, state step

    def on_breaks(self, eng: Engine, step: int, breaks: Breaks) -> None:
        atoms = eng.atom_lookup()
        q = eng.orientations()
        b = breaks.bond_id
        i1, ok1 = atoms.where(self.id1[b] + 1)
        i2, ok2 = atoms.where(self.id2[b] + 1)
        here = ok1 & ok2
        if not np.any(here):
            return
        b, i1, i2 = b[here], i1[here], i2[here]
        x = atoms.x
        fr, fs = elastic_state(x[i1], x[i2], q[i1], q[i2], self.r0[b], self.kn[b], self.ks[b])
        self.records += [(int(k), float(a), float(c), step) for k, a, c in zip(b, fr, fs)]

    def gathered(self, eng: Engine) -> dict[int, BreakState] | None:
        """All ranks' states on rank 0 (None elsewhere), one per broken bond."""
        parts = eng.comm.gather(self.records, root=0)
        if eng.rank != 0:
            return None
        return {rec[0]: BreakState(rec[1], rec[2], rec[3]) for p in parts for rec in p}

    def checkpoint(self, eng: Engine):
        parts = eng.comm.gather(self.records, root=0)
        return [r for p in parts for r in p] if eng.rank == 0 else None

    def restore(self, eng: Engine, state) -> None:
        self.records = list(state) if eng.rank == 0 else []


class Progress(Reporter):
    """A tqdm bar on rank 0: steps, deflection, load, broken bonds, ETA.

    Its total is the step of maximum deflection (the stop rule cannot be foreseen); at the end
    it is re-totalled on the last step, so a finished run's bar reads 100 %.
    """

    def __init__(self, every: int, total: int, enabled: bool = True, min_interval: float = 0.5):
        self.every = every
        self.total = total
        self.enabled = enabled
        self.min_interval = min_interval
        self._bar = None
        self._t = 0.0
        self._done = 0
        self.peak = 0.0

    def start(self, eng: Engine) -> None:
        if self.enabled and eng.rank == 0:
            from tqdm.auto import tqdm  # a widget in a notebook, text in a terminal

            self._bar = tqdm(total=self.total, unit="step", dynamic_ncols=True, smoothing=0.05)

    def on_step(self, eng: Engine, step: int) -> None:
        # variables that read computes are collective: every rank evaluates them
        load = eng.variable("load")
        broken = eng.variable("broken")
        self.peak = max(self.peak, load)
        if self._bar is None:
            return
        now = time.perf_counter()
        if now - self._t < self.min_interval:
            return
        self._t = now
        self._bar.update(step - self._done)
        self._done = step
        self._bar.set_postfix_str(
            f"defl {eng.variable('defl') * 1e3:.4f} mm  load {load:.1f} N (peak {self.peak:.1f})  broken {broken:.0f}"
        )

    def checkpoint(self, eng: Engine):
        return {"peak": self.peak}

    def restore(self, eng: Engine, state) -> None:
        self.peak = state["peak"]
        self._done = eng.current_step()
        if self._bar is not None:
            self._bar.update(self._done)

    def finish(self, eng: Engine) -> None:
        if self._bar is not None:
            # the total was the step of maximum deflection; a run the stop rule (or the guard) ended
            # earlier is done too: re-total on the last step so the bar ends at 100 %
            last = eng.current_step()
            self._bar.total = max(last, 1)
            self._bar.update(max(0, last - self._done))
            self._bar.close()


class StopRule(Reporter):
    """The deck's stop rule, evaluated here so that its state survives a checkpoint.

    It is setup.lmp's rule step for step (``fix ave/time ... ave window``
    arithmetic included: a running total to which each sample is added and
    from which the oldest is taken): the load averaged over ``smooth_records``
    records, counted once the window is full of the loading's records (``plan.stop_armed_step``); its peak; the broken count when
    the peak was last set; a record is "below" when the average is under
    ``stop_fraction`` of the peak with ``min_breaks`` breaks since it; the run
    stops when the last ``persist_records`` records are all below. A test with a
    ``stop_travel_factor`` (:mod:`eild_lmp.loadings`) also counts a record as below
    once the displacement exceeds that many times the displacement at the peak.
    The runner switches setup.lmp's own ``fix halt`` condition to this one.
    """

    def __init__(self, plan):
        self.every = plan.record_every
        self.n = plan.smooth_records
        self.frac, self.persist, self.min_breaks = plan.stop_fraction, plan.persist_records, plan.min_breaks
        self.window: list[float] = [0.0] * self.n
        self.iwin, self.full, self.total = 0, False, 0.0
        self.pwin: list[float] = [0.0] * self.persist
        self.ipw, self.pfull, self.ptotal = 0, False, 0.0
        self.peak, self.broken_at_peak = 0.0, 0.0
        self.stopped_at: int | None = None
        self.travel = plan.loading.stop_travel_factor
        self.defl_at_peak = 0.0
        self.armed_step = plan.stop_armed_step

    @staticmethod
    def _window(buf, i, full, total, x):
        total += x
        if full:
            total -= buf[i]
        buf[i] = x
        i += 1
        if i == len(buf):
            i, full = 0, True
        return i, full, total, total / (len(buf) if full else i)

    def on_step(self, eng: Engine, step: int) -> None:
        load, broken = eng.variable("load"), eng.variable("broken")  # collective
        self.iwin, self.full, self.total, smooth = self._window(self.window, self.iwin, self.full, self.total, load)
        gated = step >= self.armed_step
        self.peak = max(self.peak, smooth if gated else 0.0)
        defl = eng.variable("defl") if self.travel else 0.0  # collective
        if gated and smooth >= self.peak:
            self.broken_at_peak = max(self.broken_at_peak, broken)
            self.defl_at_peak = max(self.defl_at_peak, defl)
        below = float(self.peak > 0 and (
            (smooth < self.frac * self.peak and broken - self.broken_at_peak >= self.min_breaks)
            or (bool(self.travel) and self.defl_at_peak > 0 and defl > self.travel * self.defl_at_peak)))
        self.ipw, self.pfull, self.ptotal, share = self._window(self.pwin, self.ipw, self.pfull, self.ptotal, below)
        if share > 0.999 and self.stopped_at is None:
            self.stopped_at = step
            eng.request_stop("stop_rule")

    def checkpoint(self, eng: Engine):
        keys = ("window", "iwin", "full", "total", "pwin", "ipw", "pfull", "ptotal", "peak", "broken_at_peak",
                "stopped_at") + (("defl_at_peak",) if self.travel else ())
        return {k: getattr(self, k) for k in keys}

    def restore(self, eng: Engine, state) -> None:
        for k, v in state.items():
            setattr(self, k, v)


class StabilityGuard(Reporter):
    """Stops a run that goes unstable: non-finite positions or runaway speeds.

    Parameters
    ----------
    every
        Check interval [steps].
    speed_limit
        Largest physically plausible particle speed [m/s].
    dt, dt_critical
        Time step and its critical estimate [s].
    n_bonds
        Bonds in the specimen.
    burst_steps
        Above the critical step, more than ``burst_fraction`` of all bonds
        breaking within this many steps is an instability: a time step twice
        the critical one breaks the whole specimen in a few hundred steps
        without any particle getting fast (measured on the medium beam).
    """

    burst_fraction = 0.25

    def __init__(self, every: int, speed_limit: float, dt: float, dt_critical: float,
                 n_bonds: int = 0, burst_steps: int = 0):
        self.every = every
        self.speed_limit = speed_limit
        self.dt = dt
        self.dt_critical = dt_critical
        self.n_bonds = n_bonds
        self.burst_steps = burst_steps
        self._history: collections.deque[tuple[int, float]] = collections.deque()
        self.failure: str | None = None

    def _burst(self, eng: Engine, step: int) -> str | None:
        if self.dt <= self.dt_critical or not self.n_bonds or not self.burst_steps:
            return None
        broken = eng.variable("broken")  # collective
        self._history.append((step, broken))
        # the baseline is the last sample at or before the window's start
        while len(self._history) > 1 and self._history[1][0] <= step - self.burst_steps:
            self._history.popleft()
        rise = broken - self._history[0][1]
        if rise > self.burst_fraction * self.n_bonds:
            return (f"{100 * rise / self.n_bonds:.0f} % of the bonds broke in the last "
                    f"{step - self._history[0][0]} steps with a time step above the critical one")
        return None

    def on_step(self, eng: Engine, step: int) -> None:
        _, x = eng.tags_and_positions(ghosts=False)
        v = eng.velocities()
        finite = bool(np.all(np.isfinite(x)) and np.all(np.isfinite(v)))
        vmax = float(np.sqrt(np.max(np.einsum("ij,ij->i", v, v)))) if len(v) and finite else 0.0
        # both over the ranks in one reduction: any rank's non-finite value, the largest speed
        not_finite, vmax = eng.reduce_max_array(np.array([0.0 if finite else 1.0, vmax]))
        finite = not_finite == 0.0
        burst = self._burst(eng, step)
        if not finite:
            self.failure = "non-finite positions or velocities"
        elif vmax > self.speed_limit or math.isnan(vmax):
            self.failure = f"a particle reached {vmax:.3g} m/s (limit {self.speed_limit:.3g} m/s)"
        elif burst:
            self.failure = burst
        if self.failure:
            self.failure = f"unstable at step {step}: {self.failure}; {eng.plan.time_step_note()}"
            eng.request_abort(self.failure)


class ElasticZoneMonitor(Reporter):
    """Would-be breaks of the bonds kept elastic near the loaders (``loader_contact = "elastic_zone"``).

    Those bonds carry strengths no force reaches in the deck; this reporter
    probes them every ``every`` steps and records, once per bond, the first
    probe at which their true strengths would have been exceeded: tension when
    ``Fn > Fn_max``, shear when ``|Fs| > Fs_max - Fn tan(phi)`` (Fn tension
    positive, as JCFpm's Mohr-Coulomb). Nothing of it reaches the break log,
    the load counts or the AE analysis.

    Parameters
    ----------
    bond_ids
        Sorted ids of the elastic-zone bonds.
    fn_max, fs_max
        True strengths of every bond [N] (indexed by bond id).
    tan_phi
        Friction coefficient of the bonds.
    every
        Probe interval [steps].
    """

    def __init__(self, bond_ids: np.ndarray, fn_max: np.ndarray, fs_max: np.ndarray, tan_phi: float, every: int):
        self.bond_ids = np.asarray(bond_ids, np.int64)
        self.fn_max, self.fs_max, self.tan_phi = fn_max, fs_max, float(tan_phi)
        self.every = every
        self.records: dict[int, tuple[int, int, float, float]] = {}  # bond: step, mode (1, 2), fn, fs
        self._open = np.ones(len(self.bond_ids), bool)

    def watch(self, eng: Engine, step: int) -> np.ndarray:
        return self.bond_ids[self._open] if self._open.any() else self.bond_ids[:0]

    def on_states(self, eng: Engine, step: int, states) -> None:
        pos, mine = sorted_lookup(self.bond_ids, states.bond_id)
        if not mine.any():
            return
        b, fn, fs, pos = states.bond_id[mine], states.fn[mine], states.fs[mine], pos[mine]
        tensile = fn > self.fn_max[b]
        shear = fs > self.fs_max[b] - fn * self.tan_phi
        for k in np.flatnonzero((tensile | shear) & self._open[pos]):
            self.records[int(b[k])] = (step, 1 if tensile[k] else 2, float(fn[k]), float(fs[k]))
            self._open[pos[k]] = False

    def gathered(self, eng: Engine) -> dict | None:
        """All ranks' records on rank 0 (None elsewhere); the earliest per bond."""
        parts = eng.comm.gather(self.records, root=0)
        if eng.rank != 0:
            return None
        out: dict[int, tuple] = {}
        for part in parts:
            for bond, rec in part.items():
                if bond not in out or rec[0] < out[bond][0]:
                    out[bond] = rec
        return dict(sorted(out.items()))

    def checkpoint(self, eng: Engine):
        return self.gathered(eng)

    def restore(self, eng: Engine, state) -> None:
        # rank 0 keeps every record; every rank stops watching the bonds that already exceeded
        self.records = dict(state) if eng.rank == 0 else {}
        self._open = ~np.isin(self.bond_ids, np.fromiter(state, np.int64, len(state)))


def break_state_reporter(law, specimen):
    """The reporter that evaluates the mode and force of each break for a law whose break buffer does
    not hold them (``law.reports_break_state`` false), or None.

    Raises
    ------
    ValueError
        The law reports no break state and no reporter here evaluates it.
    """
    if law.reports_break_state:
        return None
    reporters = {"bpm_rotational": BpmBreakState}
    if law.name not in reporters:
        raise ValueError(f"bond law {law.name!r} reports no break state and no reporter evaluates it")
    return reporters[law.name](specimen)
