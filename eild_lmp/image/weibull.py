"""Two-parameter Weibull fit by maximum likelihood (the paper's appendix A, derived anew).

For data x_1..x_n > 0 and the density ``f(x) = (g/t) (x/t)^(g-1) exp(-(x/t)^g)``
(shape g, scale t) the log-likelihood is

    l(g, t) = n ln g - n g ln t + (g - 1) sum ln x - sum (x/t)^g.

``dl/dt = 0`` gives the scale for a given shape, ``t^g = sum x^g / n``, i.e.
``t = (sum x^g / n)^(1/g)``. Putting it back, ``dl/dg = 0`` becomes the profile
equation for the shape alone:

    h(g) = 1/g + (1/n) sum ln x - sum x^g ln x / sum x^g = 0,

    h'(g) = -1/g^2 - [sum x^g (ln x)^2 sum x^g - (sum x^g ln x)^2] / (sum x^g)^2.

The bracket is a variance (Cauchy-Schwarz), so ``h' < 0``: h falls from
+inf (g -> 0) to ``mean(ln x) - ln max(x) < 0`` (g -> inf), and the root is
unique. Newton's step subtracts ``h/h'``; it is kept inside a bracket that
bisection shrinks, so it always converges. (The paper's printed appendix has
``theta^(1/gamma)`` for the scale, adds the Newton step and writes the
derivative's denominator as ``sum x^gamma``; these are typos.) The data are
divided by their geometric mean first (the shape is unchanged, the scale
scales back), which keeps ``x^g`` finite for large shapes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from eild_lmp.errors import InputError


@dataclass(frozen=True)
class WeibullFit:
    """A fitted Weibull distribution.

    Attributes
    ----------
    shape, scale : float
    n : int
    iterations : int
        Newton iterations used.
    ks_statistic : float
        Kolmogorov-Smirnov distance between the data and the fit.
    shape_ci95 : tuple of float or None
        Bootstrap 95 % interval of the shape (percentiles), if computed.
    """

    shape: float
    scale: float
    n: int
    iterations: int
    ks_statistic: float
    shape_ci95: tuple[float, float] | None = None

    def pdf(self, x):
        x = np.asarray(x, float)
        k, t = self.shape, self.scale
        return (k / t) * (x / t) ** (k - 1) * np.exp(-((x / t) ** k))


def _check(x) -> np.ndarray:
    x = np.asarray(x, dtype=float).ravel()
    if x.size < 3:
        raise InputError(f"a Weibull fit needs at least 3 values, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise InputError("the data contain non-finite values")
    if np.any(x <= 0):
        raise InputError(f"Weibull data must be > 0; {int(np.sum(x <= 0))} values are not")
    if np.all(x == x[0]):
        raise InputError("all values are equal: the Weibull shape is unbounded")
    return x


def weibull_shape_mle(x, tol: float = 1e-13, max_iter: int = 200) -> tuple[float, float, int]:
    """Maximum-likelihood shape and scale.

    Parameters
    ----------
    x
        Positive data.
    tol
        Relative tolerance on the shape.
    max_iter
        Iteration cap.

    Returns
    -------
    shape, scale, iterations
    """
    x = _check(x)
    ref = math.exp(np.mean(np.log(x)))
    lx = np.log(x / ref)  # mean(lx) = 0
    mean_lx = 0.0

    def h_and_dh(g: float):
        w = np.exp(g * (lx - lx.max()))  # x^g up to a common factor, overflow-safe
        s0, s1, s2 = w.sum(), (w * lx).sum(), (w * lx * lx).sum()
        h = 1.0 / g + mean_lx - s1 / s0
        dh = -1.0 / g**2 - (s2 * s0 - s1 * s1) / (s0 * s0)
        return h, dh

    sd = float(np.std(lx))
    g = 1.2825 / sd if sd > 0 else 1.0  # Menon's moment estimate as the start
    lo, hi = 0.0, math.inf
    for it in range(1, max_iter + 1):
        h, dh = h_and_dh(g)
        if h > 0:
            lo = max(lo, g)
        else:
            hi = min(hi, g)
        step = h / dh
        new = g - step
        if not (lo < new < hi):  # leave the bracket: bisect (or expand) instead
            new = 0.5 * (lo + hi) if math.isfinite(hi) else 2.0 * max(g, lo)
        if abs(new - g) <= tol * max(abs(new), 1e-300):
            g = new
            break
        g = new
    else:
        raise InputError(f"the Weibull shape did not converge in {max_iter} iterations")
    w = np.exp(g * lx)
    scale = ref * float(np.mean(w)) ** (1.0 / g)
    return float(g), float(scale), it


def fit_weibull(x, bootstrap: int = 0, seed: int = 0) -> WeibullFit:
    """Fit a two-parameter Weibull distribution (location 0) by maximum likelihood.

    Parameters
    ----------
    x
        Positive data (at least 3 values, not all equal).
    bootstrap
        Number of bootstrap resamples for the 95 % interval of the shape (0: none).
    seed
        Seed of the bootstrap generator.

    Raises
    ------
    InputError
        Degenerate data.
    """
    from scipy import stats

    x = _check(x)
    shape, scale, it = weibull_shape_mle(x)
    ks = float(stats.kstest(x, stats.weibull_min(c=shape, scale=scale).cdf).statistic)
    ci = None
    if bootstrap:
        rng = np.random.default_rng(seed)
        shapes = []
        for _ in range(bootstrap):
            sample = rng.choice(x, size=len(x), replace=True)
            if np.all(sample == sample[0]):
                continue
            shapes.append(weibull_shape_mle(sample)[0])
        ci = (float(np.percentile(shapes, 2.5)), float(np.percentile(shapes, 97.5)))
    return WeibullFit(shape, scale, int(len(x)), it, ks, ci)
