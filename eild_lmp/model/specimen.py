"""The bonded heterogeneous specimen: packing + bonds + per-bond coefficients.

:func:`build_specimen` is the single entry from a :class:`~eild_lmp.scene.Scene`
to a :class:`Specimen`. It is deterministic: the same scene and seeds give a
bit-identical specimen on any machine and any number of MPI ranks (it is built
serially, in numpy).

Overlaps in packing files. Yade's randomDensePack leaves bonded spheres
overlapping by up to a few micrometres (several times a bond's failure
stretch). Yade does not notice, because its contacts are measured from the
distance at bonding; a LAMMPS pair contact measured from R1 + R2 would push such
a pair apart the moment its bond breaks. eild-lmp therefore gives every sphere a
*contact radius* ``s r`` with the largest uniform ``s <= 1`` that removes all
overlaps; masses, inertia and bond geometry keep the true radii (LAMMPS gets
the contact diameter and a density scaled by ``1/s^3``, so the mass is exact).
Generated packings have no overlaps and ``s = 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from eild_lmp.model import heterogeneity as het
from eild_lmp.model.bonds import BondTable, bond_properties, find_bonds
from eild_lmp.errors import InputError
from eild_lmp.laws import bond_law
from eild_lmp.model.packing import (
    Packing,
    dense_random_packing,
    max_overlaps,
    read_packing_file,
    yade_like_packing,
)
from eild_lmp.scene import Scene
from eild_lmp.model.shapes import Cylinder, cut
from eild_lmp.model.timestep import critical_timestep


@dataclass(frozen=True)
class Specimen:
    """A bonded particle assembly.

    Attributes
    ----------
    packing : Packing
        Sphere centres and true radii [m].
    contact_radii : ndarray
        Radii used by contacts and loaders [m] (``contact_shrink * radii``).
    contact_shrink : float
        Uniform factor ``s`` applied to contact radii (1 if no overlaps).
    masses : ndarray
        Particle masses [kg] from the true radii.
    bonds : BondTable
        All bonds with their exact coefficients.
    dt_critical : float
        Critical time step [s], see :func:`eild_lmp.model.timestep.critical_timestep`.
    info : dict
        Facts worth recording (overlaps, isolated particles, alpha statistics).
    """

    packing: Packing
    contact_radii: np.ndarray
    contact_shrink: float
    masses: np.ndarray
    bonds: BondTable
    dt_critical: float
    density: float
    info: dict = field(default_factory=dict)

    @property
    def n_particles(self) -> int:
        return self.packing.n

    @property
    def n_bonds(self) -> int:
        return len(self.bonds)

    def particles_frame(self) -> pd.DataFrame:
        """The run directory's ``particles.csv`` columns (initial state)."""
        p = self.packing.positions
        return pd.DataFrame(
            {
                "id": np.arange(self.n_particles),
                "x_m": p[:, 0],
                "y_m": p[:, 1],
                "z_m": p[:, 2],
                "r_m": self.packing.radii,
            }
        )


def specimen_solid(sp) -> Cylinder | None:
    """The solid a ``[specimen] shape`` cuts from the box packing (None: the whole box)."""
    if sp.shape == "cylinder":
        return Cylinder(diameter_m=sp.length_mm * 1e-3, length_m=sp.height_mm * 1e-3, axis="z")
    if sp.shape == "disc":
        return Cylinder(diameter_m=sp.length_mm * 1e-3, length_m=sp.depth_mm * 1e-3, axis="y")
    return None


def _packing_for(scene: Scene) -> Packing:
    sp = scene.specimen
    rmin, rmax = sp.radius_min_mm * 1e-3, sp.radius_max_mm * 1e-3
    if sp.packing_file is None:
        box = np.array([sp.length_mm, sp.depth_mm, sp.height_mm]) * 1e-3
        generate = {"dense": dense_random_packing, "yade_like": yade_like_packing}[sp.packing]
        packing = generate(box, rmin, rmax, sp.seed, sp.packing_fraction)
        solid = specimen_solid(sp)
        return packing if solid is None else cut(packing, solid)
    packing = read_packing_file(sp.packing_file, sp.packing_axes)
    r = packing.radii
    tol = 1e-6 * rmax
    bad = np.flatnonzero((r < rmin - tol) | (r > rmax + tol))
    if len(bad):
        k = bad[0]
        raise InputError(
            f"sphere {k} (0-based) has radius {r[k] * 1e3:.6g} mm outside [radius_min_mm, "
            f"radius_max_mm] = [{sp.radius_min_mm}, {sp.radius_max_mm}] ({len(bad)} such spheres)",
            str(sp.packing_file),
        )
    return packing


def _contact_shrink(packing: Packing, max_overlap_fraction: float, source: str) -> tuple[float, dict]:
    x, r = packing.positions, packing.radii
    from scipy.spatial import cKDTree

    pairs = cKDTree(x).query_pairs(2.0 * r.max(), output_type="ndarray")
    if len(pairs) == 0:
        return 1.0, {"n_overlapping_pairs": 0, "max_overlap_m": 0.0}
    i, j = pairs.T
    d = np.linalg.norm(x[i] - x[j], axis=1)
    ratio = d / (r[i] + r[j])
    over = ratio < 1.0
    info = {
        "n_overlapping_pairs": int(over.sum()),
        "max_overlap_m": float(np.max(r[i] + r[j] - d).clip(min=0.0)),
    }
    if not np.any(over):
        return 1.0, info
    worst = int(np.argmin(ratio))
    if 1.0 - ratio[worst] > max_overlap_fraction:
        raise InputError(
            f"spheres {i[worst]} and {j[worst]} (0-based) overlap by "
            f"{(1.0 - ratio[worst]) * 100:.3g} % of R1+R2, more than [specimen] "
            f"max_overlap_fraction = {max_overlap_fraction} ({info['n_overlapping_pairs']} "
            "overlapping pairs); fix the packing or raise the tolerance",
            source,
        )
    # a hair below the worst ratio so the closest pair is strictly apart
    return float(ratio[worst] * (1.0 - 1e-9)), info


def _alpha_for(scene: Scene, i: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, dict]:
    h = scene.heterogeneity
    n = len(i)
    if h.alpha_file is not None:
        return het.read_alpha_file(h.alpha_file, i, j), {"alpha_source": f"file {h.alpha_file}"}
    if h.eild is not None:
        data = het.load_eild(h.eild)
        if h.sampling == "empirical":
            lengths = data.get("edge_lengths_um")
            if lengths is None:
                raise InputError("has no 'edge_lengths_um' for empirical sampling", str(h.eild))
            a = het.draw_empirical(n, np.asarray(lengths), h.cutoff_min, h.cutoff_max, h.seed)
            return a, {"alpha_source": f"empirical from {h.eild}"}
        # Yade's alpha_w scale is 1: only the fitted shape is taken
        a = het.draw_alpha(n, float(data["shape"]), h.weibull_scale, h.cutoff_min, h.cutoff_max, h.seed)
        return a, {"alpha_source": f"weibull shape {data['shape']:.6g} from {h.eild}"}
    assert h.weibull_shape is not None
    a = het.draw_alpha(n, h.weibull_shape, h.weibull_scale, h.cutoff_min, h.cutoff_max, h.seed)
    return a, {"alpha_source": f"weibull shape {h.weibull_shape} scale {h.weibull_scale}"}


def build_specimen(scene: Scene) -> Specimen:
    """Build the bonded specimen a scene describes.

    Parameters
    ----------
    scene
        A validated scene.

    Returns
    -------
    Specimen

    Raises
    ------
    InputError
        A packing or alpha file is inconsistent with the scene, or the packing
        cannot be generated.
    """
    from threadpoolctl import threadpool_limits

    mat = scene.material
    # a BLAS thread pool sums in an order that depends on its size, and the packing's
    # L-BFGS would then differ in the last bits between 1 and N ranks (measured: one bond
    # of 166 182 on the paper beam): one thread makes the specimen the same everywhere
    with threadpool_limits(limits=1):
        packing = _packing_for(scene)
    source = str(scene.specimen.packing_file or "generated packing")
    shrink, overlap_info = _contact_shrink(packing, scene.specimen.max_overlap_fraction, source)
    if bond_law(scene.solver.bond_law).keeps_broken_bonds:
        # broken bonds stay contacts measured from d0: overlaps release no push
        shrink = 1.0
    i, j, d0 = find_bonds(packing.positions, packing.radii, mat.interaction_range)
    if len(i) == 0:
        raise InputError("no bonds: no two spheres are within interaction_range", source)
    alpha, alpha_info = _alpha_for(scene, i, j)
    bonds = bond_properties(
        i,
        j,
        d0,
        packing.radii,
        alpha,
        young=mat.young_GPa * 1e9,
        ks_over_kn=mat.ks_over_kn,
        tensile=mat.tensile_MPa * 1e6,
        cohesion=mat.cohesion_MPa * 1e6,
        area_rule=scene.heterogeneity.area_rule,
    )
    masses = mat.density_kg_m3 * 4.0 / 3.0 * math.pi * packing.radii**3
    dt_c = critical_timestep(packing.positions, packing.radii, masses, i, j, bonds.kn, bonds.ks)
    degree = np.bincount(i, minlength=packing.n) + np.bincount(j, minlength=packing.n)
    pair, _ = max_overlaps(packing.positions, packing.radii)
    info = {
        "packing_source": packing.source,
        "solid_fraction_box": packing.solid_fraction(),
        "coordination_mean": float(degree.mean()),
        "n_isolated_particles": int(np.sum(degree == 0)),
        "alpha_mean": float(alpha.mean()),
        "alpha2_mean": float(np.mean(alpha**2)),
        "area_rule": scene.heterogeneity.area_rule,
        "contact_shrink": shrink,
        "max_pair_overlap_m": max(pair, 0.0),
        **overlap_info,
        **alpha_info,
    }
    return Specimen(
        packing=packing,
        contact_radii=packing.radii * shrink,
        contact_shrink=shrink,
        masses=masses,
        bonds=bonds,
        dt_critical=dt_c,
        density=mat.density_kg_m3,
        info=info,
    )
