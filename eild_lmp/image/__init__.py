"""EILD from a rock image: grain segmentation, edge-interaction lengths, their Weibull fit.

Names are loaded on first use (``lazy_loader``), so importing the package costs nothing.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "grains": ["read_image", "read_labels", "segment_grains", "grain_geometry", "grains_frame"],
        "edges": ["edge_lengths"],
        "pipeline": ["EildParameters", "EildRun", "run_eild", "analyse"],
        "weibull": ["WeibullFit", "fit_weibull", "weibull_shape_mle"],
    },
)
