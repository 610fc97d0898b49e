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
    # what the C reader refuses goes through the line reader, which names the line
    for text, msg in (("0 1 1.5\n0 2 2.0 7\n1 2 1\n", "line 2: expected 'id1 id2 alpha'"),
                      ("0 1 1.5\n0 2 x\n1 2 1\n", "line 2: not 'int int float'"),
                      ("0 1 1.5\n0 2 -1\n1 2 1\n", "line 2: alpha must be a finite number > 0"),
                      ("0 1 1.5\n\n# c\n0 2 nan\n1 2 1\n", "line 4: alpha must be")):
        p.write_text(text)
        with pytest.raises(InputError, match=msg):
            read_alpha_file(p, i, j)


def test_alpha_file_readers_agree_bit_for_bit(tmp_path):
    """The C reader and the line reader give the same doubles (repr, %.17g and %.6e tokens, comments)."""
    from eild_lmp.model.heterogeneity import _alpha_rows, _alpha_rows_fast

    rng = np.random.default_rng(5)
    v = rng.lognormal(0.0, 1.0, 3000).tolist()
    lines = ["# header"] + [f"{k} {k + 1} {x!r}" for k, x in enumerate(v[:1000])] + \
        [f"  {k} {k + 1}\t{x:.17g}  # c" for k, x in enumerate(v[1000:2000])] + [f"{k} {k + 1} {x:.6e}" for k, x in enumerate(v[2000:])]
    p = tmp_path / "a.txt"
    p.write_text("\n".join(lines) + "\n")
    fast, slow = _alpha_rows_fast(p), _alpha_rows(p)
    assert fast is not None
    for a, b in zip(fast[1:], slow[1:]):
        assert np.array_equal(a, b) and a.tobytes() == b.astype(a.dtype).tobytes()


def test_alpha_file_refuses_a_pair_twice_naming_both_lines(tmp_path):
    i, j = np.array([0, 0, 1]), np.array([1, 2, 2])
    p = tmp_path / "a.txt"
    # the same bond in either order, through the C reader (well formed) and the line reader (a comment)
    for text in ("0 1 1.5\n0 2 2.0\n1 2 0.5\n1 0 0.7\n", "# c\n0 1 1.5\n0 2 2.0 # c\n1 2 0.5\n1 0 0.7\n"):
        p.write_text(text)
        first, again = (1, 4) if text[0] != "#" else (2, 5)
        with pytest.raises(InputError, match=rf"line {again}: pair \(1, 0\) is given again \(first on line {first}\)"):
            read_alpha_file(p, i, j)


@pytest.mark.parametrize("value", ["1e300", "1001", "inf"])
def test_alpha_file_refuses_absurd_values_naming_the_line(tmp_path, value):
    i, j = np.array([0, 0, 1]), np.array([1, 2, 2])
    p = tmp_path / "a.txt"
    p.write_text(f"0 1 1.5\n0 2 {value}\n1 2 1\n")
    with pytest.raises(InputError, match="line 2: alpha"):
        read_alpha_file(p, i, j)
    p.write_text("0 1 1.5\n0 2 1000\n1 2 1\n")    # the bound itself is allowed
    assert read_alpha_file(p, i, j)[1] == 1000.0


def test_alpha_and_packing_files_with_a_byte_order_mark(tmp_path):
    from eild_lmp._io import data_lines

    i, j = np.array([0, 0, 1]), np.array([1, 2, 2])
    p = tmp_path / "a.txt"
    p.write_bytes("\ufeff# id1 id2 alpha\n0 1 1.5\n0 2 2.0\n1 2 0.5\n".encode("utf-8"))
    assert list(read_alpha_file(p, i, j)) == [1.5, 2.0, 0.5]
    q = tmp_path / "p.txt"
    q.write_bytes("\ufeff0.0 0.0 0.0 0.001\n".encode("utf-8"))
    assert list(data_lines(q, "packing file")) == [(1, "0.0 0.0 0.0 0.001")]
