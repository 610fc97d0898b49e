"""AE events computed during the run: the algorithm fed live, nothing stored per step.

The recorder (:mod:`eild_lmp.ae.live.recorder`) keeps the strain energy of every
bond near a break at every step of its window, so the analyzer can later be
run with any lambda: its size grows with (breaks x neighbours x window). On a
paper-size beam with diffuse damage (Weibull shape 2: thousands of breaks,
windows overlapping over most of the beam) that is tens of GB. This reporter
instead runs :class:`~eild_lmp.ae.events.EventDetector` inside the run, with
one lambda and clustering choice, in the natural order of
:class:`~eild_lmp.ae.tables.TableView` (at each step all breaks in bond order,
then every open event; a bond that breaks keeps its energy of the step before),
so it writes the same events the analyzer would find in a recording of the
same run. It asks the engine, at each step, only for the energies of the bonds
in open events' neighbour lists and of the new breaks' candidates.

With bond_style jcfpm the runner uses
:class:`~eild_lmp.ae.live.online_plugin.PluginOnlineAE` instead, which takes the
same decisions with :class:`~eild_lmp.ae.live.neighbourhoods.BreakNeighbourhoods` but leaves the per-step
energy sums to the plugin; this all-Python reporter serves bpm/rotational.

Files written into ``RUN_DIR/ae/``: ``online_events.csv`` (the events, as
:func:`~eild_lmp.ae.replay.events_frame`) and ``recording.json`` (``mode =
"online"``, lambda, clustering, counts).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from eild_lmp.ae.events import EventDetector, View
from eild_lmp.ae.live.neighbourhoods import BreakNeighbourhoods
from eild_lmp.lammps.engine import Engine
from eild_lmp.lammps.reporter import Breaks, Reporter
from eild_lmp.laws import BondStates


class LiveView(View):
    """What the detector sees at the current step of a running simulation."""

    def __init__(self, owner):
        self.o = owner

    def schedule(self, step, breaks, open_events):
        return [("break", b) for b in breaks] + [("evaluate_open", None)]

    def radius_sum(self, bond):
        return float(self.o.radius_sum[bond])

    def candidates(self, step, bond, radius):
        j, cp = self.o.cand[bond]
        d = np.linalg.norm(cp - self.o.point[bond], axis=1)
        sel = np.flatnonzero((d < radius) & (d != 0))
        sel = sel[np.argsort(d[sel], kind="stable")]
        j = j[sel]
        return j, self.o.bstep[j] <= step

    def energies(self, step, bonds, at):
        o = self.o
        e = o.e_now[bonds]
        gone = o.bstep[bonds] <= step
        if gone.any():
            e = e.copy()
            e[gone] = o.frozen[bonds[gone]]
        return e

    def contact_points(self, step, bonds, at):
        return np.array([self.o.point[int(b)] for b in bonds])


class OnlineDetector(Reporter):
    """What both online reporters share: the settings, the break neighbourhoods, the
    detector's decisions state and the output. Parameters as :class:`OnlineAE`."""

    every = 1

    def __init__(self, specimen, lam: float, cluster: bool, vp: float, dt: float, log_base: str = "ln",
                 directory: Path | None = None):
        self.lam, self.cluster, self.vp, self.dt, self.log_base = float(lam), bool(cluster), float(vp), float(dt), log_base
        self.near = BreakNeighbourhoods(specimen, lam)
        self.radius_sum = self.near.radius_sum
        self.directory = Path(directory) if directory is not None else None
        self.det = EventDetector(lam, vp, dt, cluster, log_base, forget_closed=True)
        self.bstep = np.full(len(specimen.bonds), np.iinfo(np.int64).max // 4, np.int64)
        self.point: dict[int, np.ndarray] = {}
        self.cand: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.pending: list[int] = []

    @property
    def margin_max(self) -> float:
        return self.near.margin_max

    def _take_breaks(self, eng: Engine, step: int, breaks: Breaks) -> list[int]:
        """Record the step's breaks and their candidates for the detector; the bonds, in order."""
        bonds = []
        for bond, p, cand, cp in self.near.at_breaks(eng, breaks):
            self.bstep[bond] = step
            self.point[bond] = p
            self.cand[bond] = (cand, cp)
            self.pending.append(bond)
            bonds.append(bond)
        return bonds

    def _write(self, eng: Engine, counts: dict) -> dict:
        """Write ``online_events.csv`` and ``recording.json`` (rank 0) with the reporter's ``counts``."""
        from eild_lmp._io import write_csv, write_json
        from eild_lmp.ae.replay import events_frame

        cat = self.det.catalogue()
        info = {
            "mode": "online",
            "lambda": self.lam,
            "lambda_max": self.lam,
            "clustered": self.cluster,
            "magnitude_log": self.log_base,
            "vp_m_s": self.vp,
            "dt_s": self.dt,
            "n_events_started": int(cat.started),
            "n_events_written": int(len(cat.written())),
            "candidate_margin_max_m": self.near.margin_max,
            **counts,
        }
        if eng.rank == 0 and self.directory is not None:
            self.directory.mkdir(parents=True, exist_ok=True)
            write_csv(self.directory / "online_events.csv", events_frame(cat, self.dt))
            write_json(self.directory / "recording.json", info)
        return info


class OnlineAE(OnlineDetector):
    """Reporter: clustered AE events detected while the run goes.

    Parameters
    ----------
    specimen
        The bonded specimen.
    lam
        Spatial window factor lambda.
    cluster
        Cluster breaks into events.
    vp
        P-wave speed [m/s].
    dt
        Time step [s].
    log_base
        Magnitude logarithm (``"ln"`` as Yade, or ``"log10"``).
    directory
        ``RUN_DIR/ae``.
    """

    def __init__(self, specimen, lam: float, cluster: bool, vp: float, dt: float, log_base: str = "ln",
                 directory: Path | None = None):
        super().__init__(specimen, lam, cluster, vp, dt, log_base, directory)
        n = len(specimen.bonds)
        self.view = LiveView(self)
        self.e_now = np.zeros(n)
        self.e_last = np.full(n, np.nan)  # energy at the last probed step (frozen at a break)
        self.frozen = np.full(n, np.nan)
        self.probed_steps = 0
        self.max_watched = 0
        self._watched = np.empty(0, np.int64)
        self._reset_counts()
        self._dirty = False

    # ------------------------------------------------------------------ hooks
    def on_breaks(self, eng: Engine, step: int, breaks: Breaks) -> None:
        for bond in self._take_breaks(eng, step, breaks):
            self.frozen[bond] = self.e_last[bond]
        self._dirty = True

    def _reset_counts(self) -> None:
        # how many open events hold each bond in their neighbour list, kept up to date from
        # what each event added since the last look: uniting every list again at each step
        # with breaks cost 3 % of a paper-size run
        self._count = np.zeros(len(self.radius_sum), np.int32)
        self._counted: dict[int, list[np.ndarray]] = {}  # event number -> the members counted
        self._n_counted: dict[int, int] = {}

    def _update_counts(self) -> None:
        open_now = {e.number: e for e in self.det.open_events}
        for number in [k for k in self._counted if k not in open_now]:  # closed since the last look
            for chunk in self._counted.pop(number):
                self._count[chunk] -= 1
            del self._n_counted[number]
        for number, e in open_now.items():
            done = self._n_counted.get(number, 0)
            if len(e.nearby) > done:  # the list only grows, without repeats
                new = np.asarray(e.nearby[done:], np.int64)
                self._count[new] += 1
                self._counted.setdefault(number, []).append(new)
                self._n_counted[number] = len(e.nearby)

    def watch(self, eng: Engine, step: int) -> np.ndarray:
        if self._dirty:
            self._update_counts()
            mask = self._count > 0
            for b in self.pending:  # this step's breaks: their candidates, for the events they start or join
                mask[self.cand[b][0]] = True
            w = np.flatnonzero(mask)
            self._watched = w[self.bstep[w] > step]  # a broken bond is read from `frozen`
            self._dirty = False
            self.max_watched = max(self.max_watched, len(self._watched))
        return self._watched

    def on_states(self, eng: Engine, step: int, states: BondStates) -> None:
        bid, e = states.bond_id, states.energy
        bid, e = eng.gather(bid.astype(np.int64), e.astype(np.float64))
        self.e_now[bid] = e
        self.e_last[bid] = e
        self.probed_steps += 1

    def on_step(self, eng: Engine, step: int) -> None:
        if not (self.pending or self.det.open_events):
            return
        n_open, had_breaks = len(self.det.open_events), bool(self.pending)
        self.det.process(self.view, step, self.pending)
        for b in self.pending:
            del self.cand[b]  # a break's candidates are read only at its own step
        self.pending = []
        # new events and joins grow the neighbour lists, closed events shrink them
        if had_breaks or len(self.det.open_events) != n_open:
            self._dirty = True

    # ------------------------------------------------------------------ state
    def checkpoint(self, eng: Engine):
        if eng.rank != 0:
            return None
        return {"det": self.det, "bstep": self.bstep, "e_now": self.e_now, "e_last": self.e_last,
                "frozen": self.frozen, "point": self.point, "margin_max": self.near.margin_max,
                "probed_steps": self.probed_steps, "max_watched": self.max_watched}

    def restore(self, eng: Engine, state) -> None:
        state = dict(state)
        self.near.margin_max = state.pop("margin_max")
        for k, v in state.items():
            setattr(self, k, v)
        self.view = LiveView(self)
        self._reset_counts()  # derived from the open events: rebuilt at the next look
        self._dirty = True

    # ------------------------------------------------------------------ output
    def write(self, eng: Engine) -> dict:
        """Write ``online_events.csv`` and ``recording.json`` (rank 0)."""
        return self._write(eng, {"probed_steps": int(self.probed_steps), "max_watched_bonds": int(self.max_watched)})
