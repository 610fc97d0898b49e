"""Running a scene from Python, as ``eild-lmp run`` does from the shell.

>>> import eild_lmp
>>> scene = eild_lmp.Scene.from_file("small.toml").with_updates({"heterogeneity": {"weibull_shape": 6}})
>>> result = eild_lmp.run_scene(scene, "runs/small_k6")            # doctest: +SKIP
>>> result.summary["peak_load_N"], len(result.events)                # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from eild_lmp.run.results import RunResults, load_run
from eild_lmp.scene import Scene, load_scene

if TYPE_CHECKING:
    from eild_lmp.ae.analysis import AEAnalysis


def run_scene(scene: Scene | str | Path, out: str | Path, *, force: bool = False, progress: bool | None = None,
              checkpoint_every: int | None = None, analyze: bool = True, comm=None) -> RunResults:
    """Run a scene, analyse its AE as the scene asks, and return the run read back.

    Parameters
    ----------
    scene
        A :class:`~eild_lmp.scene.Scene` or the path of a scene file.
    out
        Run directory to create (must not exist or be empty, unless ``force``).
    force
        Replace an earlier eild-lmp run directory there.
    progress
        Progress bar: None shows one in a terminal (or a notebook widget) when the
        scene's ``[output] progress`` allows it.
    checkpoint_every
        A restartable checkpoint every this many steps (:func:`eild_lmp.run.resume_run`).
    analyze
        Run the scene's automatic AE analysis (``[ae] analyze``) after the run.
    comm
        mpi4py communicator (default: the world); under ``mpirun`` every rank calls this.

    Returns
    -------
    RunResults
        ``summary``, ``load``, ``breaks``, ``events`` and ``ae_summary``, ``path`` (on every rank).

    Raises
    ------
    InputError
        Bad input, found before any file is written.
    RunFailedError
        The run went unstable or LAMMPS failed (partial outputs are kept, marked failed).
    """
    from eild_lmp.lammps import runtime as rt
    from eild_lmp.run.runner import run_scene as _run

    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    comm = comm if comm is not None else rt.comm()
    _run(scene, out, force=force, progress=progress, checkpoint_every=checkpoint_every, comm=comm)
    if analyze:
        rt.collective(lambda: conclude_run(out), comm)
    return load_run(out)


def conclude_run(run_dir: str | Path):
    """What follows a completed run, as its scene asks (call on one rank).

    ``record.png`` with ``[output] figures``; the AE analysis with ``[ae]
    analyze`` (:func:`analyze_after_run`, whose figures follow ``[output]
    figures`` too).

    Returns
    -------
    AEAnalysis or None
        The AE analysis, None when the scene asks for none.
    """
    from eild_lmp.rundir import RunDirectory

    if load_scene(RunDirectory(run_dir).scene).output.figures:
        from eild_lmp.viz.plots import write_record

        write_record(run_dir)
    return analyze_after_run(run_dir)


def analyze_after_run(run_dir) -> "AEAnalysis | None":
    """The scene's automatic AE analysis of a completed run (``[ae] analyze``; call on one rank).

    Uses the run's resolved scene (``lambda_analysis``, ``cluster``), writes
    ``ae_events.csv``, ``ae_summary.json`` and, with ``[output] figures``, the
    AE figures, and returns the analysis (None when the scene asks for none).
    """
    from eild_lmp.ae.analysis import AEAnalysis
    from eild_lmp.rundir import RunDirectory

    rd = RunDirectory(run_dir)
    scene = load_scene(rd.scene)
    if not (scene.ae.enabled and scene.ae.analyze):
        return None
    a = AEAnalysis(rd.path, lam=scene.ae.lambda_analysis, cluster=scene.ae.cluster,
                   b_min_events=scene.ae.b_value_min_events).run()
    a.save(force=True)
    if scene.output.figures:
        from eild_lmp.viz.plots import write_ae_figures

        write_ae_figures(rd.path, a.results.events, a.results.summary, title=a.run_summary.get("scene", ""))
    return a
