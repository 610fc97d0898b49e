"""Flat rigid platens above and below a specimen (UCS, Brazilian): geometry and deck lines.

A platen is the plugin's ``fix eild/wall/polygon`` as a square prism along y turned
45 degrees (a flat face up and one down), so that it touches the spheres with the same
sphere-facet contact law as the three-point-bending loaders (Yade's). Its half-width
is 0.75 of the specimen's larger lateral extent: every sphere of the end faces meets
the flat face, none its edges. The upper platen moves down at the piston speed from
step 0, the lower one is fixed; each is placed so that its face just touches the
spheres (gap 0 up to floating point), so the displacement is the upper platen's
travel from the first step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from eild_lmp.loadings.base import repr_float as _g


@dataclass(frozen=True)
class Platens:
    """Two flat platens along z.

    Attributes
    ----------
    xc, yc : float
        The specimen's axis in the x-y plane [m].
    z_bottom, z_top : float
        The platens' faces at the start (the spheres' extent along z) [m].
    half_width : float
        Half-width of each flat face along x [m]; it spans ``y_lo..y_hi`` along y.
    y_lo, y_hi : float
        [m]
    height : float
        Specimen height between the platens, ``z_top - z_bottom`` [m].
    width, depth : float
        The spheres' extent along x and y [m].
    """

    xc: float
    yc: float
    z_bottom: float
    z_top: float
    half_width: float
    y_lo: float
    y_hi: float
    height: float
    width: float
    depth: float

    @property
    def prism_radius(self) -> float:
        """Circumradius of the square prism whose flat face has this half-width [m]."""
        return self.half_width * math.sqrt(2.0)


def distance_to_platens(points: np.ndarray, g: Platens) -> np.ndarray:
    """Distance along z from each point (n, 3) to the nearer platen face at the start [m]."""
    z = np.asarray(points, float)[:, 2]
    return np.minimum(np.abs(z - g.z_bottom), np.abs(g.z_top - z))


def place_platens(positions: np.ndarray, contact_radii: np.ndarray, box: np.ndarray) -> Platens:
    """Platens just touching the spheres, centred on the axis of the box the specimen was cut from."""
    lo = (positions - contact_radii[:, None]).min(axis=0)
    hi = (positions + contact_radii[:, None]).max(axis=0)
    width, depth, height = hi - lo
    half = 0.75 * max(width, depth)
    margin = 0.25 * depth
    return Platens(xc=float(0.5 * box[0]), yc=float(0.5 * box[1]), z_bottom=float(lo[2]), z_top=float(hi[2]),
                   half_width=float(half), y_lo=float(lo[1] - margin), y_hi=float(hi[1] + margin),
                   height=float(height), width=float(width), depth=float(depth))


def platen_lines(plan, servo: tuple[str, float, float, float] | None = None) -> str:
    """The two platens, ``v_pz`` (the upper one's travel), ``v_pload`` and ``v_react``.

    ``servo = (variable, vmax, until, scale)`` holds the upper platen at the force of the
    equal-style variable until the time ``until`` [s] (the plugin's ``servo`` keyword; a stage
    before the loading, e.g. the triaxial test's confinement); it moves at the piston speed after.
    """
    g = plan.geometry
    r = g.prism_radius
    common = (f"{_g(r)} 4 {_g(math.pi / 4)} {_g(g.y_lo)} {_g(g.y_hi)} {_g(plan.wall_young)} "
              f"{_g(plan.wall_ks_over_kn)} {_g(plan.young)} {_g(plan.sphere_ks_over_kn)} {_g(plan.wall_mu)}")
    facets = bottom = " facets" if plan.loader_facets else ""
    moves = "from step 0"
    if servo:
        var, vmax, until, scale = servo
        facets += f" servo {var} {_g(vmax)} {_g(until)} {_g(scale)}"
        moves = (f"from {until:.6g} s (before, it is held at the force v_{var} at up to {vmax:.6g} m/s)")
    return f"""\
# ---- flat rigid platens: square prisms along y turned 45 degrees (a flat face {2 * g.half_width * 1e3:.6g} mm
# wide towards the specimen{", two triangular facets each, as Yade" if plan.loader_facets else ""}), Yade's sphere-facet contact law (fix eild/wall/polygon of the plugin), just touching
# the spheres; the upper platen moves down at {plan.piston_velocity} m/s {moves}, the lower one is fixed
variable        pz equal -{_g(plan.piston_velocity)}*step*dt
fix             w_top all eild/wall/polygon {_g(g.xc)} {_g(g.z_top + g.half_width)} {common} vz -{_g(plan.piston_velocity)}{facets}
fix             w_bot all eild/wall/polygon {_g(g.xc)} {_g(g.z_bottom - g.half_width)} {common} static{bottom}
# load = force of the spheres on the upper platen (+z, compression); reaction = force of the lower platen on them
variable        pload equal f_w_top[3]
variable        react equal -f_w_bot[3]
"""


def held_end_lines(plan, group: str, lateral: str, what: str, body: str = "specimen") -> str:
    """Two groups of end spheres (``{group}_lo``, ``{group}_hi``) driven along z: ``v_pz``, ``v_pload``, ``v_react``.

    The upper one moves down at the piston speed from step 0, the lower one is held. With
    ``lateral = "fixed"`` both are moved rigidly (``fix move``: held across the load, not
    rotating; the groups are left out of the integration). With ``"free"`` only their z motion
    is imposed: they stay in the integration, damped and rotating like every other sphere,
    with the z force zeroed and the z velocity set (Yade's ``blockedDOFs = "z"``), and the load
    is the z force ``fix setforce`` took off them.
    """
    v = _g(plan.piston_velocity)
    if lateral == "fixed":
        return f"""\
# ---- the upper {what} moves down at {plan.piston_velocity} m/s from step 0, the lower one is held
variable        pz equal -{v}*step*dt
fix             hold {group}_lo move linear 0.0 0.0 0.0
fix             push {group}_hi move linear 0.0 0.0 -{v}
# load = the {body}'s push on the upper {what} (compression positive); reaction = its push on the lower one
compute         f_hi {group}_hi reduce sum fz
compute         f_lo {group}_lo reduce sum fz
variable        pload equal c_f_hi
variable        react equal -c_f_lo
"""
    return f"""\
# ---- the upper {what} moves down at {plan.piston_velocity} m/s from step 0, the lower one is held, along z only:
# across the load their spheres move and rotate under their bonds, damped as the others (Yade's blockedDOFs "z")
variable        pz equal -{v}*step*dt
velocity        {group}_lo set NULL NULL 0.0
velocity        {group}_hi set NULL NULL -{v}
fix             hold {group}_lo setforce NULL NULL 0.0
fix             push {group}_hi setforce NULL NULL 0.0
# load = the z force taken off the upper {what} (the {body}'s push, compression positive); reaction = the lower one's
variable        pload equal f_push[3]
variable        react equal -f_hold[3]
"""
