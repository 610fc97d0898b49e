"""Three-point bending: loader geometry and beam formulas (pure functions, SI).

Internal axes: x along the beam, y through its thickness, z up (the loading
direction). The two supports and the piston are cylinders along y. As in the
reference script, their radius is ``height / 15``, the support axes sit
``support_inset_radii`` radii in from the ends of the specimen's bounding box,
the piston is at mid-span, and each loader is translated along z until it
just touches the spheres (gap 0 up to floating point), so the deflection is
the piston displacement from the first step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BeamGeometry:
    """Loader positions of a three-point bending test.

    Attributes
    ----------
    loader_radius : float
        Radius of the supports and the piston [m].
    support_x : tuple of float
        x of the two support axes [m].
    support_z : tuple of float
        z of the two support axes [m] (below the beam).
    piston_x, piston_z : float
        Axis of the piston at the start [m] (above the beam).
    y_lo, y_hi : float
        Extent of the cylinders along y [m] (longer than the beam is thick).
    span : float
        Distance between the support axes [m].
    height, depth : float
        Beam height H and thickness B used in the strength formula [m].
    shape, segments : str, int
        ``"cylinder"``, ``"polygon"`` with ``segments`` sides, or ``"caps"`` (bearing caps: the
        spheres of a strip of each face move with their loader, :meth:`cap_members`).
    pad : float
        Width of the flat bearing face of each polygonal loader [m]; 0: none.
    cap_half_width, cap_depth : float
        Caps: half the strip's width along x, and how far below the face its spheres' surface may lie [m].
    """

    loader_radius: float
    support_x: tuple[float, float]
    support_z: tuple[float, float]
    piston_x: float
    piston_z: float
    y_lo: float
    y_hi: float
    span: float
    height: float
    depth: float
    shape: str = "cylinder"
    segments: int = 0
    pad: float = 0.0
    cap_half_width: float = 0.0
    cap_depth: float = 0.0

    def cap_members(self, positions: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Indices of the spheres of the bearing caps (``shape = "caps"``): support 1, support 2, piston.

        A cap is the strip of the face within ``cap_half_width`` of the loader's line along x whose
        spheres' outer surface lies within ``cap_depth`` of the face (the beam's lowest or highest
        sphere surface), across the whole thickness.
        """
        x, z = positions[:, 0], positions[:, 2]
        bottom, top = z - radii, z + radii
        low = bottom <= bottom.min() + self.cap_depth
        high = top >= top.max() - self.cap_depth

        def strip(xc, face):
            return np.flatnonzero(face & (np.abs(x - xc) <= self.cap_half_width))

        return strip(self.support_x[0], low), strip(self.support_x[1], low), strip(self.piston_x, high)

    def flexural_strength(self, load: float) -> float:
        """Nominal tensile (flexural) strength ``3 P S / (2 B H^2)`` [Pa] for a load P [N]."""
        return 3.0 * load * self.span / (2.0 * self.depth * self.height**2)


def loader_contact_lines(geometry: BeamGeometry) -> np.ndarray:
    """(x, z) of the three lines where the loaders touch the beam [m]: support 1, support 2, piston."""
    r = geometry.loader_radius
    return np.array([
        [geometry.support_x[0], geometry.support_z[0] + r],
        [geometry.support_x[1], geometry.support_z[1] + r],
        [geometry.piston_x, geometry.piston_z - r],
    ])


def distance_to_loaders(x: np.ndarray, z: np.ndarray, geometry: BeamGeometry) -> np.ndarray:
    """Distance in the x-z plane from each point to the nearest loader contact [m].

    The contact is the line where the loader touches the beam face, or with a
    bearing pad the strip of the pad's width there.
    """
    lines = loader_contact_lines(geometry)
    x, z = np.asarray(x, float), np.asarray(z, float)
    if not len(x):
        return np.empty(0)
    dx = np.abs(x[:, None] - lines[None, :, 0])
    if geometry.pad:
        dx = np.maximum(dx - 0.5 * geometry.pad, 0.0)
    return np.hypot(dx, z[:, None] - lines[None, :, 1]).min(axis=1)


def _touching_z(px, pz, pr, x_axis, radius, above: bool) -> float:
    """z of a cylinder axis at ``x_axis`` that just touches the nearest sphere.

    A sphere (px, pz, pr) constrains the axis to lie at least ``radius + pr``
    away in the x-z plane; the axis is moved down (supports) or up (piston)
    from infinity until the first sphere touches it.
    """
    reach = radius + pr
    dx = px - x_axis
    near = np.abs(dx) < reach
    if not np.any(near):
        raise ValueError(f"no sphere within reach of a loader at x = {x_axis:.6g} m")
    h = np.sqrt(reach[near] ** 2 - dx[near] ** 2)
    return float(np.max(pz[near] + h)) if above else float(np.min(pz[near] - h))


def polygon_vertices(xc: float, zc: float, radius: float, segments: int, phase: float = 0.0,
                     pad: float = 0.0) -> np.ndarray:
    """Vertices (x, z) of a loader prism: ``(xc + R sin t_k, zc + R cos t_k)``, ``t_k = phase + 2 pi k / n``.

    With phase 0 a vertex points up (+z) and, for an even count, one points down:
    Yade's facetCylinder axis along the thickness. With a bearing pad of width
    ``pad`` (even count) it is the convex hull of two such polygons ``pad``
    apart along x: flat faces of that width on top and at the bottom (the
    plugin's ``pad`` keyword builds the same).
    """
    if not pad:
        t = phase + 2.0 * np.pi * np.arange(segments) / segments
        return np.column_stack([xc + radius * np.sin(t), zc + radius * np.cos(t)])
    if segments % 2:
        raise ValueError("a bearing pad needs an even number of sides")
    right = phase + 2.0 * np.pi * np.arange(segments // 2 + 1) / segments
    left = phase + 2.0 * np.pi * np.arange(segments // 2, segments + 1) / segments
    v = np.vstack([np.column_stack([0.5 * pad + radius * np.sin(right), radius * np.cos(right)]),
                   np.column_stack([-0.5 * pad + radius * np.sin(left), radius * np.cos(left)])])
    return v + np.array([xc, zc])


def polygon_clearance(px, pz, pr, vertices: np.ndarray) -> np.ndarray:
    """Distance from each sphere surface to a polygon's boundary (negative if overlapping)."""
    a = vertices
    b = np.roll(vertices, -1, axis=0)
    p = np.column_stack([px, pz])
    best = np.full(len(px), np.inf)
    for (ax, az), (bx, bz) in zip(a, b):
        e = np.array([bx - ax, bz - az])
        t = np.clip(((p[:, 0] - ax) * e[0] + (p[:, 1] - az) * e[1]) / (e @ e), 0.0, 1.0)
        d = np.hypot(p[:, 0] - (ax + t * e[0]), p[:, 1] - (az + t * e[1]))
        best = np.minimum(best, d)
    return best - pr


def _touching_z_stadium(px, pz, pr, x_axis, radius, half_width, above: bool) -> float:
    """As :func:`_touching_z` for the hull of two circles ``2 half_width`` apart along x."""
    dx = np.maximum(np.abs(px - x_axis) - half_width, 0.0)
    reach = radius + pr
    near = dx < reach
    h = np.sqrt(reach[near] ** 2 - dx[near] ** 2)
    return float(np.max(pz[near] + h)) if above else float(np.min(pz[near] - h))


def _touching_z_polygon(px, pz, pr, x_axis, radius, segments, above: bool, pad: float = 0.0) -> float:
    """z of a polygon prism's axis that just touches the nearest sphere (bisection).

    The polygon lies between its inscribed and circumscribed circles (with a
    pad: their hulls), so the answer lies between the touching positions of
    those two.
    """
    inner = radius * np.cos(np.pi / segments)
    if pad:
        z_in = _touching_z_stadium(px, pz, pr, x_axis, inner, 0.5 * pad, above)
        z_out = _touching_z_stadium(px, pz, pr, x_axis, radius, 0.5 * pad, above)
    else:
        z_in = _touching_z(px, pz, pr, x_axis, inner, above)
        z_out = _touching_z(px, pz, pr, x_axis, radius, above)
    lo, hi = sorted((z_in, z_out))
    near = np.abs(px - x_axis) < radius + 0.5 * pad + pr
    f = lambda z: float(np.min(polygon_clearance(px[near], pz[near], pr[near],  # noqa: E731
                                                 polygon_vertices(x_axis, z, radius, segments, pad=pad))))
    # above: clearance grows with z; below: it falls with z
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0) == above:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-15:
            break
    return hi if above else lo


def loader_radius_and_inset(height: float, loader_radius: float | None, support_inset_radii: float,
                            shape: str = "cylinder", cap_width: float = 0.0) -> tuple[float, float]:
    """The loaders' radius and the support axes' distance from the beam's ends (any one length unit).

    ``loader_radius`` None gives height / 15; with ``shape = "caps"`` the supports lie at least half a
    cap width in, so that a support's cap lies on the beam.
    """
    rc = height / 15.0 if loader_radius is None else float(loader_radius)
    inset = max(support_inset_radii * rc, 0.5 * cap_width) if shape == "caps" else support_inset_radii * rc
    return rc, inset


def three_point_bending(
    positions: np.ndarray,
    contact_radii: np.ndarray,
    loader_radius: float | None = None,
    support_inset_radii: float = 2.0,
    radii: np.ndarray | None = None,
    shape: str = "cylinder",
    segments: int = 20,
    pad_radii: float = 0.0,
    cap_width: float = 0.0,
) -> BeamGeometry:
    """Place the supports and the piston around a specimen.

    Parameters
    ----------
    positions
        Sphere centres (N, 3) [m].
    contact_radii
        Radii the loaders touch [m].
    loader_radius
        Loader radius [m]; ``None`` gives height / 15.
    support_inset_radii
        Support axes this many loader radii in from the ends.
    radii
        True radii for the bounding box that sets height, span and thickness
        (as the reference script does); default ``contact_radii``.
    shape, segments
        ``"cylinder"``, or ``"polygon"`` prisms of ``segments`` sides (Yade's facetCylinder).
    pad_radii
        Width of a flat bearing face on each polygonal loader [loader radii] (0: none).
    cap_width
        ``shape = "caps"``: width of each bearing cap along the beam [m]; the support axes then lie at
        least half of it in from the ends, so that a support's cap lies on the beam.
    """
    r_box = contact_radii if radii is None else radii
    lo = (positions - r_box[:, None]).min(axis=0)
    hi = (positions + r_box[:, None]).max(axis=0)
    length, depth, height = hi - lo
    rc, inset = loader_radius_and_inset(height, loader_radius, support_inset_radii, shape, cap_width)
    pad = pad_radii * rc
    x1 = lo[0] + inset
    x2 = hi[0] - inset
    xm = 0.5 * (lo[0] + hi[0])
    if x2 <= x1:
        raise ValueError("the supports overlap: the beam is too short for its loaders")
    px, pz, pr = positions[:, 0], positions[:, 2], contact_radii
    if pad and shape != "polygon":
        raise ValueError("a bearing pad needs polygonal loaders")
    if shape == "caps":
        # virtual loader axes one radius off the faces: the contact lines are the faces themselves
        z1 = z2 = float((pz - pr).min() - rc)
        zp = float((pz + pr).max() + rc)
    elif shape == "polygon":
        z1 = _touching_z_polygon(px, pz, pr, x1, rc, segments, above=False, pad=pad)
        z2 = _touching_z_polygon(px, pz, pr, x2, rc, segments, above=False, pad=pad)
        zp = _touching_z_polygon(px, pz, pr, xm, rc, segments, above=True, pad=pad)
    else:
        z1 = _touching_z(px, pz, pr, x1, rc, above=False)
        z2 = _touching_z(px, pz, pr, x2, rc, above=False)
        zp = _touching_z(px, pz, pr, xm, rc, above=True)
    # Yade's facetCylinder is 1.2 times as long as the beam is thick
    margin = 0.1 * depth
    return BeamGeometry(
        loader_radius=float(rc),
        support_x=(float(x1), float(x2)),
        support_z=(z1, z2),
        piston_x=float(xm),
        piston_z=zp,
        y_lo=float(lo[1] - margin),
        y_hi=float(hi[1] + margin),
        span=float(x2 - x1),
        height=float(height),
        depth=float(depth),
        shape=shape,
        segments=int(segments) if shape == "polygon" else 0,
        pad=float(pad),
        cap_half_width=0.5 * float(cap_width),
        cap_depth=float(r_box.max()) if shape == "caps" else 0.0,
    )


def flexural_period(span: float, height: float, young: float, density: float) -> float:
    """First flexural period of a simply supported beam [s].

    Euler-Bernoulli: ``T1 = 2 S^2 sqrt(12) / (pi H vp)`` with ``vp = sqrt(E / rho)``.
    It sets the smoothing window of the stop rule; the bonded assembly is
    softer than ``E`` suggests, so this is an estimate (the reference used
    ``2.1 S^2 / (H vp)``, 5 % shorter).
    """
    vp = math.sqrt(young / density)
    return 2.0 * span**2 * math.sqrt(12.0) / (math.pi * height * vp)
