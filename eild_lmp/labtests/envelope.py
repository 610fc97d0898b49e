"""Failure envelopes from peak strengths at several confinements (pure numpy).

Given the principal stresses at failure, ``sigma_1`` against the confinement ``sigma_3``
(compression positive, Pa; a UCS test is ``sigma_3 = 0``):

* **Mohr-Coulomb**: ``sigma_1 = sigma_c + k sigma_3`` fitted by least squares, with
  ``k = (1 + sin phi) / (1 - sin phi)`` and ``c = sigma_c / (2 sqrt k)`` (Jaeger, Cook and
  Zimmerman 2007, sec. 4.5): the friction angle and the cohesion of the envelope.
* **Hoek-Brown** for intact rock, ``sigma_1 = sigma_3 + sigma_ci sqrt(m_i sigma_3 / sigma_ci + 1)``,
  fitted as Hoek and Brown (1980) and Hoek's RocData do: a straight line through
  ``(sigma_1 - sigma_3)^2 = m_i sigma_ci sigma_3 + sigma_ci^2``, whose intercept gives
  ``sigma_ci`` and whose slope gives ``m_i``.

Each fit reports its coefficient of determination and, with at least three points, the
standard errors of its parameters from the least-squares covariance (propagated to phi,
c and m_i to first order), so that an envelope from a few specimens says how well it is
known.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from eild_lmp.errors import InputError


@dataclass(frozen=True)
class MohrCoulomb:
    """A Mohr-Coulomb envelope ``sigma_1 = sigma_c + k sigma_3``.

    Attributes
    ----------
    friction_deg, cohesion_Pa, sigma_c_Pa, k : float
        phi [deg], c [Pa], the intercept (the envelope's UCS) [Pa] and the slope [-].
    friction_se_deg, cohesion_se_Pa : float
        Their standard errors (nan with two points).
    r2 : float
        Coefficient of determination of the fit.
    n : int
        Points fitted.
    """

    friction_deg: float
    cohesion_Pa: float
    sigma_c_Pa: float
    k: float
    friction_se_deg: float
    cohesion_se_Pa: float
    r2: float
    n: int


@dataclass(frozen=True)
class HoekBrown:
    """An intact-rock Hoek-Brown envelope.

    Attributes
    ----------
    m_i, sigma_ci_Pa : float
        The material constant [-] and the uniaxial strength of the envelope [Pa].
    m_i_se, sigma_ci_se_Pa : float
        Their standard errors (nan with two points).
    r2 : float
        Coefficient of determination of the linearised fit.
    n : int
        Points fitted.
    """

    m_i: float
    sigma_ci_Pa: float
    m_i_se: float
    sigma_ci_se_Pa: float
    r2: float
    n: int

    def sigma1(self, sigma3) -> np.ndarray:
        """The envelope's ``sigma_1`` at ``sigma_3`` [Pa]."""
        s3 = np.asarray(sigma3, float)
        return s3 + self.sigma_ci_Pa * np.sqrt(np.maximum(self.m_i * s3 / self.sigma_ci_Pa + 1.0, 0.0))


def _points(sigma3, sigma1) -> tuple[np.ndarray, np.ndarray]:
    s3, s1 = np.asarray(sigma3, float), np.asarray(sigma1, float)
    if s3.shape != s1.shape or s3.ndim != 1:
        raise InputError("sigma_3 and sigma_1 must be two lists of equal length")
    ok = np.isfinite(s3) & np.isfinite(s1)
    s3, s1 = s3[ok], s1[ok]
    if len(np.unique(s3)) < 2:
        raise InputError(f"a failure envelope needs peaks at two confinements at least (got {sorted(set(s3.tolist()))})")
    if np.any(s3 < 0) or np.any(s1 <= s3):
        raise InputError("each point needs sigma_3 >= 0 and sigma_1 > sigma_3 (compression positive)")
    return s3, s1


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, float, np.ndarray, float]:
    """Least squares ``y = a + b x``: a, b, their covariance (nan with two points) and r^2."""
    design = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    dof = len(x) - 2
    cov = (float(resid @ resid) / dof * np.linalg.inv(design.T @ design)) if dof > 0 else np.full((2, 2), np.nan)
    sst = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - float(resid @ resid) / sst if sst > 0 else float("nan")
    return float(coef[0]), float(coef[1]), cov, r2


def fit_mohr_coulomb(sigma3, sigma1) -> MohrCoulomb:
    """Mohr-Coulomb's friction angle and cohesion from peaks at several confinements [Pa].

    Raises
    ------
    InputError
        Fewer than two confinements, or a slope ``k <= 1`` (no positive friction angle).
    """
    s3, s1 = _points(sigma3, sigma1)
    a, k, cov, r2 = _line(s3, s1)
    if k <= 1.0 or a <= 0.0:
        raise InputError(f"the peaks give sigma_1 = {a / 1e6:.4g} MPa + {k:.4g} sigma_3: no Mohr-Coulomb envelope "
                         "with a positive friction angle and cohesion")
    sin_phi = (k - 1.0) / (k + 1.0)
    phi = math.asin(sin_phi)
    c = a / (2.0 * math.sqrt(k))
    # first-order propagation: dphi/dk = 1 / ((k + 1) sqrt k); dc/da = 1 / (2 sqrt k), dc/dk = -a / (4 k^1.5)
    dphi = 1.0 / ((k + 1.0) * math.sqrt(k))
    grad_c = np.array([1.0 / (2.0 * math.sqrt(k)), -a / (4.0 * k ** 1.5)])
    phi_se = math.degrees(dphi * math.sqrt(cov[1, 1])) if np.isfinite(cov[1, 1]) else float("nan")
    c_se = math.sqrt(float(grad_c @ cov @ grad_c)) if np.all(np.isfinite(cov)) else float("nan")
    return MohrCoulomb(math.degrees(phi), c, a, k, phi_se, c_se, r2, len(s3))


def fit_hoek_brown(sigma3, sigma1) -> HoekBrown:
    """Hoek-Brown's m_i and sigma_ci of intact rock from peaks at several confinements [Pa].

    Raises
    ------
    InputError
        Fewer than two confinements, or a fit without a positive ``sigma_ci^2`` or ``m_i``.
    """
    s3, s1 = _points(sigma3, sigma1)
    a, b, cov, r2 = _line(s3, (s1 - s3) ** 2)
    if a <= 0.0 or b <= 0.0:
        raise InputError("the peaks give no Hoek-Brown envelope with a positive sigma_ci and m_i "
                         f"((sigma_1 - sigma_3)^2 = {a:.4g} + {b:.4g} sigma_3)")
    sci = math.sqrt(a)
    mi = b / sci
    if np.all(np.isfinite(cov)):
        sci_se = math.sqrt(cov[0, 0]) / (2.0 * sci)
        # m_i = b a^-1/2: dm/da = -b / (2 a^1.5), dm/db = a^-1/2
        g = np.array([-b / (2.0 * a ** 1.5), 1.0 / sci])
        mi_se = math.sqrt(float(g @ cov @ g))
    else:
        sci_se = mi_se = float("nan")
    return HoekBrown(mi, sci, mi_se, sci_se, r2, len(s3))


__all__ = ["MohrCoulomb", "HoekBrown", "fit_mohr_coulomb", "fit_hoek_brown"]
