"""eild-lmp: heterogeneous bonded-particle fracture tests on LAMMPS, with simulated acoustic emission.

The data flow is one way: scene -> specimen -> deck -> run -> dumps -> analysis -> figures.

>>> from eild_lmp import load_scene, build_specimen
>>> scene = load_scene("inputs/three_point_bending_small.toml")   # doctest: +SKIP
>>> specimen = build_specimen(scene)                               # doctest: +SKIP
"""

__version__ = "0.1.0"

from .errors import EildError, InputError, OutputExistsError, RunFailedError  # noqa: E402
from .scene import Scene, load_scene, scene_from_dict  # noqa: E402
from .specimen import Specimen, build_specimen  # noqa: E402

__all__ = [
    "__version__",
    "EildError",
    "InputError",
    "OutputExistsError",
    "RunFailedError",
    "Scene",
    "load_scene",
    "scene_from_dict",
    "Specimen",
    "build_specimen",
]
