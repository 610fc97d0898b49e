"""Fingerprint of the jcfpm plugin's C++ sources (standard library only: setup.py loads this file).

The build records it next to the compiled library; a library whose recorded
fingerprint differs from the sources beside it is stale (sources edited or
updated since the build), and loading it would run an older bond law.
"""

import hashlib
from pathlib import Path

PLUGIN_DIR = Path(__file__).resolve().parent / "plugin"


def fingerprint(directory: Path = PLUGIN_DIR) -> str:
    """SHA-256 over the names and contents of ``*.cpp`` and ``*.h`` in ``directory``."""
    h = hashlib.sha256()
    for p in sorted([*directory.glob("*.cpp"), *directory.glob("*.h")]):
        h.update(p.name.encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()
