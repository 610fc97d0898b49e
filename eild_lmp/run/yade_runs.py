"""A Yade 3PB run folder (the shared reference harness's ``run_3pb.py``) in eild-lmp's terms.

``run_3pb.py`` writes ``load.txt``, ``cracks_<key>.txt`` and ``run_info.json``
with Yade's axes: x is the height (the piston moves towards -x), y the beam
axis, z the thickness. :func:`read_yade_3pb` maps them to eild-lmp's axes
(x along the beam, y the thickness, z up) and column names, so that the same
pure functions (:func:`eild_lmp.loadings.flexural_validity.flexural_validity`, the summary
functions) measure a Yade run and an eild-lmp run alike.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from eild_lmp.errors import InputError
from eild_lmp.loadings.beam_geometry import BeamGeometry


@dataclass(frozen=True)
class YadeRun:
    """The tables of one Yade 3PB run, in eild-lmp's axes and units.

    Attributes
    ----------
    load : DataFrame
        ``step, time_s, deflection_mm, load_N, reaction1_N, reaction2_N``.
    breaks : DataFrame
        ``step, x_m, y_m, z_m, mode`` (contact points of the cracks).
    geometry : BeamGeometry
        Loader positions (facet-cylinder axes), span, height, depth.
    smooth_records : int
        The run's smoothing window [records].
    step_at_peak : int
        Iteration of the raw peak load.
    """

    load: pd.DataFrame
    breaks: pd.DataFrame
    geometry: BeamGeometry
    smooth_records: int
    step_at_peak: int


def read_yade_3pb(run_dir: str | Path, key: str = "3pb") -> YadeRun:
    """Read a ``run_3pb.py`` output folder.

    Raises
    ------
    InputError
        A file is missing.
    """
    d = Path(run_dir)
    for name in ("load.txt", f"cracks_{key}.txt", "run_info.json"):
        if not (d / name).is_file():
            raise InputError(f"not a Yade run_3pb.py folder: {name} is missing", str(d))
    info = json.loads((d / "run_info.json").read_text())
    raw = np.loadtxt(d / "load.txt", comments="#", ndmin=2)
    load = pd.DataFrame({"step": raw[:, 0].astype(np.int64), "time_s": raw[:, 1], "deflection_mm": raw[:, 2] * 1e3,
                         "load_N": raw[:, 3], "reaction1_N": raw[:, 5], "reaction2_N": raw[:, 6]})
    cr = pd.read_csv(d / f"cracks_{key}.txt", sep=r"\s+")
    breaks = pd.DataFrame({"step": cr["iter"].astype(np.int64), "x_m": cr["p1"], "y_m": cr["p2"], "z_m": cr["p0"],
                           "mode": np.where(cr["type"] == 1, "tensile", "shear")})
    ax = info["cyl_axes"]
    z_lo, z_hi = info["aabb"][0][2], info["aabb"][1][2]
    margin = 0.1 * info["Z"]
    geometry = BeamGeometry(
        loader_radius=float(info["cyl_radius"]),
        support_x=(float(ax["sup1"][1]), float(ax["sup2"][1])),
        support_z=(float(ax["sup1"][0]), float(ax["sup2"][0])),
        piston_x=float(ax["piston"][1]),
        piston_z=float(ax["piston"][0]),
        y_lo=float(z_lo - margin),
        y_hi=float(z_hi + margin),
        span=float(info["L_span"]),
        height=float(info["X"]),
        depth=float(info["Z"]),
        shape="polygon",
        segments=int(info["args"]["segments"]),
    )
    step_at_peak = int(load["step"].iloc[int(np.argmax(load["load_N"].to_numpy()))])
    return YadeRun(load, breaks, geometry, int(info["stop_window_records"]), step_at_peak)
