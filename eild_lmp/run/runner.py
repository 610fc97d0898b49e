"""Running a scene: specimen -> deck -> LAMMPS -> run directory.

:func:`run_scene` is what ``eild-lmp run`` does; :func:`write_deck_dir` is
``eild-lmp deck``. Under ``mpirun -np N`` every rank calls :func:`run_scene`:
rank 0 checks the output, builds the specimen and writes the files; all ranks
run LAMMPS together; rank 0 writes the results.
"""

from __future__ import annotations

import logging
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from eild_lmp import __version__
from eild_lmp.lammps import runtime as rt
from eild_lmp.lammps.deck import TRAJ_COLUMNS, DeckFiles, final_frame_command, write_deck
from eild_lmp.lammps.checkpoint import Checkpoint, read_checkpoint, restore_reporters
from eild_lmp.lammps.engine import Engine
from eild_lmp.errors import InputError, RunFailedError, RunInterruptedError
from eild_lmp.plan import STABLE_FRACTION, RunPlan, elastic_zone_bonds, make_plan
from eild_lmp.ae.live.online import OnlineAE
from eild_lmp.ae.live.online_plugin import PluginOnlineAE
from eild_lmp.ae.live.recorder import AERecorder
from eild_lmp.ae.live.recorder_plugin import PluginAERecorder
from eild_lmp.lammps.reporters import (
    BreakLog,
    ElasticZoneMonitor,
    Progress,
    StabilityGuard,
    StopRule,
    break_state_reporter,
)
from eild_lmp.rundir import RunDirectory, clear_for_writing, prepare_output, run_status, write_scene
from eild_lmp._io import free_reserve, is_disk_full, lock_output_dir, release_output_dir, reserve_space, write_csv, write_json, write_text
from eild_lmp.scene import Scene
from eild_lmp.model.specimen import Specimen, build_specimen
from eild_lmp.run.summary import break_modes, break_results, cumulative_modes


logger = logging.getLogger(__name__)
#: warnings already given by this process (:func:`preflight`)
_WARNED: set[str] = set()

#: below the critical time step the stability guard looks every this many load records
GUARD_RECORDS = 10

def check_checkpoint_interval(every: int | None) -> None:
    """A checkpoint interval is a positive multiple of the deck's neighbour-build grain.

    The deck builds its neighbour lists at every multiple of
    :data:`eild_lmp.lammps.deck.CHECKPOINT_GRAIN` steps; a run split there (and
    resumed there) sees the lists the unsplit run saw, so its outputs are the
    same to the last bit (1 rank).
    """
    from eild_lmp.lammps.deck import CHECKPOINT_GRAIN

    if every is not None and (every <= 0 or every % CHECKPOINT_GRAIN):
        raise InputError(f"checkpoint_every (--checkpoint-every) must be a positive multiple of {CHECKPOINT_GRAIN} steps, got {every}")


def write_outputs_of_specimen(rd: RunDirectory, scene: Scene, specimen: Specimen, plan: RunPlan) -> DeckFiles:
    """The inputs part of a run directory: scene, particles, bonds, deck."""
    write_scene(rd.scene, scene)
    write_csv(rd.particles, specimen.particles_frame())
    write_csv(rd.bonds, specimen.bonds.to_frame())
    return write_deck(scene, specimen, plan, rd.deck)


def preflight(scene: Scene, n_ranks: int = 1):
    """Everything checked before the first file is written: the plugin and the machine's memory.

    Returns
    -------
    eild_lmp.model.resources.ResourceEstimate

    Raises
    ------
    InputError
        The scene would need more memory than the machine has (the message
        gives the estimate and the limit).
    PluginUnavailableError
        The compiled plugin is missing or stale.
    """
    from eild_lmp.lammps.plugin import plugin_path
    from eild_lmp.model.resources import check_resources

    est = check_resources(scene, n_ranks, source=f"scene {scene.name!r}")
    plugin_path()    # a missing or stale plugin is refused here, before anything is written
    from eild_lmp.loadings import loading_test

    warning = loading_test(scene.loading.test).resolution(scene)[1]
    if warning and scene.loading.below_resolution == "refuse":
        raise InputError(f"{warning}. The scene refuses it ([loading] below_resolution = \"refuse\"); set "
                         "below_resolution = \"warn\" to run it anyway", f"scene {scene.name!r}")
    if warning:
        warning += ": read the summary's validity before its strength"
    # once per process and only on the world's first rank: a study's cases share their specimen size
    if warning and warning not in _WARNED and rt.mpi().COMM_WORLD.Get_rank() == 0:
        _WARNED.add(warning)
        logger.warning(warning)
    return est


def write_deck_dir(scene: Scene, out: str | Path, force: bool = False) -> RunDirectory:
    """Build the specimen and write a deck directory (no simulation).

    Raises
    ------
    OutputExistsError
        ``out`` exists and ``force`` is not set.
    """
    preflight(scene)
    rd = prepare_output(out, force)
    try:
        specimen = build_specimen(scene)
        plan = make_plan(scene, specimen)
        clear_for_writing(rd, force)
        write_outputs_of_specimen(rd, scene, specimen, plan)
        write_json(rd / "deck_info.json", _provenance(scene, specimen, plan, lammps_version=None, n_ranks=0))
    finally:
        release_output_dir(rd.path)
    return rd


def _provenance(scene: Scene, specimen: Specimen, plan: RunPlan, lammps_version, n_ranks) -> dict:
    return {
        "eild_lmp_version": __version__,
        "lammps_version": lammps_version,
        "numpy_version": np.__version__,
        "python_version": platform.python_version(),
        "n_ranks": n_ranks,
        "scene_name": scene.name,
        "seeds": {"packing": scene.specimen.seed, "alpha": scene.heterogeneity.seed},
        "n_particles": specimen.n_particles,
        "n_bonds": specimen.n_bonds,
        "specimen": specimen.info,
        "plan": plan.to_dict(),
    }


def _read_raw_load(path: Path) -> pd.DataFrame:
    """LAMMPS's load record, its columns named by its title line (``# step time_s ...``)."""
    cols = None
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            if line[1:].split()[:1] == ["step"]:
                cols = line[1:].split()
    data = np.loadtxt(path, comments="#", ndmin=2)
    if cols is None or (data.size and data.shape[1] != len(cols)):
        raise RunFailedError(f"{path}: no title line naming its {data.shape[1]} columns")
    df = pd.DataFrame(data.reshape(-1, len(cols)), columns=cols)
    df["step"] = df["step"].astype(np.int64)
    # a new run command (post steps, a resumed run) writes its first step again
    return df.drop_duplicates("step", keep="last").reset_index(drop=True)


def _breaks_frame(specimen: Specimen, plan: RunPlan, log: BreakLog, states: dict | None) -> pd.DataFrame:
    steps, bonds, points = log.arrays()
    b = specimen.bonds
    n = len(bonds)
    fn, fs = np.full(n, np.nan), np.full(n, np.nan)
    sstep, law_mode = np.full(n, -1, np.int64), np.zeros(n, int)
    for k, bid in enumerate(bonds):
        rec = states.get(int(bid)) if states else None
        if rec is not None:
            fn[k], fs[k], sstep[k], law_mode[k] = rec.fn, rec.fs, rec.state_step, rec.mode or 0
    known = sstep >= 0
    df = pd.DataFrame(
        {
            "step": steps,
            "time_s": steps * plan.dt,
            "bond_id": bonds,
            "id1": b.id1[bonds],
            "id2": b.id2[bonds],
            "x_m": points[:, 0],
            "y_m": points[:, 1],
            "z_m": points[:, 2],
            "mode": break_modes(fn, fs, b.fn_max[bonds], b.fs_max[bonds], law_mode),
            # the force that broke the bond (its state in the break step)
            "fn_N": np.where(known, fn, np.nan),
            "fs_N": np.where(known, fs, np.nan),
            "state_step": sstep,
        }
    )
    return df.sort_values(["step", "bond_id"], kind="stable").reset_index(drop=True)


def run_scene(
    scene: Scene,
    out: str | Path,
    force: bool = False,
    progress: bool | None = None,
    checkpoint_every: int | None = None,
    comm=None,
) -> dict:
    """Run a scene and write its run directory.

    Parameters
    ----------
    scene
        A validated scene.
    out
        Run directory (must not exist or be empty, unless ``force``).
    force
        Replace an existing run directory.
    progress
        Show a progress bar (default: the scene's ``[output] progress``).
    checkpoint_every
        Write a restartable checkpoint every this many steps (``eild-lmp resume``).
    comm
        The mpi4py communicator to run on (default ``MPI.COMM_WORLD``).

    Returns
    -------
    dict
        The summary written to ``summary.json`` (on every rank).

    Raises
    ------
    InputError
        Bad input, found before any simulation.
    RunFailedError
        The run went unstable or LAMMPS failed; partial outputs and a summary
        with ``status = "failed"`` are kept.
    """
    t_start = time.perf_counter()
    comm = comm if comm is not None else rt.comm()
    check_checkpoint_interval(checkpoint_every)
    rt.collective(lambda: preflight(scene, comm.size), comm)
    rd = rt.collective(lambda: prepare_output(out, force), comm)

    def build():
        specimen = build_specimen(scene)
        plan = make_plan(scene, specimen)
        clear_for_writing(rd, force)
        files = write_outputs_of_specimen(rd, scene, specimen, plan)
        write_json(rd.summary, {"status": "running", "scene": scene.name,
                                "note": "the run has not finished (or was killed): see checkpoint/"})
        reserve_space(rd.path)
        return specimen, plan, files

    try:
        specimen, plan, files = rt.collective(build, comm)
        return _execute(_Run(scene, rd, specimen, plan, files.setup, comm, t_start), progress, checkpoint_every,
                        resume=None)
    finally:
        release_output_dir(rd.path)    # rank 0's lock (the others hold none)


def resume_run(run_dir: str | Path, progress: bool | None = None, checkpoint_every: int | None = None,
               comm=None) -> dict:
    """Continue a checkpointed run where its last checkpoint left it (``eild-lmp resume``).

    Outputs written after the checkpoint by the interrupted run (load records,
    AE chunks) are discarded first, so the continued run writes them again.

    Raises
    ------
    InputError
        No checkpoint, a completed run, a scene that no longer builds the run's
        specimen, or a checkpoint another eild-lmp version wrote; nothing is changed.
    """
    from eild_lmp.scene import load_scene

    t_start = time.perf_counter()
    comm = comm if comm is not None else rt.comm()
    check_checkpoint_interval(checkpoint_every)
    rd = RunDirectory(run_dir)

    def load():
        # a summary torn by a crash counts as not completed: the resume writes it again
        if run_status(rd.path) == "completed":
            raise InputError(f"{rd.path} already completed; nothing to resume")
        cp = read_checkpoint(rd / "checkpoint")
        scene = load_scene(rd.scene)
        check_resumable(rd, cp, scene, comm.Get_size())
        specimen = build_specimen(scene)
        kn = pd.read_csv(rd.bonds, usecols=["kn_N_m"])["kn_N_m"].to_numpy()
        if len(kn) != specimen.n_bonds or not np.array_equal(kn, specimen.bonds.kn):
            raise InputError(f"the scene no longer builds the specimen of {rd.path} (bonds.csv differs)")
        plan = make_plan(scene, specimen)
        # checked: take the run (two resumes of one run at once would write the same files), then
        # forget what the killed run wrote after the checkpoint
        lock_output_dir(rd.path)
        reserve_space(rd.path)
        raw = rd / "load.raw"
        if raw.is_file():
            lines = raw.read_text().splitlines(keepends=True)
            kept = _records_upto(lines, cp.step)
            write_text(raw, "".join(kept))
        chunks = cp.states.get("AERecorder", {}) or {}
        for f in sorted(rd.ae.glob("energy_*.npz")) if rd.ae.is_dir() else []:
            if int(f.stem.split("_")[1]) >= chunks.get("chunks", 0):
                f.unlink()
        return scene, specimen, plan, cp

    try:
        scene, specimen, plan, cp = rt.collective(load, comm)
        run = _Run(scene, rd, specimen, plan, rd.deck / "resume.lmp", comm, t_start)
        return _execute(run, progress, checkpoint_every, resume=cp)
    finally:
        release_output_dir(rd.path)


#: scene sections a resume may see changed: they say how a run reports, not what it simulates
_RESUME_MAY_CHANGE = ("name", "description", "output")


def _identity(scene: Scene) -> dict:
    """What a checkpoint records of its run, for the resume to compare: the resolved scene, the plugin's sources."""
    from eild_lmp._plugin_sources import fingerprint

    return {"scene": scene.to_toml_dict(), "plugin": fingerprint()}


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _records_upto(lines: list[str], step: int) -> list[str]:
    """The comment lines and the complete records of load.raw up to ``step``.

    A record is complete when it ends its line, has as many numbers as the first record
    and they all read: a crash while LAMMPS wrote the file can leave a torn last line,
    which is dropped with the records after the checkpoint (the resumed run writes them again).
    """
    kept, width = [], None
    for line in lines:
        if line.startswith("#"):
            kept.append(line)
            continue
        fields = line.split()
        try:
            values = [float(v) for v in fields]
        except ValueError:
            continue
        if not values or not line.endswith("\n"):
            continue
        width = width or len(values)
        if len(values) == width and values[0] <= step:
            kept.append(line)
    return kept


def check_resumable(rd: RunDirectory, cp: Checkpoint, scene: Scene, n_ranks: int) -> None:
    """Refuse a resume that would not continue the checkpointed run as it was.

    Raises
    ------
    InputError
        Another number of ranks (the forces would be summed in another order), a
        scene.toml changed in what it simulates since the checkpoint (the keys and
        both values named), or plugin sources other than the checkpointed run's.
    """
    from eild_lmp._plugin_sources import fingerprint

    if n_ranks != cp.n_ranks:
        command = (f"mpirun -np {cp.n_ranks} eild-lmp resume {rd.path}" if cp.n_ranks > 1
                   else f"eild-lmp resume {rd.path}")
        raise InputError(
            f"the checkpoint of {rd.path} was written on {cp.n_ranks} rank(s) and this resume runs on {n_ranks}: "
            f"resume it on {cp.n_ranks} (`{command}`); on another number of ranks the forces are summed in "
            "another order and the result changes")
    from eild_lmp.scene import as_resolved_now

    old = _flat(as_resolved_now(cp.meta.get("scene", {})))
    new = _flat(scene.to_toml_dict())
    changed = sorted(k for k in old.keys() | new.keys()
                     if k.split(".")[0] not in _RESUME_MAY_CHANGE and old.get(k) != new.get(k))
    if changed:
        said = ", ".join(f"{k}: {old.get(k)!r} -> {new.get(k)!r}" for k in changed[:6])
        more = f" and {len(changed) - 6} more" if len(changed) > 6 else ""
        raise InputError(
            f"{rd.scene} was changed since the run was checkpointed ({said}{more}); a resume continues the run as "
            "it was simulated: restore those keys, or run the edited scene as a new run")
    if cp.meta.get("plugin") != fingerprint():
        raise InputError(
            f"the plugin's sources differ from those of the run that wrote the checkpoint of {rd.path} (edited or "
            "updated since): the bond law may differ; resume with the sources it was run with, or run the scene again")


@dataclass
class _Run:
    """What one run's execution works on."""

    scene: Scene
    rd: RunDirectory
    specimen: Specimen
    plan: RunPlan
    setup_file: Path
    comm: object
    t_start: float


def _reporters(run: _Run, progress: bool | None, guard_every: int) -> dict:
    """The run's reporters by role (None where the run has none)."""
    scene, specimen, plan = run.scene, run.specimen, run.plan
    law = plan.law
    recorder = online = monitor = None
    if plan.ae_enabled and plan.ae_mode == "record":
        # with jcfpm the plugin samples the energies: Python works only when the watched set changes
        sampler = PluginAERecorder if law.energy_sums == "plugin" else AERecorder
        recorder = sampler(specimen, plan.ae_lambda_max, plan.ae_window_steps, run.rd.ae)
    elif plan.ae_enabled:
        # with jcfpm the plugin sums the energies: Python works only at the steps with breaks
        detector = PluginOnlineAE if law.energy_sums == "plugin" else OnlineAE
        online = detector(specimen, scene.ae.lambda_analysis, scene.ae.cluster, plan.vp, plan.dt, directory=run.rd.ae)
    speed_limit = max(100.0 * plan.piston_velocity, 0.02 * plan.vp)
    zone = elastic_zone_bonds(specimen, plan)
    if len(zone):
        b = specimen.bonds
        monitor = ElasticZoneMonitor(zone, b.fn_max, b.fs_max, plan.tan_phi, plan.record_every)
    # the bar redraws: into a terminal only, unless asked for (a SLURM log gets no redraws)
    show = (scene.output.progress and sys.stderr.isatty()) if progress is None else progress
    return {
        "breaks": BreakLog(),
        "classifier": break_state_reporter(law, specimen),
        "recorder": recorder,
        "online": online,
        "stop": StopRule(plan),
        "guard": StabilityGuard(guard_every, speed_limit, plan.dt, plan.dt_critical, n_bonds=len(specimen.bonds),
                                burst_steps=plan.record_every * plan.smooth_records),
        "progress": Progress(plan.record_every, plan.max_steps, enabled=show),
        "monitor": monitor,
        "zone": zone,
    }


def _execute(run: _Run, progress, checkpoint_every, resume: Checkpoint | None) -> dict:
    scene, rd, specimen, plan, comm, t_start = run.scene, run.rd, run.specimen, run.plan, run.comm, run.t_start
    rank, size = comm.Get_rank(), comm.Get_size()
    t_setup = time.perf_counter() - t_start
    # break states read at the break step and AE windows need every step; above the
    # critical step a blow-up takes a few steps, so the stability guard looks at every one;
    # below it, every GUARD_RECORDS records: a particle at the guard's speed limit (at most
    # 0.02 vp, 63 m/s in Table 1's rock) moves 0.6 mm in 100 steps of 0.1 us, a fraction of
    # the ghost cutoff, so the guard still sees it before LAMMPS could lose it
    guard_every = 1 if plan.dt > plan.dt_critical else GUARD_RECORDS * plan.record_every
    per_step = plan.law.needs_every_step or plan.ae_enabled or guard_every == 1
    every = 1 if per_step else plan.record_every
    from eild_lmp.lammps.plugin import plugin_path

    # the installed library, whatever the deck recorded: the AE detector calls into the
    # same file, and a resumed run uses the current bond law as it uses the current Python
    variables = {"brk_every": every, "plugin": plugin_path()}
    log = rd.log
    if resume:
        variables["restart"] = resume.restart
        log = rd / f"log.resume.{resume.step}.lammps"
    try:
        eng = Engine(specimen, plan, run.setup_file, rd.path, log=log, variables=variables, comm=comm)
    except RunFailedError as err:
        # LAMMPS refused the deck before step 0: the run directory says so, not "running"
        if rank == 0:
            write_json(rd.summary, {"status": "failed", "failure": str(err), "scene": scene.name, "steps": 0,
                                    "stopped_by": "failure", "wall_s": time.perf_counter() - t_start})
        raise
    rep = _reporters(run, progress, guard_every)
    order = ("breaks", "classifier", "recorder", "online", "stop", "guard", "progress", "monitor")
    eng.attach(*(rep[k] for k in order if rep[k] is not None))
    breaks, classifier, recorder, online, monitor, zone = (rep[k] for k in ("breaks", "classifier", "recorder",
                                                                             "online", "monitor", "zone"))
    if resume:
        try:
            restore_reporters(eng, resume)
        except InputError:
            eng.close()
            raise
    if scene.output.dump_every:
        eng.lmp.command(
            f"dump traj all custom {scene.output.dump_every} {eng.name(rd / 'traj.lammpstrj')} {TRAJ_COLUMNS}"
        )
        # %g keeps 6 digits: 50 nm on a 0.1 m beam, as large as the displacements before the peak
        eng.lmp.command("dump_modify traj sort id format float %.10g" + (" append yes" if resume else ""))

    warnings = []
    dt_text = f"dt = {plan.dt:.4g} s is {plan.dt / plan.dt_critical:.2f} x the critical step {plan.dt_critical:.4g} s"
    if plan.dt > plan.dt_critical:
        warnings.append(f"{dt_text}: the run may go unstable (the shipped scenes do at 2 x)")
    elif plan.dt > STABLE_FRACTION * plan.dt_critical:
        # a fixed dt_s chosen for one material runs a stiffer one closer to its critical step
        warnings.append(f"{dt_text}: stable, but above {STABLE_FRACTION:g} the results drift (docs/robustness.md); for a "
                        "material stiffer than the one a fixed dt_s was chosen for, give [solver] timestep_fraction "
                        "instead")
    if rank == 0:
        for w in warnings:
            logger.warning(w)
    status, failure, info = "completed", None, {}
    try:
        with rt.interrupt_handlers():
            info = eng.run(checkpoint_every=checkpoint_every, checkpoint_dir=rd / "checkpoint",
                           checkpoint_meta=_identity(scene))
        if info["stopped_by"] == "abort":
            status = "interrupted" if eng.interrupted else "failed"
            failure = info["abort_reason"]
    except RunFailedError as err:
        status, failure = "failed", str(err)
        try:
            info = {"steps": eng.current_step(), "stopped_by": "failure"}
        except Exception:  # LAMMPS may be unusable after its error
            info = {"stopped_by": "failure"}
    if scene.output.dump_every:
        try:
            eng.lmp.command("undump traj")
            if eng.current_step() % scene.output.dump_every:
                eng.lmp.command(final_frame_command(eng.name(rd / "traj.lammpstrj")))
        except Exception:  # LAMMPS may be unusable after its error: keep the frames written
            pass
    modes = classifier.gathered(eng) if classifier is not None else breaks.law_states()
    ae_nearby = recorder.gathered_nearby(eng) if recorder is not None else None
    ae_online = online.write(eng) if online is not None else None
    zone_records = monitor.gathered(eng) if monitor is not None else None
    lammps_version = str(eng.lmp.version())
    eng.close()
    import resource

    peak_mb = comm.gather(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, root=0)

    def finish() -> dict:
        # rank 0's part; a disk that fills on the way still leaves a summary that says "failed"
        try:
            summary = _finish(scene, specimen, plan, rd, breaks, modes, info, status, failure, lammps_version, size)
            if monitor is not None:
                summary["elastic_zone"] = _write_elastic_zone(rd, specimen, plan, zone, zone_records,
                                                              summary.get("step_at_peak"))
            if ae_nearby is not None:
                summary["ae_recording"] = recorder.write(rd.ae, ae_nearby, vp=plan.vp, dt=plan.dt)
            if ae_online is not None:
                summary["ae_recording"] = ae_online
            summary["wall_s"] = time.perf_counter() - t_start
            summary["wall_setup_s"] = t_setup
            summary["memory_peak_mb_per_rank"] = [round(m, 1) for m in peak_mb]
            summary["checkpoint_every"] = checkpoint_every
            summary["warnings"] = warnings
            if resume:
                summary["resumed_from_step"] = resume.step
            if eng.interrupted:
                summary["interrupted"] = {"signal": eng.interrupted[0], "step": eng.interrupted[1],
                                          "checkpoint_step": eng.final_checkpoint}
            write_json(rd.summary, summary)
        except OSError as err:
            if not is_disk_full(err):
                raise
            free_reserve(rd.path)
            write_json(rd.summary, {"status": "failed", "scene": scene.name, "steps": info.get("steps"),
                                    "stopped_by": "failure", "wall_s": time.perf_counter() - t_start,
                                    "failure": f"the disk filled while the run's outputs were written: {err}"})
            raise
        return summary

    summary = rt.collective(finish, comm)
    if status == "interrupted":
        at = f" (step {eng.final_checkpoint}: it ran on to the checkpoint grain)" if eng.final_checkpoint else ""
        more = (f" (resume from the last checkpoint{at} with eild-lmp resume)" if checkpoint_every else "")
        raise RunInterruptedError(f"{failure}: partial outputs kept in {rd.path}{more}", eng.interrupted[0])
    if eng.interrupted and status == "completed":
        # the signal came in the post-peak steps, which end on their own: the run is complete, and the
        # command (a study's next case) still stops
        import signal

        raise RunInterruptedError(f"interrupted by {signal.Signals(eng.interrupted[0]).name} at step "
                                  f"{eng.interrupted[1]}, after the loading had ended: the run completed "
                                  f"({rd.path})", eng.interrupted[0])
    if status == "failed":
        raise RunFailedError(f"{failure} (partial outputs kept in {rd.path})")
    return summary


def _finish(scene, specimen, plan, rd, breaks, modes, info, status, failure, lammps_version, n_ranks) -> dict:
    test = plan.loading
    raw_load = rd / "load.raw"
    load = _read_raw_load(raw_load) if raw_load.is_file() else None
    brk = _breaks_frame(specimen, plan, breaks, modes)
    write_csv(rd.breaks, brk)
    if load is None:
        load_csv = pd.DataFrame(columns=["step", "time_s", *test.load_columns])
    else:
        tens, shear = cumulative_modes(load["step"].to_numpy(), brk)
        load_csv = test.load_frame(load, tens, shear, plan)
    write_csv(rd.load, load_csv)
    res = test.results(load_csv, brk, plan, scene)
    counts = break_results(brk, res.get("step_at_peak"))
    summary = {
        "status": status,
        "failure": failure,
        "scene": scene.name,
        "n_particles": specimen.n_particles,
        "n_bonds": specimen.n_bonds,
        "dt_s": plan.dt,
        "dt_critical_s": plan.dt_critical,
        "piston_velocity_m_s": plan.piston_velocity,
        "steps": info.get("steps"),
        "stopped_by": info.get("stopped_by"),
        "wall_loading_s": info.get("wall_loading_s"),
        "wall_run_s": info.get("wall_run_s"),
        "wall_reporters_s": info.get("wall_reporters_s"),
        "wall_reporters_min_s": info.get("wall_reporters_min_s"),
        "us_per_particle_step": (
            1e6 * info["wall_run_s"] / (specimen.n_particles * max(info["steps"], 1))
            if info.get("wall_run_s") else None
        ),
        "test": scene.loading.test,
        **res,
        **counts,
        "mode_rule": plan.law.mode_rule,
        "breaks_without_state": int(np.sum(brk["state_step"] < 0)) if len(brk) else 0,
        **_provenance(scene, specimen, plan, lammps_version, n_ranks),
    }
    return summary


def _write_elastic_zone(rd: RunDirectory, specimen: Specimen, plan: RunPlan, zone: np.ndarray,
                        records: dict, step_at_peak: int | None) -> dict:
    """``loader_zone.csv`` (the would-be breaks of the elastic zone) and the summary's numbers."""
    b = specimen.bonds
    ids = np.fromiter(records, np.int64, len(records))
    rows = np.array(list(records.values()), dtype=float).reshape(-1, 4)
    cp = b.contact_points(specimen.packing.positions)[ids] if len(ids) else np.empty((0, 3))
    write_csv(rd / "loader_zone.csv", pd.DataFrame({
        "bond_id": ids, "step": rows[:, 0].astype(np.int64), "mode": np.where(rows[:, 1] == 1, "tensile", "shear"),
        "fn_N": rows[:, 2], "fs_N": rows[:, 3], "x_m": cp[:, 0], "y_m": cp[:, 1], "z_m": cp[:, 2]}))
    pre = int(np.sum(rows[:, 0] <= step_at_peak)) if step_at_peak is not None else None
    return {"radius_mm": plan.elastic_zone_radius * 1e3, "n_bonds": int(len(zone)),
            "n_would_break": int(len(ids)), "n_would_break_pre_peak": pre,
            "note": "bonds kept elastic near the loaders; a would-be break is the first record at which the "
                    "bond's true strength was exceeded (probed every record interval); none of them is in "
                    "breaks.csv, the load counts or the AE analysis"}


def format_summary(s: dict) -> str:
    """A one-screen human summary of ``summary.json``."""
    from eild_lmp.loadings import loading_test
    from eild_lmp.loadings.base import value_formatter

    f = value_formatter(s)
    parts = loading_test(s.get("test", "three_point_bending")).summary_lines(s)
    lines = [
        f"scene {s.get('scene')}: {s.get('status')}"
        + (f" ({s.get('failure')})" if s.get("failure") else f", stopped by {s.get('stopped_by')}"),
        f"  specimen      {s.get('n_particles')} spheres, {s.get('n_bonds')} bonds{parts['specimen']}",
        f"  time step     {f('dt_s')} s ({f('dt_s', '{:.3g}')} / critical {f('dt_critical_s', '{:.3g}')} s), {s.get('steps')} steps",
        *parts["results"],
        f"  broken bonds  {s.get('broken_tensile')} tensile, {s.get('broken_shear')} shear "
        f"({s.get('broken_tensile_at_peak')} / {s.get('broken_shear_at_peak')} at the peak)",
        *parts["checks"],
        f"  wall time     {f('wall_s', '{:.1f}', ' s')} on {s.get('n_ranks')} rank(s), "
        f"{f('us_per_particle_step', '{:.3g}')} us per particle-step",
    ]
    z = s.get("elastic_zone")
    if z:
        lines.insert(-1, f"  elastic zone  {z['n_bonds']} bonds within {z['radius_mm']:.3g} mm of the loaders; "
                         f"{z['n_would_break']} would have broken ({z['n_would_break_pre_peak']} before the peak)")
    return "\n".join(lines)


__all__ = ["run_scene", "resume_run", "write_deck_dir", "format_summary"]
