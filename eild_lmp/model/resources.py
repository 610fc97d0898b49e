"""What a scene will cost, estimated from the scene alone, before any packing is built.

The estimate is cheap (the box, the radius distribution, a solid fraction) and
deliberately conservative: it exists to refuse, within seconds and before
any file is written, a scene that cannot run on this machine (a 24 x 8 x 4 m
beam asks for about 10^10 spheres), not to predict a run to the per cent.

Constants, measured on this project's runs (December 2026, 2-core Xeon 2.0 GHz):

- memory: 223 MB for the 423-sphere small scene, 364 MB for a 2 788-sphere
  half-size case (online AE, checkpoints, figures), 389-523 MB for the 25 684-sphere
  paper-size cases of the study (one rank each; ``summary.json["memory_peak_mb_per_rank"]``);
  the specimen build itself adds about 2 KB per sphere (166 MB at 25 684,
  212 MB at 52 798). Hence :data:`BASE_MB_PER_RANK` and the upper bound
  :data:`KB_PER_PARTICLE`.
- time: 0.37-0.73 us of wall time per particle-step on one rank, 0.41 on two
  (``us_per_particle_step``); the stop rule ended the shipped scenes after
  6-11 % of the steps to the maximum deflection.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from eild_lmp.errors import InputError
from eild_lmp.model.packing import _mean_sphere_volume, estimated_jamming_fraction
from eild_lmp.scene import Scene

#: resident memory of one rank before the specimen (Python, numpy, LAMMPS, the AE recorder, figures) [MB]
BASE_MB_PER_RANK = 400.0
#: memory per sphere, over all ranks (its bonds, LAMMPS's atoms and ghosts, recorders), an upper bound [KB]
KB_PER_PARTICLE = 8.0
#: bonds per sphere, an upper bound (measured 4.2-4.9; 5.4 for the densest generated packing)
BONDS_PER_PARTICLE = 5.4
#: wall time per particle-step on one rank of a 2 GHz core, the slow end of the measurements [us]
US_PER_PARTICLE_STEP = 0.75
#: critical time step ~ this factor times r_min sqrt(rho / E) (measured 0.745-0.78 on the shipped packings)
DT_CRITICAL_FACTOR = 0.7
#: share of the steps to maximum deflection after which the stop rule usually ends a run (measured 6-11 %)
TYPICAL_STEP_SHARE = 0.12


@dataclass(frozen=True)
class ResourceEstimate:
    """Estimated size and cost of a scene's run.

    Attributes
    ----------
    n_particles, n_bonds
        Spheres and bonds (bonds: an upper bound).
    memory_mb
        Peak resident memory over all ranks [MB].
    n_ranks
        The ranks the estimate is for.
    dt_s
        Time step [s].
    max_steps
        Steps to the maximum deflection (or ``[solver] max_steps``).
    run_time_s, run_time_max_s
        Wall time when the stop rule ends the run as usual, and to the maximum deflection [s].
    """

    n_particles: int
    n_bonds: int
    memory_mb: float
    n_ranks: int
    dt_s: float
    max_steps: int
    run_time_s: float
    run_time_max_s: float

    def format(self) -> str:
        """A few lines for the terminal."""
        return (f"  spheres       about {self.n_particles:,d}, bonds up to {self.n_bonds:,d}\n"
                f"  memory        up to {_size(self.memory_mb)} over {self.n_ranks} rank(s)\n"
                f"  time step     about {self.dt_s:.3g} s; at most {self.max_steps:,d} steps\n"
                f"  run time      about {_duration(self.run_time_s)} (the stop rule usually ends a run early; "
                f"at most {_duration(self.run_time_max_s)})")


def _size(mb: float) -> str:
    return f"{mb / 1024:.3g} GiB" if mb >= 1024 else f"{mb:.0f} MB"


def _duration(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    if s < 3 * 86400:
        return f"{s / 3600:.1f} h"
    return f"{s / 86400:.3g} days"


def _count_lines(path: Path) -> int:
    with open(path, "rb") as f:
        return sum(1 for line in f if line.strip() and not line.lstrip().startswith(b"#"))


def estimate_resources(scene: Scene, n_ranks: int = 1) -> ResourceEstimate:
    """Spheres, bonds, memory and run time of a scene, without building it.

    Parameters
    ----------
    scene
        A validated scene.
    n_ranks
        MPI ranks of the run.

    Returns
    -------
    ResourceEstimate
    """
    sp, mat = scene.specimen, scene.material
    if sp.packing_file is not None:
        n = _count_lines(Path(sp.packing_file))
    else:
        box_m = [sp.length_mm * 1e-3, sp.height_mm * 1e-3, sp.depth_mm * 1e-3]
        if sp.packing_fraction != "auto":
            phi = float(sp.packing_fraction)
        elif sp.packing == "yade_like":
            # of the bulk (randomDensePack's 0.571); a sphere is kept when its centre lies at least its
            # radius inside every face (paper size: 0.502 over the box, 0.498 measured)
            r = 0.5 * (sp.radius_min_mm + sp.radius_max_mm) * 1e-3
            phi = 0.571 * math.prod(max(0.0, 1.0 - 2.0 * r / b) for b in box_m)
        else:
            phi = 0.97 * estimated_jamming_fraction(box_m)
        n = int(math.ceil(phi * math.prod(box_m) / _mean_sphere_volume(sp.radius_min_mm * 1e-3,
                                                                         sp.radius_max_mm * 1e-3)))
    n_ranks = max(1, int(n_ranks))
    memory = n_ranks * BASE_MB_PER_RANK + n * KB_PER_PARTICLE / 1024.0
    sol, load = scene.solver, scene.loading
    if sol.dt_s is not None:
        dt = sol.dt_s
    else:
        dt = sol.timestep_fraction * DT_CRITICAL_FACTOR * sp.radius_min_mm * 1e-3 * math.sqrt(
            mat.density_kg_m3 / (mat.young_GPa * 1e9))
    stop = load.stop
    max_defl = sp.height_mm * 1e-3 / 40.0 if stop.max_deflection_mm == "auto" else stop.max_deflection_mm * 1e-3
    max_steps = int(math.ceil(max_defl / (load.piston_speed(sp) * dt)))
    if sol.max_steps is not None:
        max_steps = min(max_steps, sol.max_steps)
    per_step = n * US_PER_PARTICLE_STEP * 1e-6 / n_ranks
    return ResourceEstimate(n_particles=n, n_bonds=int(math.ceil(BONDS_PER_PARTICLE * n)), memory_mb=memory,
                            n_ranks=n_ranks, dt_s=dt, max_steps=max_steps,
                            run_time_s=per_step * min(max_steps, TYPICAL_STEP_SHARE * max_steps),
                            run_time_max_s=per_step * max_steps)


def machine_memory_mb() -> float:
    """Physical memory of this machine [MB] (a cgroup limit, when one is set and smaller)."""
    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**20
    for p in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            v = Path(p).read_text().strip()
        except OSError:
            continue
        if v.isdigit():
            total = min(total, int(v) / 2**20)
    return total


def check_resources(scene: Scene, n_ranks: int = 1, limit_mb: float | None = None,
                    source: str | None = None) -> ResourceEstimate:
    """The estimate, or an :class:`InputError` naming it and the limit when the memory would not fit.

    Parameters
    ----------
    scene, n_ranks
        As :func:`estimate_resources`.
    limit_mb
        Memory available [MB] (default: :func:`machine_memory_mb`).
    source
        Where the scene came from, for the message.
    """
    est = estimate_resources(scene, n_ranks)
    limit = machine_memory_mb() if limit_mb is None else limit_mb
    if est.memory_mb > limit:
        raise InputError(
            f"[specimen] {_specimen_text(scene)} needs about {est.n_particles:,d} spheres and up to "
            f"{_size(est.memory_mb)} of memory; this machine has {_size(limit)}. Make the specimen smaller "
            f"or the spheres larger (`eild-lmp plan` prints the estimate)", source)
    return est


def _specimen_text(scene: Scene) -> str:
    """The specimen's size, as a scene file writes it."""
    sp = scene.specimen
    if sp.packing_file is not None:
        return f"packing_file {sp.packing_file}"
    return (f"length_mm {sp.length_mm:g} x height_mm {sp.height_mm:g} x depth_mm {sp.depth_mm:g} with "
            f"radius {sp.radius_min_mm:g}-{sp.radius_max_mm:g} mm")
