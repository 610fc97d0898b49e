"""Two-particle experiments: how a bond law breaks (tension, shear, compression + shear).

The analogue of the Yade reference's ``exp3_pair_break.py``: two bonded spheres,
sphere 1 held fixed, sphere 2 moved kinematically (no rotation) so that the
bond is pulled, sheared, or first compressed and then sheared. The force state
is recorded every step until the bond breaks. Used by the tests and by users
validating a bond law against Yade's numbers (FINDINGS.md section 3).
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eild_lmp.lammps import runtime as rt
from eild_lmp.lammps.paths import LammpsNames
from eild_lmp.laws import bond_law as law_named


@dataclass(frozen=True)
class PairBreak:
    """Outcome of a two-particle experiment.

    Attributes
    ----------
    broke : bool
    break_step : int
        Step at which the bond broke (-1 if it did not).
    fn_before, fs_before : float
        Normal force (tension positive) and shear force magnitude in the last
        step before the break [N].
    history : ndarray (steps, 3)
        step, fn, fs of every recorded step.
    """

    broke: bool
    break_step: int
    fn_before: float
    fs_before: float
    history: np.ndarray


def pair_break(
    motion: str,
    *,
    radius1: float = 1.5e-3,
    radius2: float = 1.5e-3,
    gap: float = 0.0,
    kn: float = 7.5e7,
    ks: float = 2.25e7,
    fn_max: float = 20.0,
    fs_max: float = 90.0,
    bond_law: str = "bpm_rotational",
    tan_phi: float = math.tan(math.radians(19.0)),
    speed: float = 0.01,
    dt: float = 1e-8,
    compression: float = 0.0,
    max_steps: int = 200000,
    after: int = 0,
) -> PairBreak:
    """Move sphere 2 until the bond between two spheres breaks.

    Parameters
    ----------
    motion
        ``"tension"`` (along the bond), ``"shear"`` (on an arc around sphere 1
        at constant distance, so the normal force stays 0), ``"translation"``
        (perpendicular to the bond, which also stretches it a little: Yade's
        exp3 "shear") or ``"compression_shear"`` (first push sphere 2 by
        ``compression`` [m] along the bond, then translate it perpendicular to it).
    radius1, radius2, gap
        Geometry [m]; the bond is force-free at the start.
    kn, ks, fn_max, fs_max
        Bond coefficients [N/m], [N].
    bond_law
        Bond law name as in a scene.
    speed
        Speed of sphere 2 [m/s].
    dt
        Time step [s].
    compression
        Normal pre-displacement for ``compression_shear`` [m].
    max_steps
        Give up after this many steps.
    after
        Keep moving and recording this many steps after the break (a broken
        jcfpm bond stays as a frictional contact in compression).
    """
    if motion not in ("tension", "shear", "translation", "compression_shear"):
        raise ValueError(f"unknown motion {motion!r}")
    d0 = radius1 + radius2 + gap
    box = 4 * d0
    n_comp = int(math.ceil(compression / (speed * dt))) if motion == "compression_shear" else 0
    law = law_named(bond_law)
    header, rows, fmt = law.coefficient_table(np.array([kn]), np.array([ks]), np.array([fn_max]),
                                              np.array([fs_max]), tan_phi)
    with tempfile.TemporaryDirectory(prefix="eild_pair_") as tmp:
        data = Path(tmp) / "pair.data"
        data.write_text(
            "two bonded spheres\n\n2 atoms\n1 bonds\n1 atom types\n1 bond types\n\n"
            f"{-box} {box} xlo xhi\n{-box} {box} ylo yhi\n{-box} {box} zlo zhi\n\n"
            "Atoms # bpm/sphere\n\n"
            f"1 1 1 {2 * radius1!r} 5000.0 0.0 0.0 0.0\n"
            f"2 1 1 {2 * radius2!r} 5000.0 {d0!r} 0.0 0.0\n\n"
            "Bonds\n\n1 1 1 2\n",
            encoding="ascii",
        )
        coeffs = Path(tmp) / "coeffs.lmp"
        with open(coeffs, "w") as f:
            f.write(header)
            np.savetxt(f, rows, fmt=fmt)
        lmp = rt.new_lammps(world=rt.mpi().COMM_SELF)
        names = LammpsNames()    # TMPDIR may hold white space
        try:
            v = speed
            if motion == "tension":
                vx, vz = f"{v!r}", "0.0"
                dx, dz = f"{v!r}*step*dt", "0.0"
            elif motion == "translation":
                vx, vz = "0.0", f"{v!r}"
                dx, dz = "0.0", f"{v!r}*step*dt"
            elif motion == "shear":
                # on an arc around sphere 1 at constant distance: Fn stays 0
                w = v / d0
                dx = f"{d0!r}*(cos({w!r}*step*dt)-1)"
                dz = f"{d0!r}*sin({w!r}*step*dt)"
                vx = f"-{v!r}*sin({w!r}*step*dt)"
                vz = f"{v!r}*cos({w!r}*step*dt)"
            else:
                tc = n_comp
                vx = f"-{v!r}*(step<{tc})"
                vz = f"{v!r}*(step>={tc})"
                dx = f"-{v!r}*dt*(step*(step<{tc})+{tc}*(step>={tc}))"
                dz = f"{v!r}*dt*(step-{tc})*(step>={tc})"
            if law.needs_plugin:
                from eild_lmp.lammps.plugin import plugin_path

                lmp.command(f"plugin load {names(plugin_path())}")
            lmp.commands_string("\n".join((
                "units si",
                "atom_style bpm/sphere",
                "atom_modify map array",
                law.newton(),
                f"comm_modify vel yes cutoff {2 * d0!r}",
                law.special_bonds(),
                f"read_data {names(data)}",
                law.bond_style("1"),
                f"include {names(coeffs)}",
                "pair_style zero 0.01 nocoeff",
                "pair_coeff * *",
                f"timestep {dt!r}",
                "group mover id 2",
                f"variable dx equal {dx}",
                f"variable dz equal {dz}",
                f"variable vx equal {vx}",
                f"variable vz equal {vz}",
                "fix mv mover move variable v_dx NULL v_dz v_vx NULL v_vz",
                f"compute bl all bond/local {law.probe_values}",
                "fix hook all external pf/callback 1 1",
            )))
            lm = rt.lammps_module()
            hist: list[tuple[int, float, float]] = []
            state = {"broke": -1}

            def cb(caller, step, nlocal, tag, x, f):
                if state["broke"] >= 0 and step > state["broke"] + after:
                    return
                nb = lmp.extract_fix("brk", lm.LMP_STYLE_LOCAL, lm.LMP_SIZE_ROWS)
                if nb and state["broke"] < 0:
                    state["broke"] = int(step)
                    return
                n = lmp.extract_compute("bl", lm.LMP_STYLE_LOCAL, lm.LMP_SIZE_ROWS)
                if not n:
                    return
                a = np.array(lmp.numpy.extract_compute("bl", lm.LMP_STYLE_LOCAL, lm.LMP_TYPE_ARRAY))
                st = law.decode_states(a.reshape(1, -1), np.ones(1), np.array([kn]), np.array([ks]))
                hist.append((int(step), float(st.fn[0]), float(st.fs[0])))

            lmp.set_fix_external_callback("hook", cb, None)
            chunk = 2000
            done = 0
            while (state["broke"] < 0 or done < state["broke"] + after + 1) and done < max_steps + n_comp + after:
                lmp.command(f"run {chunk} pre {'yes' if done == 0 else 'no'} post no")
                done += chunk
        finally:
            lmp.close()
            names.close()
    h = np.array(hist) if hist else np.empty((0, 3))
    broke = state["broke"] >= 0
    last = h[h[:, 0] < state["broke"]][-1] if broke and len(h) else (h[-1] if len(h) else [np.nan] * 3)
    if not after and broke:
        h = h[h[:, 0] < state["broke"]]
    return PairBreak(broke, state["broke"], float(last[1]), float(last[2]), h)
