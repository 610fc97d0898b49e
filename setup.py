"""Build of the compiled LAMMPS plugin (bond_style jcfpm, the loaders, the AE fix); everything else is in
pyproject.toml.

The plugin is a shared library loaded by LAMMPS's `plugin load`, compiled
against the headers and liblammps.so of the pinned `lammps` wheel (and mpi.h
of the `mpich` wheel), both installed in the build environment, by the recipe
of eild_lmp/_plugin_sources.py. Without a C++ compiler the package installs
anyway (decks can be written), and `eild-lmp plugin` says why the plugin is
missing; runs need it.
"""

import importlib.util
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent

# the build recipe (standard library only) is the package's own: load it without the package
_spec = importlib.util.spec_from_file_location("_plugin_sources", HERE / "eild_lmp" / "_plugin_sources.py")
recipe = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(recipe)

SOURCES = [str(p.relative_to(HERE)) for p in recipe.sources()]


class BuildWithExamples(build_py):
    """Package the example scenes: inputs/*.toml (one source of truth) -> eild_lmp/examples/ in the wheel."""

    def run(self):
        super().run()
        if self.editable_mode:  # an editable install reads the checkout's inputs/ directly
            return
        dest = Path(self.build_lib) / "eild_lmp" / "examples"
        dest.mkdir(parents=True, exist_ok=True)
        for p in sorted((HERE / "inputs").glob("*.toml")):
            self.copy_file(str(p), str(dest / p.name))


class OptionalBuild(build_ext):
    """Build the plugin if possible; record why not otherwise."""

    def run(self):
        try:
            includes, libdirs = recipe.lammps_paths()
            for ext in self.extensions:
                ext.include_dirs += includes
                ext.library_dirs += libdirs
            super().run()
            self._record(recipe.build_record(True))
        except Exception as err:  # no compiler, no headers: the package still installs
            msg = f"{type(err).__name__}: {err}"
            self.warn(f"eild-lmp: the LAMMPS plugin was not built ({msg}); `eild-lmp plugin --build` builds it")
            self._record(recipe.build_record(False, msg))

    def _record(self, text: str) -> None:
        # beside the library that was built (build/lib... for a wheel, the source tree for an
        # editable install): the record must travel with the library, and build_py has already
        # copied the package data by now
        for ext in self.extensions:
            out = Path(self.get_ext_fullpath(ext.name)).parent / recipe.RECORD_NAME
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(text)


setup(
    ext_modules=[
        Extension(
            "eild_lmp._jcfpm",
            sources=SOURCES,
            language="c++",
            libraries=["lammps"],
            define_macros=recipe.DEFINES,
            extra_compile_args=recipe.CXXFLAGS,
            optional=True,
        )
    ],
    cmdclass={"build_ext": OptionalBuild, "build_py": BuildWithExamples},
)
