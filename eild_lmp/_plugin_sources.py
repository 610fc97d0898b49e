"""The jcfpm plugin's sources, their fingerprint and the one recipe that compiles them.

Standard library only: ``setup.py`` loads this file by path in its build
environment, where the package itself cannot be imported. ``eild-lmp plugin
--build`` and the loader (:mod:`eild_lmp.lammps.plugin`) use the same names,
so the plugin is built one way.

Every build writes a record (:data:`RECORD_NAME`: built or not, why, the
sources' fingerprint) next to the compiled library, so the record travels with
the library into a wheel. A library whose recorded fingerprint differs from the
sources beside the package is stale (sources edited or updated since the
build), and loading it would run an older bond law.
"""

import hashlib
import json
import importlib.metadata
import importlib.util
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
#: the C++ sources of the plugin
PLUGIN_DIR = PACKAGE_DIR / "lammps" / "plugin_src"
#: the pinned LAMMPS wheel and the version string its headers are built for
LAMMPS_WHEEL = "lammps[mpi]==2025.7.22.4.0"
LAMMPS_VERSION = "22 Jul 2025"
#: preprocessor definitions and flags of the plugin build. None of the flags changes a value:
#: -fno-math-errno: sqrt needs no errno branch (IEEE sqrt is correctly rounded either way);
#: -fno-trapping-math: no floating-point operation traps (none is ever enabled to), which lets
#: the compiler compute the bond law's lanes without branches, several bonds per instruction;
#: -ffp-contract=off: never a fused multiply-add, whose single rounding would change results.
DEFINES = [("LAMMPS_SMALLBIG", None), ("LAMMPS_VERSION", f'"{LAMMPS_VERSION}"')]
CXXFLAGS = ["-std=c++17", "-O3", "-fno-math-errno", "-fno-trapping-math", "-ffp-contract=off", "-Wall"]
#: the build record's file name, written in the directory of the compiled library
RECORD_NAME = "_jcfpm_build.json"


def sources(directory: Path = PLUGIN_DIR) -> list[Path]:
    """The plugin's ``*.cpp`` files, sorted."""
    return sorted(directory.glob("*.cpp"))


def fingerprint(directory: Path = PLUGIN_DIR) -> str:
    """SHA-256 over the names and contents of ``*.cpp`` and ``*.h`` in ``directory``."""
    h = hashlib.sha256()
    for p in sorted([*directory.glob("*.cpp"), *directory.glob("*.h")]):
        h.update(p.name.encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def build_record(built: bool, reason: str | None = None) -> str:
    """The JSON text of a build record: whether it built, why not, and the fingerprint of the sources."""
    rec = {"built": built, "sources": fingerprint(), "lammps_version": LAMMPS_VERSION}
    if reason:
        rec["reason"] = reason
    return json.dumps(rec)


def mpich_file(name: str) -> Path | None:
    """A file of the installed ``mpich`` wheel (``mpi.h``, ``libmpi.so.12``), or None."""
    try:
        files = importlib.metadata.files("mpich") or []
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in files:
        if f.name == name:
            path = Path(f.locate()).resolve()
            if path.exists():
                return path
    return None


def lammps_paths() -> tuple[list[str], list[str]]:
    """Include and library directories of the installed lammps (and mpich) wheels.

    Raises
    ------
    RuntimeError
        The lammps wheel is not installed.
    """
    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("the lammps wheel is not installed")
    lmp_dir = Path(list(spec.submodule_search_locations)[0])
    includes = [str(lmp_dir / "include" / "lammps")]
    mpi_h = mpich_file("mpi.h")
    if mpi_h is not None:
        includes.append(str(mpi_h.parent))
    return includes, [str(lmp_dir)]


def compile_command(cxx: str, out: Path) -> list[str]:
    """The compiler call that builds the plugin into ``out`` (as setup.py's extension does)."""
    includes, libdirs = lammps_paths()
    defines = [f"-D{k}" if v is None else f"-D{k}={v}" for k, v in DEFINES]
    return [cxx, *CXXFLAGS, "-fPIC", "-shared", *defines, *[f"-I{p}" for p in includes],
            *map(str, sources()), *[f"-L{p}" for p in libdirs], "-llammps", "-o", str(out)]
