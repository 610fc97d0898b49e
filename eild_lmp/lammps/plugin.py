"""Where the compiled LAMMPS plugin (bond_style jcfpm, the loaders, the AE fix) is, and why it may be missing.

``pip install`` builds it (``setup.py``) into the package as ``_jcfpm*.so``,
with its build record beside it. ``eild-lmp plugin --build`` builds it again
later (with g++ and the installed lammps and mpich wheels), for an install that
had no compiler or whose sources were edited, into a per-user cache
(``platformdirs.user_cache_dir("eild-lmp")/plugin/<fingerprint>``, so
site-packages is never written after install). Both follow the one recipe of
:mod:`eild_lmp._plugin_sources`. The loader takes the first library whose
record matches the sources: the cached build, then the installed one.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sysconfig
import tempfile
from pathlib import Path

from eild_lmp._plugin_sources import PACKAGE_DIR, PLUGIN_DIR, RECORD_NAME, build_record, compile_command, fingerprint
from eild_lmp.errors import PluginUnavailableError


def _suffix() -> str:
    return sysconfig.get_config_var("EXT_SUFFIX") or ".so"


def cache_dir(sources: str | None = None) -> Path:
    """The per-user directory of a rebuilt plugin for the sources of fingerprint ``sources`` (default: these)."""
    import platformdirs

    return Path(platformdirs.user_cache_dir("eild-lmp")) / "plugin" / (sources or fingerprint())[:16]


def _library(directory: Path) -> Path | None:
    for p in [directory / f"_jcfpm{_suffix()}", *sorted(directory.glob("_jcfpm*.so"))]:
        if p.is_file():
            return p
    return None


def _record(directory: Path) -> dict:
    p = directory / RECORD_NAME
    try:
        return json.loads(p.read_text()) if p.is_file() else {}
    except (OSError, ValueError):
        return {}


def status() -> dict:
    """Where the plugin is and whether it can be used.

    Returns
    -------
    dict
        ``path`` (the library to load, or None), ``where`` (``"user cache"`` or
        ``"package"``), ``current`` (its record matches the sources) and
        ``reason`` (why there is none to use, or None).
    """
    fp = fingerprint()
    for where, d in (("user cache", cache_dir(fp)), ("package", PACKAGE_DIR)):
        lib = _library(d)
        if lib is not None and _record(d).get("sources") == fp:
            return {"path": lib, "where": where, "current": True, "reason": None}
    lib = _library(PACKAGE_DIR)
    if lib is not None:
        reason = (f"the compiled plugin {lib} is older than its sources in {PLUGIN_DIR} (edited or updated "
                  "since it was built, or its build record is missing); rebuild it with `eild-lmp plugin --build` "
                  "or reinstall the package")
        return {"path": None, "where": "package", "current": False, "reason": reason}
    rec = _record(PACKAGE_DIR)
    why = rec["reason"] if not rec.get("built") and rec.get("reason") else "it was not built"
    reason = (f"eild-lmp's loaders and bond_law = \"jcfpm\" need the compiled LAMMPS plugin, which is missing "
              f"({why}). Install a C++ compiler and run `eild-lmp plugin --build`.")
    return {"path": None, "where": None, "current": False, "reason": reason}


def plugin_path() -> Path:
    """The plugin's shared library.

    Raises
    ------
    PluginUnavailableError
        It was not built, or was built from other sources than those of the
        package; the message says why and how to build it.
    """
    st = status()
    if st["path"] is None:
        raise PluginUnavailableError(st["reason"])
    return st["path"]


def available() -> bool:
    """Whether a compiled plugin is installed (a stale one counts: using it raises, loudly)."""
    return _library(PACKAGE_DIR) is not None or _library(cache_dir()) is not None


def build(compiler: str | None = None) -> Path:
    """Compile the plugin now (g++ or $CXX) into the per-user cache; returns the library's path."""
    cxx = compiler or os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++")
    if not cxx:
        raise PluginUnavailableError("no C++ compiler found (set CXX or install g++)")
    fp = fingerprint()
    out_dir = cache_dir(fp)
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / f"_jcfpm{_suffix()}"
    # compile beside the target and rename: a run that loads the plugin meanwhile never sees half a file
    fd, tmp = tempfile.mkstemp(dir=out_dir, prefix=".build-", suffix=".so")
    os.close(fd)
    try:
        try:
            cmd = compile_command(cxx, Path(tmp))
        except RuntimeError as err:
            raise PluginUnavailableError(str(err)) from None
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise PluginUnavailableError(f"compiling the plugin failed:\n{proc.stderr[-3000:]}")
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    (out_dir / RECORD_NAME).write_text(build_record(True))
    return out


def load_command() -> str:
    """The LAMMPS command that loads the plugin."""
    return f"plugin load {plugin_path()}"
