"""Array helpers shared by the physics and the analysis (pure numpy)."""

from __future__ import annotations

import numpy as np


def sorted_lookup(sorted_values: np.ndarray, queries: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where each query sits in a sorted array, and whether it is there.

    Returns
    -------
    pos : ndarray of int
        Index into ``sorted_values`` (clipped to a valid index where not found).
    found : ndarray of bool
    """
    queries = np.asarray(queries)
    if not len(sorted_values):
        return np.zeros(queries.shape, np.int64), np.zeros(queries.shape, bool)
    pos = np.clip(np.searchsorted(sorted_values, queries), 0, len(sorted_values) - 1)
    return pos, sorted_values[pos] == queries


def pair_keys(a: np.ndarray, b: np.ndarray, base: int) -> np.ndarray:
    """One int64 key per unordered pair of ids in ``[0, base)``: ``min * base + max``."""
    a, b = np.asarray(a, np.int64), np.asarray(b, np.int64)
    return np.minimum(a, b) * base + np.maximum(a, b)


class PairIndex:
    """Row of each unordered pair of ids in a table of pairs (ids in ``[0, base)``).

    Parameters
    ----------
    a, b : ndarray of int
        The table's pairs, in its row order.
    base : int
        More than the largest id.
    """

    def __init__(self, a: np.ndarray, b: np.ndarray, base: int):
        self.base = int(base)
        keys = pair_keys(a, b, self.base)
        self.order = np.argsort(keys, kind="stable")
        self.keys = keys[self.order]

    def find(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Row of each pair (either order), -1 where it is not in the table."""
        pos, found = sorted_lookup(self.keys, pair_keys(a, b, self.base))
        return np.where(found, self.order[pos], -1)


__all__ = ["PairIndex", "pair_keys", "sorted_lookup"]
