import math

import numpy as np
import pytest

from eild_lmp.errors import InputError
from eild_lmp.model.heterogeneity import draw_alpha, read_alpha_file


def test_infinite_shape_is_homogeneous():
    assert np.array_equal(draw_alpha(10, math.inf), np.ones(10))


def test_clamps_instead_of_resampling():
    a = draw_alpha(200000, 2.0, 1.0, 0.5, 1.5, seed=1)
    # Weibull(2,1): P(a<0.5) = 1-exp(-0.25), P(a>1.5) = exp(-2.25)
    assert np.mean(a == 0.5) == pytest.approx(1 - math.exp(-0.25), abs=0.005)
    assert np.mean(a == 1.5) == pytest.approx(math.exp(-2.25), abs=0.005)
    assert a.min() == 0.5 and a.max() == 1.5


def test_seeded():
    assert np.array_equal(draw_alpha(50, 4, seed=7), draw_alpha(50, 4, seed=7))
    assert not np.array_equal(draw_alpha(50, 4, seed=7), draw_alpha(50, 4, seed=8))


def test_alpha_file_maps_pairs_and_names_bad_lines(tmp_path):
    i, j = np.array([0, 0, 1]), np.array([1, 2, 2])
    p = tmp_path / "a.txt"
    p.write_text("# id1 id2 alpha\n2 1 0.5\n0 1 1.5\n0 2 2.0\n")
    assert list(read_alpha_file(p, i, j)) == [1.5, 2.0, 0.5]
    p.write_text("0 1 1.5\n0 3 2.0\n")
    with pytest.raises(InputError, match=r"line 2: pair \(0, 3\) is not a bond"):
        read_alpha_file(p, i, j)
    p.write_text("0 1 1.5\n")
    with pytest.raises(InputError, match="2 bonds have no alpha"):
        read_alpha_file(p, i, j)
