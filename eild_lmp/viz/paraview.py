"""ParaView export of a run directory: particles, broken bonds and AE events over time.

``export_paraview(RUN_DIR)`` writes ``RUN_DIR/paraview/``:

* ``particles.pvd`` -> ``particles_STEP.vtu``: one vertex per sphere with
  ``radius`` [m], ``displacement`` [m] (from the initial packing),
  ``broken_bonds`` (bonds of the sphere broken so far) and ``id``;
  show them with ParaView's *Point Gaussian* representation scaled by radius;
* ``broken_bonds.pvd`` -> ``broken_bonds_STEP.vtu``: a line between the two
  spheres of every bond broken so far, with ``break_step`` and ``mode``
  (1 tensile, 2 shear);
* ``ae_events.pvd`` -> ``ae_events_STEP.vtu``: a vertex per AE event begun so
  far, with ``magnitude``, ``n_breaks``, ``delta_e_J`` and ``time_s``.

Frames are the steps of the LAMMPS trajectory (``[output] dump_every``), read
with MDAnalysis; a run without a trajectory gives one frame at its last step
with the initial positions. Times in the ``.pvd`` files are in seconds.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd

from eild_lmp._io import claim_output_dir, clear_output_dir
from eild_lmp.errors import InputError
from eild_lmp.run.results import load_run

#: what marks a directory as a ParaView export of eild-lmp
_MARKERS = ("particles.pvd",)

MODE_CODE = {"tensile": 1, "shear": 2}


def read_trajectory(path: Path, n_particles: int, every: int = 1):
    """Frames of a LAMMPS ``dump custom`` file: yields ``(step, positions [m], sorted by id)``.

    Read with MDAnalysis (positions are single precision there: ~1e-8 m on a
    0.2 m beam, ample for viewing).
    """
    import warnings

    import MDAnalysis as mda

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # no masses or elements in a granular dump: MDAnalysis says so
        u = mda.Universe(str(path), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                         lammps_coordinate_convention="unscaled", dt=1.0)
    if u.atoms.n_atoms != n_particles:
        raise InputError(f"{path}: {u.atoms.n_atoms} atoms per frame, the run has {n_particles} spheres")
    order = np.argsort(u.atoms.ids)
    lo = _box_lo(path)  # MDAnalysis moves the box origin to 0; the run's box is fixed
    for ts in u.trajectory[::every]:
        yield int(ts.data.get("step", ts.frame)), ts.positions[order].astype(float) + lo


def _box_lo(path: Path) -> np.ndarray:
    with open(path) as f:
        head = [next(f) for _ in range(9)]
    k = next(i for i, line in enumerate(head) if line.startswith("ITEM: BOX BOUNDS"))
    return np.array([float(head[k + 1 + d].split()[0]) for d in range(3)])


def _pvd(path: Path, entries: list[tuple[float, str]]) -> None:
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for t, f in entries:
        ET.SubElement(coll, "DataSet", timestep=repr(float(t)), group="", part="0", file=f)
    ET.indent(root)
    ET.ElementTree(root).write(path, xml_declaration=True, encoding="utf-8")


def export_paraview(run_dir: str | Path, out: str | Path | None = None, every: int = 1, force: bool = False) -> Path:
    """Write the ParaView files of a completed run.

    Parameters
    ----------
    run_dir
        A completed run directory.
    out
        Output directory (default ``RUN_DIR/paraview``).
    every
        Use every this many trajectory frames.
    force
        Replace an existing output directory.

    Returns
    -------
    Path
        The output directory (``particles.pvd``, ``broken_bonds.pvd``, ``ae_events.pvd``).
    """
    import meshio

    if every < 1:
        raise InputError(f"every (--every) must be >= 1, got {every}")
    r = load_run(run_dir)
    out = Path(out) if out is not None else r.path / "paraview"
    claim_output_dir(out, force, _MARKERS, "a ParaView export of eild-lmp")
    clear_output_dir(out, force, _MARKERS)
    parts = r.particles.sort_values("id")
    n = len(parts)
    x0 = parts[["x_m", "y_m", "z_m"]].to_numpy(float)
    radius = parts["r_m"].to_numpy(float)
    dt = float(r.summary["dt_s"])
    traj = r.path / "traj.lammpstrj"
    frames = (read_trajectory(traj, n, every) if traj.is_file()
              else iter([(int(r.summary["steps"]), x0)]))

    br = r.breaks
    b_step = br["step"].to_numpy(np.int64)
    b_i, b_j = br["id1"].to_numpy(np.int64), br["id2"].to_numpy(np.int64)
    b_mode = br["mode"].map(MODE_CODE).fillna(0).to_numpy(np.int32)
    ev = r.events if r.events is not None else pd.DataFrame(columns=["step_start", "x_m", "y_m", "z_m", "magnitude",
                                                                     "n_breaks", "delta_e_J", "time_s"])
    out.mkdir(parents=True, exist_ok=True)
    entries = {"particles": [], "broken_bonds": [], "ae_events": []}
    for step, x in frames:
        t = step * dt
        gone = b_step <= step
        count = np.bincount(b_i[gone], minlength=n) + np.bincount(b_j[gone], minlength=n)
        name = f"particles_{step:09d}.vtu"
        meshio.Mesh(x, [("vertex", np.arange(n)[:, None])],
                    point_data={"radius": radius, "displacement": x - x0, "broken_bonds": count.astype(np.int32),
                                "id": parts["id"].to_numpy(np.int32)}).write(out / name)
        entries["particles"].append((t, name))

        k = np.flatnonzero(gone)
        pts = np.vstack([x[b_i[k]], x[b_j[k]]]) if len(k) else np.zeros((0, 3))
        lines = np.column_stack([np.arange(len(k)), len(k) + np.arange(len(k))])
        name = f"broken_bonds_{step:09d}.vtu"
        meshio.Mesh(pts, [("line", lines.astype(np.int64))] if len(k) else [],
                    cell_data={"break_step": [b_step[k]], "mode": [b_mode[k]]} if len(k) else {}).write(out / name)
        entries["broken_bonds"].append((t, name))

        e = ev[ev["step_start"] <= step]
        name = f"ae_events_{step:09d}.vtu"
        pe = e[["x_m", "y_m", "z_m"]].to_numpy(float) if len(e) else np.zeros((0, 3))
        meshio.Mesh(pe, [("vertex", np.arange(len(e))[:, None])] if len(e) else [],
                    point_data={c: e[c].to_numpy(float) for c in ("magnitude", "n_breaks", "delta_e_J", "time_s")}
                    if len(e) else {}).write(out / name)
        entries["ae_events"].append((t, name))
    for kind, ent in entries.items():
        _pvd(out / f"{kind}.pvd", ent)
    return out
