"""Conventional triaxial compression of a cylinder: a hydrostatic stage, then the UCS test under a confining pressure.

The confining pressure ``p`` acts as in a Hoek cell:

* on the mantle, through a flexible jacket: the mantle is cut into patches about one mean
  sphere diameter wide (angle by height), and each patch's pressure (``p`` times its share
  of the lateral area ``pi D H``) pushes the patch's outermost sphere with at least three
  bonds, towards the axis along its current radial direction. A membrane touches the
  outermost grains and spans the hollows between them; a sphere with fewer bonds sits
  loose in a hollow (three springs hold a sphere against a force of any direction). A
  servo-controlled rigid cylinder would impose one radial displacement on the whole
  mantle; a jacket lets the specimen bulge and localise, which is what the test measures.
  The magnitudes stay those of the initial areas, so a specimen that bulges by a strain
  ``e`` sees a pressure lower by that fraction (small before the peak). The membrane
  follows the surface at up to :func:`follow_speed`: a sphere moving inward faster (thrown
  into an opening crack at the rupture) carries no pressure until it slows down;
* on the ends, through the platens: the upper platen is held at the force ``p A`` by a
  servo (the plugin's ``servo``) while the pressure rises and is held, as a lab seats its
  piston under the cell pressure; the lower platen is fixed.

The stages:

1. **hydrostatic**: ``p`` rises linearly from 0 over ``confining_ramp_periods`` axial
   periods (``2 H / vp``) and is held for ``confining_hold_periods``;
2. **deviatoric**: the upper platen moves down at the piston speed from where the servo
   left it and loads the specimen as in UCS. The load is the deviatoric one, the platen's
   force beyond ``p A``: ``sigma_1 - sigma_3 = F / A``; the displacement counts from the
   end of the hydrostatic stage.

Measured as :mod:`eild_lmp.loadings.ucs` (strains from gauge slices and the mid-height
mantle, E and nu, crack thresholds), from the start of stage 2: the strains are
referenced to the specimen's state at the end of the hydrostatic stage and the moduli and
thresholds are read on the deviatoric stress, so E and nu are those of the confined rock.
The summary gives ``sigma1_peak_MPa``, ``confining_MPa`` and ``deviatoric_peak_MPa``; a
set of runs over confinements gives the failure envelope (:mod:`eild_lmp.labtests.envelope`,
``eild-lmp envelope``: Mohr-Coulomb's cohesion and friction angle, Hoek-Brown's m_i).

A run is valid when its ends did not crush (as UCS) and the confinement did not damage
the specimen before the axial loading: at most 10 % of the pre-peak breaks in the
hydrostatic stage.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
import pandas as pd
from pydantic import Field, field_validator

from eild_lmp.loadings.config import LabLoading
from eild_lmp.loadings.base import id_group, repr_float as _g, value_formatter
from eild_lmp.loadings.ucs import Ucs, UcsGeometry, UcsLoading
from eild_lmp.loadings.validity import Validity

#: at most this share of the pre-peak breaks may happen in the hydrostatic stage
MAX_CONFINEMENT_SHARE = 0.1


@dataclass(frozen=True)
class TriaxialGeometry(UcsGeometry):
    """:class:`~eild_lmp.loadings.ucs.UcsGeometry` and the confinement.

    Attributes
    ----------
    confining : float
        The confining pressure ``p`` once ramped [Pa].
    ramp_time, hold_time : float
        The time over which it rises from 0 (0: at once), and the time it is then held
        before the upper platen moves [s].
    """

    confining: float = 0.0
    ramp_time: float = 0.0
    hold_time: float = 0.0

    @property
    def confinement_time(self) -> float:
        """The hydrostatic stage's length [s]."""
        return self.ramp_time + self.hold_time

    def mantle(self, positions: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """The mantle's jacket spheres, one per patch: :func:`membrane_patches` over
        (angle, height) with the outer surface's distance from the axis as the height above the patch, among
        the spheres within one largest diameter of the mantle (a patch with none of them is a hollow the
        membrane spans)."""
        rho = np.hypot(positions[:, 0] - self.xc, positions[:, 1] - self.yc)
        theta = np.arctan2(positions[:, 1] - self.yc, positions[:, 0] - self.xc) + math.pi
        d = 2.0 * float(np.mean(radii))
        n_theta = max(8, int(round(math.pi * self.diameter / d)))
        n_z = max(1, int(round(self.height / d)))
        it = np.minimum((theta / (2.0 * math.pi) * n_theta).astype(np.int64), n_theta - 1)
        iz = np.clip(((positions[:, 2] - self.z_bottom) / self.height * n_z).astype(np.int64), 0, n_z - 1)
        near = rho + radii >= 0.5 * self.diameter - 2.0 * float(radii.max())
        return membrane_patches(it * n_z + iz, rho + radii, near)


def follow_speed(piston_velocity: float) -> float:
    """How fast the membrane follows the specimen's surface [m/s]: 1 m/s, or ten times a faster piston.

    A quasi-static test moves its surface at a fraction of the piston speed; a sphere thrown off it
    at the rupture moves at tens of m/s. A constant force on such a sphere would throw it on
    through the crack (a confining fluid cannot flow in that fast): above this speed it carries none.
    """
    return max(1.0, 10.0 * float(piston_velocity))


def membrane_patches(patch: np.ndarray, height: np.ndarray, reach: np.ndarray | None = None) -> np.ndarray:
    """Where a membrane pressed on a packing touches it: the outermost sphere of each patch.

    Parameters
    ----------
    patch : (n,) int
        The patch of the surface each sphere lies under (about one sphere diameter wide).
    height : (n,) float
        How far each sphere reaches out of the specimen (the outer surface's distance from
        the axis, its height) [m].
    reach : (n,) bool, optional
        The spheres near enough to the surface for the membrane to touch (default all).

    Returns
    -------
    ndarray of int
        The sorted 0-based indices of the outermost sphere within reach of each patch that
        has one; each patch's pressure acts on that sphere only, as a membrane spans the
        hollows between them (a patch without a sphere within reach is such a hollow).
    """
    patch, height = np.asarray(patch), np.asarray(height, float)
    pool = np.arange(len(patch)) if reach is None else np.flatnonzero(reach)
    order = pool[np.lexsort((-height[pool], patch[pool]))]
    first = np.ones(len(order), bool)
    first[1:] = patch[order][1:] != patch[order][:-1]
    return np.sort(order[first])


class TriaxialLoading(LabLoading):
    """``[loading]`` of ``test = "triaxial"`` (flat platens only: a cap moved with the platen from step 0 would
    load the specimen in its confinement)."""

    test: Literal["triaxial"]
    confining_MPa: Annotated[float, Field(le=1000)] = Field(
        0.0,
        description="the confining pressure sigma_3 (> 0): on the mantle as a jacket (the mantle is cut "
        "into patches about a sphere diameter wide, and each patch's pressure pushes its outermost sphere, bonded "
        "or loose, towards the axis), on the ends by the platens (the upper one servo-held at p A until the "
        "hydrostatic stage ends) [MPa]",
    )
    confining_ramp_periods: Annotated[float, Field(ge=0, le=1000)] = Field(
        10.0,
        description="the confining pressure rises linearly from 0 over this many axial periods (2 H / vp) "
        "from step 0 (the hydrostatic stage); 0 = at once",
    )
    confining_hold_periods: Annotated[float, Field(ge=0, le=1000)] = Field(
        5.0,
        description="the pressure is then held for this many axial periods before the upper platen "
        "moves, so that the deviatoric loading starts from rest",
    )

    @field_validator("confining_MPa")
    @classmethod
    def _confined(cls, value: float) -> float:
        if value <= 0:
            raise ValueError("test = 'triaxial' needs confining_MPa > 0 (without confinement it is test = 'ucs')")
        return value


class Triaxial(Ucs):
    """``[loading] test = "triaxial"``."""

    name = "triaxial"
    specimen_shapes = ("cylinder",)
    config = TriaxialLoading
    load_columns = ("axial_strain", "lateral_strain", "volumetric_strain", "deviatoric_stress_MPa", "axial_stress_MPa",
                    "confining_MPa", "jacket_released", "axial_strain_platen", "load_N", "displacement_mm",
                    "reaction_N", "broken_tensile", "broken_shear")
    curves = (("axial_strain", "deviatoric_stress_MPa", "axial"), ("lateral_strain", "deviatoric_stress_MPa", "lateral"),
              ("volumetric_strain", "deviatoric_stress_MPa", "volumetric"))
    axis_labels = ("strain from the end of the confinement [-] (compression positive)", "deviatoric stress [MPa]")
    marks = (("sigma_cd_MPa", "sigma_cd"), ("sigma_ci_MPa", "sigma_ci"))
    validity_labels = Ucs.validity_labels + (("confinement_break_fraction", "pre-peak breaks in the hydrostatic stage"),)
    stress_column = "deviatoric_stress_MPa"
    # under confinement the residual load can stay above half the peak (friction on the shear band): the run
    # stops when the platen has gone half as far again beyond the smoothed peak as it went to reach it
    stop_travel_factor = 1.5
    summary_keys = {
        **{k: v for k, v in Ucs.summary_keys.items() if k not in ("ucs_MPa", "ucs_smoothed_MPa", "validity")},
        "sigma1_peak_MPa": "axial stress at the raw peak: the confinement plus the upper platen's force over the "
                           "cross-section [MPa]",
        "sigma1_peak_smoothed_MPa": "the same at the smoothed peak [MPa]",
        "confining_MPa": "the confining pressure on the mantle, sigma_3 [MPa]",
        "deviatoric_peak_MPa": "sigma1_peak_MPa - confining_MPa [MPa]",
        "confinement_breaks": "bonds broken in the hydrostatic stage",
        "jacket_released_max_pre_peak": "the most jacket spheres at one record up to the peak that moved inward faster "
                                        "than the membrane follows (they carried no pressure then)",
        "validity": "end_break_fraction (as ucs) and confinement_break_fraction (the pre-peak breaks of the "
                    "hydrostatic stage, at most 10 %), valid, reasons",
    }

    def check_specimen(self, loading, specimen) -> None:
        """Flat platens: no caps to fit in the height."""

    def caps(self, loading, radius_max: float) -> dict:
        return {}

    def geometry(self, scene, specimen) -> TriaxialGeometry:
        g = super().geometry(scene, specimen)
        mat, load = scene.material, scene.loading
        period = self.period(g, mat.young_GPa * 1e9, mat.density_kg_m3)
        ramp, hold = float(load.confining_ramp_periods) * period, float(load.confining_hold_periods) * period
        return TriaxialGeometry(**vars(g), confining=float(load.confining_MPa) * 1e6, ramp_time=ramp, hold_time=hold)

    def approach_time(self, geometry: TriaxialGeometry) -> float:
        return geometry.confinement_time

    def platen_servo(self, plan) -> tuple[str, float, float, float]:
        # held at p A (the axial share of the hydrostatic stress) until the confinement ends, then moving
        g = plan.geometry
        return "ftarget", follow_speed(plan.piston_velocity), g.confinement_time, g.confining * g.area

    def displacement(self, plan) -> str:
        # the platen's travel since the confinement ended (negative before; the servo's travel not counted)
        return f"-v_pz-{_g(plan.piston_velocity * plan.geometry.confinement_time)}"

    def jacket(self, specimen, geometry: TriaxialGeometry) -> np.ndarray:
        """The jacket's spheres (0-based): the mantle's outermost sphere of each patch, bonded or loose.

        A membrane presses on whatever sphere it touches; a loose one it did not press would be
        unconfined (and was thrown out of the box at a 20 MPa rupture, docs/labtests.md). The follow
        speed, not the bonds, keeps a pressed sphere from being thrown inward.
        """
        return geometry.mantle(specimen.packing.positions, specimen.packing.radii)

    def system_section(self, specimen, plan) -> str:
        return super().system_section(specimen, plan) + (
            "# ---- the jacket: the outermost sphere of each patch (about a sphere diameter wide) of the mantle\n" + id_group("jacket", self.jacket(specimen, plan.geometry)))

    def deck_section(self, specimen, plan) -> str:
        g = plan.geometry
        # each patch's area: the mantle shared among the patches that hold a sphere
        a = math.pi * g.diameter * g.height / len(self.jacket(specimen, g))
        vf = follow_speed(plan.piston_velocity)
        ramp = (f"{_g(g.confining)}*ternary(step*dt<{_g(g.ramp_time)},step*dt/{_g(g.ramp_time)},1.0)"
                if g.ramp_time > 0 else _g(g.confining))
        # defined before the integrator and the damping: the jacket's forces are damped as the others
        return super().deck_section(specimen, plan) + f"""\
# ---- the confinement: a pressure of {g.confining / 1e6:.6g} MPa, rising from 0 over {g.ramp_time:.6g} s and held for {g.hold_time:.6g} s.
# Axially the upper platen holds p A until then; on the mantle a jacket: each patch's pressure (patches of
# {a * 1e6:.6g} mm^2) pushes its outermost sphere towards the axis; the forces add up to p times the lateral area
variable        pconf equal {ramp}
variable        ftarget equal v_pconf*{_g(g.area)}
# the load is the deviatoric one: the platen's force beyond p A
variable        pload equal f_w_top[3]-v_ftarget
# the membrane follows the surface at up to {vf:.6g} m/s: a sphere that leaves it faster (thrown into an opening crack
# at the rupture) leaves the membrane behind, and carries no pressure until it slows down (the plugin's fix;
# f_jacket: how many jacket spheres left the membrane behind now)
fix             jacket jacket eild/jacket {_g(g.xc)} {_g(g.yc)} pconf {_g(a)} {_g(vf)}
variable        jreleased equal f_jacket
"""

    def record_columns(self, plan) -> tuple[str, str]:
        cols, titles = super().record_columns(plan)
        return cols + " v_pconf v_jreleased", titles + " confining_Pa jacket_released"

    def loading_start(self, load: pd.DataFrame, plan) -> int:
        t = load["time_s"].to_numpy(float)
        # the first record at or after the platen's arrival (the records' times are steps times dt)
        return int(np.searchsorted(t, plan.geometry.confinement_time * (1.0 - 1e-9)))

    def load_frame(self, raw: pd.DataFrame, tensile, shear, plan) -> pd.DataFrame:
        g = plan.geometry
        i0 = min(self.loading_start(raw, plan), len(raw) - 1) if len(raw) else 0
        axial = raw["gauge_strain"] - (raw["gauge_strain"].iloc[i0] if len(raw) else 0.0)
        # lateral extension relative to the mantle's state at the end of the confinement
        ext = raw["lateral_extension"]
        lateral = -((1.0 + ext) / (1.0 + (ext.iloc[i0] if len(raw) else 0.0)) - 1.0)
        p = raw["confining_Pa"] / 1e6
        dev = raw["load_N"] / g.area / 1e6
        return self.record_frame(raw, tensile, shear, axial_strain=axial, lateral_strain=lateral,
                                 volumetric_strain=axial + 2.0 * lateral, deviatoric_stress_MPa=dev,
                                 axial_stress_MPa=p + dev, confining_MPa=p,
                                 jacket_released=raw["jacket_released"].astype(np.int64),
                                 axial_strain_platen=raw["deflection_m"] / g.height)

    def results(self, load, breaks, plan, scene) -> dict:
        out = super().results(load, breaks, plan, scene)
        g = plan.geometry
        p = g.confining / 1e6
        out["confining_MPa"] = p
        if "ucs_MPa" in out:
            # peak_stress_MPa (sigma_1 at the peak) already holds the confinement; the smoothed one is a platen force
            out["sigma1_peak_MPa"] = out.pop("ucs_MPa")
            out["sigma1_peak_smoothed_MPa"] = p + out.pop("ucs_smoothed_MPa")
            out["deviatoric_peak_MPa"] = out["peak_load_N"] / g.area / 1e6
            step0 = int(round(g.confinement_time / plan.dt))
            pre_conf = breaks["step"].to_numpy() < step0 if len(breaks) else np.zeros(0, bool)
            out["confinement_breaks"] = int(pre_conf.sum())
            ip = int(np.argmax(load["step"].to_numpy() == out["step_at_peak"]))
            out["jacket_released_max_pre_peak"] = int(load["jacket_released"].to_numpy()[: ip + 1].max())
            out["validity"] = confinement_validity(Validity.from_dict(out["validity"]), breaks, out["step_at_peak"],
                                                   step0).to_dict()
            out["definitions"] = ("triaxial: strains from the end of the hydrostatic stage, moduli and thresholds on "
                                  "the deviatoric stress sigma_1 - sigma_3; " + out["definitions"])
        return out

    def summary_lines(self, s: dict) -> dict:
        f = value_formatter(s)
        lines = super().summary_lines(s)
        lines["results"][0] = (
            f"  triaxial      sigma_1 {f('sigma1_peak_MPa', '{:.3f}', ' MPa')} at sigma_3 {f('confining_MPa', '{:.3g}', ' MPa')}: "
            f"deviatoric {f('deviatoric_peak_MPa', '{:.3f}', ' MPa')} (raw peak; smoothed sigma_1 "
            f"{f('sigma1_peak_smoothed_MPa', '{:.3f}', ' MPa')}), peak load {f('peak_load_N', '{:.1f}', ' N')}, "
            f"{f('confinement_breaks', '{:d}')} break(s) in the hydrostatic stage")
        return lines


def envelope_loading(test: str, confining: float) -> dict:
    """The ``[loading]`` updates of a failure envelope's case (:mod:`eild_lmp.study.envelope`): the UCS test at
    confinement 0, the triaxial test at ``confining`` [MPa] otherwise, from a scene of test ``test``.

    Raises
    ------
    ValueError
        ``test`` is neither the triaxial test nor UCS.
    """
    if test not in (Triaxial.name, Ucs.name):
        raise ValueError(f"an envelope runs a triaxial scene ([loading] test = {Triaxial.name!r}), not {test!r}")
    if confining == 0:
        return {"test": Ucs.name, **{key: None for key in TriaxialLoading.model_fields
                                     if key not in UcsLoading.model_fields}}
    return {"test": Triaxial.name, "confining_MPa": float(confining)}


def confinement_validity(v: Validity, breaks: pd.DataFrame, step_at_peak: int, step0: int,
                         max_share: float = MAX_CONFINEMENT_SHARE) -> Validity:
    """:func:`~eild_lmp.loadings.ucs.end_validity`'s verdict and whether the hydrostatic stage (steps before
    ``step0``) damaged the specimen: at most ``max_share`` of the pre-peak breaks in it."""
    step = breaks["step"].to_numpy() if len(breaks) else np.empty(0, np.int64)
    pre = step <= step_at_peak
    share = float((step[pre] < step0).mean()) if pre.any() else None
    reason = None
    if share is not None and share > max_share:
        reason = (f"{share:.0%} of the pre-peak breaks happened in the hydrostatic stage (at most {max_share:.0%} "
                  "allowed): the confinement damaged the specimen before the axial loading")
    return v.with_check("confinement_break_fraction", share, reason, {"max_confinement_share": max_share})


__all__ = ["Triaxial", "TriaxialGeometry", "confinement_validity", "envelope_loading", "follow_speed", "membrane_patches"]
