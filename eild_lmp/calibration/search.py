"""The calibration loop: optuna asks, the MPI rank groups run the cases, optuna is told.

``mpirun -np N eild-lmp calibrate CAL.toml --out DIR`` splits the world into groups
of ``ranks_per_case`` ranks (as a study does); each round, rank 0 asks optuna for a
batch of trials (one per group by default), every case of the batch (test x seed) is
dealt to the groups, and the measured macro-properties and their misfit are told back.
The search stops when one trial meets every target within its tolerance, or after
``trials`` evaluations.

Why optuna: a maintained library with an ask-and-tell interface that one rank can
drive while the others run LAMMPS, batches (TPE's constant liar), a storage that
survives a kill (SQLite in DIR/optuna.db: a resumed calibration re-evaluates the trials
the kill left running, from the case cache), and samplers for a handful of continuous
parameters (TPE; CMA-ES with the ``cmaes`` package). GrainLearning's iterative Bayesian
filter is the other choice the field uses; it runs a fixed ensemble per iteration
(tens of evaluations each) and drives the model through its own callback, where
optuna lets us stop at the first evaluation inside the tolerances and keeps the MPI
scheduling with LAMMPS.
"""

from __future__ import annotations

import json
import logging
import math
import time
from pathlib import Path

from eild_lmp.calibration.config import CalibrationConfig, load_calibration
from eild_lmp.calibration.evaluate import case_scenes, converged, loss, measured
from eild_lmp.calibration.report import read_trials, write_report
from eild_lmp.errors import InputError, OutputExistsError
from eild_lmp.batch import RankGroups, run_case
from eild_lmp.rundir import ended_summary

logger = logging.getLogger(__name__)


def _resolved(cfg: CalibrationConfig, path: Path) -> dict:
    return {"file": str(path.resolve()), "config": cfg.model_dump(mode="json")}


def _identity(resolved: dict) -> dict:
    """What must match to continue a calibration directory: all but the trial budget and the batch size."""
    cfg = json.loads(json.dumps(resolved["config"]))
    for k in ("trials", "batch"):
        cfg["calibration"].pop(k, None)
    return cfg


def _prepare(cfg: CalibrationConfig, path: Path, out: Path) -> Path:
    """The calibration directory: new, or this calibration's own (resumed); anything else is refused."""
    from eild_lmp._io import write_json

    out = Path(out)
    marker = out / "calibration.json"
    if out.exists() and any(out.iterdir()):
        if not marker.is_file():
            raise OutputExistsError(f"{out} exists and is not a calibration directory: choose another --out")
        old = json.loads(marker.read_text())
        if _identity(old) != _identity(_resolved(cfg, path)):
            raise OutputExistsError(f"{out} holds another calibration ({old['file']}): choose another --out")
    (out / "cases").mkdir(parents=True, exist_ok=True)
    (out / "trials").mkdir(exist_ok=True)
    write_json(marker, _resolved(cfg, path))
    return out


def _sampler(cfg: CalibrationConfig, offset: int = 0):
    """The sampler; ``offset`` (the trials already in the storage) shifts its seed, so that a resumed
    search does not draw its first trials again."""
    import optuna

    c = cfg.calibration
    seed = c.sampler_seed + 7919 * offset
    if c.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if c.sampler == "cmaes":
        try:
            import cmaes  # noqa: F401
        except ImportError:
            raise InputError("[calibration] sampler = \"cmaes\" needs the cmaes package (pip install cmaes)") from None
        # the search is centred on [start] when there is one (optuna's default centre is the middle
        # of the ranges, which makes a start near the answer no help at all); parameters the start
        # leaves out start from the middle of their range (geometric for a log scale)
        if not cfg.start:
            return optuna.samplers.CmaEsSampler(seed=seed)
        x0 = {k: cfg.start.get(k, math.sqrt(p.low * p.high) if p.is_log else 0.5 * (p.low + p.high))
              for k, p in cfg.parameters.items()}
        import warnings

        # optuna 4.9 deprecates x0 (removal planned for 6.0) without a replacement for a given centre;
        # where it is gone, the start is only the first trial, as with the other samplers
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            try:
                return optuna.samplers.CmaEsSampler(seed=seed, x0=x0)
            except TypeError:
                return optuna.samplers.CmaEsSampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed, multivariate=True, constant_liar=True)


def _open_study(cfg: CalibrationConfig, out: Path):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = optuna.storages.RDBStorage(f"sqlite:///{(out / 'optuna.db').resolve()}")
    study = optuna.create_study(study_name=cfg.calibration.name, storage=storage, load_if_exists=True,
                                direction="minimize", sampler=_sampler(cfg))
    if not study.trials and cfg.start:
        study.enqueue_trial(dict(cfg.start))
    elif study.trials:
        study.sampler = _sampler(cfg, offset=len(study.trials))
    return study


def _next_batch(cfg: CalibrationConfig, study, out: Path, batch: int) -> list[tuple[int, dict]]:
    """Trials to evaluate now: those a kill left running, else new ones (empty: the search is over)."""
    from optuna.trial import TrialState

    trials = study.get_trials(deepcopy=False)
    done = {t.number for t in trials if t.state == TrialState.COMPLETE}
    if any(r["converged"] and r["number"] in done for r in read_trials(out)):
        return []
    running = [t for t in trials if t.state == TrialState.RUNNING]
    if running:
        return [(t.number, dict(t.params)) for t in running]
    left = cfg.calibration.trials - sum(t.state in (TrialState.COMPLETE, TrialState.FAIL) for t in trials)
    out = []
    for _ in range(max(0, min(batch, left))):
        t = study.ask()
        params = {name: t.suggest_float(name, p.low, p.high, log=p.is_log) for name, p in cfg.parameters.items()}
        out.append((t.number, params))
    return out


def run_calibration(path: str | Path, out: str | Path, progress: bool = False) -> dict:
    """Run (or continue) a calibration; every rank calls this under ``mpirun``.

    Returns
    -------
    dict
        ``best`` (trial number, parameters, loss, converged), ``trials`` evaluated,
        ``report`` path (on every rank).
    """
    from eild_lmp.lammps.runtime import collective

    cfg, path = load_calibration(path)
    with RankGroups(cfg.calibration.ranks_per_case, cfg.calibration.name) as rg:
        world = rg.world
        batch = rg.groups if cfg.calibration.batch == "auto" else cfg.calibration.batch
        # every test scene must build before anything is written
        collective(lambda: case_scenes(cfg, path.parent, {k: p.low for k, p in cfg.parameters.items()}), world)
        out = collective(lambda: _prepare(cfg, path, out), world)
        opened = {}  # the search's study lives on rank 0; opening it there may fail like any rank-0 work

        def open_study():
            opened["study"] = _open_study(cfg, out)

        collective(open_study, world)
        study = opened.get("study")
        t0 = time.perf_counter()
        while True:
            # rank 0's work goes through collective: an error there must not leave the others waiting
            todo = collective(lambda: _next_batch(cfg, study, out, batch), world)
            if not todo:
                break
            cases = [(number, c) for number, params in todo for c in case_scenes(cfg, path.parent, params)]
            t_round = time.perf_counter()
            for number, c in rg.mine(cases):
                run_case(c.scene, out / "cases" / c.key, rg.comm, rg.say, f"trial {number} {c.test} seed {c.seed}",
                         progress=progress and rg.groups == 1)
            world.Barrier()
            collective(lambda: _tell(cfg, study, out, todo, cases, time.perf_counter() - t_round), world)
        return collective(lambda: write_report(cfg, path, out, study, wall_s=time.perf_counter() - t0), world)


def evaluate_params(path: str | Path, params: dict[str, float], out: str | Path) -> dict:
    """Run one evaluation of a calibration file at given micro-parameters (e.g. its ``[reference]``).

    The cases go to ``out/cases`` (the same cache as the calibration's), dealt to the
    MPI rank groups; every rank gets the measured targets (:func:`measured`).
    """
    from eild_lmp.lammps.runtime import collective

    cfg, path = load_calibration(path)
    with RankGroups(cfg.calibration.ranks_per_case, cfg.calibration.name) as rg:
        world = rg.world
        out = Path(out)
        cases = case_scenes(cfg, path.parent, params)
        collective(lambda: (out / "cases").mkdir(parents=True, exist_ok=True), world)
        for c in rg.mine(cases):
            run_case(c.scene, out / "cases" / c.key, rg.comm, lambda m: None, f"{c.test} seed {c.seed}")
        world.Barrier()

        def conclude():
            summaries: dict[str, list[dict]] = {}
            for c in cases:
                summaries.setdefault(c.test, []).append(ended_summary(out / "cases" / c.key) or {})
            return measured(cfg, summaries)

        return collective(conclude, world)


def _tell(cfg, study, out: Path, todo, cases, wall_s: float) -> None:
    from optuna.trial import TrialState

    for number, params in todo:
        summaries: dict[str, list[dict]] = {}
        for n, c in cases:
            if n != number:
                continue
            summaries.setdefault(c.test, []).append(ended_summary(out / "cases" / c.key) or {})
        macros = measured(cfg, summaries)
        value = loss(macros)
        record = {"number": number, "params": params, "macros": macros, "loss": value, "converged": converged(macros),
                  "cases": [c.key for n, c in cases if n == number], "round_wall_s": wall_s}
        from eild_lmp._io import write_json

        write_json(out / "trials" / f"{number:04d}.json", record)
        if value == float("inf"):
            study.tell(number, state=TrialState.FAIL)
        else:
            study.tell(number, value)
        got = ", ".join(f"{k.split('.')[1]} {m['mean']:.4g}" if m["mean"] is not None else f"{k} n/a"
                        for k, m in macros.items())
        logger.info(f"[{cfg.calibration.name}] trial {number}: {got}; loss {value:.4g}"
                    + (" (within every tolerance)" if converged(macros) else ""))


__all__ = ["run_calibration", "evaluate_params"]
