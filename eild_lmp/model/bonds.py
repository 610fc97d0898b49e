"""Bond detection and per-bond properties (pure functions, SI units).

A bond joins every pair whose centre distance is below ``gamma_int (Ra + Rb)``
at the start. Per bond (as Yade's Ip2_JCFpmMat_JCFpmMat_JCFpmPhys computes it):

* ``kn = 2 E Ra Rb / (Ra + Rb)``, ``ks = (ks/kn) kn``;
* ``A = pi (alpha_w min(Ra, Rb))^2`` (or the paper's area rule, see
  :mod:`eild_lmp.model.heterogeneity`);
* ``Fn_max = t A``, ``Fs_max = c A``.

Bonds are numbered 0..M-1 in sorted ``(id1, id2)`` order with ``id1 < id2``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from eild_lmp.model.heterogeneity import cross_section


def find_bonds(positions: np.ndarray, radii: np.ndarray, gamma_int: float):
    """Pairs closer than ``gamma_int (Ra + Rb)``.

    Parameters
    ----------
    positions
        Sphere centres (N, 3) [m].
    radii
        Radii (N,) [m].
    gamma_int
        Interaction range factor [-].

    Returns
    -------
    i, j : ndarray of int64
        Particle indices with ``i < j``, sorted by ``(i, j)``.
    d0 : ndarray
        Initial centre distance [m].
    """
    tree = cKDTree(positions)
    pairs = tree.query_pairs(gamma_int * 2.0 * float(radii.max()), output_type="ndarray")
    if len(pairs) == 0:
        empty = np.empty(0, dtype=np.int64)
        return empty, empty.copy(), np.empty(0)
    i = np.minimum(pairs[:, 0], pairs[:, 1]).astype(np.int64)
    j = np.maximum(pairs[:, 0], pairs[:, 1]).astype(np.int64)
    d = np.linalg.norm(positions[i] - positions[j], axis=1)
    keep = d < gamma_int * (radii[i] + radii[j])
    i, j, d = i[keep], j[keep], d[keep]
    order = np.lexsort((j, i))
    return i[order], j[order], d[order]


@dataclass(frozen=True)
class BondTable:
    """All bonds of a specimen and their exact per-bond coefficients.

    Attributes
    ----------
    id1, id2 : ndarray of int64
        0-based particle indices, ``id1 < id2``.
    r1, r2 : ndarray
        Radii of the two particles [m].
    d0 : ndarray
        Initial centre distance [m] (the bond is force-free there).
    kn, ks : ndarray
        Normal and shear stiffness [N/m].
    alpha : ndarray
        Cross-section factor alpha_w [-].
    area : ndarray
        Cross-section A [m^2].
    fn_max, fs_max : ndarray
        Tensile and cohesive strength [N].
    """

    id1: np.ndarray
    id2: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    d0: np.ndarray
    kn: np.ndarray
    ks: np.ndarray
    alpha: np.ndarray
    area: np.ndarray
    fn_max: np.ndarray
    fs_max: np.ndarray

    def __len__(self) -> int:
        return len(self.id1)

    def to_frame(self) -> pd.DataFrame:
        """The run directory's ``bonds.csv`` columns."""
        return pd.DataFrame(
            {
                "bond_id": np.arange(len(self)),
                "id1": self.id1,
                "id2": self.id2,
                "r1_m": self.r1,
                "r2_m": self.r2,
                "d0_m": self.d0,
                "kn_N_m": self.kn,
                "ks_N_m": self.ks,
                "alpha": self.alpha,
                "area_m2": self.area,
                "fn_max_N": self.fn_max,
                "fs_max_N": self.fs_max,
            }
        )

    @classmethod
    def from_frame(cls, df: pd.DataFrame) -> "BondTable":
        """Inverse of :meth:`to_frame`."""
        return cls(
            id1=df["id1"].to_numpy(np.int64),
            id2=df["id2"].to_numpy(np.int64),
            r1=df["r1_m"].to_numpy(float),
            r2=df["r2_m"].to_numpy(float),
            d0=df["d0_m"].to_numpy(float),
            kn=df["kn_N_m"].to_numpy(float),
            ks=df["ks_N_m"].to_numpy(float),
            alpha=df["alpha"].to_numpy(float),
            area=df["area_m2"].to_numpy(float),
            fn_max=df["fn_max_N"].to_numpy(float),
            fs_max=df["fs_max_N"].to_numpy(float),
        )

    def contact_points(self, positions: np.ndarray) -> np.ndarray:
        """Yade's ScGeom contact point of every bond for the given centres [m].

        The point lies on the centre line, in the middle of the gap (or of the
        overlap): ``x1 + n (d + R1 - R2) / 2``.
        """
        return contact_point(positions[self.id1], positions[self.id2], self.r1, self.r2)


def contact_point(x1: np.ndarray, x2: np.ndarray, r1: np.ndarray, r2: np.ndarray) -> np.ndarray:
    """Yade's ScGeom contact point of sphere pairs: on the centre line, mid-gap (or mid-overlap).

    Parameters
    ----------
    x1, x2 : ndarray (n, 3)
        Centres [m].
    r1, r2 : ndarray (n,)
        Radii [m].

    Returns
    -------
    ndarray (n, 3)
        ``x1 + (x2 - x1) (d + r1 - r2) / (2 d)`` [m]; NaN where the centres coincide.
    """
    d = x2 - x1
    dist = np.linalg.norm(d, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return x1 + d * ((dist + r1 - r2) / (2.0 * dist))[:, None]


def bond_properties(
    id1: np.ndarray,
    id2: np.ndarray,
    d0: np.ndarray,
    radii: np.ndarray,
    alpha: np.ndarray,
    *,
    young: float,
    ks_over_kn: float,
    tensile: float,
    cohesion: float,
    area_rule: str = "radius",
) -> BondTable:
    """Per-bond stiffness and strength.

    Parameters
    ----------
    id1, id2, d0
        Bonds from :func:`find_bonds`.
    radii
        Particle radii [m].
    alpha
        alpha_w per bond [-].
    young
        Bond Young's modulus E [Pa].
    ks_over_kn
        Shear to normal stiffness ratio [-].
    tensile, cohesion
        Tensile strength t and cohesion c [Pa].
    area_rule
        ``"radius"`` or ``"area"``, see :func:`eild_lmp.model.heterogeneity.cross_section`.
    """
    r1, r2 = radii[id1], radii[id2]
    kn = 2.0 * young * r1 * r2 / (r1 + r2)
    area = cross_section(np.asarray(alpha, float), np.minimum(r1, r2), area_rule)
    return BondTable(
        id1=np.asarray(id1, np.int64),
        id2=np.asarray(id2, np.int64),
        r1=r1,
        r2=r2,
        d0=np.asarray(d0, float),
        kn=kn,
        ks=ks_over_kn * kn,
        alpha=np.asarray(alpha, float),
        area=area,
        fn_max=tensile * area,
        fs_max=cohesion * area,
    )
