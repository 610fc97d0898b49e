import math

import numpy as np
import pytest

from eild_lmp.loadings.beam_geometry import flexural_period, three_point_bending
from eild_lmp.loadings.base import trailing_mean
from eild_lmp.model.timestep import critical_timestep


def test_loaders_just_touch():
    rng = np.random.default_rng(2)
    x = np.column_stack([rng.uniform(0, 0.06, 300), rng.uniform(0, 0.01, 300), rng.uniform(0, 0.02, 300)])
    r = rng.uniform(1e-3, 1.5e-3, 300)
    g = three_point_bending(x, r)
    for cx, cz in [(g.support_x[0], g.support_z[0]), (g.support_x[1], g.support_z[1]), (g.piston_x, g.piston_z)]:
        gap = np.hypot(x[:, 0] - cx, x[:, 2] - cz) - r - g.loader_radius
        assert gap.min() == pytest.approx(0.0, abs=1e-15)
    assert g.support_z[0] < x[:, 2].min() < x[:, 2].max() < g.piston_z
    height = (x[:, 2] + r).max() - (x[:, 2] - r).min()
    assert g.loader_radius == pytest.approx(height / 15)
    assert g.span == pytest.approx(((x[:, 0] + r).max() - (x[:, 0] - r).min()) - 4 * g.loader_radius)
    assert g.flexural_strength(100.0) == pytest.approx(3 * 100 * g.span / (2 * g.depth * g.height**2))


def test_flexural_period_euler_bernoulli():
    t = flexural_period(0.2, 0.04, 50e9, 5000)
    omega = (math.pi / 0.2) ** 2 * math.sqrt(50e9 * 0.04**2 / (12 * 5000))
    assert t == pytest.approx(2 * math.pi / omega)


def test_critical_step_of_a_pair():
    # two spheres on the x axis: K_x = kn, K_y = ks; dt = sqrt(m / kn) (and rotational sqrt(0.4 m / ks))
    x = np.array([[0.0, 0, 0], [3e-3, 0, 0]])
    r = np.array([1.5e-3, 1.5e-3])
    m = np.array([2.0, 2.0])
    kn, ks = np.array([1e8]), np.array([3e7])
    dt = critical_timestep(x, r, m, np.array([0]), np.array([1]), kn, ks)
    assert dt == pytest.approx(min(math.sqrt(2 / 1e8), math.sqrt(0.4 * 2 / 3e7)))


def test_trailing_mean_matches_lammps_window_average():
    v = np.arange(1.0, 8.0)
    assert trailing_mean(v, 3) == pytest.approx([1, 1.5, 2, 3, 4, 5, 6])
