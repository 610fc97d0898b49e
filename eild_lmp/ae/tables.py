"""A natural-order view of recorded tables: what eild-lmp's runs store.

Tables (all bonds are bond ids of the specimen):

``breaks``
    ``step, bond_id, x_m, y_m, z_m`` (contact point at the break) and
    ``radius_sum_m`` (R1 + R2).
``nearby``
    ``break_bond, bond_id, x_m, y_m, z_m``: for every break, the bonds whose
    contact point lay within ``lambda_max (R1 + R2)`` of it at the break step,
    with their contact points then.
``energy``
    ``step, bond_id, energy_J``: strain energies of the watched bonds at each
    step of the recording windows.

Semantics (``order = "natural"``): at each step all breaks of the step first,
in bond order, then every open event, all seeing the forces of that step; a
bond that has broken keeps its last energy before the break (as Yade freezes
it); a bond breaking in this step is not a neighbour; joins go to the event
of the nearest eligible bond.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from eild_lmp._arrays import sorted_lookup
from eild_lmp.errors import InputError
from eild_lmp.ae.events import View


class EnergyTable:
    """Sampled strain energies by (step, bond), in the recorder's set layout.

    Each sampled step points to a sorted bond set; its energies are stored in
    that set's order (see :meth:`eild_lmp.ae.live.recorder.AERecorder.flush`).
    """

    def __init__(self, steps, set_index, sets, set_offsets, energy):
        self.steps = np.asarray(steps, np.int64)
        self.set_index = np.asarray(set_index, np.int64)
        self.sets = np.asarray(sets, np.int64)
        self.set_offsets = np.asarray(set_offsets, np.int64)
        self.energy = np.asarray(energy, float)
        lengths = np.diff(self.set_offsets)[self.set_index]
        self.e_offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        order = np.argsort(self.steps, kind="stable")
        if not np.all(order == np.arange(len(order))):
            raise ValueError("sampled steps must be increasing")

    @classmethod
    def from_samples(cls, step, bond, energy) -> "EnergyTable":
        """From flat (step, bond, energy) samples."""
        step, bond, energy = np.asarray(step, np.int64), np.asarray(bond, np.int64), np.asarray(energy, float)
        order = np.lexsort((bond, step))
        step, bond, energy = step[order], bond[order], energy[order]
        steps, start = np.unique(step, return_index=True)
        end = np.append(start[1:], len(step))
        sets = [bond[a:b] for a, b in zip(start, end)]
        offsets = np.concatenate([[0], np.cumsum([len(x) for x in sets])])
        return cls(steps, np.arange(len(steps)), np.concatenate(sets) if sets else np.empty(0, np.int64),
                   offsets, energy)

    @classmethod
    def from_chunks(cls, paths) -> "EnergyTable":
        """Concatenate the recorder's ``energy_NNNNN.npz`` chunks."""
        steps, set_index, sets, offsets, energy = [], [], [], [0], []
        n_sets = 0
        for p in sorted(paths):
            z = np.load(p)
            steps.append(z["step"].astype(np.int64))
            set_index.append(z["set_index"].astype(np.int64) + n_sets)
            sets.append(z["sets"].astype(np.int64))
            offsets.extend((z["set_offsets"][1:] + offsets[-1]).tolist())
            n_sets += len(z["set_offsets"]) - 1
            energy.append(z["energy"])
        if not steps:
            return cls([], [], [], [0], [])
        return cls(np.concatenate(steps), np.concatenate(set_index), np.concatenate(sets), offsets,
                   np.concatenate(energy))

    @property
    def bond(self) -> np.ndarray:
        return self.sets

    def _block(self, k: int):
        s = self.set_index[k]
        bonds = self.sets[self.set_offsets[s]:self.set_offsets[s + 1]]
        return bonds, self.energy[self.e_offsets[k]:self.e_offsets[k + 1]]

    def at(self, step: int, bonds: np.ndarray) -> np.ndarray:
        """Energies of ``bonds`` at ``step``; NaN where not sampled."""
        out = np.full(len(bonds), np.nan)
        k = np.searchsorted(self.steps, step)
        if k >= len(self.steps) or self.steps[k] != step:
            return out
        b, e = self._block(int(k))
        p, ok = sorted_lookup(b, bonds)
        out[ok] = e[p[ok]]
        return out

    def last_before(self, steps: np.ndarray, bonds: np.ndarray, max_back: int = 100000) -> np.ndarray:
        """For each (step, bond): the bond's last sampled energy at a step < step (NaN if none)."""
        out = np.full(len(bonds), np.nan)
        for n, (step, bond) in enumerate(zip(np.asarray(steps, np.int64), np.asarray(bonds, np.int64))):
            k = int(np.searchsorted(self.steps, step)) - 1
            stop = max(-1, k - max_back)
            while k > stop:
                b, e = self._block(k)
                p = np.searchsorted(b, bond)
                if p < len(b) and b[p] == bond:
                    out[n] = e[p]
                    break
                k -= 1
        return out


class TableView(View):
    """Natural-order view over ``breaks``, ``nearby`` and ``energy`` tables.

    Parameters
    ----------
    breaks, nearby, energy
        See the module docstring.
    strict
        Raise if an energy the algorithm needs was not recorded (a recording
        window too short for the requested lambda).
    """

    def __init__(self, breaks: pd.DataFrame, nearby: pd.DataFrame, energy: EnergyTable, strict: bool = True):
        self.breaks = breaks.sort_values(["step", "bond_id"], kind="stable").reset_index(drop=True)
        self.energy = energy
        self.strict = strict
        self.break_step = dict(zip(self.breaks["bond_id"].astype(int), self.breaks["step"].astype(int)))
        n = int(max(self.breaks["bond_id"].to_numpy().max(initial=-1),
                    nearby["bond_id"].to_numpy().max(initial=-1), energy.sets.max(initial=-1))) + 1
        self._bstep = np.full(n, np.iinfo(np.int64).max // 4, np.int64)
        self._bstep[self.breaks["bond_id"].to_numpy(np.int64)] = self.breaks["step"].to_numpy(np.int64)
        # a broken bond keeps its last energy before the break
        bb = self.breaks["bond_id"].to_numpy(np.int64)
        self._frozen = np.full(n, np.nan)
        self._frozen[bb] = energy.last_before(self.breaks["step"].to_numpy(np.int64), bb)
        self.point = {
            int(b): np.array([x, y, z])
            for b, x, y, z in self.breaks[["bond_id", "x_m", "y_m", "z_m"]].itertuples(index=False)
        }
        self.rsum = dict(zip(self.breaks["bond_id"].astype(int), self.breaks["radius_sum_m"].astype(float)))
        self._by_step = {int(s): [int(b) for b in g["bond_id"]] for s, g in self.breaks.groupby("step", sort=True)}
        self._near = {
            int(b): (g["bond_id"].to_numpy(np.int64), g[["x_m", "y_m", "z_m"]].to_numpy(float))
            for b, g in nearby.groupby("break_bond", sort=False)
        }
        self._steps = sorted(set(self._by_step) | set(int(s) for s in energy.steps))

    def steps(self):
        return self._steps

    def breaks_at(self, step):
        return self._by_step.get(step, [])

    def schedule(self, step, breaks, open_events):
        return [("break", b) for b in breaks] + [("evaluate_open", None)]

    def radius_sum(self, bond):
        return self.rsum[bond]

    def candidates(self, step, bond, radius):
        if bond not in self._near:
            return np.empty(0, np.int64), np.empty(0, bool)
        j, cp = self._near[bond]
        d = np.linalg.norm(cp - self.point[bond], axis=1)
        sel = np.flatnonzero((d < radius) & (d != 0))
        sel = sel[np.argsort(d[sel], kind="stable")]
        j = j[sel]
        return j, self._bstep[j] <= step

    def energies(self, step, bonds, at):
        e = self.energy.at(step, bonds)
        gone = self._bstep[bonds] <= step
        e[gone] = self._frozen[bonds[gone]]
        if self.strict and np.any(np.isnan(e)):
            missing = [int(b) for b, v in zip(bonds, e) if np.isnan(v)][:5]
            raise InputError(
                f"the run recorded no strain energy at step {step} for bonds {missing}: "
                "the analysis asks for more than was recorded (lambda above the run's lambda_max?)"
            )
        return e

    def contact_points(self, step, bonds, at):
        return np.array([self.point[int(b)] for b in bonds])
