"""Reporters: small objects that say what they need from the engine and when.

Each reporter has an ``every`` (steps between calls) and any of the hooks
``start``, ``on_breaks``, ``watch``, ``on_states``, ``on_step``, ``finish``
(see :mod:`eild_lmp.engine`). Reporters own their results; the runner reads
them after the run.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .engine import BondStates, Breaks, Engine


class BreakLog:
    """Collects every break: step, bond and contact point (identical on all ranks)."""

    every = 1

    def __init__(self):
        self.steps: list[np.ndarray] = []
        self.bonds: list[np.ndarray] = []
        self.points: list[np.ndarray] = []
        self.count = 0

    def on_breaks(self, eng: Engine, step: int, breaks: Breaks) -> None:
        self.steps.append(np.full(len(breaks), step, np.int64))
        self.bonds.append(breaks.bond_id)
        self.points.append(breaks.contact_point)
        self.count += len(breaks)

    def arrays(self):
        if not self.bonds:
            return np.empty(0, np.int64), np.empty(0, np.int64), np.empty((0, 3))
        return np.concatenate(self.steps), np.concatenate(self.bonds), np.vstack(self.points)


class BpmModeClassifier:
    """Tensile or shear, by the dominant term of bpm/rotational's combined criterion.

    bpm/rotational breaks a bond when ``Fr/Fcr + |Fs|/Fcs >= 1`` and does not
    say which term dominated. This reporter samples all bond forces every
    ``sample_every`` steps; bonds whose criterion is at least ``risk`` are then
    probed every ``probe_every`` steps (and at every step where a probe runs
    anyway), so each break is classified from a force state at most
    ``probe_every`` steps old; ``breaks.csv`` records its step (``state_step``).

    Parameters
    ----------
    fn_max, fs_max
        Per-bond strengths Fcr, Fcs [N].
    sample_every
        Full-sample interval [steps].
    probe_every
        Interval at which the at-risk bonds are probed [steps]; they are also
        probed whenever another reporter's probe runs.
    risk
        Criterion value above which a bond is at risk.
    """

    every = 1

    def __init__(
        self,
        fn_max: np.ndarray,
        fs_max: np.ndarray,
        sample_every: int = 100,
        probe_every: int = 10,
        risk: float = 0.5,
    ):
        n = len(fn_max)
        self.fn_max, self.fs_max = fn_max, fs_max
        self.sample_every = sample_every
        self.probe_every = probe_every
        self.risk = risk
        self.last_fn = np.full(n, np.nan)
        self.last_fs = np.full(n, np.nan)
        self.last_step = np.full(n, -1, np.int64)
        self.at_risk = np.empty(0, np.int64)
        self.records: list[tuple[int, int, float, float, int]] = []  # bond, step, fn, fs, state step

    def _remember(self, states: BondStates, step: int) -> None:
        self.last_fn[states.bond_id] = states.fn
        self.last_fs[states.bond_id] = states.fs
        self.last_step[states.bond_id] = step

    def on_breaks(self, eng: Engine, step: int, breaks: Breaks) -> None:
        for b in breaks.bond_id:
            if self.last_step[b] >= 0:
                self.records.append((int(b), step, float(self.last_fn[b]), float(self.last_fs[b]), int(self.last_step[b])))

    def watch(self, eng: Engine, step: int) -> np.ndarray:
        if step % self.sample_every == 0:
            states = eng.probe_all()
            self._remember(states, step)
            crit = states.fn / self.fn_max[states.bond_id] + states.fs / self.fs_max[states.bond_id]
            self.at_risk = np.sort(states.bond_id[crit >= self.risk])
        return self.at_risk if step % self.probe_every == 0 else np.empty(0, np.int64)

    def watch_optional(self, eng: Engine, step: int) -> np.ndarray:
        return self.at_risk

    def on_states(self, eng: Engine, step: int, states: BondStates) -> None:
        # every probed bond's state is worth keeping, asked for by us or not
        if len(states):
            self._remember(states, step)

    def gathered(self, eng: Engine):
        """All ranks' records on rank 0 (None elsewhere), best state per break."""
        parts = eng.comm.gather(self.records, root=0)
        if eng.rank != 0:
            return None
        best: dict[int, tuple] = {}
        for rec in (r for p in parts for r in p):
            b, step, fn, fs, sstep = rec
            if b not in best or sstep > best[b][4]:
                best[b] = rec
        return best


class Progress:
    """A tqdm bar on rank 0: steps, deflection, load, broken bonds, ETA."""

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
            from tqdm import tqdm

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

    def finish(self, eng: Engine) -> None:
        if self._bar is not None:
            self._bar.update(max(0, min(self.total, eng.current_step()) - self._done))
            self._bar.close()


class StabilityGuard:
    """Stops a run that goes unstable: non-finite positions or runaway speeds.

    Parameters
    ----------
    every
        Check interval [steps].
    speed_limit
        Largest physically plausible particle speed [m/s].
    dt, dt_critical
        For the message.
    """

    def __init__(self, every: int, speed_limit: float, dt: float, dt_critical: float):
        self.every = every
        self.speed_limit = speed_limit
        self.dt = dt
        self.dt_critical = dt_critical
        self.failure: str | None = None

    def on_step(self, eng: Engine, step: int) -> None:
        nlocal, _ = eng.nall()
        v = eng.lmp.numpy.extract_atom("v", nelem=nlocal, dim=3)
        x = eng.lmp.numpy.extract_atom("x", nelem=nlocal, dim=3)
        finite = bool(np.all(np.isfinite(x)) and np.all(np.isfinite(v)))
        vmax = float(np.sqrt(np.max(np.einsum("ij,ij->i", v, v)))) if nlocal and finite else 0.0
        if eng.size > 1:
            from .lammps_runtime import mpi

            finite = eng.comm.allreduce(finite, op=mpi().LAND)
            vmax = eng.comm.allreduce(vmax, op=mpi().MAX)
        if not finite:
            self.failure = "non-finite positions or velocities"
        elif vmax > self.speed_limit or math.isnan(vmax):
            self.failure = f"a particle reached {vmax:.3g} m/s (limit {self.speed_limit:.3g} m/s)"
        if self.failure:
            self.failure = (
                f"unstable at step {step}: {self.failure}; dt = {self.dt:.4g} s, critical step "
                f"{self.dt_critical:.4g} s (dt/dt_crit = {self.dt / self.dt_critical:.3g})"
            )
            eng.request_abort(self.failure)
