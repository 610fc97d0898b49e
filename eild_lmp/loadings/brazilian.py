"""The Brazilian (indirect tension) test: a disc compressed across its diameter between flat platens.

The disc's axis lies along y (its thickness), the load along z. ``BTS = 2 P / (pi D t)``
with the cut diameter D and thickness t (ISRM 1978). Flat platens, not ISRM's curved
jaws: the plugin's loaders are convex prisms, and a concave jaw is not one. A run is
valid when (1) the crack starts at the centre: of the first 20 breaks, at least half
lie within half a radius of the centre along the loaded diameter
(:func:`eild_lmp.labtests.brazilian.centre_initiation`); (2) the disc does not crush
under the platens: at most 21 % of the pre-peak breaks (twice a uniform spread) lie
within a tenth of the diameter of a platen; (3) it splits along the loaded diameter: at
least 63 % of the post-peak breaks (twice a uniform spread) lie within D/8 of it. A disc
that cracks under a platen measures crushing, not tension.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
import pandas as pd
from pydantic import Field, model_validator

from eild_lmp.loadings.config import LabLoading, Lateral
from eild_lmp.loadings.base import PEAK_KEYS, LoadingTest, id_group, peak_summary, value_formatter
from eild_lmp.loadings.platens import Platens, distance_to_platens, held_end_lines, place_platens, platen_lines
from eild_lmp.loadings.validity import Validity


@dataclass(frozen=True)
class BrazilianGeometry(Platens):
    """:class:`~eild_lmp.loadings.platens.Platens` and the disc's nominal size [m]."""

    diameter: float = 0.0
    thickness: float = 0.0
    zc: float = 0.0
    jaw_arc_deg: float = 0.0
    rim: float = 0.0
    lateral: str = "fixed"

    def jaw_members(self, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices of the spheres of the lower and the upper jaw: rim spheres within the arc of each."""
        dx, dz = positions[:, 0] - self.xc, positions[:, 2] - self.zc
        rho = np.hypot(dx, dz)
        rim = rho >= 0.5 * self.diameter - self.rim
        # angle from the loaded (vertical) diameter
        off = np.degrees(np.arctan2(np.abs(dx), np.abs(dz)))
        within = rim & (off <= 0.5 * self.jaw_arc_deg)
        return np.flatnonzero(within & (dz < 0)), np.flatnonzero(within & (dz > 0))


class BrazilianLoading(LabLoading):
    """``[loading]`` of ``test = "brazilian"``."""

    test: Literal["brazilian"]
    jaw_arc_deg: Annotated[float, Field(ge=0, le=90)] = Field(
        0.0,
        description="brazilian: ISRM's curved jaws as rigid caps: the rim spheres (centres within two largest radii "
        "of the disc's surface) within this arc, centred on the loaded diameter, at the top and at the bottom are "
        "moved rigidly (the upper cap down at the piston speed, the lower one held) instead of flat platens; "
        "0 = flat platens [degrees]",
    )
    lateral: Lateral = "fixed"

    @model_validator(mode="after")
    def _lateral_needs_jaws(self) -> "BrazilianLoading":
        if self.lateral != "fixed" and not self.jaw_arc_deg:
            raise ValueError("lateral is the jaws' setting: set jaw_arc_deg")
        return self


class Brazilian(LoadingTest):
    """``[loading] test = "brazilian"``."""

    name = "brazilian"
    specimen_shapes = ("disc",)
    config = BrazilianLoading
    load_columns = ("displacement_mm", "load_N", "tensile_stress_MPa", "reaction_N", "broken_tensile", "broken_shear")
    curves = (("displacement_mm", "tensile_stress_MPa", "2P / (pi D t)"),)
    axis_labels = ("platen displacement [mm]", "indirect tensile stress [MPa]")
    marks = ()
    validity_labels = (("central_share", "first breaks at the centre"),
                       ("platen_break_fraction", "pre-peak breaks at the loaders"),
                       ("diametral_break_fraction", "post-peak breaks on the loaded diameter"))
    summary_keys = {
        **PEAK_KEYS,
        "bts_MPa": "Brazilian tensile strength 2 P / (pi D t) at the raw peak [MPa]",
        "bts_smoothed_MPa": "the same at the smoothed peak [MPa]",
        "displacement_at_peak_mm": "upper platen travel at the raw peak [mm]",
        "validity": "central_share (of the first 20 breaks within half a radius of the centre along the loaded "
                    "diameter, >= 50 %), platen_break_fraction (pre-peak breaks within D/10 of a platen, <= 21 %), "
                    "diametral_break_fraction (post-peak breaks within D/8 of the loaded diameter, >= 63 %), valid, "
                    "reasons",
        "diameter_mm, thickness_mm": "the disc's cut diameter D and thickness t",
    }

    def geometry(self, scene, specimen) -> BrazilianGeometry:
        p = place_platens(specimen.packing.positions, specimen.contact_radii, specimen.packing.box)
        sp = scene.specimen
        g = BrazilianGeometry(**vars(p), diameter=sp.length_mm * 1e-3, thickness=sp.depth_mm * 1e-3,
                              zc=float(0.5 * specimen.packing.box[2]), jaw_arc_deg=float(scene.loading.jaw_arc_deg),
                              rim=2.0 * float(specimen.packing.radii.max()), lateral=scene.loading.lateral)
        if g.jaw_arc_deg:
            low, up = g.jaw_members(specimen.packing.positions)
            if not len(low) or not len(up):
                from eild_lmp.errors import InputError

                raise InputError(f"[loading] jaw_arc_deg = {g.jaw_arc_deg:g} holds no rim sphere at the top or the "
                                 "bottom of the disc: make it wider")
        return g

    def period(self, geometry, young: float, density: float) -> float:
        return 2.0 * geometry.height / np.sqrt(young / density)

    def loader_distance(self, points, geometry):
        return distance_to_platens(points, geometry)

    def integrate_group(self, plan) -> str:
        return "mobile" if plan.geometry.jaw_arc_deg and plan.geometry.lateral == "fixed" else "all"

    def system_section(self, specimen, plan) -> str:
        g = plan.geometry
        if not g.jaw_arc_deg:
            return ""
        low, up = g.jaw_members(specimen.packing.positions)
        return (f"# ---- the jaws: the rim spheres within {g.jaw_arc_deg:g} degrees of the loaded diameter, top and "
                "bottom, moved rigidly (ISRM's curved jaws)\n" + id_group("jaw_lo", low) + id_group("jaw_hi", up)
                + "group           jaws union jaw_lo jaw_hi\ngroup           mobile subtract all jaws\n")

    def deck_section(self, specimen, plan) -> str:
        if not plan.geometry.jaw_arc_deg:
            return platen_lines(plan) + "variable        none equal 0\n"
        return held_end_lines(plan, "jaw", plan.geometry.lateral, "jaw", body="disc") + "variable        none equal 0\n"

    def record_columns(self, plan) -> tuple[str, str]:
        return " v_react v_none", " reaction_N unused"

    def load_frame(self, raw: pd.DataFrame, tensile, shear, plan) -> pd.DataFrame:
        from eild_lmp.labtests.brazilian import brazilian_strength

        g = plan.geometry
        return self.record_frame(raw, tensile, shear, tensile_stress_MPa=brazilian_strength(
            1.0, g.diameter, g.thickness) * raw["load_N"] / 1e6)

    def results(self, load: pd.DataFrame, breaks: pd.DataFrame, plan, scene) -> dict:
        from eild_lmp.labtests.brazilian import brazilian_strength

        g = plan.geometry
        out = peak_summary(load, plan.smooth_records, "displacement_mm")
        out.update({"diameter_mm": g.diameter * 1e3, "thickness_mm": g.thickness * 1e3})
        if "step_at_peak" not in out:
            return out
        out["bts_MPa"] = brazilian_strength(out["peak_load_N"], g.diameter, g.thickness) / 1e6
        out["bts_smoothed_MPa"] = brazilian_strength(out["peak_load_smoothed_N"], g.diameter, g.thickness) / 1e6
        out["validity"] = disc_validity(breaks, out["step_at_peak"], g).to_dict()
        return out

    def summary_lines(self, s: dict) -> dict:
        f = value_formatter(s)
        checks = self.validity_lines(s)
        return {
            "specimen": f", disc {f('diameter_mm')} x {f('thickness_mm')} mm",
            "results": [f"  BTS           {f('bts_MPa', '{:.3f}', ' MPa')} raw ({f('bts_smoothed_MPa', '{:.3f}', ' MPa')} "
                        f"smoothed; 2P/(pi D t)), peak load {f('peak_load_N', '{:.1f}', ' N')} at "
                        f"{f('displacement_at_peak_mm', '{:.4f}', ' mm')}"],
            "checks": checks,
        }


def disc_validity(breaks: pd.DataFrame, step_at_peak: int, g: BrazilianGeometry) -> Validity:
    """The three checks of a Brazilian run (module docstring); each share has its uniform-spread value beside it."""
    from eild_lmp.labtests.brazilian import centre_initiation

    n = len(breaks)
    step = breaks["step"].to_numpy() if n else np.empty(0)
    x = breaks["x_m"].to_numpy(float) - g.xc if n else np.empty(0)
    z = breaks["z_m"].to_numpy(float) - g.zc if n else np.empty(0)
    r = 0.5 * g.diameter
    c = centre_initiation(np.column_stack([x, z]), g.diameter)
    pre, post = step <= step_at_peak, step > step_at_peak
    # within a tenth of the diameter of a platen: 10.4 % of the disc's area; within D/8 of the loaded
    # diameter: 31.5 %; "at most / at least twice that"
    platen = float(np.mean(np.abs(z[pre]) >= r - 0.1 * g.diameter)) if pre.any() else None
    split = float(np.mean(np.abs(x[post]) <= g.diameter / 8)) if post.any() else None
    reasons = []
    if c["first_breaks"] == 0:
        reasons.append("no break: the disc did not crack")
    elif not c["valid"]:
        reasons.append(f"only {c['central_share']:.0%} of the first {c['first_breaks']} breaks lie within half a "
                       "radius of the centre (at least 50 % required): the crack did not start at the centre")
    if platen is not None and platen > 0.21:
        reasons.append(f"{platen:.0%} of the pre-peak breaks lie within D/10 of a platen or jaw (at most 21 %, "
                       "twice a uniform spread): the disc crushed under the loaders")
    if split is None:
        reasons.append("no break after the peak: the fracture cannot be located")
    elif split < 0.63:
        reasons.append(f"only {split:.0%} of the post-peak breaks lie within D/8 of the loaded diameter (at least "
                       "63 %, twice a uniform spread): no diametral split")
    return Validity({"central_share": c["central_share"], "platen_break_fraction": platen,
                     "diametral_break_fraction": split}, tuple(reasons), {"first_breaks": c["first_breaks"]},
                    {"first": 20, "central_fraction": 0.5, "min_central_share": 0.5, "platen_band_D": 0.1,
                     "max_platen_share": 0.21, "diametral_band_D": 0.125, "min_diametral_share": 0.63})


__all__ = ["Brazilian", "BrazilianGeometry", "disc_validity"]
