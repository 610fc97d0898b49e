"""Where the compiled ``bond_style jcfpm`` plugin is, and why it may be missing.

``pip install .`` builds it (``setup.py``) into the package as ``_jcfpm*.so``;
``eild-lmp plugin --build`` builds it again later (with g++ and the installed
lammps and mpich wheels) if the install had no compiler.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import json
import shutil
import subprocess
import sysconfig
from pathlib import Path

from ._plugin_sources import fingerprint
from .errors import PluginUnavailableError

PACKAGE = Path(__file__).resolve().parent
SOURCES = sorted((PACKAGE / "plugin").glob("*.cpp"))


def _candidates() -> list[Path]:
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    return [PACKAGE / f"_jcfpm{suffix}", *sorted(PACKAGE.glob("_jcfpm*.so"))]


def plugin_path() -> Path:
    """The plugin's shared library.

    Raises
    ------
    PluginUnavailableError
        It was not built, or was built from other sources than those beside it;
        the message says why and how to build it.
    """
    status = PACKAGE / "_jcfpm_build.json"
    info = json.loads(status.read_text()) if status.is_file() else {}
    for p in _candidates():
        if p.is_file():
            if info.get("sources") != fingerprint():
                raise PluginUnavailableError(
                    f"the compiled jcfpm plugin {p.name} is older than its sources in {PACKAGE / 'plugin'} "
                    "(edited or updated since it was built); rebuild it with `eild-lmp plugin --build` "
                    "or reinstall the package"
                )
            return p
    reason = "it was not built"
    if not info.get("built") and info.get("reason"):
        reason = info["reason"]
    raise PluginUnavailableError(
        f"bond_law = \"jcfpm\" needs the compiled LAMMPS plugin, which is missing ({reason}). "
        "Install a C++ compiler and run `eild-lmp plugin --build`, or use bond_law = \"bpm_rotational\"."
    )


def available() -> bool:
    """Whether a compiled plugin is installed (a stale one counts: using it raises, loudly)."""
    return any(p.is_file() for p in _candidates())


def build(compiler: str | None = None) -> Path:
    """Compile the plugin now into the package directory (g++ or $CXX)."""
    import os

    cxx = compiler or os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++")
    if not cxx:
        raise PluginUnavailableError("no C++ compiler found (set CXX or install g++)")
    spec = importlib.util.find_spec("lammps")
    lmp_dir = Path(list(spec.submodule_search_locations)[0])
    inc = [lmp_dir / "include" / "lammps"]
    for f in importlib.metadata.files("mpich") or []:
        if f.name == "mpi.h":
            inc.append(Path(f.locate()).resolve().parent)
    out = PACKAGE / f"_jcfpm{sysconfig.get_config_var('EXT_SUFFIX') or '.so'}"
    cmd = [cxx, "-std=c++17", "-O3", "-fPIC", "-shared", "-DLAMMPS_SMALLBIG", '-DLAMMPS_VERSION="22 Jul 2025"',
           *[f"-I{p}" for p in inc], *map(str, SOURCES), f"-L{lmp_dir}", "-llammps", "-o", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise PluginUnavailableError(f"compiling the plugin failed:\n{proc.stderr[-3000:]}")
    (PACKAGE / "_jcfpm_build.json").write_text(json.dumps({"built": True, "sources": fingerprint()}))
    return out


def load_command() -> str:
    """The LAMMPS command that loads the plugin."""
    return f"plugin load {plugin_path()}"
