"""Build of the compiled LAMMPS plugin (bond_style jcfpm); everything else is in pyproject.toml.

The plugin is a shared library loaded by LAMMPS's `plugin load`, compiled
against the headers and liblammps.so of the pinned `lammps` wheel (and mpi.h
of the `mpich` wheel), both installed in the build environment. It is an
optional extension: without a C++ compiler the package installs anyway, runs
the stock bpm/rotational law, and `eild-lmp plugin` says why jcfpm is missing.
"""

import importlib.metadata
import importlib.util
import json
import os
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = Path(__file__).resolve().parent


def _fingerprint() -> str:
    # eild_lmp/_plugin_sources.py uses the standard library only: load it without the package
    spec = importlib.util.spec_from_file_location("_plugin_sources", HERE / "eild_lmp" / "_plugin_sources.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.fingerprint()


SOURCES = sorted(str(p.relative_to(HERE)) for p in (HERE / "eild_lmp" / "plugin").glob("*.cpp"))
STATUS = HERE / "eild_lmp" / "_jcfpm_build.json"


def _paths():
    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("the lammps wheel is not installed in the build environment")
    lmp_dir = Path(list(spec.submodule_search_locations)[0])
    includes = [str(lmp_dir / "include" / "lammps")]
    try:
        for f in importlib.metadata.files("mpich") or []:
            if f.name == "mpi.h":
                includes.append(str(Path(f.locate()).resolve().parent))
    except importlib.metadata.PackageNotFoundError:
        pass
    return includes, [str(lmp_dir)]


class OptionalBuild(build_ext):
    """Build the plugin if possible; record why not otherwise."""

    def run(self):
        try:
            includes, libdirs = _paths()
            for ext in self.extensions:
                ext.include_dirs += includes
                ext.library_dirs += libdirs
            super().run()
            STATUS.write_text(json.dumps({"built": True, "sources": _fingerprint()}))
        except Exception as err:  # no compiler, no headers: the package still works
            msg = f"{type(err).__name__}: {err}"
            self.warn(f"eild-lmp: the jcfpm LAMMPS plugin was not built ({msg}); bpm_rotational remains")
            STATUS.write_text(json.dumps({"built": False, "reason": msg}))


setup(
    ext_modules=[
        Extension(
            "eild_lmp._jcfpm",
            sources=SOURCES,
            language="c++",
            libraries=["lammps"],
            define_macros=[("LAMMPS_SMALLBIG", None), ("LAMMPS_VERSION", '"22 Jul 2025"')],
            extra_compile_args=["-std=c++17", "-O3", "-Wall"],
            optional=True,
        )
    ],
    cmdclass={"build_ext": OptionalBuild},
)
