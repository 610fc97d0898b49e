"""The elastic force of LAMMPS's ``bond_style bpm/rotational``, in numpy.

bpm/rotational does not report which term of its combined break rule
``Fr/Fcr + |Fs|/Fcs >= 1`` failed a bond, nor the force at the break. Its
elastic force is a pure function of the two positions, the two orientation
quaternions and the bond's reference vector, all of which are known at the
step a bond breaks (the break happens inside that step's force computation,
before the positions and orientations are updated again). This module
evaluates that function for the broken bonds, so each break is classified
exactly by the state that broke it. It follows ``BondBPMRotational::
elastic_forces`` of LAMMPS (22 Jul 2025) for ``Kb = Kt = 0``; the tests check
it against LAMMPS's ``compute bond/local`` forces.

Conventions (as LAMMPS): atom 1 has the lower tag, ``r = x1 - x2``, the
reference vector ``r0 = x1 - x2`` at the first step (orientations are the
identity then), quaternions ``(w, x, y, z)``.
"""

from __future__ import annotations

import numpy as np


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternion arrays (n, 4)."""
    a0, a1, a2, a3 = a.T
    b0, b1, b2, b3 = b.T
    return np.column_stack(
        [
            a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + b0 * a1 + a2 * b3 - a3 * b2,
            a0 * b2 + b0 * a2 + a3 * b1 - a1 * b3,
            a0 * b3 + b0 * a3 + a1 * b2 - a2 * b1,
        ]
    )


def _qconj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _qrot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors v (n, 3) by unit quaternions q (n, 4): q v q*."""
    p = np.column_stack([np.zeros(len(v)), v])
    return _qmul(_qmul(q, p), _qconj(q))[:, 1:]


def elastic_state(x1, x2, q1, q2, r0vec, kr, ks):
    """Normal and shear force of bpm/rotational bonds (no bending/twisting stiffness).

    Parameters
    ----------
    x1, x2 : (n, 3)
        Positions of the lower-tag and higher-tag atom [m].
    q1, q2 : (n, 4)
        Their orientations.
    r0vec : (n, 3)
        Reference vector ``x1 - x2`` at the start [m].
    kr, ks : (n,)
        Kr, Ks [N/m].

    Returns
    -------
    fr : ndarray
        Normal force, positive in tension [N].
    fs : ndarray
        Magnitude of the shear force [N].
    """
    x1, x2, q1, q2, r0vec = map(np.atleast_2d, (x1, x2, q1, q2, r0vec))
    r = x1 - x2
    r_mag = np.linalg.norm(r, axis=1)
    r0_mag = np.linalg.norm(r0vec, axis=1)
    q2inv = _qconj(q2)
    rb = _qrot(q2inv, r)
    fr = kr * (r_mag - r0_mag)

    c = np.einsum("ij,ij->i", r0vec, rb) / (r_mag * r0_mag)
    gamma = np.arccos(np.clip(c, -1.0, 1.0))
    s = np.cross(rb, np.cross(rb, r0vec))
    s_len = np.linalg.norm(s, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(s_len[:, None] > 0, s / s_len[:, None], 0.0)
    fs = (ks * r_mag * gamma)[:, None] * s

    # relative rotation of the two spheres in the bond frame (Wang and Mora 2009)
    mq = np.zeros((len(r), 4))
    mq[:, 0] = np.sqrt(2.0) * 0.5 * np.sqrt(np.maximum(r_mag + rb[:, 2], 0.0) / r_mag)
    rxy = np.sqrt(rb[:, 0] ** 2 + rb[:, 1] ** 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        m1 = np.where(rxy != 0, -np.sqrt(2.0) * 0.5 / rxy * np.sqrt(np.maximum(r_mag - rb[:, 2], 0.0) / r_mag), 0.0)
    mq[:, 1] = m1 * rb[:, 1]
    mq[:, 2] = -m1 * rb[:, 0]
    q21 = _qmul(_qmul(_qconj(mq), _qmul(q2inv, q1)), mq)
    w, a, b, z = q21.T
    theta = np.arccos(np.clip(w * w - a * a - b * b + z * z, -1.0, 1.0))
    mag_out = w * w + z * z
    mag_in = a * a + b * b
    with np.errstate(invalid="ignore", divide="ignore"):
        both = np.sqrt(mag_out * mag_in)
        cos_phi = np.where(mag_in == 0, 0.0, np.where(mag_out == 0, b / np.sqrt(mag_in), (a * z + w * b) / both))
        sin_phi = np.where(mag_in == 0, 0.0, np.where(mag_out == 0, -a / np.sqrt(mag_in), (b * z - w * a) / both))
    fsp = np.column_stack([-0.5 * ks * r_mag * theta * cos_phi, -0.5 * ks * r_mag * theta * sin_phi,
                           np.zeros(len(r))])
    fs = fs + _qrot(mq, fsp)
    return fr, np.linalg.norm(fs, axis=1)
