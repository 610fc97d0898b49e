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

from eild_lmp.config import Auto, Section
from eild_lmp.errors import InputError
from eild_lmp.loadings import TESTS

Axis = Literal["height", "length", "depth"]


def _inf_or_positive(value: Any) -> Any:
    """Accept ``inf`` as a TOML float or as the string ``"inf"``."""
    if isinstance(value, str) and value.strip().lower() in ("inf", "infinity", "none"):
        return math.inf
    return value


ShapeValue = Annotated[float, Field(gt=0, allow_inf_nan=True), BeforeValidator(_inf_or_positive)]
class SpecimenConfig(Section):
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


class MaterialConfig(Section):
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
    rolling_friction: Annotated[float, Field(ge=0, le=1)] = Field(
        0.0, description="rolling resistance mu_r of the contact law (LAMMPS pair granular's `rolling sds`: the "
        "rolling moment capped at mu_r Fn R_eff, its stiffness 2.25 mu_r^2 kn R_eff^2, Ai et al. 2011, 3D). It acts "
        "on pairs without a bond: spheres never bonded that touch and, with bond_law = 'bpm_rotational', broken "
        "bonds (jcfpm keeps a broken bond in its own frictional law: docs/labtests.md); 0 = none, as JCFpm and Yade [-]"
    )
    twisting_resistance: bool = Field(
        False, description="twisting resistance of the contact law: pair granular's `twisting marshall` (stiffness "
        "and friction from the tangential spring, Marshall 2009), on the same pairs as rolling_friction; false = none, "
        "as JCFpm"
    )


class HeterogeneityConfig(Section):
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


def _keys_of_the_test(data: Any) -> Any:
    """Another test's key set away from its default is an error; at its default it is dropped (a scene dumped
    by an earlier version, or derived from another test's scene, may hold it)."""
    if not isinstance(data, dict) or data.get("test") not in TESTS:
        return data  # the union names a missing or unknown test
    test = data["test"]
    own = TESTS[test].config.model_fields
    kept, foreign = {}, {}
    for key, value in data.items():
        owners = [name for name, cls in TESTS.items() if key in cls.config.model_fields]
        if key in own or not owners:
            kept[key] = value  # the test's key, or an unknown one (the model names it)
            continue
        default = TESTS[owners[0]].config.model_fields[key].get_default(call_default_factory=True)
        if value != (default.model_dump() if isinstance(default, BaseModel) else default):
            foreign[key] = owners
    if foreign:
        first = next(iter(foreign))
        hint = TESTS[test].config.foreign_hints.get(first)
        raise ValueError(f"test = {test!r} has no {', '.join(foreign)} (keys of test = "
                         + " or ".join(repr(t) for t in foreign[first]) + ")" + (f": {hint}" if hint else ""))
    return kept


#: ``[loading]``: the model of the test its ``test`` names (each test's module declares it,
#: :mod:`eild_lmp.loadings`), its keys checked there
LoadingConfig = Annotated[Union[tuple(cls.config for cls in TESTS.values())], Field(discriminator="test"),
                          BeforeValidator(_keys_of_the_test)]


class SolverConfig(Section):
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

class AEConfig(Section):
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


class OutputConfig(Section):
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
        shapes = TESTS[self.loading.test].specimen_shapes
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
        if loc[:1] == ["loading"] and len(loc) > 2 and loc[1] in TESTS:
            del loc[1]  # the union's member: its keys are [loading]'s
        if e["type"] in ("union_tag_invalid", "union_tag_not_found"):
            loc = loc + ["test"]
            tag = (e.get("ctx") or {}).get("tag")
            e = {**e, "type": "missing" if tag is None else e["type"], "input": tag,
                 "msg": f"unknown test; one of {', '.join(repr(t) for t in TESTS)}"}
        if loc and loc[0] in Scene.model_fields and len(loc) > 1:
            key = "[" + ".".join(loc[:-1]) + "] " + loc[-1]
        elif len(loc) == 1 and loc[0] in Scene.model_fields and loc[0] not in ("name", "description"):
            key = f"[{loc[0]}]"  # a check across the section's keys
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
