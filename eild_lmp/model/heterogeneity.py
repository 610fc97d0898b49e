"""The per-bond cross-section factor alpha_w and how it enters the bond area.

alpha_w is drawn once per bond, in the bond order of the specimen (sorted
``(id1, id2)``), from a seeded generator, then *clamped* to
``[cutoff_min, cutoff_max]`` exactly as Yade clamps its own Weibull draw
(values outside are set to the cutoff, not redrawn). A Weibull shape of
``inf`` is the homogeneous model: alpha_w = 1 for every bond.

The area rule is kept here, in one place (:func:`cross_section`):

* ``"radius"`` (Yade 2023.02a, the default): ``A = pi (alpha_w r_min)^2``;
* ``"area"`` (the paper's equation 12): ``A = alpha_w pi r_min^2``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from eild_lmp._arrays import PairIndex

from eild_lmp.errors import InputError


def draw_alpha(
    n: int,
    shape: float,
    scale: float = 1.0,
    cutoff_min: float = 0.1,
    cutoff_max: float = 10.0,
    seed: int = 12345,
) -> np.ndarray:
    """Draw alpha_w for ``n`` bonds from a clamped Weibull distribution.

    Parameters
    ----------
    n
        Number of bonds.
    shape
        Weibull shape k > 0; ``math.inf`` gives alpha_w = 1 (no heterogeneity).
    scale
        Weibull scale lambda > 0.
    cutoff_min, cutoff_max
        Clamp bounds: draws outside are set to the bound.
    seed
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    ndarray, shape (n,)
        alpha_w [-].
    """
    if math.isinf(shape):
        return np.ones(n)
    if not shape > 0 or not scale > 0:
        raise InputError(f"Weibull shape and scale must be > 0, got {shape}, {scale}")
    rng = np.random.default_rng(seed)
    return np.clip(rng.weibull(shape, n) * scale, cutoff_min, cutoff_max)


def draw_empirical(
    n: int, lengths: np.ndarray, cutoff_min: float, cutoff_max: float, seed: int
) -> np.ndarray:
    """Draw alpha_w by resampling measured edge lengths normalised by their mean.

    Parameters
    ----------
    n
        Number of bonds.
    lengths
        Measured grain edge-interaction lengths (any unit).
    cutoff_min, cutoff_max
        Clamp bounds.
    seed
        Seed of ``numpy.random.default_rng``.
    """
    lengths = np.asarray(lengths, float)
    if lengths.size < 3 or not np.all(lengths > 0):
        raise InputError("empirical sampling needs at least 3 positive edge lengths")
    rng = np.random.default_rng(seed)
    return np.clip(rng.choice(lengths / lengths.mean(), size=n, replace=True), cutoff_min, cutoff_max)


def cross_section(alpha: np.ndarray, r_min: np.ndarray, rule: str = "radius") -> np.ndarray:
    """Bond cross-section area [m^2] from alpha_w and the smaller radius.

    Parameters
    ----------
    alpha
        alpha_w per bond [-].
    r_min
        ``min(Ra, Rb)`` per bond [m].
    rule
        ``"radius"``: ``pi (alpha r_min)^2`` (Yade); ``"area"``: ``alpha pi r_min^2`` (paper eq. 12).
    """
    if rule == "radius":
        return np.pi * (alpha * r_min) ** 2
    if rule == "area":
        return alpha * np.pi * r_min**2
    raise InputError(f"unknown area rule {rule!r} (expected 'radius' or 'area')")


# alpha_w scales the bond radius (alpha_w x the smaller sphere's radius); a file value above this
# is no rock's heterogeneity (generated fields are clamped at [heterogeneity] cutoff_max, 10 by
# default; Yade's files stay below 3) but a unit or column mistake, and 1e300 gave inf strengths
ALPHA_MAX = 1000.0


def read_alpha_file(path: str | Path, pairs_i: np.ndarray, pairs_j: np.ndarray) -> np.ndarray:
    """Read ``id1 id2 alpha`` lines (0-based particle indices) and map them onto bonds.

    Parameters
    ----------
    path
        Text file, ``#`` comments allowed.
    pairs_i, pairs_j
        The specimen's bonds (``i < j``), in bond order.

    Returns
    -------
    ndarray
        alpha_w per bond, in bond order.

    Raises
    ------
    InputError
        A malformed line, a pair that is not a bond of the specimen (naming the
        line), a pair given twice (naming both lines), a bond with no alpha, or an alpha
        that is not finite, not positive or above :data:`ALPHA_MAX`.
    """
    path = Path(path)
    n_particles = int(max(pairs_i.max(initial=-1), pairs_j.max(initial=-1))) + 1
    index = PairIndex(pairs_i, pairs_j, n_particles)
    alpha = np.full(len(pairs_i), np.nan)
    # a well-formed file is parsed in C (0.49 s -> 0.05 s for the paper beam's 125 687 lines); any
    # problem sends it through the line-by-line reader, which names the offending line
    rows = _alpha_rows_fast(path)
    bond = None if rows is None else _bond_of(index, n_particles, rows[1], rows[2])
    if bond is None or np.any(bond < 0):
        rows = _alpha_rows(path)
        bond = _bond_of(index, n_particles, rows[1], rows[2])
    lineno, a, b, val = rows
    if len(bond):
        if np.any(bond < 0):
            k = int(np.flatnonzero(bond < 0)[0])
            raise InputError(
                f"line {lineno[k]}: pair ({a[k]}, {b[k]}) is not a bond of this specimen "
                "(wrong packing or interaction_range?)",
                str(path),
            )
        order = np.argsort(bond, kind="stable")
        twice = np.flatnonzero(bond[order][1:] == bond[order][:-1])
        if len(twice):
            if lineno is None:    # the fast reader keeps no line numbers
                lineno = _alpha_rows(path)[0]
            first, again = sorted((int(order[twice[0]]), int(order[twice[0] + 1])))
            raise InputError(f"line {lineno[again]}: pair ({a[again]}, {b[again]}) is given again (first on "
                             f"line {lineno[first]}); give each bond's alpha once", str(path))
        alpha[bond] = val
    missing = np.flatnonzero(np.isnan(alpha))
    if len(missing):
        k = missing[0]
        raise InputError(
            f"{len(missing)} bonds have no alpha, e.g. ({pairs_i[k]}, {pairs_j[k]})", str(path)
        )
    return alpha


def _bond_of(index: PairIndex, n_particles: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Bond index of each pair (a, b), -1 where it is not a bond (or lies outside the packing)."""
    if not len(a):
        return np.empty(0, np.int64)
    outside = (np.minimum(a, b) < 0) | (np.maximum(a, b) >= n_particles)
    return np.where(outside, -1, index.find(np.clip(a, 0, None), np.clip(b, 0, None)))


def _alpha_rows_fast(path: Path):
    """``(None, id1, id2, alpha)`` of a well-formed alpha file via pandas' C parser, else None."""
    import pandas as pd

    # the doubles must be those of Python's float() of each token: pandas 3's parser gives them
    # (checked on 2.4 million values written by repr, %.16g, %.17g and %.20e) and deprecates the
    # option that earlier versions need for it
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    try:
        df = pd.read_csv(path, sep=r"\s+", comment="#", header=None, engine="c",
                         dtype={0: np.int64, 1: np.int64, 2: np.float64}, encoding="utf-8", **exact)
    except Exception:  # noqa: BLE001 - anything unusual is for the careful reader to name
        return None
    if df.shape[1] != 3 or not len(df):
        return None
    val = df[2].to_numpy()
    if not (np.isfinite(val).all() and (val > 0).all() and (val <= ALPHA_MAX).all()):
        return None
    return None, df[0].to_numpy(), df[1].to_numpy(), val


def _alpha_rows(path: Path):
    """``(line numbers, id1, id2, alpha)`` of an alpha file, line by line; InputError names a bad line."""
    from eild_lmp._io import data_lines

    rows = []  # line number, id1, id2, alpha
    for lineno, body in data_lines(path, "alpha file"):
        parts = body.split()
        if len(parts) != 3:
            raise InputError(f"line {lineno}: expected 'id1 id2 alpha', got {body!r}", str(path))
        try:
            a, b, val = int(parts[0]), int(parts[1]), float(parts[2])
        except ValueError:
            raise InputError(f"line {lineno}: not 'int int float': {body!r}", str(path)) from None
        if not (math.isfinite(val) and val > 0):
            raise InputError(f"line {lineno}: alpha must be a finite number > 0, got {val}", str(path))
        if val > ALPHA_MAX:
            raise InputError(f"line {lineno}: alpha = {val:g} is above {ALPHA_MAX:g} (a bond radius of "
                             f"{val:g} sphere radii): a unit or column mistake?", str(path))
        rows.append((lineno, a, b, val))
    if not rows:
        return np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0)
    return tuple(np.array(c) for c in zip(*rows))


def load_eild(path: str | Path) -> dict:
    """Read an ``eild.json`` written by ``eild-lmp eild`` (shape, scale, edge lengths)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read EILD result: {err}", str(path)) from None
    for key in ("shape", "scale"):
        if not isinstance(data.get(key), (int, float)) or not data[key] > 0:
            raise InputError(f"'{key}' must be a positive number", str(path))
    return data
