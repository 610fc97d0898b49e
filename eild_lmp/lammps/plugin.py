"""Where the compiled LAMMPS plugin (bond_style jcfpm, the loaders, the AE fix) is, and why it may be missing.

``pip install .`` builds it (``setup.py``) into the package as ``_jcfpm*.so``;
``eild-lmp plugin --build`` builds it again later (with g++ and the installed
lammps and mpich wheels) if the install had no compiler. Both follow the one
recipe of :mod:`eild_lmp._plugin_sources`.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sysconfig
from pathlib import Path

from eild_lmp._plugin_sources import PACKAGE_DIR, PLUGIN_DIR, STATUS_FILE, compile_command, fingerprint
from eild_lmp.errors import PluginUnavailableError


def _candidates() -> list[Path]:
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    return [PACKAGE_DIR / f"_jcfpm{suffix}", *sorted(PACKAGE_DIR.glob("_jcfpm*.so"))]


def plugin_path() -> Path:
    """The plugin's shared library.

    Raises
    ------
    PluginUnavailableError
        It was not built, or was built from other sources than those beside it;
        the message says why and how to build it.
    """
    info = json.loads(STATUS_FILE.read_text()) if STATUS_FILE.is_file() else {}
    for p in _candidates():
        if p.is_file():
            if info.get("sources") != fingerprint():
                raise PluginUnavailableError(
                    f"the compiled plugin {p.name} is older than its sources in {PLUGIN_DIR} "
                    "(edited or updated since it was built); rebuild it with `eild-lmp plugin --build` "
                    "or reinstall the package"
                )
            return p
    reason = "it was not built"
    if not info.get("built") and info.get("reason"):
        reason = info["reason"]
    raise PluginUnavailableError(
        f"eild-lmp's loaders and bond_law = \"jcfpm\" need the compiled LAMMPS plugin, which is missing "
        f"({reason}). Install a C++ compiler and run `eild-lmp plugin --build`."
    )


def available() -> bool:
    """Whether a compiled plugin is installed (a stale one counts: using it raises, loudly)."""
    return any(p.is_file() for p in _candidates())


def build(compiler: str | None = None) -> Path:
    """Compile the plugin now into the package directory (g++ or $CXX)."""
    cxx = compiler or os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++")
    if not cxx:
        raise PluginUnavailableError("no C++ compiler found (set CXX or install g++)")
    out = PACKAGE_DIR / f"_jcfpm{sysconfig.get_config_var('EXT_SUFFIX') or '.so'}"
    try:
        cmd = compile_command(cxx, out)
    except RuntimeError as err:
        raise PluginUnavailableError(str(err)) from None
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise PluginUnavailableError(f"compiling the plugin failed:\n{proc.stderr[-3000:]}")
    STATUS_FILE.write_text(json.dumps({"built": True, "sources": fingerprint()}))
    return out


def load_command() -> str:
    """The LAMMPS command that loads the plugin."""
    return f"plugin load {plugin_path()}"
