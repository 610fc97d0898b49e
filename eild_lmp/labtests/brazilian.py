"""The Brazilian (indirect tension) test: its strength formula and its validity check (pure numpy)."""

from __future__ import annotations

import math

import numpy as np

from eild_lmp.errors import InputError


def brazilian_strength(peak_load_N: float, diameter_m: float, thickness_m: float) -> float:
    """BTS = 2 P / (pi D t) [Pa] (ISRM 1978), for a disc of diameter D and thickness t loaded across D."""
    if not (diameter_m > 0 and thickness_m > 0):
        raise InputError(f"disc diameter and thickness must be > 0, got {diameter_m} and {thickness_m} m")
    return 2.0 * peak_load_N / (math.pi * diameter_m * thickness_m)


def centre_initiation(break_xz_m, diameter_m: float, first: int = 20, central_fraction: float = 0.5,
                      min_share: float = 0.5) -> dict:
    """Whether the crack started at the centre: a valid Brazilian test.

    Parameters
    ----------
    break_xz_m
        Positions of the breaks in the disc's plane, in break order, relative to its
        centre (x across the load, z along it) [m], shape (n, 2).
    diameter_m
        Disc diameter [m].
    first
        How many first breaks to look at.
    central_fraction
        The first breaks must lie within this fraction of the radius of the centre
        along the loaded diameter (ISRM: the crack starts in the centre and runs to the
        jaws; one that starts at a jaw measures crushing, not tension).
    min_share
        Share of the first breaks that must be central for a valid test.

    Returns
    -------
    dict
        ``valid`` (bool), ``central_share`` (share of the first breaks within the
        central part), ``first_breaks`` (how many were looked at).
    """
    xz = np.asarray(break_xz_m, dtype=float).reshape(-1, 2)[:first]
    if len(xz) == 0:
        return {"valid": False, "central_share": float("nan"), "first_breaks": 0}
    r = 0.5 * diameter_m
    central = np.abs(xz[:, 1]) <= central_fraction * r
    share = float(central.mean())
    return {"valid": bool(share >= min_share), "central_share": share, "first_breaks": int(len(xz))}
