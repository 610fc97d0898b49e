"""Direct tension: a prism or a cylinder pulled by rigid grips bonded to its two ends.

The grips are the specimen's own end layers: the spheres whose centres lie within
``[loading] grip_length_mm`` of an end (the spheres' extent along z). They keep their
bonds and move rigidly (``fix move``): the lower grip is held, the upper one moves up at
the piston speed from step 0; everything else is integrated and damped. The load is
the pull the specimen exerts on the upper grip (the sum of the forces on its spheres),
the stress ``P / A`` with the cut cross-section A, the strain the grip's travel over
the gauge length between the grips. A run is valid when it ruptures away from the
grips: at least 80 % of its post-peak breaks lie farther than two largest radii from
either grip (from the edge of the elastic end zone, with ``end_zone_mm``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Union

import numpy as np
import pandas as pd
from pydantic import Field, PositiveFloat

from eild_lmp.config import Auto
from eild_lmp.loadings.config import LabLoading
from eild_lmp.loadings.base import PEAK_KEYS, LoadingTest, id_group, peak_summary, repr_float as _g, value_formatter
from eild_lmp.loadings.validity import Validity


@dataclass(frozen=True)
class Grips:
    """The grips of a direct-tension test.

    Attributes
    ----------
    z_bottom, z_top : float
        The spheres' extent along z [m].
    grip_length : float
        Spheres whose centres lie this close to an end belong to its grip [m].
    gauge_length : float
        ``z_top - z_bottom - 2 grip_length``: the length that deforms [m].
    height : float
        ``z_top - z_bottom`` [m].
    area : float
        Cross-section of the cut solid [m^2].
    clearance : float
        Two largest radii: a break this close to a grip counts as at the grip [m].
    """

    z_bottom: float
    z_top: float
    grip_length: float
    gauge_length: float
    height: float
    area: float
    clearance: float

    def grip_members(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices of the spheres of the lower and the upper grip (by centre height)."""
        return (np.flatnonzero(z <= self.z_bottom + self.grip_length),
                np.flatnonzero(z >= self.z_top - self.grip_length))


class DirectTensionLoading(LabLoading):
    """``[loading]`` of ``test = "direct_tension"``."""

    test: Literal["direct_tension"]
    grip_length_mm: Union[Auto, PositiveFloat] = Field(
        "auto",
        description="direct tension: the spheres whose centres lie this close to an end of the specimen form "
        "its grip, moved rigidly [mm]; auto = height / 8",
    )


class DirectTension(LoadingTest):
    """``[loading] test = "direct_tension"``."""

    name = "direct_tension"
    specimen_shapes = ("box", "cylinder")
    config = DirectTensionLoading
    scaled_lengths = ("grip_length_mm", "end_zone_mm")
    load_columns = ("axial_strain", "tensile_stress_MPa", "load_N", "displacement_mm", "reaction_N",
                    "broken_tensile", "broken_shear")
    curves = (("axial_strain", "tensile_stress_MPa", "tension"),)
    axis_labels = ("axial strain [-] (extension positive)", "tensile stress [MPa]")
    marks = ()
    validity_labels = (("gauge_break_fraction", "post-peak breaks away from the grips"),)
    summary_keys = {
        **PEAK_KEYS,
        "tensile_strength_MPa": "direct tensile strength: the raw peak pull over the cross-section [MPa]",
        "tensile_strength_smoothed_MPa": "the same at the smoothed peak [MPa]",
        "young_modulus_GPa": "tangent modulus in tension, 40-60 % of the peak [GPa]",
        "axial_strain_at_peak": "grip travel over the gauge length at the raw peak [-]",
        "validity": "gauge_break_fraction (post-peak breaks farther than two largest radii from the grips, or "
                    "from the end zone's edge), valid (>= 80 %), reasons",
        "gauge_length_mm, grip_length_mm, area_mm2": "the length between the grips, the grips', the cross-section",
    }

    def check_specimen(self, loading, specimen) -> None:
        g = loading.grip_length_mm
        if g != "auto":
            gauge = specimen.height_mm - 2.0 * g
            if gauge < 4.0 * specimen.radius_max_mm:
                raise ValueError(f"[loading] grip_length_mm = {g} leaves a gauge length of {gauge:.4g} mm of the "
                                 f"{specimen.height_mm} mm height_mm: at least four largest radii "
                                 f"({4 * specimen.radius_max_mm:.4g} mm) needed")

    def geometry(self, scene, specimen) -> Grips:
        x, rc = specimen.packing.positions, specimen.contact_radii
        lo, hi = float((x[:, 2] - rc).min()), float((x[:, 2] + rc).max())
        h = hi - lo
        load, sp = scene.loading, scene.specimen
        g = h / 8.0 if load.grip_length_mm == "auto" else load.grip_length_mm * 1e-3
        clearance = 2.0 * float(specimen.packing.radii.max())
        if h - 2.0 * g < 2.0 * clearance:
            from eild_lmp.errors import InputError

            raise InputError(f"[loading] grip_length_mm = {g * 1e3:.4g} mm leaves a gauge length of "
                             f"{(h - 2 * g) * 1e3:.4g} mm between the grips of a {h * 1e3:.4g} mm specimen: "
                             f"at least {2 * clearance * 1e3:.4g} mm (four largest radii) needed")
        area = (math.pi * (sp.length_mm * 1e-3) ** 2 / 4.0 if sp.shape == "cylinder"
                else sp.length_mm * sp.depth_mm * 1e-6)
        grips = Grips(z_bottom=lo, z_top=hi, grip_length=float(g), gauge_length=float(h - 2 * g), height=h,
                      area=float(area), clearance=clearance)
        low, up = grips.grip_members(x[:, 2])
        if not len(low) or not len(up):
            from eild_lmp.errors import InputError

            raise InputError(f"[loading] grip_length_mm = {g * 1e3:.4g} mm holds no sphere centre at an end: "
                             "make it longer")
        return grips

    def period(self, geometry: Grips, young: float, density: float) -> float:
        return 2.0 * geometry.height / math.sqrt(young / density)

    def facet_contacts(self, loading) -> bool:
        return False  # grips are spheres, not loaders

    def integrate_group(self, plan) -> str:
        return "mobile"

    def loader_distance(self, points, geometry: Grips):
        """Distance along z from each point to the nearer grip's inner face [m]."""
        z = np.asarray(points, float)[:, 2]
        return np.minimum(np.abs(z - (geometry.z_bottom + geometry.grip_length)),
                          np.abs(geometry.z_top - geometry.grip_length - z))

    def system_section(self, specimen, plan) -> str:
        low, up = plan.geometry.grip_members(specimen.packing.positions[:, 2])
        return ("# ---- the grips: the spheres whose centres lie within "
                f"{plan.geometry.grip_length * 1e3:.6g} mm of an end, moved rigidly\n"
                + id_group("grip_lo", low) + id_group("grip_hi", up)
                + "group           grips union grip_lo grip_hi\ngroup           mobile subtract all grips\n")

    def deck_section(self, specimen, plan) -> str:
        v = _g(plan.piston_velocity)
        return f"""\
# ---- the lower grip is held, the upper one moves up at {plan.piston_velocity} m/s from step 0
variable        pz equal {v}*step*dt
fix             hold grip_lo move linear 0.0 0.0 0.0
fix             pull grip_hi move linear 0.0 0.0 {v}
# load = the specimen's pull on the upper grip (tension positive); reaction = its pull on the lower grip
compute         f_hi grip_hi reduce sum fz
compute         f_lo grip_lo reduce sum fz
variable        pload equal -c_f_hi
variable        react equal c_f_lo
variable        none equal 0
"""

    def displacement(self, plan) -> str:
        return "v_pz"

    def record_columns(self, plan) -> tuple[str, str]:
        return " v_react v_none", " reaction_N unused"

    def load_frame(self, raw: pd.DataFrame, tensile, shear, plan) -> pd.DataFrame:
        g = plan.geometry
        return self.record_frame(raw, tensile, shear, axial_strain=raw["deflection_m"] / g.gauge_length,
                                 tensile_stress_MPa=raw["load_N"] / g.area / 1e6)

    def results(self, load: pd.DataFrame, breaks: pd.DataFrame, plan, scene) -> dict:
        from eild_lmp.errors import InputError
        from eild_lmp.labtests.stress_strain import elastic_constants

        g = plan.geometry
        out = peak_summary(load, plan.smooth_records, "displacement_mm")
        out.update({"gauge_length_mm": g.gauge_length * 1e3, "grip_length_mm": g.grip_length * 1e3,
                    "area_mm2": g.area * 1e6})
        if "step_at_peak" not in out:
            return out
        out["tensile_strength_MPa"] = out["peak_load_N"] / g.area / 1e6
        out["tensile_strength_smoothed_MPa"] = out["peak_load_smoothed_N"] / g.area / 1e6
        ip = int(np.argmax(load["step"].to_numpy() == out["step_at_peak"]))
        out["axial_strain_at_peak"] = float(load["axial_strain"].iloc[ip])
        try:
            el = elastic_constants(load["tensile_stress_MPa"].to_numpy(float)[: ip + 1] * 1e6,
                                   load["axial_strain"].to_numpy(float)[: ip + 1])
            out["young_modulus_GPa"] = el.young_tangent_Pa / 1e9
        except InputError as err:
            out["moduli_note"] = str(err)
        step = breaks["step"].to_numpy() if len(breaks) else np.empty(0)
        z = breaks["z_m"].to_numpy(float) if len(breaks) else np.empty(0)
        post = step > out["step_at_peak"]
        # away from the grips, and from an elastic end zone's edge (else the check would hold by construction)
        reach = g.grip_length + plan.elastic_zone_radius + g.clearance
        inner_lo, inner_hi = g.z_bottom + reach, g.z_top - reach
        share = float(np.mean((z[post] > inner_lo) & (z[post] < inner_hi))) if post.any() else None
        reasons = []
        if share is None:
            reasons.append("no break after the peak: the rupture cannot be located")
        elif share < 0.8:
            reasons.append(f"only {share:.0%} of the post-peak breaks lie away from the grips (at least 80 % "
                           "required): the specimen broke at a grip")
        out["validity"] = Validity({"gauge_break_fraction": share}, tuple(reasons), {"n_breaks_post_peak": int(post.sum())},
                                   {"gauge_min_fraction": 0.8}).to_dict()
        return out

    def summary_lines(self, s: dict) -> dict:
        f = value_formatter(s)
        checks = self.validity_lines(s)
        return {
            "specimen": f", gauge {f('gauge_length_mm')} mm, cross-section {f('area_mm2')} mm^2",
            "results": [f"  strength      {f('tensile_strength_MPa', '{:.3f}', ' MPa')} raw "
                        f"({f('tensile_strength_smoothed_MPa', '{:.3f}', ' MPa')} smoothed), peak load "
                        f"{f('peak_load_N', '{:.1f}', ' N')} at axial strain {f('axial_strain_at_peak', '{:.3e}')}",
                        f"  elastic       E {f('young_modulus_GPa', '{:.3g}', ' GPa')} (tangent, 40-60 % of the peak)"],
            "checks": checks,
        }


__all__ = ["DirectTension", "Grips"]
