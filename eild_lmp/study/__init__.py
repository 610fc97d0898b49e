"""The shape-parameter study: cases and replicates, pre-registered claims, metrics, the report.

Names are loaded on first use (``lazy_loader``), so importing the package costs nothing.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "cases": ["Study", "StudyConfig", "Case", "run_study"],
        "claims": ["ClaimFile", "load_claims", "evaluate_claims", "interval_stats"],
        "results": ["StudyResults", "load_study"],
        "report": ["write_report"],
    },
)
