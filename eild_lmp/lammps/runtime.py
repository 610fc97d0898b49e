"""Loading the ``lammps`` Python module and MPI in-process.

The ``mpich`` wheel installs ``libmpi.so.12`` in ``<venv>/lib``, which is not
on the dynamic loader's path, so ``import lammps; lammps.lammps()`` fails in a
plain Python process. :func:`load_lammps` preloads that library with
``RTLD_GLOBAL`` (found through the wheel's own file list) before importing
mpi4py and lammps. Under ``mpirun -np N`` every rank then runs LAMMPS on
``MPI.COMM_WORLD``.

On a cluster whose MPI is ABI-compatible with MPICH (MPICH, Intel MPI, Cray
MPICH), ``EILD_LMP_SYSTEM_MPI=1`` skips the preload, so the system's
``libmpi.so.12`` (on ``LD_LIBRARY_PATH``, e.g. after ``module load``) is the
one used and ``srun`` or the system ``mpirun`` can launch the ranks.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import signal
import threading

from eild_lmp._plugin_sources import LAMMPS_WHEEL, mpich_file
from eild_lmp.errors import EildError


@functools.cache
def _preload_libmpi() -> str | None:
    """Load the mpich wheel's libmpi globally; return its path (None if not a wheel install, or skipped)."""
    if os.environ.get("EILD_LMP_SYSTEM_MPI", "").strip().lower() in ("1", "yes", "true", "on"):
        return None
    path = mpich_file("libmpi.so.12")
    if path is None:
        return None
    ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
    return str(path)


@functools.cache
def mpi():
    """The ``mpi4py.MPI`` module, with MPI initialised."""
    _preload_libmpi()
    try:
        from mpi4py import MPI
    except ImportError as err:  # pragma: no cover - dependency
        raise EildError(f"mpi4py is required: {err}") from err
    return MPI


def comm():
    """``MPI.COMM_WORLD``."""
    return mpi().COMM_WORLD


def rank() -> int:
    return comm().Get_rank()


def size() -> int:
    return comm().Get_size()


@functools.cache
def lammps_module():
    """The imported ``lammps`` package (after the libmpi fix)."""
    mpi()
    try:
        import lammps
    except ImportError as err:
        raise EildError(
            f"the lammps Python module is not installed ({err}); "
            f"install eild-lmp with its dependencies ({LAMMPS_WHEEL})"
        ) from err
    return lammps


def new_lammps(log: str | os.PathLike | None = None, screen: bool = False, args=(), world=None):
    """A LAMMPS instance on ``world`` (default ``MPI.COMM_WORLD``).

    Parameters
    ----------
    log
        LAMMPS log file, or None for no log.
    screen
        Echo LAMMPS output to the terminal.
    args
        Extra command-line arguments (e.g. ``["-var", "outdir", "run"]``).
    world
        An mpi4py communicator; ``MPI.COMM_SELF`` gives a serial instance.
    """
    lmp_mod = lammps_module()
    cmdargs = ["-log", str(log) if log else "none"]
    if not screen:
        cmdargs += ["-screen", "none"]
    cmdargs += [str(a) for a in args]
    return lmp_mod.lammps(cmdargs=cmdargs, comm=world if world is not None else comm())


def lammps_version() -> str:
    """LAMMPS version as 'YYYYMMDD' from a throw-away serial instance."""
    lmp = new_lammps(world=mpi().COMM_SELF)
    try:
        return str(lmp.version())
    finally:
        lmp.close()


def collective(fn, comm):
    """Run ``fn`` on rank 0 and broadcast its result; raise its error on every rank.

    An eild-lmp error is raised as it is on every rank; any other exception is
    raised on rank 0 and, as an :class:`EildError` naming it, on the others, so
    that no rank is left waiting for a broadcast that never comes.
    """
    result, err, foreign = None, None, None
    if comm.Get_rank() == 0:
        try:
            result = fn()
        except EildError as e:
            err = e
        except BaseException as e:  # noqa: BLE001 - re-raised below, after the other ranks know
            foreign = e
    err, failed = comm.bcast((err, None if foreign is None else f"{type(foreign).__name__}: {foreign}"), root=0)
    if foreign is not None:
        raise foreign
    if failed is not None:
        raise EildError(f"rank 0 failed: {failed}")
    if err is not None:
        raise err
    return comm.bcast(result, root=0)


# ---------------------------------------------------------------------- signals
#: the first SIGINT or SIGTERM seen during a run (0: none); the engine's hook reads it
_signal_seen = 0


def signal_seen() -> int:
    """The signal that asked the running simulation to stop (0: none)."""
    return _signal_seen


@contextlib.contextmanager
def interrupt_handlers():
    """Catch SIGINT and SIGTERM for the duration of a run: the first one asks the run to stop at its next
    safe point (the engine's hook sees :func:`signal_seen`), a second one ends the process at once.

    A context manager; outside the main thread (where Python cannot set handlers) it does nothing.
    """
    global _signal_seen
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}

    def first(signum, _frame):
        global _signal_seen
        _signal_seen = signum
        # LAMMPS runs in C between the hook's calls: a second signal must not wait for it
        for s in old:
            signal.signal(s, signal.SIG_DFL)

    _signal_seen = 0
    for s in old:
        signal.signal(s, first)
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        _signal_seen = 0
