"""This rank's atoms by tag: positions, current contact points, displacement bounds.

LAMMPS keeps a rank's atoms (local, then ghosts) in slots that change only
when it rebuilds its neighbour lists; these helpers find atoms by tag in
those slots. They take arrays, not the engine, except where noted.
"""

from __future__ import annotations

import numpy as np

from eild_lmp.model.bonds import contact_point


class TagSort:
    """A cached sort of the slots' tags, reused while the atoms stay in the same slots."""

    def __init__(self):
        self._tags: np.ndarray | None = None
        self.order = self.sorted_tags = np.empty(0, np.int64)

    def update(self, tag: np.ndarray) -> None:
        # sorting is the expensive part; comparing the tags detects a re-slotting
        if self._tags is None or not np.array_equal(self._tags, tag):
            self.order = np.argsort(tag, kind="stable")
            self.sorted_tags = tag[self.order]
            self._tags = tag.copy()


class AtomLookup:
    """Positions of this rank's atoms (local and ghost) by tag, at the current step.

    Parameters
    ----------
    tag : ndarray of int
        Tags of the slots.
    x : ndarray (n, 3)
        Positions of the slots [m].
    cache : TagSort, optional
        A sort to reuse across steps (the engine keeps one).
    """

    def __init__(self, tag: np.ndarray, x: np.ndarray, cache: TagSort | None = None):
        self.x = x
        cache = cache if cache is not None else TagSort()
        cache.update(tag)
        self.order, self.sorted_tags = cache.order, cache.sorted_tags

    def where(self, tags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Slot of each tag, and whether this rank holds it."""
        st = self.sorted_tags
        if not len(st):
            return np.zeros(len(tags), np.int64), np.zeros(len(tags), bool)
        p = np.clip(np.searchsorted(st, tags), 0, len(st) - 1)
        return self.order[p], st[p] == tags

    def contact_points(self, id1: np.ndarray, id2: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Current contact points of the pairs (0-based particle ids) both of whose atoms are here.

        Returns
        -------
        cp : ndarray (n, 3)
            Contact points [m] (garbage where not ``ok``).
        ok : ndarray of bool
            Both atoms present on this rank.
        """
        i1, ok1 = self.where(id1 + 1)
        i2, ok2 = self.where(id2 + 1)
        return contact_point(self.x[i1], self.x[i2], radii[id1], radii[id2]), ok1 & ok2


def displacement_margin(eng, x0: np.ndarray) -> float:
    """Room for motion since the start (collective): a contact point moves at most
    the largest particle displacement, so twice it (both ends) bounds the shift [m]."""
    tag, x = eng.tags_and_positions(ghosts=False)
    d = float(np.sqrt(np.max(np.sum((x - x0[tag - 1]) ** 2, axis=1)))) if len(tag) else 0.0
    return 2.0 * eng.reduce_max(d) + 1e-9


__all__ = ["AtomLookup", "TagSort", "displacement_margin"]
