"""AE events computed during a jcfpm run, with the energy sums in the plugin.

:class:`~eild_lmp.ae.live.online.OnlineAE` runs the whole detector in Python: every
step an event is open it probes the strain energy of every watched bond,
gathers it to all ranks and sums it per event. :class:`PluginOnlineAE` keeps
the decisions in Python (at a break: which event it starts or joins, which
bonds are its neighbours, computed exactly as there) and hands each event's
neighbour list to the plugin's ``fix JCFPM/AE``, which evaluates the open
events at the end of every step in C++ (see ``plugin/fix_jcfpm_ae.cpp``).
Python is then busy only at the steps with breaks. The fix sums the same
energies in the same order, so the events are the same to the last bit as
those of :class:`~eild_lmp.ae.live.online.OnlineAE` and of the recorded analysis
(``tests/integration/test_ae_run.py`` compares them).

The fix's entry points are plain C functions of the plugin library, called
with :mod:`ctypes` on the LAMMPS instance's handle.

Files written into ``RUN_DIR/ae/``: as :class:`~eild_lmp.ae.live.online.OnlineAE`.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

from eild_lmp.ae.events import magnitude
from eild_lmp.ae.live.online import LiveView, OnlineDetector
from eild_lmp.errors import RunFailedError
from eild_lmp.lammps.engine import Engine
from eild_lmp.lammps.reporter import Breaks

FIX_ID = "eild_ae"

_INT_P = ctypes.POINTER(ctypes.c_int)
_DBL_P = ctypes.POINTER(ctypes.c_double)


class _DecisionView(LiveView):
    """The live view without energies: the plugin adds them (a join's reference included)."""

    def energies(self, step, bonds, at):
        return np.zeros(len(bonds))


def _take_numbers(ev, v) -> None:
    """An event's running numbers from a fix row ``reference first elapsed de_max end_step``."""
    ev.reference, ev.first_evaluation, ev.elapsed, ev.de_max = float(v[0]), bool(v[1]), int(v[2]), float(v[3])


class AEFix:
    """The plugin's ``fix JCFPM/AE`` of one LAMMPS instance, through its C entry points.

    Every rank must make the same calls with the same arguments.
    """

    _lib: ctypes.CDLL | None = None

    def __init__(self, eng: Engine, fix_id: str = FIX_ID):
        from eild_lmp.lammps import plugin as jcfpm_plugin

        if AEFix._lib is None:
            # the library LAMMPS loaded with `plugin load`: the same file, so the same code
            lib = ctypes.CDLL(str(jcfpm_plugin.plugin_path()))
            for name, args in (
                ("eild_ae_open", [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int, _INT_P, ctypes.c_int]),
                ("eild_ae_join", [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, _INT_P, ctypes.c_int]),
                ("eild_ae_take_closed", [ctypes.c_void_p, ctypes.c_char_p, _INT_P, _DBL_P, ctypes.c_int]),
                ("eild_ae_n_open", [ctypes.c_void_p, ctypes.c_char_p]),
                ("eild_ae_open_state", [ctypes.c_void_p, ctypes.c_char_p, _INT_P, _DBL_P, ctypes.c_int]),
                ("eild_ae_restore", [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int, _INT_P,
                                     ctypes.c_int, _DBL_P]),
                ("eild_ae_energies", [ctypes.c_void_p, ctypes.c_char_p, _INT_P, ctypes.c_int, _DBL_P, _DBL_P]),
                ("eild_ae_set_energies", [ctypes.c_void_p, ctypes.c_char_p, _INT_P, ctypes.c_int, _DBL_P, _DBL_P]),
                ("eild_ae_counts", [ctypes.c_void_p, ctypes.c_char_p, _DBL_P]),
                ("eild_ae_set_counts", [ctypes.c_void_p, ctypes.c_char_p, _DBL_P]),
                ("eild_ae_set_trigger", [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p, ctypes.c_void_p]),
            ):
                f = getattr(lib, name)
                f.argtypes, f.restype = args, ctypes.c_int
            lib.eild_ae_nval.argtypes, lib.eild_ae_nval.restype = [], ctypes.c_int
            AEFix._lib = lib
        self.lib = AEFix._lib
        self.nval = self.lib.eild_ae_nval()
        self.handle = eng.lmp.lmp
        self.id = fix_id.encode()

    @staticmethod
    def _ints(a) -> np.ndarray:
        return np.ascontiguousarray(a, dtype=np.intc)

    def _check(self, rc: int, what: str) -> int:
        if rc < 0:
            why = {-1: f"no fix JCFPM/AE '{self.id.decode()}' in this LAMMPS instance",
                   -2: "a bond id out of range or an unknown event number",
                   -3: "more open events than expected"}.get(rc, f"code {rc}")
            raise RunFailedError(f"internal: the plugin's AE fix refused {what}: {why}")
        return rc

    def open(self, number: int, window: int, bonds) -> None:
        b = self._ints(bonds)
        self._check(self.lib.eild_ae_open(self.handle, self.id, number, window, b.ctypes.data_as(_INT_P), len(b)),
                    f"event {number}")

    def join(self, number: int, bonds) -> None:
        b = self._ints(bonds)
        self._check(self.lib.eild_ae_join(self.handle, self.id, number, b.ctypes.data_as(_INT_P), len(b)),
                    f"a join to event {number}")

    def take_closed(self) -> tuple[np.ndarray, np.ndarray]:
        """Events closed since the last call: numbers and rows ``reference first elapsed de_max end_step``."""
        cap = 256
        numbers, values = [], []
        while True:
            num = np.empty(cap, np.intc)
            val = np.empty((cap, self.nval))
            k = self._check(self.lib.eild_ae_take_closed(self.handle, self.id, num.ctypes.data_as(_INT_P),
                                                         val.ctypes.data_as(_DBL_P), cap), "the closed events")
            numbers.append(num[:k])
            values.append(val[:k])
            if k < cap:
                return np.concatenate(numbers), np.concatenate(values)

    def open_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Open events, in creation order: numbers and rows as :meth:`take_closed`."""
        cap = max(1, self.lib.eild_ae_n_open(self.handle, self.id))
        num = np.empty(cap, np.intc)
        val = np.empty((cap, self.nval))
        k = self._check(self.lib.eild_ae_open_state(self.handle, self.id, num.ctypes.data_as(_INT_P),
                                                    val.ctypes.data_as(_DBL_P), cap), "a state query")
        return num[:k], val[:k]

    def restore(self, number: int, window: int, bonds, values) -> None:
        b = self._ints(bonds)
        v = np.ascontiguousarray(values, dtype=np.float64)
        self._check(self.lib.eild_ae_restore(self.handle, self.id, number, window, b.ctypes.data_as(_INT_P), len(b),
                                             v.ctypes.data_as(_DBL_P)), f"restoring event {number}")

    def energies(self, bonds) -> tuple[np.ndarray, np.ndarray]:
        """Last evaluated and frozen (NaN: not broken) energy of ``bonds`` [J]."""
        b = self._ints(bonds)
        last, frozen = np.empty(len(b)), np.empty(len(b))
        self._check(self.lib.eild_ae_energies(self.handle, self.id, b.ctypes.data_as(_INT_P), len(b),
                                              last.ctypes.data_as(_DBL_P), frozen.ctypes.data_as(_DBL_P)),
                    "an energy query")
        return last, frozen

    def set_energies(self, bonds, last, frozen) -> None:
        b = self._ints(bonds)
        last = np.ascontiguousarray(last, dtype=np.float64)
        frozen = np.ascontiguousarray(frozen, dtype=np.float64)
        self._check(self.lib.eild_ae_set_energies(self.handle, self.id, b.ctypes.data_as(_INT_P), len(b),
                                                  last.ctypes.data_as(_DBL_P), frozen.ctypes.data_as(_DBL_P)),
                    "restoring energies")

    def set_trigger(self, cfunc) -> None:
        """Have the fix call ``cfunc(None, step)`` at every step with breaks (keep ``cfunc`` alive)."""
        self._check(self.lib.eild_ae_set_trigger(self.handle, self.id, ctypes.cast(cfunc, ctypes.c_void_p), None),
                    "the break trigger")

    def counts(self) -> tuple[int, int, float]:
        """Steps at which events were evaluated, the most bonds watched at one step, and the
        wall time the fix has spent on this rank since it was created [s]."""
        out = np.zeros(3)
        self._check(self.lib.eild_ae_counts(self.handle, self.id, out.ctypes.data_as(_DBL_P)), "the counts")
        return int(out[0]), int(out[1]), float(out[2])

    def set_counts(self, evaluated: int, max_watched: int) -> None:
        v = np.array([evaluated, max_watched], np.float64)
        self._check(self.lib.eild_ae_set_counts(self.handle, self.id, v.ctypes.data_as(_DBL_P)), "the counts")


class UsesAEFix:
    """Mixin of the reporters backed by the plugin's ``fix JCFPM/AE``: the fix defined on first use
    (``fix_class`` wraps its entry points), and the engine's break trigger installed through it."""

    fix_class = AEFix
    fix = None

    def _ensure_fix(self, eng: Engine) -> None:
        if self.fix is None:
            eng.lmp.command(f"fix {FIX_ID} all JCFPM/AE")
            self.fix = self.fix_class(eng)

    def install_break_trigger(self, eng: Engine, cfunc) -> None:
        """Let the fix call the engine's hook at the steps with breaks (the engine asks)."""
        self._ensure_fix(eng)
        self.fix.set_trigger(cfunc)


class PluginOnlineAE(UsesAEFix, OnlineDetector):
    """Reporter: clustered AE events detected while a jcfpm run goes, energies summed in the plugin.

    Parameters as :class:`~eild_lmp.ae.live.online.OnlineAE`.
    """

    every = None  # called at every step with breaks, through the fix's trigger
    break_trigger = True

    def __init__(self, specimen, lam: float, cluster: bool, vp: float, dt: float, log_base: str = "ln",
                 directory: Path | None = None):
        super().__init__(specimen, lam, cluster, vp, dt, log_base, directory)
        self.view = _DecisionView(self)
        self._sent: dict[int, int] = {}  # event number -> neighbours handed to the fix
        self._restored: dict | None = None

    # ------------------------------------------------------------------ hooks
    def start(self, eng: Engine) -> None:
        self._ensure_fix(eng)
        if self._restored is not None:
            self._push(self._restored)
            self._restored = None

    def on_breaks(self, eng: Engine, step: int, breaks: Breaks) -> None:
        self._take_breaks(eng, step, breaks)

    def on_step(self, eng: Engine, step: int) -> None:
        if not self.pending:
            return  # the fix evaluates the open events at the end of the step
        self._take_closed()  # events closed at earlier steps can no longer be joined
        det, fix = self.det, self.fix
        for b in self.pending:
            det.apply_break(self.view, step, b)
            role, ev = det.role[b]
            done = self._sent.get(ev.number, 0)
            if role == "original":
                fix.open(ev.number, ev.window, ev.nearby)
            else:
                fix.join(ev.number, ev.nearby[done:])
            self._sent[ev.number] = len(ev.nearby)
            del self.cand[b]  # a break's candidates are read only at its own step
        self.pending = []

    def _take_closed(self) -> None:
        numbers, values = self.fix.take_closed()
        if not len(numbers):
            return
        by_number = {e.number: e for e in self.det.open_events}
        for number, v in zip(numbers.tolist(), values):
            ev = by_number.pop(number)
            _take_numbers(ev, v)
            ev.end_step, ev.closed = int(v[4]), True
            ev.centroid = np.array([self.point[int(b)] for b in ev.breaks]).mean(axis=0)
            ev.centroid_stale = False
            if ev.de_max != 0:
                ev.magnitude = magnitude(ev.de_max, self.log_base)
            ev.nearby, ev.nearby_set, ev.nearby_array = [], set(), None  # nothing reads them again
            del self._sent[number]
        self.det.open_events = [e for e in self.det.open_events if not e.closed]

    def finish(self, eng: Engine) -> None:
        self._take_closed()

    # ------------------------------------------------------------------ state
    def checkpoint(self, eng: Engine):
        """The detector with the fix's numbers of the open events (collective: every rank asks the fix)."""
        self._take_closed()
        numbers, values = self.fix.open_state()
        opened = self.det.open_events
        if [e.number for e in opened] != numbers.tolist():
            raise RunFailedError("internal: the plugin's open AE events differ from the detector's")
        for ev, v in zip(opened, values):
            _take_numbers(ev, v)
        members = np.unique(np.concatenate([np.asarray(e.nearby, np.int64) for e in opened])) if opened else \
            np.empty(0, np.int64)
        last, frozen = self.fix.energies(members)
        counts = self.fix.counts()[:2]
        if eng.rank != 0:
            return None
        return {"det": self.det, "bstep": self.bstep, "point": self.point, "margin_max": self.near.margin_max,
                "members": members, "last": last, "frozen": frozen, "counts": counts}

    def restore(self, eng: Engine, state) -> None:
        self.det, self.bstep, self.point = state["det"], state["bstep"], state["point"]
        self.near.margin_max = state["margin_max"]
        self._sent = {e.number: len(e.nearby) for e in self.det.open_events}
        self._restored = state  # the fix exists from start() on

    def _push(self, state) -> None:
        for ev in self.det.open_events:
            values = np.zeros(self.fix.nval)
            values[:4] = ev.reference, float(ev.first_evaluation), ev.elapsed, ev.de_max
            self.fix.restore(ev.number, ev.window, ev.nearby, values)
        self.fix.set_energies(state["members"], state["last"], state["frozen"])
        self.fix.set_counts(*state["counts"])

    # ------------------------------------------------------------------ output
    def write(self, eng: Engine) -> dict:
        """Write ``online_events.csv`` and ``recording.json`` (rank 0)."""
        evaluated, max_watched, seconds = self.fix.counts() if self.fix is not None else (0, 0, 0.0)
        return self._write(eng, {"energy_sums": "plugin", "probed_steps": evaluated, "max_watched_bonds": max_watched,
                                 # rank 0's time in the fix (since the start or the resume)
                                 "wall_energy_sums_s": seconds})
