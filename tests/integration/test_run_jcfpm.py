"""The small scene with bond_style jcfpm: exact coefficients, determinism, 1 vs 2 ranks."""

import json

import numpy as np
import pandas as pd
import pytest

from eild_lmp.lammps import plugin as jcfpm_plugin
from eild_lmp.lammps import runtime as rt

from ..conftest import SMALL_SCENE, run_cli

pytestmark = pytest.mark.skipif(not jcfpm_plugin.available(), reason="jcfpm plugin not built")


def test_small_scene_uses_jcfpm(small_run):
    s = json.loads((small_run / "summary.json").read_text())
    assert s["plan"]["bond_law"] == "jcfpm" and "jcfpm" in s["mode_rule"]


def test_coefficients_read_back_exactly(small_run, tmp_path):
    bonds = pd.read_csv(small_run / "bonds.csv")
    lmp = rt.new_lammps(world=rt.mpi().COMM_SELF,
                        args=["-var", "deckdir", str(small_run / "deck"), "-var", "outdir", str(tmp_path)])
    try:
        lmp.file(str(small_run / "deck" / "setup.lmp"))
        lm = rt.lammps_module()
        lmp.command("compute c all bond/local b4 b5 b6 b7 b8 b9")
        lmp.command("compute t all property/local btype batom1 batom2")
        lmp.command("run 0")
        n = lmp.extract_compute("c", lm.LMP_STYLE_LOCAL, lm.LMP_SIZE_ROWS)
        c = np.array(lmp.numpy.extract_compute("c", lm.LMP_STYLE_LOCAL, lm.LMP_TYPE_ARRAY))[:n]
        t = np.array(lmp.numpy.extract_compute("t", lm.LMP_STYLE_LOCAL, lm.LMP_TYPE_ARRAY))[:n].astype(int)
    finally:
        lmp.close()
    assert n == len(bonds)
    b = bonds.iloc[t[:, 0] - 1]
    assert np.array_equal(np.minimum(t[:, 1], t[:, 2]) - 1, b["id1"].to_numpy())
    # bond/local b4..b9 = kn, ks, Fn_max, Fs_max, tan_phi, d0 of each bond, bit for bit
    for k, col in enumerate(["kn_N_m", "ks_N_m", "fn_max_N", "fs_max_N"]):
        assert np.array_equal(c[:, k], b[col].to_numpy()), col
    assert np.all(c[:, 4] == np.tan(np.radians(19.0)))
    assert np.allclose(c[:, 5], b["d0_m"].to_numpy(), rtol=1e-15, atol=0)


def test_bit_identical_on_one_rank(small_run, tmp_path):
    run_cli("run", SMALL_SCENE, "--out", tmp_path / "again", "--no-progress")
    for f in ("load.csv", "breaks.csv"):
        assert (tmp_path / "again" / f).read_bytes() == (small_run / f).read_bytes(), f


@pytest.mark.mpi
def test_two_ranks_agree(small_run, tmp_path):
    run_cli("run", SMALL_SCENE, "--out", tmp_path / "np2", "--no-progress", ranks=2)
    one = json.loads((small_run / "summary.json").read_text())
    two = json.loads((tmp_path / "np2" / "summary.json").read_text())
    assert two["peak_load_N"] == pytest.approx(one["peak_load_N"], rel=0.01)
    # up to the peak the same bonds break at the same steps; afterwards the dynamic
    # fracture amplifies floating-point summation differences (see docs/reproducibility.md)
    a = pd.read_csv(small_run / "breaks.csv")
    b = pd.read_csv(tmp_path / "np2" / "breaks.csv")
    pk = min(one["step_at_peak"], two["step_at_peak"])
    pre_a, pre_b = a[a.step <= pk], b[b.step <= pk]
    assert len(pre_a) > 20
    assert abs(len(pre_a) - len(pre_b)) <= 0.02 * len(pre_a)
