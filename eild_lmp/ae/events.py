"""Clustered acoustic-emission events from bond breaks (the algorithm, pure Python).

This is Yade 2023.02a's JCFpm "moments" algorithm (Caulk's implementation of
Hazzard and Damjanac), written so that *when* each quantity is read is a
choice of a :class:`View`, not an accident of a loop:

* A break of bond b at step n looks at the bonds whose contact point lies
  within ``lambda (R1 + R2)`` of b's (distance > 0). If clustering is on and
  one of them (in the view's iteration order) is the original bond of an open
  event, or a clustered bond of one, b joins that event: the event's
  neighbour list grows by b's new unique neighbours, its reference energy by
  their current strain energy, its window restarts (elapsed = 1) and b joins
  its cluster. Otherwise b starts a new event (window
  ``TW = floor(lambda (R1+R2) / (vp dt))`` steps) whose neighbours are b's
  intact neighbours.
* At every later evaluation of an open event: ``S = sum of the strain
  energies of its neighbours`` (summed in list order); the first time the
  reference ``E0 = S``; ``dE = S - E0``; ``dE_max = max(dE_max, dE)`` (it
  starts at 0); elapsed += 1; when ``elapsed >= TW`` the event closes and, if
  ``dE_max != 0``, it is written with magnitude ``(2/3) ln(dE_max) - 3.2``.
* A neighbour that breaks keeps counting with its last strain energy (Yade
  never updates a broken bond's strainEnergy again).

The schedule (which actions happen in a step, in what order) and the view
(what an action sees) come from a :class:`View`:

* ``order="yade"`` replays Yade's interaction loop: actions in loop order,
  each seeing the energies and contact points of interactions processed
  before it in this step and of the previous step for the others;
* ``order="natural"``: at each step all breaks first (in bond order), then
  every open event, all seeing the forces of that one step. This is how
  eild-lmp's own runs are analysed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Event:
    """One (clustered) AE event and its running state."""

    number: int
    original: int
    begin_step: int
    window: int
    nearby: list[int] = field(default_factory=list)
    nearby_set: set[int] = field(default_factory=set)
    nearby_array: np.ndarray | None = field(default=None, repr=False)  # cache of nearby (it only grows)
    reference: float = 0.0
    first_evaluation: bool = True
    elapsed: int = 1
    de_max: float = 0.0
    breaks: list[int] = field(default_factory=list)
    centroid: np.ndarray | None = None
    centroid_stale: bool = True
    closed: bool = False
    end_step: int = -1
    magnitude: float = 0.0

    @property
    def written(self) -> bool:
        return self.closed and self.de_max != 0


class View:
    """What the algorithm sees. Subclasses implement the data access.

    Bonds are integer indices. ``at`` is the bond whose action is being
    processed (it matters only for loop-order views).
    """

    #: steps at which anything may happen, in increasing order
    def steps(self):  # pragma: no cover - interface
        raise NotImplementedError

    def breaks_at(self, step: int) -> list[int]:  # pragma: no cover - interface
        raise NotImplementedError

    def schedule(self, step: int, breaks: list[int], open_events: list[Event]) -> list[tuple[str, object]]:
        """Actions of a step, in order: ``("break", bond)``, ``("evaluate", event)``,
        or ``("evaluate_open", None)`` (every event open at that point, in creation order)."""
        raise NotImplementedError  # pragma: no cover - interface

    def candidates(self, step: int, bond: int, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Bonds within ``radius`` of ``bond``'s contact point (distance > 0), in
        iteration order, and whether each counts as broken at this moment."""
        raise NotImplementedError  # pragma: no cover - interface

    def energies(self, step: int, bonds: np.ndarray, at: int) -> np.ndarray:
        """Strain energies of ``bonds`` as seen at this action [J]."""
        raise NotImplementedError  # pragma: no cover - interface

    def contact_points(self, step: int, bonds: np.ndarray, at: int) -> np.ndarray:
        """Contact points of ``bonds`` as seen at this action [m]."""
        raise NotImplementedError  # pragma: no cover - interface

    def radius_sum(self, bond: int) -> float:
        """R1 + R2 of a bond [m]."""
        raise NotImplementedError  # pragma: no cover - interface


def _seq_sum(values: np.ndarray) -> float:
    """Left-to-right sum, as the C++ loop does (cumsum is sequential)."""
    return float(np.cumsum(values)[-1]) if len(values) else 0.0


@dataclass
class EventCatalogue:
    """Result of :func:`detect_events`."""

    events: list[Event]
    started: int
    lam: float
    log_base: str

    def written(self) -> list[Event]:
        return [e for e in self.events if e.written]


def magnitude(de_max: float, log_base: str = "ln", fudge: float = 1.0) -> float:
    """AE magnitude ``(2/3) log(dE_max) - 3.2``; ``ln`` as Yade computes, or ``log10`` (Scholz)."""
    x = de_max * fudge
    return (2.0 / 3.0) * (math.log(x) if log_base == "ln" else math.log10(x)) - 3.2


def _evaluate(view: View, ev: Event, step: int, log_base: str, fudge: float) -> None:
    """One evaluation of an open event (Yade's computeCentroid + computeClusteredMoment)."""
    if ev.closed:
        return
    at = ev.original
    if ev.centroid_stale:
        ev.centroid = view.contact_points(step, np.asarray(ev.breaks), at).mean(axis=0)
        ev.centroid_stale = False
    if ev.nearby_array is None or len(ev.nearby_array) != len(ev.nearby):
        ev.nearby_array = np.asarray(ev.nearby, dtype=np.int64)
    s = _seq_sum(view.energies(step, ev.nearby_array, at))
    if ev.first_evaluation:
        ev.reference = s
        ev.first_evaluation = False
    de = s - ev.reference
    ev.elapsed += 1
    if de > ev.de_max:
        ev.de_max = de
    if ev.elapsed >= ev.window:
        ev.closed = True
        ev.end_step = step
        if ev.de_max != 0:
            ev.magnitude = magnitude(ev.de_max, log_base, fudge)


class EventDetector:
    """The AE algorithm as a state machine fed one step at a time.

    :func:`detect_events` feeds it every step of a recorded view; the in-run
    detector (:class:`eild_lmp.ae.live.online.OnlineAE`) feeds it each step as the
    simulation makes it. Parameters as :func:`detect_events`.
    """

    def __init__(self, lam: float, vp: float, dt: float, cluster: bool = True, log_base: str = "ln",
                 fudge: float = 1.0, forget_closed: bool = False):
        self.lam, self.vp, self.dt = float(lam), float(vp), float(dt)
        self.cluster, self.log_base, self.fudge = bool(cluster), log_base, float(fudge)
        #: drop the neighbour lists of closed events (nothing reads them again): bounded memory in long runs
        self.forget_closed = forget_closed
        self.events: list[Event] = []
        self.role: dict[int, tuple[str, Event]] = {}  # bond -> ("original"|"clustered", event)
        self.n_started = 0
        self.open_events: list[Event] = []

    def process(self, view: View, step: int, breaks: list[int]) -> None:
        """Run the step's actions (its breaks and the evaluations of open events)."""
        if not breaks and not self.open_events:
            return
        for kind, obj in view.schedule(step, breaks, list(self.open_events)):
            if kind == "evaluate_open":
                for ev in list(self.open_events):
                    _evaluate(view, ev, step, self.log_base, self.fudge)
            elif kind == "evaluate":
                _evaluate(view, obj, step, self.log_base, self.fudge)
            else:
                self.apply_break(view, step, obj)
        still = []
        for e in self.open_events:
            if not e.closed:
                still.append(e)
            elif self.forget_closed:
                e.nearby, e.nearby_set, e.nearby_array = [], set(), None
        self.open_events = still

    def apply_break(self, view: View, step: int, b: int) -> None:
        """Start or join an event with the break of bond ``b`` (one ``("break", b)`` action)."""
        rsum = view.radius_sum(b)
        cand, broken = view.candidates(step, b, self.lam * rsum)
        joined: Event | None = None
        if self.cluster:
            for j in cand:
                r = self.role.get(int(j))
                if r is not None and not r[1].closed:
                    joined = r[1]
                    break
        nearby = [int(j) for j, brk in zip(cand, broken) if not brk]
        if joined is None:
            self.n_started += 1
            ev = Event(
                number=self.n_started,
                original=b,
                begin_step=step,
                window=int(math.floor(self.lam * rsum / (self.vp * self.dt))),
                nearby=nearby,
                nearby_set=set(nearby),
            )
            ev.breaks.append(b)
            self.role[b] = ("original", ev)
            self.events.append(ev)
            self.open_events.append(ev)
        else:
            new = [j for j in nearby if j not in joined.nearby_set]
            if new:
                e_new = view.energies(step, np.asarray(new, dtype=np.int64), b)
                for j, e in zip(new, e_new):
                    joined.nearby.append(j)
                    joined.nearby_set.add(j)
                    joined.reference += float(e)
            joined.elapsed = 1
            joined.centroid_stale = True
            joined.breaks.append(b)
            self.role[b] = ("clustered", joined)

    def catalogue(self) -> EventCatalogue:
        return EventCatalogue(events=self.events, started=self.n_started, lam=self.lam, log_base=self.log_base)


def detect_events(
    view: View,
    lam: float,
    vp: float,
    dt: float,
    cluster: bool = True,
    log_base: str = "ln",
    fudge: float = 1.0,
) -> EventCatalogue:
    """Run the AE algorithm over a view.

    Parameters
    ----------
    view
        Source of breaks, neighbourhoods, energies and contact points.
    lam
        ``momentRadiusFactor``: spatial window ``lam (R1 + R2)``.
    vp
        P-wave speed ``sqrt(E / rho)`` [m/s] (the larger of the two materials).
    dt
        Time step [s].
    cluster
        Cluster breaks into events (``clusterMoments``).
    log_base
        ``"ln"`` (Yade) or ``"log10"``.
    fudge
        ``momentFudgeFactor``.
    """
    det = EventDetector(lam, vp, dt, cluster, log_base, fudge)
    for step in view.steps():
        det.process(view, step, view.breaks_at(step))
    return det.catalogue()
