"""The model: packing, bonds, heterogeneity and specimen (pure numpy, SI units; the run plan that
joins a specimen to its loading test and bond law is :mod:`eild_lmp.plan`).

Nothing here imports LAMMPS: a specimen can be built, inspected and written
without a simulation engine.

Names are loaded on first use (``lazy_loader``), so importing the package costs nothing.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "packing": ["Packing", "dense_random_packing", "yade_like_packing", "packing_statistics", "read_packing_file", "write_packing_file"],
        "bonds": ["BondTable", "find_bonds", "bond_properties", "contact_point"],
        "heterogeneity": ["draw_alpha", "draw_empirical", "cross_section", "read_alpha_file", "load_eild"],
        "shapes": ["Cylinder", "cut"],
        "resources": ["ResourceEstimate", "estimate_resources", "check_resources"],
        "specimen": ["Specimen", "build_specimen"],
        "timestep": ["critical_timestep"],
    },
)
