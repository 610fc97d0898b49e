"""Running a scene into a run directory, and reading run directories back (the directory's contract
itself is :mod:`eild_lmp.rundir`).

Names are loaded on first use (``lazy_loader``), so importing the package costs nothing.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "runner": ["resume_run", "write_deck_dir", "format_summary", "preflight"],
        "results": ["RunResults", "load_run"],
        "summary": ["break_results", "break_modes", "cumulative_modes"],
        "yade_runs": ["YadeRun", "read_yade_3pb"],
    },
)
