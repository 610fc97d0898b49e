"""The LAMMPS side: the deck writer, the engine and its reporters, the compiled plugin.

The only package that imports ``lammps`` and ``mpi4py`` (when first used).

Names are loaded on first use (``lazy_loader``), so importing the package costs nothing.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "deck": ["write_deck", "DeckFiles"],
        "engine": ["Engine"],
        "reporter": ["Reporter", "Breaks", "BreakState"],
        "reporters": ["BreakLog", "BpmBreakState", "StopRule", "StabilityGuard", "Progress", "ElasticZoneMonitor"],
        "checkpoint": ["Checkpoint", "read_checkpoint"],
        "bondtests": ["PairBreak", "pair_break"],
        "plugin": ["plugin_path", "available", "build"],
    },
)
