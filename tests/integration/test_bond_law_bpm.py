"""Two-particle tests of the stock bpm/rotational bond law through LAMMPS."""

import pytest

from eild_lmp.lammps.bondtests import pair_break

FN_MAX, FS_MAX = 20.0, 90.0


def test_pull_apart_breaks_at_fn_max():
    r = pair_break("tension", fn_max=FN_MAX, fs_max=FS_MAX)
    assert r.broke
    # last state before the break is within one step's force increment of Fn_max
    assert r.fn_before == pytest.approx(FN_MAX, rel=5e-3)
    assert r.fn_before < FN_MAX
    assert r.fs_before == pytest.approx(0.0, abs=1e-9)


@pytest.mark.slow
def test_pure_shear_breaks_at_the_mohr_coulomb_limit():
    # Fn = 0: Mohr-Coulomb gives |Fs| = c A = Fs_max
    r = pair_break("shear", fn_max=FN_MAX, fs_max=FS_MAX)
    assert r.broke
    assert abs(r.fn_before) < 1e-9
    assert r.fs_before == pytest.approx(FS_MAX, rel=5e-3)


@pytest.mark.slow
def test_compression_shear_shows_the_documented_deviation():
    # bpm/rotational: |Fs| >= Fcs (1 + |Fr|/Fcr), not Fs_max + |Fn| tan(phi) (docs/bond_laws.md)
    r = pair_break("compression_shear", fn_max=FN_MAX, fs_max=FS_MAX, compression=1e-6)
    assert r.broke and r.fn_before < -50
    assert r.fs_before == pytest.approx(FS_MAX * (1 + abs(r.fn_before) / FN_MAX), rel=5e-3)
