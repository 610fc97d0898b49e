"""Reading the bond law's break buffer (``store/local brk``) at a step, merged over ranks."""

from __future__ import annotations

import ctypes

import numpy as np

from eild_lmp._arrays import PairIndex
from eild_lmp.errors import RunFailedError
from eild_lmp.lammps import runtime as rt
from eild_lmp.lammps.reporter import Breaks
from eild_lmp.laws import BondLaw

#: the fix id of the break buffer in the deck
FIX_ID = b"brk"


class BreakReader:
    """The breaks of one engine, read from the bond law's buffer.

    Parameters
    ----------
    eng
        The engine (its LAMMPS instance, communicator and atoms).
    law
        The bond law that fills the buffer.
    specimen
        Bond table (to name bonds) and radii (for contact points the law does not log).
    """

    def __init__(self, eng, law: BondLaw, specimen):
        self.eng, self.law = eng, law
        self.radii = specimen.packing.radii
        b = specimen.bonds
        self.index = PairIndex(b.id1, b.id2, specimen.n_particles)
        lm = rt.lammps_module()
        self._LOCAL, self._ARRAY, self._ROWS = lm.LMP_STYLE_LOCAL, lm.LMP_TYPE_ARRAY, lm.LMP_SIZE_ROWS
        # a private prototype of lammps_extract_fix with its own restype: the lammps module
        # reassigns the shared one's before each of its calls, we would have to at every step
        proto = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_void_p, ctypes.c_char_p,
                                 ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int)
        self._extract_fix = proto(("lammps_extract_fix", eng.lmp.lib))
        self.none = Breaks(-1, np.empty(0, np.int64), np.empty((0, 3)))  # shared: never filled
        self._count_mine = np.zeros(1, np.int64)
        self._count_all = np.zeros(1, np.int64)
        # local rows: bond id, contact point (3), [mode fn fs], step
        self._width = 5 + (3 if law.reports_break_state else 0)

    def read(self, step: int, every: int) -> Breaks:
        """The breaks since the last read (the same on every rank; collective under MPI)."""
        eng = self.eng
        p = self._extract_fix(eng.lmp.lmp, FIX_ID, self._LOCAL, self._ROWS, 0, 0)
        rows = ctypes.cast(p, ctypes.POINTER(ctypes.c_int))[0] if p else 0
        local = np.empty((0, self._width))
        if rows:
            arr = eng.lmp.numpy.extract_fix("brk", self._LOCAL, self._ARRAY, nrow=rows)
            arr = np.array(arr[:rows], copy=True)
            if every == 1 and np.any(arr[:, 0] != step):
                # the break log's post_force must run before this callback's
                raise RunFailedError(
                    f"internal: at step {step} the break log holds breaks of step {int(arr[0, 0])} "
                    "(fix order: the break log must be defined before the eild-lmp hook)")
            got = self.law.decode_breaks(arr)
            bid = self.index.find(got.tag1 - 1, got.tag2 - 1)
            point = got.point
            if not self.law.logs_contact_point:
                atoms = eng.atom_lookup()
                cp, ok = atoms.contact_points(got.tag1 - 1, got.tag2 - 1, self.radii)
                point = np.where(ok[:, None], cp, got.point)
            cols = [bid, point]
            if self.law.reports_break_state:
                cols += [got.mode, got.fn, got.fs]
            local = np.column_stack(cols + [got.step])
        if eng.size > 1:
            # most steps break nothing: a buffer reduction is ten times cheaper than a pickled gather
            mine, total = self._count_mine, self._count_all
            mine[0] = len(local)
            eng.comm.Allreduce(mine, total)
            if total[0]:
                parts = eng.comm.allgather(local)
                local = np.vstack([p for p in parts if len(p)])
        if len(local) == 0:
            return self.none  # most steps: reporters are not called with it
        bid = local[:, 0].astype(np.int64)
        uniq, first = np.unique(bid, return_index=True)
        r = local[first]
        steps = r[:, -1].astype(np.int64)
        if self.law.reports_break_state:
            return Breaks(step, uniq, r[:, 1:4], r[:, 4].astype(int), r[:, 5], r[:, 6], steps)
        return Breaks(step, uniq, r[:, 1:4], steps=steps)


__all__ = ["BreakReader", "FIX_ID"]
