"""Critical time step of a bonded specimen (pure function).

For each particle and each Cartesian direction d, the translational stiffness
of its bonds is ``K_d = sum(kn n_d^2 + ks (1 - n_d^2))`` (n = bond unit vector)
and the rotational one ``K_rot,d = sum(ks (1 - n_d^2)) r^2`` about the
centre. The critical step is the smallest ``sqrt(m / K_d)`` and
``sqrt(I / K_rot,d)``, with ``I = 2/5 m r^2``. This is the estimate the shared
Yade reference computed from its bonds (min sqrt(m/K) = 3.16e-7 s for the small
beam); its fixed dt of 1e-7 s is 0.32 of it.
"""

from __future__ import annotations

import numpy as np


def critical_timestep(
    positions: np.ndarray,
    radii: np.ndarray,
    masses: np.ndarray,
    id1: np.ndarray,
    id2: np.ndarray,
    kn: np.ndarray,
    ks: np.ndarray,
) -> float:
    """Smallest ``sqrt(m/K)`` over particles, directions and DOF kinds [s].

    Parameters
    ----------
    positions, radii, masses
        Per particle [m], [m], [kg].
    id1, id2, kn, ks
        Bonds and their stiffnesses [N/m].
    """
    n = len(radii)
    d = positions[id2] - positions[id1]
    n2 = (d / np.linalg.norm(d, axis=1)[:, None]) ** 2
    k_t = kn[:, None] * n2 + ks[:, None] * (1.0 - n2)
    k_s = ks[:, None] * (1.0 - n2)
    kt = np.zeros((n, 3))
    krot = np.zeros((n, 3))
    for k in range(3):
        kt[:, k] = np.bincount(id1, k_t[:, k], n) + np.bincount(id2, k_t[:, k], n)
        krot[:, k] = (
            np.bincount(id1, k_s[:, k] * radii[id1] ** 2, n)
            + np.bincount(id2, k_s[:, k] * radii[id2] ** 2, n)
        )
    inertia = 0.4 * masses * radii**2
    with np.errstate(divide="ignore"):
        dt_t = np.sqrt(masses[:, None] / kt)
        dt_r = np.sqrt(inertia[:, None] / krot)
    return float(min(dt_t.min(), dt_r.min()))
