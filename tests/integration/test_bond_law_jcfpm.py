"""The compiled bond_style jcfpm against Yade's two-particle experiments (FINDINGS.md section 3).

Yade's exp3_pair_break.py: R1 = 1.2 mm, R2 = 1.7 mm, gap 0.1 mm, E = 50 GPa, ks = 0.3 kn,
Fn_max and Fs_max half of t A and c A (A = pi R1^2), dt = 1e-8 s, sphere 2 moved at
1e-3 m/s (tension) or 1e-2 m/s (translated across the bond), or first pushed 2 um
closer and then translated.
"""

import math

import numpy as np
import pytest

from eild_lmp.lammps import plugin as jcfpm_plugin
from eild_lmp.lammps.bondtests import pair_break

pytestmark = pytest.mark.skipif(not jcfpm_plugin.available(), reason="jcfpm plugin not built")

E, R1, R2, GAP = 50e9, 1.2e-3, 1.7e-3, 1e-4
KN = 2 * E * R1 * R2 / (R1 + R2)
A = math.pi * R1**2
FN_MAX, FS_MAX = 0.5 * 9e6 * A, 0.5 * 40e6 * A
TAN = math.tan(math.radians(19))
PAIR = dict(radius1=R1, radius2=R2, gap=GAP, kn=KN, ks=0.3 * KN, fn_max=FN_MAX, fs_max=FS_MAX,
            tan_phi=TAN, bond_law="jcfpm", dt=1e-8)


def test_tensile_break_at_fn_max_over_kn():
    r = pair_break("tension", speed=1e-3, **PAIR)
    # Yade: |Fn| just before = 20.3571 N against Fn_max = 20.3575 N, broke at iteration 28940
    assert r.fn_before == pytest.approx(20.3571, rel=1e-4)
    assert r.fn_before < FN_MAX < r.fn_before + KN * 1e-3 * 1e-8 * 1.0001
    assert r.break_step == 28940


def test_tension_shear_break_at_mohr_coulomb():
    r = pair_break("translation", speed=1e-2, **PAIR)
    # Yade: |Fs| = 90.3985 N against the criterion 90.3986 N, at iteration 44314
    assert r.fs_before == pytest.approx(90.3985, rel=1e-4)
    assert r.fs_before == pytest.approx(FS_MAX - r.fn_before * TAN, rel=1e-4)
    assert r.break_step == 44314


def test_compression_shear_break_and_friction_after():
    r = pair_break("compression_shear", speed=1e-2, compression=2e-6, after=2000, **PAIR)
    # Yade: break at |Fs| = 138.733 N against 138.735 N = 90.478 + 140.148 tan(19 deg)
    assert -r.fn_before == pytest.approx(140.148, rel=1e-4)
    assert r.fs_before == pytest.approx(138.733, rel=1e-4)
    # afterwards a frictional contact measured from d0: Fn stays, |Fs| = |Fn| tan(phi)
    post = r.history[r.history[:, 0] > r.break_step + 1]
    assert len(post) > 1000
    assert np.allclose(-post[:, 1], 140.148, rtol=1e-3)
    assert np.allclose(post[:, 2], -post[:, 1] * TAN, rtol=1e-9)


def test_broken_bond_in_tension_carries_nothing():
    r = pair_break("tension", speed=1e-3, after=500, **PAIR)
    post = r.history[r.history[:, 0] > r.break_step]
    assert len(post) and np.all(post[:, 1:] == 0)
