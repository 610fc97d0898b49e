"""Laboratory tests beyond three-point bending (issue 16): UCS, Brazilian, direct tension.

This room holds, per test, what the test needs from the pipeline; it starts with the
pure parts, testable without LAMMPS: the macro-properties read off a stress-strain
record (:mod:`eild_lmp.labtests.stress_strain`) and the Brazilian test's formula and
validity (:mod:`eild_lmp.labtests.brazilian`). The specimen shapes are in
:mod:`eild_lmp.model.shapes`.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "stress_strain": ["ElasticConstants", "elastic_constants", "peak_stress", "crack_thresholds",
                          "CrackThresholds"],
        "brazilian": ["brazilian_strength", "centre_initiation"],
    },
)
