"""The small scene with bond_style jcfpm: exact coefficients, determinism, 1 vs 2 ranks."""

import json

import numpy as np
import pandas as pd
import pytest

from eild_lmp.lammps import plugin as jcfpm_plugin
from eild_lmp.lammps import runtime as rt

from ..conftest import SMALL_SCENE, roundoff_ensemble, run_cli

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


@pytest.mark.slow
@pytest.mark.mpi
def test_two_ranks_agree(small_run, small_run_np2, tmp_path):
    """Two ranks sum the forces in another order: the run must be one more member of the
    one-rank round-off ensemble (docs/reproducibility.md), and the first breaks the same."""
    from eild_lmp.study.claims import interval_stats

    two = small_run_np2
    ones = [small_run, *roundoff_ensemble(SMALL_SCENE, tmp_path, "piston_velocity_m_s")]

    def peak_and_prepeak(run):
        s = json.loads((run / "summary.json").read_text())
        b = pd.read_csv(run / "breaks.csv")
        return s["peak_load_N"], int((b.step <= s["step_at_peak"]).sum()), b.bond_id.to_numpy()

    ens = [peak_and_prepeak(r) for r in ones]
    p2, n2, ids2 = peak_and_prepeak(two)
    assert min(e[1] for e in ens) > 20
    for k, value in ((0, p2), (1, n2)):
        lo, hi = interval_stats([e[k] for e in ens], level=0.99)["pi95"]
        assert lo <= value <= hi, (k, value, lo, hi, [e[k] for e in ens])
    # the same bonds go first, in the same order, on any number of ranks
    for e in ens:
        assert np.array_equal(e[2][:15], ids2[:15])
