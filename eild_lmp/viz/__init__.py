"""Figures and exports: AE plots, heterogeneity figures, ParaView files.

Names are loaded on first use (``lazy_loader``), so importing the package costs nothing.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "plots": ["magnitude_distribution", "ae_map", "write_ae_figures", "write_figures"],
        "eild": ["write_eild_figures"],
        "heterogeneity": ["heterogeneity_figures"],
        "paraview": ["export_paraview", "read_trajectory"],
    },
)
