"""The AE recording of a jcfpm run, with the energies sampled in the plugin.

:class:`~eild_lmp.ae.live.recorder.AERecorder` probes the watched bonds from
Python at every step a recording group is open (``compute bond/local``, one
library call and a NumPy filter per step): on the small beam that cost as much
as the whole bond kernel. :class:`PluginAERecorder` keeps the decisions in
Python (at a break: the candidates, the recording groups; when a group closes:
the new watched set) and hands the watched set to the plugin's
``fix JCFPM/AE``, which appends the bonds' strain energies to a buffer at the
end of every step in C++. Python takes the buffer when it writes a chunk. The
energies are those ``compute bond/local`` reports (the same function of the
bond's state), so the chunks, and every AE analysis of them, are the Python
recorder's to the last bit (``tests/integration/test_ae_run.py`` compares them).

Python is called only at the steps with breaks, at the step after a group
closes and at the chunk boundaries (the fix's trigger), besides the engine's
own interval.

Files written into ``RUN_DIR/ae/``: as :class:`~eild_lmp.ae.live.recorder.AERecorder`.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

from eild_lmp.ae.live.online_plugin import FIX_ID, AEFix, UsesAEFix
from eild_lmp.ae.live.recorder import Recording
from eild_lmp.lammps.engine import Engine

_INT_P = ctypes.POINTER(ctypes.c_int)
_I64_P = ctypes.POINTER(ctypes.c_int64)
_DBL_P = ctypes.POINTER(ctypes.c_double)


class RecordingFix(AEFix):
    """The recording entry points of the plugin's ``fix JCFPM/AE`` (every rank makes the same calls)."""

    def __init__(self, eng: Engine, fix_id: str = FIX_ID):
        super().__init__(eng, fix_id)
        lib = self.lib
        if not hasattr(lib.eild_ae_record_set, "_eild_typed"):
            for name, args in (
                ("eild_ae_record_set", [ctypes.c_void_p, ctypes.c_char_p, _INT_P, ctypes.c_int, ctypes.c_int64]),
                ("eild_ae_record_sizes", [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, _DBL_P]),
                ("eild_ae_record_take", [ctypes.c_void_p, ctypes.c_char_p, _I64_P, _INT_P, _INT_P, _INT_P, _DBL_P]),
            ):
                f = getattr(lib, name)
                f.argtypes, f.restype = args, ctypes.c_int
            lib.eild_ae_record_set._eild_typed = True

    def record_set(self, bonds: np.ndarray, wake: int) -> None:
        """Record ``bonds`` (sorted, distinct ids) from now on; call the trigger at step ``wake`` (-1: never)."""
        b = self._ints(bonds)
        self._check(self.lib.eild_ae_record_set(self.handle, self.id, b.ctypes.data_as(_INT_P), len(b), int(wake)),
                    "the recorded set")

    def record_take(self, now: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
        """This rank's buffer, emptied: steps, set index per step, sets, set offsets, energies
        (NaN where another rank holds the bond), and the steps recorded so far (every rank the same).
        ``now``: record the current step first if the end of the step has not yet (inside a hook)."""
        sizes = np.zeros(5)
        self._check(self.lib.eild_ae_record_sizes(self.handle, self.id, int(now), sizes.ctypes.data_as(_DBL_P)),
                    "the recording's sizes")
        n_steps, n_energy, n_sets, n_offsets, probed = (int(v) for v in sizes)
        steps, index = np.empty(n_steps, np.int64), np.empty(n_steps, np.intc)
        sets, offsets = np.empty(n_sets, np.intc), np.empty(n_offsets, np.intc)
        energy = np.empty(n_energy)
        self._check(self.lib.eild_ae_record_take(self.handle, self.id, steps.ctypes.data_as(_I64_P),
                                                 index.ctypes.data_as(_INT_P), sets.ctypes.data_as(_INT_P),
                                                 offsets.ctypes.data_as(_INT_P), energy.ctypes.data_as(_DBL_P)),
                    "the recording's buffer")
        return steps, index, sets, offsets, energy, probed


class PluginAERecorder(UsesAEFix, Recording):
    """Reporter recording break neighbourhoods and windowed strain energies, sampled by the plugin.

    For jcfpm runs. Parameters as :class:`~eild_lmp.ae.live.recorder.Recording`.
    """

    every = None  # called at the steps with breaks and at the steps it asks for, through the fix's trigger
    break_trigger = True
    fix_class = RecordingFix

    def __init__(self, specimen, lambda_max: float, window_steps: int, directory: Path | None = None):
        super().__init__(specimen, lambda_max, window_steps, directory)
        self._pushed: tuple[np.ndarray, int] | None = None
        self._next_close: int | None = None  # the earliest close of an open group
        self._stale = True  # the groups changed since the last push
        self._next_flush = self.flush_every
        self._probed_base = 0  # steps recorded before a resume

    # ------------------------------------------------------------------ hooks
    def start(self, eng: Engine) -> None:
        super().start(eng)
        self._ensure_fix(eng)
        step = eng.current_step()
        self._next_flush = (step // self.flush_every + 1) * self.flush_every
        self._push()

    def _push(self) -> None:
        # the next step Python must see without a break: a group's close, or a chunk boundary
        self._next_close = min(g.close for g in self.groups) if self.groups else None
        wake = self._next_flush if self.directory is not None else -1
        if self._next_close is not None:
            wake = self._next_close + 1 if wake < 0 else min(wake, self._next_close + 1)
        if self._pushed is None or self._pushed[1] != wake or not np.array_equal(self._pushed[0], self.watched):
            self.fix.record_set(self.watched, wake)
            self._pushed = (self.watched, wake)
        self._stale = False

    def on_breaks(self, eng: Engine, step: int, breaks) -> None:
        super().on_breaks(eng, step, breaks)
        self._stale = True

    def on_step(self, eng: Engine, step: int) -> None:
        # collective: every rank reaches the same steps. As the Python recorder: a group is
        # recorded up to its close step and dropped at the step after. Most calls (the engine's
        # interval) find nothing to do
        if self._next_close is not None and self._next_close < step:
            self._update_watch(step)
            self._stale = True
        due = self.directory is not None and step >= self._next_flush
        if due:
            self._next_flush = (step // self.flush_every + 1) * self.flush_every
        if self._stale or due:
            self._push()
        if due:  # after the push: the chunk holds this step, sampled with this step's set
            self._flush(eng, now=True)

    # ------------------------------------------------------------------ output
    def flush(self, eng: Engine) -> None:
        self._flush(eng, now=False)

    def _flush(self, eng: Engine, now: bool) -> None:
        steps, index, sets, offsets, energy, probed = self.fix.record_take(now)
        self.probed_steps = self._probed_base + probed
        if eng.size > 1:
            parts = eng.comm.gather(energy, root=0)
            if eng.rank != 0:
                return
            for other in parts[1:]:  # each bond comes from the one rank that holds it
                energy = np.where(np.isnan(energy), other, energy)
        if eng.rank != 0 or not len(steps):
            return

        def samples():
            at = 0
            for step, k in zip(steps.tolist(), index.tolist()):
                b = sets[offsets[k]:offsets[k + 1]].astype(np.int64)
                e = energy[at:at + len(b)]
                at += len(b)
                held = ~np.isnan(e)
                if held.any():  # a step at which no rank held a watched bond is not sampled
                    yield step, b[held], e[held]

        self._write_chunk(samples())

    def _probed_total(self, eng: Engine) -> int:
        return self.probed_steps  # steps recorded: the fix counts the same on every rank

    def restore(self, eng: Engine, state) -> None:
        super().restore(eng, state)
        self._probed_base = state["probed_steps"]  # every rank: each counts the steps itself
        self._pushed = None  # start() hands the set to the fix
        self._stale = True


__all__ = ["PluginAERecorder", "RecordingFix"]
