"""The polygonal loader (fix eild/wall/polygon): one contact per prism, or one per facet as Yade.

A single sphere pressed by delta into a static 20-sided prism: at a face it feels kn delta; at the
prism's edge that points at the beam it feels kn delta from each of the two facets that share the
edge when contacts are per facet (Yade's Ig2_Facet_Sphere_ScGeom), once per prism otherwise; on a
side's diagonal (where its two triangles meet) likewise.
"""

import math

import numpy as np
import pytest

from eild_lmp.lammps import plugin as jcfpm_plugin
from eild_lmp.lammps import runtime as rt

pytestmark = pytest.mark.skipif(not jcfpm_plugin.available(), reason="jcfpm plugin not built")

RL, R, DELTA, NSEG = 5e-3, 1.5e-3, 2e-6, 20
YLO, YHI = -0.01, 0.01
EW, NUW, ES, NUS = 80e9, 0.45, 50e9, 0.3
KN = 2 * EW * (2 * R) * ES * R / (EW * 2 * R + ES * R)


def wall_force(centre, facets: bool = False, extra: str = "") -> np.ndarray:
    """Force of the sphere on the prism [N] after one force evaluation (``extra``: more fix keywords)."""
    centre = [float(c) for c in centre]
    lmp = rt.new_lammps(world=rt.mpi().COMM_SELF)
    try:
        lmp.command(jcfpm_plugin.load_command())
        for cmd in ("units si", "atom_style sphere", "boundary f f f",
                    "region box block -0.05 0.05 -0.05 0.05 -0.05 0.05", "create_box 1 box",
                    f"create_atoms 1 single {centre[0]!r} {centre[1]!r} {centre[2]!r}",
                    f"set atom 1 diameter {2 * R!r} density 5000", "timestep 1e-8",
                    f"fix w all eild/wall/polygon 0.0 0.0 {RL!r} {NSEG} 0.0 {YLO!r} {YHI!r} {EW!r} {NUW!r} "
                    f"{ES!r} {NUS!r} 0.5 static" + (" facets" if facets else "") + extra,
                    "run 0"):
            lmp.command(cmd)
        return np.array([lmp.extract_fix("w", 0, 1, k) for k in range(3)])
    finally:
        lmp.close()


def _face_point(t: float, s: float, y: float, out: float):
    """A point at height ``out`` above side 0 (vertices t=0 and t=2pi/n) at fraction s along it."""
    a = np.array([RL * math.sin(0.0), RL * math.cos(0.0)])
    b = np.array([RL * math.sin(2 * math.pi / NSEG), RL * math.cos(2 * math.pi / NSEG)])
    p = a + s * (b - a)
    mid = 0.5 * (a + b)  # the side's outward normal points along its midpoint
    n = mid / np.linalg.norm(mid)
    q = p + out * n
    return np.array([q[0], y, q[1]])


def test_at_the_edge_that_points_at_the_beam_two_facets_push():
    centre = np.array([0.0, 0.0, RL + R - DELTA])  # straight above the vertex at t = 0
    one = wall_force(centre, facets=False)
    two = wall_force(centre, facets=True)
    assert one[2] == pytest.approx(-KN * DELTA, rel=1e-9)  # the sphere pushes the prism down
    assert two[2] == pytest.approx(2 * one[2], rel=1e-9)


def test_on_a_face_one_facet_pushes():
    # near vertex k+1 at the low end: inside triangle (k+1 hi, k+1 lo, k lo), far from its diagonal
    centre = _face_point(0.0, 0.8, YLO + 0.25 * (YHI - YLO), R - DELTA)
    one = wall_force(centre, facets=False)
    per = wall_force(centre, facets=True)
    assert np.linalg.norm(one) == pytest.approx(KN * DELTA, rel=1e-6)
    np.testing.assert_allclose(per, one, rtol=1e-9, atol=1e-12)


def test_on_a_sides_diagonal_both_triangles_push():
    # the diagonal of side 0 runs from vertex 0 at ylo to vertex 1 at yhi: its midpoint is the face's centre
    centre = _face_point(0.0, 0.5, 0.5 * (YLO + YHI), R - DELTA)
    one = wall_force(centre, facets=False)
    per = wall_force(centre, facets=True)
    assert np.linalg.norm(per) == pytest.approx(2 * np.linalg.norm(one), rel=1e-6)


def test_a_bearing_pad_pushes_straight_down_across_its_width():
    # a sphere off the pad's centre, under its flat face: the contact normal is vertical
    pad = 4e-3
    centre = [1.5e-3, 0.0, RL + R - DELTA]
    lmp_force = wall_force(centre, extra=f" pad {pad!r}")
    assert lmp_force[0] == pytest.approx(0.0, abs=1e-9 * KN * DELTA)
    assert lmp_force[2] == pytest.approx(-KN * DELTA, rel=1e-9)
    # the same sphere against the prism without a pad misses its vertex: no contact at all
    assert np.allclose(wall_force(centre), 0.0)
