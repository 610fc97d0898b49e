"""Calibration of micro-parameters to a rock's macro-properties (``eild-lmp calibrate``).

:mod:`~eild_lmp.calibration.config` reads the calibration file,
:mod:`~eild_lmp.calibration.evaluate` turns micro-parameters into case scenes and
measured targets (pure), :mod:`~eild_lmp.calibration.search` drives optuna over MPI
rank groups, :mod:`~eild_lmp.calibration.report` writes the outcome.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "config": ["CalibrationConfig", "load_calibration", "PARAMETER_SECTIONS"],
        "evaluate": ["case_scenes", "measured", "loss", "converged", "sensitivity"],
        "search": ["run_calibration", "evaluate_params"],
        "report": ["write_report", "trials_frame", "read_trials"],
    },
)
