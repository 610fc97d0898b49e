"""Three-point bending (the paper's test): a beam on two supports, a piston at mid-span.

The geometry is :mod:`eild_lmp.model.loading`'s; the validity of a run (did it break
in flexure?) is :mod:`eild_lmp.run.validity`'s, computed from the same records.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from eild_lmp.loadings.base import PEAK_KEYS, LoadingTest, repr_float as _g, value_formatter as _formatter
from eild_lmp.model.loading import ThreePointBending as Geometry, flexural_period, three_point_bending


class ThreePointBending(LoadingTest):
    """``[loading] test = "three_point_bending"``."""

    name = "three_point_bending"
    load_columns = ("deflection_mm", "load_N", "broken_tensile", "broken_shear", "reaction1_N", "reaction2_N")
    curves = (("deflection_mm", "load_N", "load"), ("deflection_mm", "reaction1_N", "support 1"),
              ("deflection_mm", "reaction2_N", "support 2"))
    axis_labels = ("deflection [mm]", "force [N]")
    summary_keys = {
        **PEAK_KEYS,
        "deflection_at_peak_mm": "piston travel at the raw peak [mm]",
        "tensile_strength_MPa": "flexural strength 3 P S / (2 B H^2) at the raw peak [MPa]",
        "tensile_strength_smoothed_MPa": "the same at the smoothed peak [MPa]",
        "validity": "midspan_break_fraction, support_reaction_min_share, loader_zone_break_fraction, valid, "
                    "reasons (eild_lmp.run.validity; thresholds under [loading.validity])",
        "span_mm, height_mm, depth_mm": "span S and the beam's height H and thickness B [mm]",
    }

    def geometry(self, scene, specimen) -> Geometry:
        load = scene.loading
        loader_r = None if load.loader_radius_mm == "auto" else load.loader_radius_mm * 1e-3
        return three_point_bending(specimen.packing.positions, specimen.contact_radii, loader_r,
                                   load.support_inset_radii, radii=specimen.packing.radii, shape=load.loader_shape,
                                   segments=load.loader_segments, pad_radii=load.bearing_pad_radii)

    def period(self, geometry: Geometry, young: float, density: float) -> float:
        return flexural_period(geometry.span, geometry.height, young, density)

    def box_z(self, geometry: Geometry):
        return (min(geometry.support_z) - 2 * geometry.loader_radius, geometry.piston_z + 2 * geometry.loader_radius)

    def facet_contacts(self, loading) -> bool:
        return loading.loader_shape == "polygon" and loading.polygon_contacts == "facets"

    def elastic_zone_radius(self, geometry: Geometry, loading) -> float:
        return loading.elastic_zone_radii * geometry.loader_radius if loading.loader_contact == "elastic_zone" else 0.0

    def loader_distance(self, points, geometry: Geometry):
        from eild_lmp.model.loading import distance_to_loaders

        return distance_to_loaders(points[:, 0], points[:, 2], geometry)

    def deck_section(self, specimen, plan) -> str:
        g = plan.geometry
        head = (f"# ---- loaders along y, radius {g.loader_radius * 1e3:.6g} mm, just touching the beam; span "
                f"{g.span * 1e3:.6g} mm.\n# The piston moves at {plan.piston_velocity} m/s from step 0.\n")
        common = (f"{_g(g.loader_radius)} {g.segments or 4} 0.0 {_g(g.y_lo)} {_g(g.y_hi)} {_g(plan.wall_young)} "
                  f"{_g(plan.wall_ks_over_kn)} {_g(plan.young)} {_g(plan.sphere_ks_over_kn)} {_g(plan.wall_mu)}")
        if g.shape == "polygon":
            # one contact per triangular facet (Yade) or one per prism
            shape = " facets" if plan.loader_facets else ""
            shape += f" pad {_g(g.pad)}" if g.pad else ""
            what = (f"{g.segments}-sided prisms"
                    + (f" with flat bearing faces {g.pad * 1e3:.6g} mm wide" if g.pad else "")
                    + (", one contact per triangular facet as Yade" if plan.loader_facets else ", one contact per prism"))
        else:
            shape = " circle"
            what = "smooth cylinders, one contact per sphere"
        engage = f" engage w_pist {_g(plan.engagement_velocity)}" if plan.engagement_velocity else ""
        return head + f"""\
# {what}, with Yade's sphere-facet contact law (fix eild/wall/polygon of the plugin)
variable        pz equal -{_g(plan.piston_velocity)}*step*dt
fix             w_sup1 all eild/wall/polygon {_g(g.support_x[0])} {_g(g.support_z[0])} {common} static{shape}{engage}
fix             w_sup2 all eild/wall/polygon {_g(g.support_x[1])} {_g(g.support_z[1])} {common} static{shape}{engage}
fix             w_pist all eild/wall/polygon {_g(g.piston_x)} {_g(g.piston_z)} {common} vz -{_g(plan.piston_velocity)}{shape}
# load = force of the spheres on the piston (+z); reactions = force of the supports on the beam
variable        pload equal f_w_pist[3]
variable        s1 equal -f_w_sup1[3]
variable        s2 equal -f_w_sup2[3]
""" + (f"""\
# the supports engage (the author's ensureBlockEngagement, at most {plan.engagement_velocity} m/s): each is driven
# towards the beam while it carries less than half the load; the deflection adds their mean travel
variable        supdz equal 0.5*(f_w_sup1[4]+f_w_sup2[4])
""" if plan.engagement_velocity else "")

    def displacement(self, plan) -> str:
        return "-v_pz+v_supdz" if plan.engagement_velocity else "-v_pz"

    def record_columns(self, plan) -> tuple[str, str]:
        return " v_s1 v_s2", " support1_N support2_N"

    def load_frame(self, raw: pd.DataFrame, tensile, shear, plan) -> pd.DataFrame:
        return pd.DataFrame(
            {
                "step": raw["step"].astype(np.int64),
                "time_s": raw["time_s"],
                "deflection_mm": raw["deflection_m"] * 1e3,
                "load_N": raw["load_N"],
                "broken_tensile": tensile,
                "broken_shear": shear,
                "reaction1_N": raw["support1_N"],
                "reaction2_N": raw["support2_N"],
            }
        )

    def results(self, load: pd.DataFrame, breaks: pd.DataFrame, plan, scene) -> dict:
        from eild_lmp.run.summary import load_results
        from eild_lmp.run.validity import ValidityCriteria, flexural_validity

        g = plan.geometry
        res = load_results(load, g, plan.smooth_records)
        validity = None
        if res.get("step_at_peak") is not None:
            validity = flexural_validity(load, breaks, g, res["step_at_peak"], plan.smooth_records,
                                         ValidityCriteria(**scene.loading.validity.model_dump()))
        return {**res, "validity": validity, "span_mm": g.span * 1e3, "height_mm": g.height * 1e3,
                "depth_mm": g.depth * 1e3}

    def summary_lines(self, s: dict) -> dict:
        from eild_lmp.run.validity import format_validity

        f = _formatter(s)
        return {
            "specimen": f", span {f('span_mm')} mm",
            "results": [
                f"  peak load     {f('peak_load_N', '{:.2f}', ' N')} raw at {f('deflection_at_peak_mm', '{:.4f}', ' mm')}; "
                f"{f('peak_load_smoothed_N', '{:.2f}', ' N')} smoothed",
                f"  strength      {f('tensile_strength_MPa', '{:.3f}', ' MPa')} (3PS/2BH^2, raw peak)",
            ],
            "checks": [f"  validity      {format_validity(s['validity'])}"] if s.get("validity") else [],
        }


__all__ = ["ThreePointBending"]
