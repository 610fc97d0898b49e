"""The numpy port of bpm/rotational's elastic force agrees with LAMMPS."""

import numpy as np
import pandas as pd
import pytest

from eild_lmp.lammps import runtime as rt
from eild_lmp.model.bpm_force import elastic_state


@pytest.mark.slow
def test_matches_lammps_on_a_loaded_beam(small_bpm_run, tmp_path):
    small_run = small_bpm_run
    bonds = pd.read_csv(small_run / "bonds.csv")
    x0 = pd.read_csv(small_run / "particles.csv")[["x_m", "y_m", "z_m"]].to_numpy()
    lmp = rt.new_lammps(world=rt.mpi().COMM_SELF,
                        args=["-var", "deckdir", str(small_run / "deck"), "-var", "outdir", str(tmp_path)])
    try:
        lmp.file(str(small_run / "deck" / "setup.lmp"))
        lmp.command("run 9000")  # loaded, rotated, partly broken
        lm = rt.lammps_module()
        lmp.command("compute bl all bond/local dx dy dz b5 b6 b7")
        lmp.command("compute bt all property/local btype batom1 batom2")
        lmp.command("run 0 post no")
        n = lmp.extract_compute("bl", lm.LMP_STYLE_LOCAL, lm.LMP_SIZE_ROWS)
        a = np.array(lmp.numpy.extract_compute("bl", lm.LMP_STYLE_LOCAL, lm.LMP_TYPE_ARRAY))[:n]
        t = np.array(lmp.numpy.extract_compute("bt", lm.LMP_STYLE_LOCAL, lm.LMP_TYPE_ARRAY))[:n].astype(int)
        tag = lmp.numpy.extract_atom("id").copy()
        x = lmp.numpy.extract_atom("x").copy()
        q = lmp.numpy.extract_atom("quat").copy()
    finally:
        lmp.close()
    assert n > 0.9 * len(bonds) and n < len(bonds)  # some bonds have broken
    idx = np.empty(tag.max() + 1, int)
    idx[tag] = np.arange(len(tag))
    d, f = a[:, :3], a[:, 3:]
    nrm = d / np.linalg.norm(d, axis=1)[:, None]
    fd = np.einsum("ij,ij->i", f, nrm)
    fr_lmp, fs_lmp = -fd, np.linalg.norm(f - fd[:, None] * nrm, axis=1)
    lo, hi = np.minimum(t[:, 1], t[:, 2]), np.maximum(t[:, 1], t[:, 2])
    b = bonds.iloc[t[:, 0] - 1]
    fr, fs = elastic_state(x[idx[lo]], x[idx[hi]], q[idx[lo]], q[idx[hi]], x0[lo - 1] - x0[hi - 1],
                           b["kn_N_m"].to_numpy(), b["ks_N_m"].to_numpy())
    assert np.max(np.abs(fr - fr_lmp)) < 1e-12 * np.max(np.abs(fr_lmp))
    # the shear angle comes from acos(cos gamma): rounding in the cosine is amplified by
    # 1/gamma for small angles, in LAMMPS as here; the two agree to 1e-5 of the largest force
    assert np.max(np.abs(fs - fs_lmp)) < 1e-5 * np.max(fs_lmp)
    assert np.median(np.abs(fs - fs_lmp) / fs_lmp) < 1e-6
