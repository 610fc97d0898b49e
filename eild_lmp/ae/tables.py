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

from ..errors import InputError
from .events import View


class EnergyTable:
    """Fast lookup of sampled energies by (step, bond)."""

    def __init__(self, step: np.ndarray, bond: np.ndarray, energy: np.ndarray):
        step = np.asarray(step, np.int64)
        bond = np.asarray(bond, np.int64)
        order = np.lexsort((bond, step))
        self.step, self.bond, self.energy = step[order], bond[order], np.asarray(energy, float)[order]
        self.steps, self.start = np.unique(self.step, return_index=True)
        self.end = np.append(self.start[1:], len(self.step))
        # the same samples by (bond, step), for a bond's last value before a step
        by_bond = np.lexsort((self.step, self.bond))
        self._bb, self._bs, self._be = self.bond[by_bond], self.step[by_bond], self.energy[by_bond]

    def at(self, step: int, bonds: np.ndarray) -> np.ndarray:
        """Energies of ``bonds`` at ``step``; NaN where not sampled."""
        out = np.full(len(bonds), np.nan)
        k = np.searchsorted(self.steps, step)
        if k >= len(self.steps) or self.steps[k] != step:
            return out
        lo, hi = self.start[k], self.end[k]
        b = self.bond[lo:hi]
        p = np.searchsorted(b, bonds)
        p = np.clip(p, 0, len(b) - 1)
        ok = b[p] == bonds if len(b) else np.zeros(len(bonds), bool)
        out[ok] = self.energy[lo:hi][p[ok]]
        return out

    def last_before(self, steps: np.ndarray, bonds: np.ndarray) -> np.ndarray:
        """For each (step, bond): the bond's last sampled energy at a step < step (NaN if none)."""
        steps, bonds = np.asarray(steps, np.int64), np.asarray(bonds, np.int64)
        lo = np.searchsorted(self._bb, bonds, side="left")
        hi = np.searchsorted(self._bb, bonds, side="right")
        out = np.full(len(bonds), np.nan)
        for k in range(len(bonds)):
            if hi[k] > lo[k]:
                p = lo[k] + np.searchsorted(self._bs[lo[k]:hi[k]], steps[k], side="left") - 1
                if p >= lo[k]:
                    out[k] = self._be[p]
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
                    nearby["bond_id"].to_numpy().max(initial=-1), energy.bond.max(initial=-1))) + 1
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
