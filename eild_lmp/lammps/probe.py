"""Force states of chosen bonds: a ``compute bond/local`` restricted to a group the engine fills.

LAMMPS evaluates a local compute only when it is extracted, and only over the
bonds of its group's atoms; the probe sets the group's mask bit directly on
the atoms of the bonds asked for, so a step with nothing watched costs
nothing and a step with a few hundred watched bonds costs a few hundred bond
evaluations, not the specimen's.
"""

from __future__ import annotations

import ctypes

import numpy as np

from eild_lmp.lammps import runtime as rt
from eild_lmp.laws import BondLaw, BondStates

GROUP = "eild_watch"
COMPUTE = "eild_w"


class BondProbe:
    """The probe of one engine (created only when a reporter watches bonds).

    Parameters
    ----------
    lmp
        The LAMMPS instance (the group and computes are defined here).
    law
        The bond law: what the compute reads and how to decode it.
    bonds
        The specimen's bond table.
    n_particles
        Particles of the specimen.
    """

    def __init__(self, lmp, law: BondLaw, bonds, n_particles: int):
        self.lmp, self.law = lmp, law
        self.id1, self.id2, self.kn, self.ks = bonds.id1, bonds.id2, bonds.kn, bonds.ks
        lm = rt.lammps_module()
        self._LOCAL, self._ROWS = lm.LMP_STYLE_LOCAL, lm.LMP_SIZE_ROWS
        self._VECTOR, self._ARRAY = lm.LMP_TYPE_VECTOR, lm.LMP_TYPE_ARRAY
        lmp.command(f"group {GROUP} empty")
        self.group_bit = 1 << list(lmp.available_ids("group")).index(GROUP)
        lmp.command(f"compute {COMPUTE} {GROUP} bond/local {law.probe_values}")
        if law.probe_type_compute:
            lmp.command(f"compute {COMPUTE}t {GROUP} property/local btype")
        self._ncols = len(law.probe_values.split())
        self._watched_atom = np.zeros(n_particles + 1, bool)
        self._want = np.zeros(len(self.id1), bool)
        self.current = np.empty(0, np.int64)

    def _set_watch(self, bond_ids: np.ndarray, nall: int) -> None:
        if np.array_equal(bond_ids, self.current):
            return
        mask = self.lmp.numpy.extract_atom("mask", nelem=nall)
        mask &= ~self.group_bit
        if len(bond_ids):
            watched = self._watched_atom
            watched[:] = False
            watched[self.id1[bond_ids] + 1] = True
            watched[self.id2[bond_ids] + 1] = True
            tag = self.lmp.numpy.extract_atom("id", nelem=nall)
            mask[watched[tag]] |= self.group_bit
        self.current = bond_ids

    def _local(self, cid: bytes, ncols: int) -> np.ndarray:
        """Zero-copy view of a local compute (the C API directly: the numpy wrapper costs
        several library calls per access)."""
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

    def states(self, bond_ids: np.ndarray, nall: int) -> BondStates:
        """Force state at this step of the requested bonds (sorted ids) counted on this rank."""
        self._set_watch(bond_ids, nall)
        if not len(bond_ids):
            return BondStates.empty()
        arr = self._local(COMPUTE.encode(), self._ncols)
        if not len(arr):
            return BondStates.empty()
        types = self._local((COMPUTE + "t").encode(), 0)[: len(arr)] if self.law.probe_type_compute else None
        states = self.law.decode_states(arr, types, self.kn, self.ks)
        # the group also holds bonds between two watched atoms nobody asked for
        want = self._want
        want[bond_ids] = True
        keep = want[states.bond_id]
        want[bond_ids] = False
        return states if keep.all() else states.select(keep)


__all__ = ["BondProbe"]
