import numpy as np
import pytest
from scipy import stats

from eild_lmp.errors import InputError
from eild_lmp.model.packing import (
    dense_random_packing,
    estimated_jamming_fraction,
    max_overlaps,
    packing_statistics,
    read_packing_file,
    write_packing_file,
    yade_like_packing,
)

from ..conftest import INPUTS, SHARED, requires_shared

BOX = np.array([40e-3, 20e-3, 20e-3])
RMIN, RMAX = 1.125e-3, 1.875e-3


@pytest.fixture(scope="module")
def packing():
    return dense_random_packing(BOX, RMIN, RMAX, seed=3)


def test_no_overlaps_and_inside_box(packing):
    pair, wall = max_overlaps(packing.positions, packing.radii, packing.box)
    assert pair < 0 and wall <= 0


def test_dense(packing):
    # 'auto' asks for 0.97 of the box's estimated jamming fraction
    assert packing.solid_fraction() > 0.9 * estimated_jamming_fraction(BOX)
    assert packing.solid_fraction() > 0.5


def test_radii_are_uniform(packing):
    r = (packing.radii - RMIN) / (RMAX - RMIN)
    assert r.min() >= 0 and r.max() <= 1
    assert stats.kstest(r, "uniform").pvalue > 0.01


def test_reproducible_bit_for_bit(packing):
    again = dense_random_packing(BOX, RMIN, RMAX, seed=3)
    assert np.array_equal(again.positions, packing.positions)
    assert np.array_equal(again.radii, packing.radii)
    other = dense_random_packing(BOX, RMIN, RMAX, seed=4)
    assert not np.array_equal(other.radii[:10], packing.radii[:10])


def test_too_dense_is_a_clear_error():
    with pytest.raises(InputError, match="jammed"):
        dense_random_packing(np.array([15e-3, 15e-3, 15e-3]), RMIN, RMAX, seed=1, packing_fraction=0.7,
                             max_iterations=300)


def test_file_round_trip(packing, tmp_path):
    p = tmp_path / "pack.txt"
    write_packing_file(packing, p)
    back = read_packing_file(p)
    assert np.allclose(back.positions, packing.positions - (packing.positions - packing.radii[:, None]).min(0),
                       atol=1e-15)
    assert np.array_equal(back.radii, packing.radii)


@pytest.mark.parametrize(
    "text, expect",
    [
        ("0 0 0 0.001\n0 0 nan 0.001\n", "line 2: non-finite"),
        ("0 0 0 0.001\n0 0 0.002\n", "line 2: expected 4 numbers"),
        ("# c\n0 0 0 -1\n0 0 1 1\n", "line 2: radius must be > 0"),
        ("0 0 0 0.001\n0 0 x 0.001\n", "line 2: not a number"),
    ],
)
def test_bad_packing_lines_are_named(tmp_path, text, expect):
    p = tmp_path / "bad.txt"
    p.write_text(text)
    with pytest.raises(InputError, match=expect):
        read_packing_file(p)


@requires_shared()
def test_reads_the_shared_yade_packing_in_internal_axes():
    pk = read_packing_file(SHARED / "small" / "beam_20x60x10.txt")
    assert pk.n == 260
    # file x = height, y = length, z = depth -> internal (length, depth, height)
    assert pk.box == pytest.approx([59.724e-3, 9.965e-3, 19.717e-3], rel=1e-3)


def test_specimen_does_not_depend_on_blas_threads():
    """1 rank (a BLAS pool of all cores) and N ranks (one thread each) must build the same specimen:
    on the medium beam a 2-thread pool moved spheres by 0.2 um before build_specimen pinned it."""
    from threadpoolctl import threadpool_limits

    from eild_lmp.scene import load_scene
    from eild_lmp.model.specimen import build_specimen

    scene = load_scene(INPUTS / "three_point_bending_medium.toml")
    with threadpool_limits(limits=2):
        a = build_specimen(scene)
    with threadpool_limits(limits=1):
        b = build_specimen(scene)
    assert np.array_equal(a.packing.positions, b.packing.positions)
    assert np.array_equal(a.bonds.id1, b.bonds.id1) and np.array_equal(a.bonds.alpha, b.bonds.alpha)


# ---------------------------------------------------------------- the Yade-like generator


@pytest.fixture(scope="module")
def yade_like_small():
    return yade_like_packing(BOX, RMIN, RMAX, seed=3)


def test_yade_like_is_inside_the_box_without_overlaps(yade_like_small):
    p = yade_like_small
    pair, wall = max_overlaps(p.positions, p.radii, p.box)
    assert pair < 0 and wall <= 0
    # faces are not flattened: no sphere is pressed against a wall as the dense generator's are
    lo = (p.positions - p.radii[:, None]).min(axis=0)
    assert np.all(lo >= 0)
    assert p.solid_fraction() < 0.53


def test_yade_like_is_seeded(yade_like_small):
    again = yade_like_packing(BOX, RMIN, RMAX, seed=3)
    assert np.array_equal(again.positions, yade_like_small.positions)
    assert not np.array_equal(yade_like_packing(BOX, RMIN, RMAX, seed=4).radii[:10], yade_like_small.radii[:10])


def test_yade_like_refuses_a_jammed_bulk():
    with pytest.raises(InputError, match="jammed"):
        yade_like_packing(BOX, RMIN, RMAX, seed=1, bulk_fraction=0.72, max_iterations=200)


@pytest.mark.slow
@requires_shared()
def test_yade_like_matches_randomDensePack_paper_size():
    """The shared Yade paper-size packing against ours (another seed): the issue's acceptance numbers."""
    yade = read_packing_file(SHARED / "paper_size" / "beam_80x240x40.txt")
    ours = yade_like_packing(np.array([240e-3, 40e-3, 80e-3]), RMIN, RMAX, seed=11)
    sy, so = packing_statistics(yade), packing_statistics(ours)
    assert abs(so["solid_fraction_box"] - sy["solid_fraction_box"]) < 0.01
    assert abs(so["solid_fraction_bulk"] - sy["solid_fraction_bulk"]) < 0.01
    assert abs(so["bonds_per_sphere"] - sy["bonds_per_sphere"]) < 0.1
    assert abs(so["n"] - sy["n"]) < 0.01 * sy["n"]
    # the radius distributions: uniform in both, and the same after the crop favoured the small spheres
    assert stats.ks_2samp(ours.radii, yade.radii).pvalue > 0.01
    assert abs(ours.radii.mean() - yade.radii.mean()) < 0.005e-3
    # the solid fraction rises from 0 to the bulk over the first sphere diameter at every face
    assert np.max(np.abs(np.array(so["face_profile"]) - np.array(sy["face_profile"]))) < 0.03
    assert so["face_profile"][0] < 0.05 and so["face_profile"][-1] > 0.53
