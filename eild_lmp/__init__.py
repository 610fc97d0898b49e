"""eild-lmp: heterogeneous bonded-particle fracture tests on LAMMPS, with simulated acoustic emission.

The data flow is one way: scene -> specimen -> deck -> run -> dumps -> analysis -> figures.

>>> from eild_lmp import load_scene, build_specimen
>>> scene = load_scene("inputs/three_point_bending_small.toml")   # doctest: +SKIP
>>> specimen = build_specimen(scene)                               # doctest: +SKIP
"""

__version__ = "0.1.0"

import os as _os

# Under mpirun every rank is one process per core: a BLAS thread pool per rank
# oversubscribes the cores (measured: specimen build 8.7 s instead of 0.7 s on
# 2 ranks). Must happen before numpy loads OpenBLAS; an explicit user setting wins.
if any(int(_os.environ.get(k, "1") or 1) > 1 for k in ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS")):
    for _k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        _os.environ.setdefault(_k, "1")

from eild_lmp.errors import EildError, InputError, OutputExistsError, RunFailedError  # noqa: E402
from eild_lmp.scene import Scene, load_scene, scene_from_dict  # noqa: E402
from eild_lmp.model.specimen import Specimen, build_specimen  # noqa: E402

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
