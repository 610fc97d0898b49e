"""The bonds near each break at the break step: the candidates of an AE event's neighbour list."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from eild_lmp.lammps.atoms import displacement_margin
from eild_lmp.lammps.engine import Engine
from eild_lmp.lammps.reporter import Breaks


class BreakNeighbourhoods:
    """The bonds near each break, with their contact points at the break step.

    Candidates are found on the initial contact points with a KD-tree,
    widened by :func:`~eild_lmp.lammps.atoms.displacement_margin`, and their
    current contact points computed where both atoms are (local or ghost);
    under MPI every rank ends with the same sorted, duplicate-free set.

    Parameters
    ----------
    specimen
        The bonded specimen.
    lam
        Spatial window factor lambda: candidates within ``lam (R1 + R2)`` [-].
    """

    def __init__(self, specimen, lam: float):
        b = specimen.bonds
        self.lam = float(lam)
        self.radius_sum = b.r1 + b.r2
        self.radii = specimen.packing.radii
        self.id1, self.id2 = b.id1, b.id2
        self.x0 = specimen.packing.positions
        self.tree = cKDTree(b.contact_points(self.x0))
        self.margin_max = 0.0  # the largest widening used so far [m]

    def at_breaks(self, eng: Engine, breaks: Breaks):
        """``(bond, contact point, candidate bonds, their contact points)`` of each break (collective).

        All the step's breaks at once: one tree query, one contact-point pass and,
        under MPI, one gather, whatever the number of breaks.
        """
        margin = displacement_margin(eng, self.x0)
        self.margin_max = max(self.margin_max, margin)
        bonds, points = breaks.bond_id, np.asarray(breaks.contact_point, float)
        lists = self.tree.query_ball_point(points, self.lam * self.radius_sum[bonds] + margin)
        sizes = np.fromiter((len(c) for c in lists), np.int64, len(bonds))
        cand = np.concatenate([np.asarray(c, np.int64) for c in lists]) if sizes.sum() else np.empty(0, np.int64)
        which = np.repeat(np.arange(len(bonds), dtype=np.int64), sizes)  # the break each row is for
        cp, ok = eng.atom_lookup().contact_points(self.id1[cand], self.id2[cand], self.radii)
        which, cand, cp = which[ok], cand[ok], cp[ok]
        if eng.size > 1:
            which, cand, *xyz = eng.gather(which, cand, *(np.ascontiguousarray(cp[:, k]) for k in range(3)))
            cp = np.column_stack(xyz)
        # per break, sorted and without the ghost copies (first row kept): a rank-count-free order
        _, first = np.unique(which * len(self.radius_sum) + cand, return_index=True)
        which, cand, cp = which[first], cand[first], cp[first]
        cuts = np.searchsorted(which, np.arange(len(bonds) + 1))
        return [(int(bonds[k]), points[k], cand[cuts[k]:cuts[k + 1]], cp[cuts[k]:cuts[k + 1]])
                for k in range(len(bonds))]


__all__ = ["BreakNeighbourhoods"]
