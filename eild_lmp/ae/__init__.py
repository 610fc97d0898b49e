"""Acoustic emission after a run: event detection, replay of Yade's data, statistics.

The in-run reporters are in :mod:`eild_lmp.ae.live` (they need LAMMPS; nothing here does).

Names are loaded on first use (``lazy_loader``), so importing the package costs nothing.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "events": ["Event", "EventCatalogue", "EventDetector", "View", "detect_events", "magnitude"],
        "analysis": ["AEAnalysis", "Results"],
        "replay": ["load_replay", "replay", "match_events", "events_frame"],
        "stats": ["b_value", "b_value_lsq", "bin_magnitudes", "completeness_magnitude", "ipz_width", "rupture_fit",
                  "log10_magnitudes"],
        "tables": ["EnergyTable", "TableView"],
    },
)
