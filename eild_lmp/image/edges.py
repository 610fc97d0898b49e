"""Grain edge-interaction lengths (paper section 2.1, equations 9-11).

* Potential neighbours (eq. 9): grains 1 and 2 with ``|c1 - c2| < (D1 + D2)/2``
  (c centroids, D Feret diameters).
* Interacting points (eq. 10): a perimeter point p1 of grain 1 interacts with
  grain 2 when some perimeter point of grain 2 is closer than ``s D1``.
* Edge length (eq. 11): the sum of the segment lengths between consecutive
  perimeter points of grain 1 that both interact; a gap in the run of
  interacting points adds nothing.

The directed length L12 (from grain 1's perimeter) and L21 generally differ a
little (``s D1 != s D2``, different pixel traces); one length per grain
boundary is reported, their mean, and both are kept in ``edges.csv``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from eild_lmp.image.grains import Grain


def directed_length(p1: np.ndarray, tree2: cKDTree, reach: float) -> float:
    """Eq. 10-11: length of grain 1's closed perimeter ``p1`` lying within ``reach`` of grain 2."""
    d, _ = tree2.query(p1)
    inter = d < reach
    if inter.sum() < 2:
        return 0.0
    nxt = np.roll(np.arange(len(p1)), -1)
    both = inter & inter[nxt]
    seg = np.linalg.norm(p1[nxt] - p1, axis=1)
    return float(seg[both].sum())


def edge_lengths(grains: list[Grain], s: float = 0.2) -> pd.DataFrame:
    """Edge-interaction length of every neighbouring pair of grains.

    Parameters
    ----------
    grains
        From :func:`eild_lmp.image.grains.grain_geometry`.
    s
        Interaction factor of eq. 10.

    Returns
    -------
    DataFrame
        ``grain1, grain2, length_um, length_12_um, length_21_um`` for pairs
        with a positive length.
    """
    if len(grains) < 2:
        return pd.DataFrame(columns=["grain1", "grain2", "length_um", "length_12_um", "length_21_um"])
    c = np.array([g.centroid for g in grains])
    d = np.array([g.feret for g in grains])
    trees = [cKDTree(g.perimeter) for g in grains]
    pairs = cKDTree(c).query_pairs(float(d.max()), output_type="ndarray")
    rows = []
    for i, j in pairs:
        if np.linalg.norm(c[i] - c[j]) >= 0.5 * (d[i] + d[j]):
            continue
        l12 = directed_length(grains[i].perimeter, trees[j], s * d[i])
        l21 = directed_length(grains[j].perimeter, trees[i], s * d[j])
        if l12 > 0 or l21 > 0:
            a, b = sorted((grains[i].id, grains[j].id))
            rows.append({"grain1": a, "grain2": b, "length_um": 0.5 * (l12 + l21),
                         "length_12_um": l12 if grains[i].id == a else l21,
                         "length_21_um": l21 if grains[i].id == a else l12})
    df = pd.DataFrame(rows, columns=["grain1", "grain2", "length_um", "length_12_um", "length_21_um"])
    return df.sort_values(["grain1", "grain2"]).reset_index(drop=True)
