"""The paper's shape-parameter study: one scene, several Weibull shapes, one report.

A study file names a base scene and the Weibull shapes to run on it::

    [study]
    name = "paper_study"
    base_scene = "three_point_bending_paper.toml"
    shapes = [2, 4, 6, "inf"]
    figure_shape = 4          # the shape of the single-shape figures (10)
    checkpoint_every = 20000  # steps; a killed study resumes inside a case

    [overrides]               # optional: scene keys replaced in every case
    output = { dump_every = 10000 }

Every case uses the base scene's packing seed (so the same packing) and its
heterogeneity seed (recorded per case); only ``weibull_shape`` changes.
``eild-lmp study FILE --out DIR`` runs the cases one after the other under
the same MPI communicator (``mpirun -np N eild-lmp study ...``), skips those
already completed, resumes those with a checkpoint, and writes the report
(:mod:`eild_lmp.report`) when all are done.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any, Union

from pydantic import BaseModel, ConfigDict, Field, PositiveInt, ValidationError, field_validator

from .errors import InputError, OutputExistsError
from .scene import Scene, _format_errors, load_scene, read_toml, scene_from_dict

Shape = Union[float, str]


class StudySection(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.\-]+$")]
    description: str = ""
    base_scene: str = Field(description="scene file of the specimen (relative to the study file)")
    shapes: Annotated[list[Shape], Field(min_length=1)] = Field(
        description="Weibull shape parameters of the cases; \"inf\" = homogeneous"
    )
    figure_shape: Shape = Field(4.0, description="shape of the single-shape figures")
    checkpoint_every: PositiveInt | None = Field(20000, description="checkpoint interval of each case [steps]")

    @field_validator("shapes", mode="after")
    @classmethod
    def _shapes(cls, v: list[Shape]) -> list[float]:
        out = [_shape_value(s) for s in v]
        if len(set(out)) != len(out):
            raise ValueError(f"shapes repeat a value: {v}")
        return sorted(out)

    @field_validator("figure_shape", mode="after")
    @classmethod
    def _figure_shape(cls, v: Shape) -> float:
        return _shape_value(v)


class StudyConfig(BaseModel):
    """A validated study file."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    study: StudySection
    overrides: dict[str, dict[str, Any]] = Field(default_factory=dict)


def _shape_value(s: Shape) -> float:
    if isinstance(s, str):
        if s.strip().lower() in ("inf", "infinity"):
            return math.inf
        raise ValueError(f"a shape is a number > 0 or \"inf\", got {s!r}")
    if not (s > 0):
        raise ValueError(f"a shape must be > 0, got {s}")
    return float(s)


def shape_label(shape: float) -> str:
    """``2.0 -> "2"``, ``inf -> "inf"``, ``2.5 -> "2.5"`` (directory and legend names)."""
    if math.isinf(shape):
        return "inf"
    return f"{shape:g}"


class Study:
    """A study file resolved into one validated scene per shape.

    Parameters
    ----------
    path
        The study file (TOML).
    scale
        Multiply the specimen's length, height and depth by this factor
        (particle sizes unchanged): a quick look at the study on a smaller beam.
    """

    def __init__(self, path: str | Path, scale: float | None = None):
        path = Path(path)
        data = read_toml(path, "study file")
        try:
            self.config = StudyConfig.model_validate(data)
        except ValidationError as err:
            raise InputError(_format_errors(err).replace("invalid scene", "invalid study file"), str(path)) from None
        if scale is not None and not (0 < scale <= 1):
            raise InputError(f"--scale must be in (0, 1], got {scale}")
        self.path = path.resolve()
        self.scale = scale
        s = self.config.study
        if s.figure_shape not in s.shapes:
            raise InputError(f"[study] figure_shape = {shape_label(s.figure_shape)} is not one of the shapes "
                             f"{[shape_label(x) for x in s.shapes]}", str(path))
        self.base = load_scene(self.path.parent / s.base_scene)
        self.scenes = {shape_label(x): self._case_scene(x) for x in s.shapes}

    @property
    def name(self) -> str:
        return self.config.study.name

    def _case_scene(self, shape: float) -> Scene:
        data = self.base.to_toml_dict()
        for section, values in self.config.overrides.items():
            if not isinstance(values, dict):
                raise InputError(f"[overrides] {section} must be a table of scene keys", str(self.path))
            data.setdefault(section, {}).update(values)
        het = data["heterogeneity"]
        if het.get("alpha_file") or het.get("eild"):
            raise InputError("the base scene fixes alpha_w (alpha_file or eild); a shape study needs weibull_shape",
                             str(self.path))
        het["weibull_shape"] = "inf" if math.isinf(shape) else shape
        sp = data["specimen"]
        if self.scale is not None and self.scale != 1:
            if sp.get("packing_file"):
                raise InputError("--scale cannot shrink a specimen read from a packing_file", str(self.path))
            for k in ("length_mm", "height_mm", "depth_mm"):
                sp[k] = sp[k] * self.scale
            lr = data["loading"].get("loader_radius_mm")
            if isinstance(lr, (int, float)):
                data["loading"]["loader_radius_mm"] = lr * self.scale
        data["name"] = f"{self.name}_shape{shape_label(shape)}"
        data["description"] = (f"{self.name}: {self.base.name} with Weibull shape {shape_label(shape)}"
                               + (f", specimen scaled by {self.scale:g}" if self.scale not in (None, 1) else ""))
        return scene_from_dict(data, base=self.path.parent, source=f"{self.path} (case shape {shape_label(shape)})")

    def resolved(self) -> dict:
        """What identifies the study's cases (compared when an output directory is reused)."""
        st = self.config.study.model_dump(mode="json")
        st["shapes"] = [shape_label(x) for x in self.config.study.shapes]  # JSON has no infinity
        st["figure_shape"] = shape_label(self.config.study.figure_shape)
        return {"study": st, "scale": self.scale,
                "cases": {k: s.to_toml_dict() for k, s in self.scenes.items()}}


def case_status(run_dir: Path) -> str:
    """``"missing"``, ``"completed"``, ``"failed"``, ``"resumable"`` (has a checkpoint) or ``"incomplete"``."""
    summ = run_dir / "summary.json"
    if not run_dir.exists():
        return "missing"
    status = json.loads(summ.read_text()).get("status") if summ.is_file() else None
    if status == "completed":
        return "completed"
    if status == "failed":
        return "failed"
    if (run_dir / "checkpoint" / "latest.json").is_file():
        return "resumable"
    return "incomplete"


def prepare_study_dir(study: Study, out: str | Path) -> Path:
    """Create the study directory, or check that an existing one holds this same study.

    Raises
    ------
    OutputExistsError
        ``out`` exists and is not this study's directory (other file, other
        shapes, scale or scene settings).
    """
    out = Path(out)
    marker = out / "study.json"
    want = study.resolved()
    if out.exists():
        if not out.is_dir():
            raise OutputExistsError(f"{out} exists and is not a directory")
        if marker.is_file():
            have = json.loads(marker.read_text())
            if have != json.loads(json.dumps(want)):
                diff = [k for k in want if json.dumps(want[k], sort_keys=True) != json.dumps(have.get(k), sort_keys=True)]
                raise OutputExistsError(
                    f"{out} holds another study (differs in {', '.join(diff)}); choose another --out"
                )
        elif any(out.iterdir()):
            raise OutputExistsError(f"{out} exists, is not empty and is not a study directory")
    return out


def run_study(study: Study, out: str | Path, progress: bool = True, retry_failed: bool = False,
              report: bool = True) -> dict:
    """Run (or continue) every case of a study, then write its report.

    Parameters
    ----------
    study
        The resolved study.
    out
        Study directory: ``study.json``, ``cases/shape_<label>/`` (run
        directories), ``report.md``, ``report.html``, ``figures/``.
    progress
        Progress bars of the cases.
    retry_failed
        Run again the cases whose earlier run failed (otherwise they are
        reported as failed and skipped).
    report
        Write the report when every case is completed.

    Returns
    -------
    dict
        ``{label: status}`` after the study, and ``report`` (path or None).
    """
    from . import lammps_runtime as rt
    from .ae.analysis import analyze_after_run
    from .rundir import write_json
    from .runner import _collective, resume_run, run_scene

    comm = rt.comm()
    rank = comm.Get_rank()
    out = _collective(lambda: prepare_study_dir(study, out), comm)

    def start():
        (out / "cases").mkdir(parents=True, exist_ok=True)
        write_json(out / "study.json", study.resolved())

    _collective(start, comm)
    statuses = {}
    say = (lambda msg: print(msg, flush=True)) if rank == 0 else (lambda msg: None)
    for label, scene in study.scenes.items():
        rd = out / "cases" / f"shape_{label}"
        st = _collective(lambda: case_status(rd), comm)
        if st == "completed":
            say(f"[{study.name}] shape {label}: completed earlier, skipped")
        elif st == "failed" and not retry_failed:
            say(f"[{study.name}] shape {label}: failed earlier (see {rd}/summary.json); --retry-failed runs it again")
            statuses[label] = "failed"
            continue
        else:
            try:
                if st == "resumable":
                    say(f"[{study.name}] shape {label}: resuming from its checkpoint")
                    resume_run(rd, progress=progress, checkpoint_every=study.config.study.checkpoint_every)
                else:
                    if st == "incomplete":
                        say(f"[{study.name}] shape {label}: an earlier run stopped before its first checkpoint; "
                            "starting it again")
                    say(f"[{study.name}] shape {label}: running {scene.name}")
                    run_scene(scene, rd, force=st in ("incomplete", "failed"), progress=progress,
                              checkpoint_every=study.config.study.checkpoint_every)
            except Exception as err:  # one failed case must not lose the others
                from .errors import RunFailedError

                if not isinstance(err, RunFailedError):
                    raise
                say(f"[{study.name}] shape {label}: run failed: {err}")
                statuses[label] = "failed"
                continue
        if rank == 0 and not (rd / "ae_summary.json").is_file():
            analyze_after_run(rd)
        statuses[label] = "completed"
    result = {"cases": statuses, "report": None}
    if report and rank == 0 and all(v == "completed" for v in statuses.values()):
        from .report import write_report

        result["report"] = str(write_report(out))
    return comm.bcast(result, root=0)


__all__ = ["Study", "StudyConfig", "run_study", "case_status", "shape_label", "prepare_study_dir"]
