"""The loading tests: one class each, looked up by the scene's ``[loading] test``.

>>> from eild_lmp.loadings import loading_test
>>> loading_test("ucs").load_columns[:2]
('axial_strain', 'lateral_strain')
"""

from eild_lmp.loadings.base import LoadingTest
from eild_lmp.loadings.brazilian import Brazilian
from eild_lmp.loadings.direct_tension import DirectTension
from eild_lmp.loadings.three_point_bending import ThreePointBending
from eild_lmp.loadings.triaxial import Triaxial
from eild_lmp.loadings.ucs import Ucs
from eild_lmp.loadings.validity import Validity

#: the registry: the only place that knows the tests' names
TESTS: dict[str, type[LoadingTest]] = {t.name: t for t in (ThreePointBending, Ucs, Triaxial, Brazilian, DirectTension)}


def loading_test(name: str) -> LoadingTest:
    """The loading test of a scene's ``[loading] test``."""
    try:
        return TESTS[name]()
    except KeyError:
        raise ValueError(f"unknown loading test {name!r}; one of {sorted(TESTS)}") from None


__all__ = ["TESTS", "LoadingTest", "ThreePointBending", "Ucs", "Triaxial", "Brazilian", "DirectTension", "Validity", "loading_test"]
