import math

import numpy as np
import pytest

from eild_lmp.model.bonds import bond_properties, find_bonds


def test_bond_criterion_by_hand():
    # spheres 0-1 at 1.3 (R0+R1) (bonded, < 1.329), 1-2 at 1.35 (R1+R2) (not bonded)
    r = np.array([1e-3, 2e-3, 1e-3])
    x = np.array([[0, 0, 0], [1.3 * 3e-3, 0, 0], [1.3 * 3e-3 + 1.35 * 3e-3, 0, 0]])
    i, j, d0 = find_bonds(x, r, 1.329)
    assert list(zip(i, j)) == [(0, 1)]
    assert d0[0] == pytest.approx(3.9e-3)


def test_bonds_sorted_by_pair():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 0.02, (80, 3))
    r = rng.uniform(1e-3, 1.5e-3, 80)
    i, j, d0 = find_bonds(x, r, 1.329)
    assert np.all(i < j)
    keys = i * 80 + j
    assert np.all(np.diff(keys) > 0)
    # brute force agrees
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    ii, jj = np.nonzero(np.triu(d < 1.329 * (r[:, None] + r[None]), 1))
    assert set(zip(ii, jj)) == set(zip(i, j))


def test_coefficients_by_hand():
    r = np.array([1.2e-3, 1.8e-3])
    b = bond_properties(np.array([0]), np.array([1]), np.array([3.1e-3]), r, np.array([0.7]),
                        young=50e9, ks_over_kn=0.3, tensile=9e6, cohesion=40e6)
    kn = 2 * 50e9 * 1.2e-3 * 1.8e-3 / 3.0e-3
    area = math.pi * (0.7 * 1.2e-3) ** 2  # Yade scales the radius
    assert b.kn[0] == pytest.approx(kn, rel=1e-15)
    assert b.ks[0] == pytest.approx(0.3 * kn, rel=1e-15)
    assert b.area[0] == pytest.approx(area, rel=1e-15)
    assert b.fn_max[0] == pytest.approx(9e6 * area, rel=1e-15)
    assert b.fs_max[0] == pytest.approx(40e6 * area, rel=1e-15)
    paper = bond_properties(np.array([0]), np.array([1]), np.array([3.1e-3]), r, np.array([0.7]),
                            young=50e9, ks_over_kn=0.3, tensile=9e6, cohesion=40e6, area_rule="area")
    assert paper.area[0] == pytest.approx(0.7 * math.pi * 1.2e-3**2, rel=1e-15)


def test_contact_point_is_mid_gap():
    from eild_lmp.model.bonds import BondTable

    r = np.array([1e-3, 2e-3])
    x = np.array([[0.0, 0, 0], [4e-3, 0, 0]])  # gap 1 mm
    b = bond_properties(np.array([0]), np.array([1]), np.array([4e-3]), r, np.array([1.0]),
                        young=1e9, ks_over_kn=0.3, tensile=1e6, cohesion=1e6)
    assert isinstance(b, BondTable)
    assert b.contact_points(x)[0] == pytest.approx([1.5e-3, 0, 0])
