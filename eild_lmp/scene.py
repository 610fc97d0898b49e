"""The scene file: a validated description of one fracture test.

A scene is a TOML file with the sections ``[specimen]``, ``[material]``,
``[heterogeneity]``, ``[loading]`` (with ``[loading.stop]``), ``[solver]``,
``[ae]`` and ``[output]``. User-facing quantities carry their unit in the key
name (``length_mm``, ``young_GPa``, ...); everything inside the package is SI.

:func:`load_scene` reads and validates a scene. Unknown keys, missing required
keys, wrong types and out-of-range values raise :class:`~eild_lmp.errors.InputError`
naming every offending key, before any work is done. Relative paths are
resolved against the directory of the scene file.

Coordinates inside eild-lmp: ``x`` is the beam axis (length), ``y`` the
thickness (depth) and ``z`` the loading direction (height); the piston moves
towards ``-z``.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    NonNegativeInt,
    PositiveFloat,
    PositiveInt,
    ValidationError,
    field_validator,
    model_validator,
)

from eild_lmp.errors import InputError
from eild_lmp.loadings import TESTS

Axis = Literal["height", "length", "depth"]


def _inf_or_positive(value: Any) -> Any:
    """Accept ``inf`` as a TOML float or as the string ``"inf"``."""
    if isinstance(value, str) and value.strip().lower() in ("inf", "infinity", "none"):
        return math.inf
    return value


ShapeValue = Annotated[float, Field(gt=0, allow_inf_nan=True), BeforeValidator(_inf_or_positive)]
Auto = Literal["auto"]


class _Section(BaseModel):
    # finite numbers only (dt_s = inf passed as a positive float); booleans are no numbers (pydantic's lax
    # mode reads young_GPa = true as 1.0)
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _no_booleans_as_numbers(cls, data):
        if isinstance(data, dict):
            for key, value in data.items():
                field = cls.model_fields.get(key)
                if isinstance(value, bool) and field is not None and not _takes_bool(field.annotation):
                    raise ValueError(f"{key} = {str(value).lower()}: a boolean where a number or a word is expected")
        return data


def _takes_bool(annotation) -> bool:
    """Whether a field's type admits a boolean (bool itself, or a union or annotation holding it)."""
    import typing

    if annotation is bool:
        return True
    return any(_takes_bool(a) for a in typing.get_args(annotation))


class SpecimenConfig(_Section):
    """Geometry and packing of the bonded specimen (lengths in mm)."""

    length_mm: PositiveFloat = Field(description="beam length along its axis [mm]")
    height_mm: PositiveFloat = Field(description="beam height, the loading direction [mm]")
    depth_mm: PositiveFloat = Field(description="beam thickness [mm]")
    radius_min_mm: PositiveFloat = Field(description="smallest sphere radius [mm]")
    radius_max_mm: PositiveFloat = Field(description="largest sphere radius [mm]")
    seed: NonNegativeInt = Field(1, description="seed of the packing generator")
    shape: Literal["box", "cylinder", "disc"] = Field(
        "box",
        description="'box': the whole box (a beam, a prism); 'cylinder': a core with its axis along the height "
        "(length_mm = depth_mm = its diameter), for UCS; 'disc': a disc with its axis along the thickness "
        "(length_mm = height_mm = its diameter, depth_mm its thickness), for the Brazilian test. Cut from the "
        "box packing keeping the spheres wholly inside (rough faces, as Yade's predicates); with packing_file the "
        "file holds the specimen as it is, and the shape gives its nominal diameter and cross-section",
    )
    packing: Literal["dense", "yade_like"] = Field(
        "dense",
        description="generator: 'dense' fills the box itself, walls flatten the faces (solid fraction "
        "about 0.6 over the box); 'yade_like' cuts the beam out of a periodic bulk keeping the spheres wholly "
        "inside, as Yade's randomDensePack (about 0.50 over the box, 0.57 in the bulk)",
    )
    packing_fraction: Union[Auto, Annotated[float, Field(gt=0.05, lt=0.74)]] = Field(
        "auto",
        description="solid fraction the generator fills: of the box ('dense'; 'auto' = 0.97 of the "
        "estimated jamming fraction of this box) or of the periodic bulk ('yade_like'; 'auto' = 0.571, "
        "randomDensePack's)",
    )
    packing_file: Path | None = Field(
        None, description="Yade x_y_z_r text packing (m) that replaces generation"
    )
    packing_axes: tuple[Axis, Axis, Axis] = Field(
        ("height", "length", "depth"),
        description="beam direction of the file's x, y and z columns",
    )
    max_overlap_fraction: float = Field(
        0.01,
        ge=0,
        lt=0.5,
        description="largest overlap (fraction of R1+R2) accepted in a packing file",
    )

    @property
    def diameter_mm(self) -> float | None:
        """The diameter of a cylinder or a disc [mm] (None for a box)."""
        return None if self.shape == "box" else self.length_mm

    @field_validator("packing_axes")
    @classmethod
    def _distinct_axes(cls, v: tuple[str, str, str]) -> tuple[str, str, str]:
        if len(set(v)) != 3:
            raise ValueError(f"must name each of height, length, depth once, got {list(v)}")
        return v

    @model_validator(mode="after")
    def _radius_range(self) -> "SpecimenConfig":
        if self.radius_max_mm < self.radius_min_mm:
            raise ValueError(
                f"radius range inverted: radius_min_mm = {self.radius_min_mm} > "
                f"radius_max_mm = {self.radius_max_mm}"
            )
        if self.packing_file is not None and (self.packing != "dense" or self.packing_fraction != "auto"):
            raise ValueError("packing_file replaces generation: give it without packing / packing_fraction")
        across = {"cylinder": ("length_mm", "depth_mm"), "disc": ("length_mm", "height_mm")}.get(self.shape)
        if across and not math.isclose(getattr(self, across[0]), getattr(self, across[1]), rel_tol=1e-9):
            raise ValueError(
                f"shape = {self.shape!r}: {across[0]} and {across[1]} are both its diameter and must be equal, got "
                f"{getattr(self, across[0])} and {getattr(self, across[1])} mm")
        dims = {"length_mm": self.length_mm, "height_mm": self.height_mm, "depth_mm": self.depth_mm}
        key = min(dims, key=dims.get)
        if self.packing_file is None and dims[key] < 2 * self.radius_max_mm:
            raise ValueError(
                f"{key} = {dims[key]} mm is less than one sphere "
                f"diameter (2 x radius_max_mm = {2 * self.radius_max_mm} mm)"
            )
        return self


class MaterialConfig(_Section):
    """Micro-parameters of the bonds (paper Table 1 units)."""

    young_GPa: Annotated[float, Field(gt=0, le=2000)] = Field(
        description="bond Young's modulus E [GPa] (<= 2000: a larger value is a unit slip)"
    )
    ks_over_kn: Annotated[float, Field(gt=0, le=10)] = Field(description="ks/kn [-]")
    friction_deg: Annotated[float, Field(ge=0, lt=90)] = Field(description="friction angle [deg]")
    cohesion_MPa: Annotated[float, Field(ge=0, le=1e5)] = Field(description="bond cohesion c [MPa]")
    tensile_MPa: Annotated[float, Field(gt=0, le=1e5)] = Field(description="bond tensile strength t [MPa]")
    density_kg_m3: Annotated[float, Field(ge=10, le=1e5)] = Field(
        description="particle density [kg/m3] (10..1e5: g/cm3 is a unit slip)"
    )
    interaction_range: Annotated[float, Field(ge=1.0)] = Field(
        description="gamma_int: pairs closer than gamma_int*(Ra+Rb) are bonded"
    )


class HeterogeneityConfig(_Section):
    """Per-bond cross-section factor alpha_w (Weibull, EILD, or a file)."""

    weibull_shape: ShapeValue | None = Field(
        None, description="Weibull shape of alpha_w; inf = homogeneous (alpha_w = 1)"
    )
    weibull_scale: PositiveFloat = Field(1.0, description="Weibull scale of alpha_w")
    cutoff_min: Annotated[float, Field(ge=0)] = Field(0.1, description="alpha_w clamp low")
    cutoff_max: PositiveFloat = Field(10.0, description="alpha_w clamp high")
    seed: NonNegativeInt = Field(12345, description="seed of the alpha_w generator")
    alpha_file: Path | None = Field(None, description="'id1 id2 alpha' file fixing alpha_w")
    eild: Path | None = Field(None, description="eild.json from `eild-lmp eild`")
    sampling: Literal["weibull", "empirical"] = Field(
        "weibull",
        description="'empirical' draws alpha_w from the measured edge lengths / mean",
    )
    area_rule: Literal["radius", "area"] = Field(
        "radius",
        description="'radius': A = pi (alpha r_min)^2 (Yade); 'area': A = alpha pi r_min^2 (paper eq. 12)",
    )

    @model_validator(mode="after")
    def _one_source(self) -> "HeterogeneityConfig":
        sources = [
            name
            for name, v in (
                ("weibull_shape", self.weibull_shape),
                ("alpha_file", self.alpha_file),
                ("eild", self.eild),
            )
            if v is not None
        ]
        if not sources:
            raise ValueError("give one of weibull_shape (a number or \"inf\"), alpha_file or eild")
        if len(sources) > 1:
            raise ValueError(f"give only one of weibull_shape, alpha_file, eild (got {sources})")
        if self.sampling == "empirical" and self.eild is None:
            raise ValueError("sampling = \"empirical\" needs eild = \"path/eild.json\"")
        if self.cutoff_max <= self.cutoff_min:
            raise ValueError(
                f"cutoffs inverted: cutoff_min = {self.cutoff_min} >= cutoff_max = {self.cutoff_max}"
            )
        return self


class StopConfig(_Section):
    """When the loading stops."""

    post_peak_fraction: Annotated[float, Field(gt=0, lt=1)] = Field(
        0.5, description="stop when the smoothed load falls below this fraction of its peak"
    )
    smoothing_window_ms: Union[Auto, PositiveFloat] = Field(
        "auto", description="trailing moving-average window [ms]; auto = the test's slowest elastic period "
        "(three-point bending: the first flexural period; the others: the axial period 2 H / vp)"
    )
    persist_records: PositiveInt = Field(5, description="consecutive records below the threshold")
    min_breaks: NonNegativeInt = Field(1, description="bonds that must have broken since the smoothed peak")
    max_deflection_mm: Union[Auto, PositiveFloat] = Field(
        "auto", description="hard stop at this piston travel [mm]; auto = height/40"
    )
    post_steps: Union[Auto, NonNegativeInt] = Field(
        "auto", description="steps run after the stop to close AE windows; auto = 2 windows"
    )


class ValidityConfig(_Section):
    """When a three-point bending run counts as a valid flexural test (eild_lmp.loadings.flexural_validity)."""

    midspan_min_fraction: Annotated[float, Field(ge=0, le=1)] = Field(
        0.8, description="least share of the post-peak breaks within H/2 of mid-span"
    )
    support_min_share: Annotated[float, Field(ge=0, le=2)] = Field(
        0.8, description="least ratio of a support's reaction to half the load up to the peak (averaged)"
    )
    loader_zone_max_fraction: Annotated[float, Field(ge=0, le=1)] = Field(
        0.1, description="largest share of the pre-peak breaks near a loader"
    )
    loader_zone_radii: PositiveFloat = Field(
        2.0, description="'near a loader': within this many loader radii of its contact line"
    )
    support_from_load_fraction: Annotated[float, Field(gt=0, lt=1)] = Field(
        0.5, description="check the support reactions from this share of the pre-peak load on"
    )


#: the loading tests (one class each in eild_lmp.loadings, which declares them) and the specimen
#: shapes each accepts
TEST_SHAPES: dict[str, tuple[str, ...]] = {name: cls.specimen_shapes for name, cls in TESTS.items()}
#: [loading] keys that belong to some tests only (the others refuse them), and those tests
TEST_ONLY_KEYS: dict[str, tuple[str, ...]] = {
    k: tuple(name for name, cls in TESTS.items() if k in cls.own_keys)
    for k in dict.fromkeys(k for cls in TESTS.values() for k in cls.own_keys)}


class LoadingConfig(_Section):
    """The test and its loaders."""

    test: Literal[tuple(TESTS)] = Field(
        description="'three_point_bending' (a beam on two supports, a piston at mid-span); 'ucs' (uniaxial "
        "compression of a cylinder or prism between two flat platens); 'triaxial' (a cylinder confined by a "
        "pressure on its mantle and its ends, then compressed between flat platens as in ucs); 'brazilian' (a disc compressed across "
        "its diameter between two flat platens); 'direct_tension' (a prism or cylinder pulled by bonded grips "
        "at its two ends). The load is along the height (z) in every test"
    )
    piston_velocity_m_s: Annotated[float, Field(gt=0, le=100)] = Field(
        description="speed of the piston, the upper platen or the upper grip [m/s]; the other side is fixed"
    )
    grip_length_mm: Union[Auto, PositiveFloat] = Field(
        "auto",
        description="direct tension: the spheres whose centres lie this close to an end of the specimen form "
        "its grip, moved rigidly [mm]; auto = height / 8",
    )
    jaw_arc_deg: Annotated[float, Field(ge=0, le=90)] = Field(
        0.0,
        description="brazilian: ISRM's curved jaws as rigid caps: the rim spheres (centres within two largest radii "
        "of the disc's surface) within this arc, centred on the loaded diameter, at the top and at the bottom are "
        "moved rigidly (the upper cap down at the piston speed, the lower one held) instead of flat platens; "
        "0 = flat platens [degrees]",
    )
    platens: Literal["flat", "capped"] = Field(
        "flat",
        description="ucs: 'flat' (two rigid platens; a specimen cut from a packing has rough ends, which touch "
        "them only where they stand out) or 'capped' (the end layers of the specimen, cap_thickness_mm thick, "
        "are moved rigidly with the platens: a specimen capped or ground flat and bonded to its platens, as a "
        "lab prepares one)",
    )
    cap_thickness_mm: Union[Auto, PositiveFloat] = Field(
        "auto",
        description="ucs with platens = 'capped': the spheres whose outer surface lies within this distance of "
        "an end form that end's cap [mm]; auto = one largest sphere diameter",
    )
    lateral: Literal["fixed", "free"] = Field(
        "fixed",
        description="ucs caps and brazilian jaws: 'fixed' (their spheres move rigidly with the platen: held "
        "across the load, not rotating; a platen that grips) or 'free' (their motion along the load is imposed; "
        "across it they move and rotate under their bonds, damped as the other spheres: a platen without "
        "friction, Yade's blockedDOFs = 'z')",
    )
    confining_MPa: Annotated[float, Field(ge=0, le=1000)] = Field(
        0.0,
        description="triaxial: the confining pressure sigma_3 (> 0): on the mantle as a jacket (the mantle is cut "
        "into patches about a sphere diameter wide, and each patch's pressure pushes its outermost sphere, bonded "
        "or loose, towards the axis), on the ends by the platens (the upper one servo-held at p A until the "
        "hydrostatic stage ends) [MPa]",
    )
    confining_ramp_periods: Annotated[float, Field(ge=0, le=1000)] = Field(
        10.0,
        description="triaxial: the confining pressure rises linearly from 0 over this many axial periods (2 H / vp) "
        "from step 0 (the hydrostatic stage); 0 = at once",
    )
    confining_hold_periods: Annotated[float, Field(ge=0, le=1000)] = Field(
        5.0,
        description="triaxial: the pressure is then held for this many axial periods before the upper platen "
        "moves, so that the deviatoric loading starts from rest",
    )
    end_zone_mm: Annotated[float, Field(ge=0)] = Field(
        0.0,
        description="ucs, triaxial, brazilian, direct_tension: bonds whose contact point lies within this distance (along the "
        "load) of a platen's face or a grip's inner face stay elastic and never break, as loader_contact = "
        "'elastic_zone' does for three-point bending (their would-be breaks go to loader_zone.csv, not to the "
        "breaks or the AE) [mm]; 0 = none",
    )
    loader_radius_mm: Union[Auto, PositiveFloat] = Field(
        "auto", description="radius of the supports and piston [mm]; auto = height/15"
    )
    support_inset_radii: Annotated[float, Field(ge=1)] = Field(
        2.0, description="support axes this many loader radii in from the beam ends"
    )
    loader_shape: Literal["cylinder", "polygon"] = Field(
        "cylinder",
        description="'cylinder': smooth LAMMPS region walls; 'polygon': prisms of loader_segments sides "
        "with Yade's sphere-facet contact law, as Yade's facetCylinder (needs the compiled plugin)",
    )
    loader_segments: Annotated[int, Field(ge=3, le=720)] = Field(
        20, description="sides of the polygonal loaders (Yade's facetCylinder default: 20)"
    )
    bearing_pad_radii: Annotated[float, Field(ge=0, le=20)] = Field(
        0.0,
        description="width of a flat bearing face on each polygonal loader, centred where it touches the "
        "beam [loader radii]; 0 = none (a vertex of the prism points at the beam, as Yade's)",
    )
    polygon_contacts: Literal["prism", "facets"] = Field(
        "prism",
        description="'prism': a sphere has one contact with a polygonal loader (or a platen), at its nearest point; "
        "'facets': one per triangular facet it overlaps, as Yade (two at an edge of the prism, or across the "
        "diagonal of a platen's face)",
    )
    wall_young_GPa: PositiveFloat = Field(80.0, description="loader Young's modulus [GPa]")
    wall_poisson: Annotated[float, Field(gt=0, lt=0.5)] = Field(0.45, description="loader ks/kn (Yade's FrictMat.poisson, which is ks/kn)")
    wall_friction_deg: Annotated[float, Field(ge=0, lt=90)] = Field(
        45.0, description="loader friction angle; the contact uses min(wall, material)"
    )
    loader_contact: Literal["none", "elastic_zone"] = Field(
        "none",
        description="'none': every bond may break (Yade); 'elastic_zone': bonds whose contact point lies "
        "within elastic_zone_radii loader radii of a loader's contact line stay elastic and never break "
        "(their would-be breaks are counted in loader_zone.csv and make no AE)",
    )
    elastic_zone_radii: PositiveFloat = Field(
        1.0, description="radius of the elastic zone around each loader contact line [loader radii]"
    )
    support_engagement: bool = Field(
        False,
        description="drive the supports as the author's bendingTest.py does (ensureBlockEngagement): at "
        "engagement_velocity_m_s (P/2 - R)/(P/2) along z, so that each carries half the load; the "
        "deflection adds their mean travel (polygon loaders only)",
    )
    engagement_velocity_m_s: Annotated[float, Field(gt=0, le=10)] = Field(
        0.01, description="largest support speed of the engagement [m/s] (the author's maxVel)"
    )
    rolling_loaders: Literal["none", "piston", "supports", "all"] = Field(
        "none",
        description="three-point-bending loaders that roll freely, pushing along their contact normals only (no "
        "friction), as the rollers of a fully articulated fixture (ASTM C1161): 'none' (Yade's: every loader has the "
        "loader friction), 'piston', 'supports', 'all'. A piston with friction pushes the beam sideways at its top "
        "while a support's friction holds it at the bottom: a couple over the beam's height that unloads a support. "
        "Supports without friction leave nothing to hold the beam along x (there is no gravity), and it can bounce "
        "off them (docs/study.md, 'Valid by design')",
    )
    bearings: Literal["prisms", "caps"] = Field(
        "prisms",
        description="'prisms': the loaders are rigid prisms that touch the beam's face (Yade's); 'caps': each loader "
        "holds the spheres of a strip of the face, cap_width_diameters wide across the whole thickness, whose "
        "outer surface lies within one largest sphere radius of the face (a capped or ground bearing): the piston's "
        "strip moves down, support 1's is pinned, support 2's is held along z only (a roller), and the piston's moves "
        "freely across the load, so that no friction couple forms, the beam cannot roll about its long axis on a "
        "few rough contacts, and each load acts over a strip centred on its line (docs/study.md, 'Valid by design')",
    )
    cap_width_diameters: Annotated[float, Field(gt=0, le=20)] = Field(
        1.0, description="width of each bearing cap along the beam [largest sphere diameters] (bearings = 'caps'); "
        "a wider cap holds the beam's end flat over its width, a partial clamp"
    )
    piston_ramp_periods: Annotated[float, Field(ge=0, le=100)] = Field(
        0.0,
        description="the piston's speed rises linearly from 0 to piston_velocity_m_s over this many first "
        "flexural periods of the beam (eild_lmp.loadings.beam_geometry.flexural_period), then stays; 0 = full speed from "
        "step 0 (Yade's), which strikes the beam and sets it rocking",
    )
    stop: StopConfig = StopConfig()
    validity: ValidityConfig = ValidityConfig()

    @model_validator(mode="after")
    def _keys_of_the_test(self) -> "LoadingConfig":
        # a key away from its default (not "given": a scene dumped and validated again gives every key)
        foreign = sorted(k for k, tests in TEST_ONLY_KEYS.items()
                         if self.test not in tests and getattr(self, k) != type(self).model_fields[k].get_default(
                             call_default_factory=True))
        if foreign:
            owners = " or ".join(repr(t) for t in TEST_ONLY_KEYS[foreign[0]])
            raise ValueError(f"test = {self.test!r} has no {', '.join(foreign)} (keys of test = {owners})")
        TESTS[self.test]().check_loading(self)
        return self

    @model_validator(mode="after")
    def _engagement_needs_polygons(self) -> "LoadingConfig":
        if self.support_engagement and self.loader_shape != "polygon":
            raise ValueError("support_engagement drives polygonal loaders: set loader_shape = \"polygon\"")
        if self.bearings == "caps" and (self.bearing_pad_radii or self.support_engagement
                                        or self.rolling_loaders != "none"):
            raise ValueError("bearings = 'caps' holds the face's spheres: it has no bearing_pad_radii, "
                             "support_engagement or rolling_loaders (the caps are free across the load already)")
        if self.bearing_pad_radii and (self.loader_shape != "polygon" or self.loader_segments % 2):
            raise ValueError("bearing_pad_radii needs loader_shape = \"polygon\" with an even loader_segments")
        return self


class SolverConfig(_Section):
    """Time integration and the bond law."""

    dt_s: PositiveFloat | None = Field(None, description="fixed time step [s]")
    timestep_fraction: Annotated[float, Field(gt=0, le=1)] = Field(
        0.3, description="dt = fraction x critical step, when dt_s is not given"
    )
    damping: Annotated[float, Field(ge=0, lt=1)] = Field(
        0.2, description="local non-viscous (Cundall) damping coefficient"
    )
    damping_velocity: Literal["half_step", "predicted"] = Field(
        "half_step",
        description="the velocity whose sign against the force sets the damping: 'half_step': LAMMPS's fix "
        "damping/cundall (the integrator's half-step velocity); 'predicted': Yade's NewtonIntegrator "
        "(cundallDamp2nd: v + dt a / 2, plugin fix eild/damping)",
    )
    bond_law: str = Field(
        "jcfpm",
        description="a law of the registry eild_lmp.laws.LAWS: 'jcfpm': Yade's JCFpm law (compiled plugin, "
        "exact); 'bpm_rotational': stock LAMMPS, combined break rule (docs/bond_laws.md)",
    )
    record_every: PositiveInt = Field(10, description="load record interval [steps]")
    neighbor_skin_mm: Union[Auto, PositiveFloat] = Field(
        "auto", description="neighbour-list skin [mm]; auto = 0.1 radius_min"
    )
    max_steps: PositiveInt | None = Field(None, description="hard limit on loading steps")


    @field_validator("bond_law")
    @classmethod
    def _registered_law(cls, v: str) -> str:
        from eild_lmp.laws import LAWS  # the registry: a new law needs no change here

        if v not in LAWS:
            raise ValueError(f"unknown bond law {v!r}; one of {sorted(LAWS)}")
        return v

class AEConfig(_Section):
    """In-run sampling for the acoustic-emission analyzer."""

    enabled: bool = True
    mode: Literal["auto", "record", "online"] = Field(
        "auto",
        description="'record': keep the windowed strain energies near every break, so `eild-lmp ae` can "
        "redo the analysis with any lambda <= lambda_max (memory and disk grow with breaks x neighbours x "
        "window); 'online': detect the events during the run with lambda_analysis and cluster only "
        "(bounded memory, for large specimens); 'auto': record up to 5000 bonds, online above",
    )
    lambda_max: Annotated[float, Field(gt=0, le=20)] = Field(
        5.0, description="largest lambda the analyzer may be asked for (window = lambda (R1+R2))"
    )
    analyze: bool = Field(True, description="run the AE analyzer when the run completes (ae_events.csv, figures)")
    lambda_analysis: Annotated[float, Field(gt=0, le=20)] = Field(
        3.0, description="lambda of that automatic analysis (Yade's default momentRadiusFactor is 3)"
    )
    cluster: bool = Field(True, description="cluster breaks into events in that analysis")
    b_value_min_events: Annotated[int, Field(ge=2)] = Field(
        50, description="that analysis gives the catalogue's b-values only from this many events up (Aki's "
        "standard error b/sqrt(n) is 14 % at 50; a small beam's 30 events leave 5-10 above Mc); the study "
        "computes its own b-values as inputs/claims.toml defines them"
    )

    @model_validator(mode="after")
    def _lambda_within_recording(self) -> "AEConfig":
        if self.lambda_analysis > self.lambda_max:
            raise ValueError(
                f"[ae] lambda_analysis = {self.lambda_analysis} exceeds lambda_max = {self.lambda_max}: "
                "the recorder keeps only the bonds within lambda_max (R1+R2) of a break"
            )
        return self


class OutputConfig(_Section):
    """Optional outputs."""

    dump_every: NonNegativeInt = Field(
        0,
        description="LAMMPS 'dump custom' interval for OVITO/MDAnalysis/ParaView [steps], "
        "plus a frame of the last step; 0 = off",
    )
    progress: bool = Field(True, description="show a progress bar")
    figures: bool = Field(
        True,
        description="draw the run's figures when it ends (record.png and, with an AE analysis, ae_magnitudes.png "
        "and ae_map.png); false saves their cost (about 1 s: matplotlib and three renderings), "
        "`eild-lmp plot RUN_DIR` draws them later",
    )


class Scene(BaseModel):
    """A whole, validated scene."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.\-]+$")]
    description: str = ""
    specimen: SpecimenConfig
    material: MaterialConfig
    heterogeneity: HeterogeneityConfig
    loading: LoadingConfig
    solver: SolverConfig = SolverConfig()
    ae: AEConfig = AEConfig()
    output: OutputConfig = OutputConfig()

    @model_validator(mode="after")
    def _shape_of_the_test(self) -> "Scene":
        shapes = TEST_SHAPES[self.loading.test]
        if self.specimen.shape not in shapes:
            raise ValueError(f"[loading] test = {self.loading.test!r} needs [specimen] shape = "
                             f"{' or '.join(repr(x) for x in shapes)}, got {self.specimen.shape!r}")
        TESTS[self.loading.test]().check_specimen(self.loading, self.specimen)
        return self

    @model_validator(mode="after")
    def _interaction_range_limit(self) -> "Scene":
        rmin, rmax = self.specimen.radius_min_mm, self.specimen.radius_max_mm
        limit = (rmin + rmax) / rmax
        if self.material.interaction_range >= limit:
            raise ValueError(
                f"[material] interaction_range = {self.material.interaction_range} violates "
                f"gamma_int < (Rmin+Rmax)/Rmax = {limit:.6g} for radii "
                f"[{rmin}, {rmax}] mm: a bond could then skip over a whole sphere"
            )
        return self

    @classmethod
    def from_file(cls, path: str | Path) -> "Scene":
        """Read and validate a scene file (:func:`load_scene`)."""
        return load_scene(path)

    # ------------------------------------------------------------------ output
    def to_toml_dict(self) -> dict[str, Any]:
        """Plain data for writing the resolved scene back as TOML."""
        data = self.model_dump(mode="json", exclude_none=True)
        shape = self.heterogeneity.weibull_shape
        if shape is not None and math.isinf(shape):
            data["heterogeneity"]["weibull_shape"] = "inf"
        return data

    def with_updates(self, updates: dict[str, Any]) -> "Scene":
        """A copy with some keys replaced (:func:`merge_updates`), validated again."""
        return _validate(merge_updates(self.model_dump(), updates), "scene")


def merge_updates(data: dict[str, Any], updates: dict[str, Any]) -> dict[str, Any]:
    """Scene data with some keys replaced: tables merged key by key, at any depth.

    A value of None removes the key (back to its default); any other value
    replaces it. ``data`` is not changed. The one way a scene is derived from
    another: :meth:`Scene.with_updates`, a study's ``[overrides]``, the tests'
    and the benchmarks' scene variants.
    """
    out = dict(data)
    for key, value in updates.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge_updates(out[key], value)
        else:
            out[key] = value
    return out


def format_validation_errors(err: ValidationError, what: str = "scene") -> str:
    """A pydantic validation error as one line per bad key, ``[section] key: what is wrong (got ...)``.

    Shared by the scene, study and claims files (``what`` names the file kind).
    """
    lines = []
    for e in err.errors():
        loc = [str(p) for p in e["loc"]]
        if loc and loc[0] in Scene.model_fields and len(loc) > 1:
            key = "[" + ".".join(loc[:-1]) + "] " + loc[-1]
        else:
            key = ".".join(loc) if loc else "(scene)"
        msg = e["msg"]
        if e["type"] == "missing":
            msg = "required key is missing"
        elif e["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; see docs/scene.md)"
        inp = e.get("input")
        got = "" if e["type"] in ("missing",) or isinstance(inp, dict) else f" (got {inp!r})"
        lines.append(f"  {key}: {msg}{got}")
    return f"invalid {what}:\n" + "\n".join(lines)


def _validate(data: dict[str, Any], source: str) -> Scene:
    try:
        return Scene.model_validate(data)
    except ValidationError as err:
        raise InputError(format_validation_errors(err), source) from None


def _resolve_paths(data: dict[str, Any], base: Path) -> None:
    for section, key in (
        ("specimen", "packing_file"),
        ("heterogeneity", "alpha_file"),
        ("heterogeneity", "eild"),
    ):
        sec = data.get(section)
        if isinstance(sec, dict) and isinstance(sec.get(key), str):
            p = Path(sec[key]).expanduser()
            sec[key] = str(p if p.is_absolute() else (base / p).resolve())


def load_validated(path: str | Path, what: str, model: type[BaseModel]):
    """A TOML file validated by a pydantic model; every bad key named (:class:`InputError`)."""
    path = Path(path)
    data = read_toml(path, what)
    try:
        return model.model_validate(data)
    except ValidationError as err:
        raise InputError(format_validation_errors(err, what), str(path)) from None


def read_toml(path: Path, what: str) -> dict[str, Any]:
    """A TOML file as a dictionary; a missing or malformed file is an :class:`InputError`."""
    if not path.is_file():
        raise InputError(f"{what} not found: {path}")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8-sig"))
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"not valid TOML: {err}", str(path)) from None
    except UnicodeDecodeError as err:
        raise InputError(f"not a text file: {err}", str(path)) from None


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file.

    Parameters
    ----------
    path
        TOML scene file. Relative paths inside it are taken relative to its
        directory.

    Returns
    -------
    Scene
        The validated scene with every default filled in.

    Raises
    ------
    InputError
        The file is missing or not TOML, a key is unknown or missing, a value is
        out of range, or a referenced file does not exist.
    """
    path = Path(path)
    data = read_toml(path, "scene file")
    _resolve_paths(data, path.parent.resolve())
    scene = _validate(data, str(path))
    _check_files_exist(scene, str(path))
    return scene


def scene_from_dict(data: dict[str, Any], base: str | Path = ".", source: str = "scene") -> Scene:
    """Validate a scene given as a dictionary (same rules as :func:`load_scene`)."""
    import copy

    data = copy.deepcopy(data)
    _resolve_paths(data, Path(base).resolve())
    scene = _validate(data, source)
    _check_files_exist(scene, source)
    return scene


def as_resolved_now(data: dict[str, Any]) -> dict[str, Any]:
    """A resolved scene written earlier (a checkpoint's, a study's case), as this version resolves it.

    A key added to the scene since then takes its default, which is what the earlier version did
    without the key: the scene is the same and a resume or a study may go on. Anything else that
    changed (a key removed or renamed, a value out of today's bounds) leaves ``data`` as it is,
    so that the comparison with today's scene names it.
    """
    import copy

    try:
        return _validate(copy.deepcopy(data), "an earlier resolved scene").to_toml_dict()
    except InputError:
        return data


def _check_files_exist(scene: Scene, source: str) -> None:
    for key, p in (
        ("[specimen] packing_file", scene.specimen.packing_file),
        ("[heterogeneity] alpha_file", scene.heterogeneity.alpha_file),
        ("[heterogeneity] eild", scene.heterogeneity.eild),
    ):
        if p is not None and not Path(p).is_file():
            raise InputError(f"{key}: file not found: {p}", source)
