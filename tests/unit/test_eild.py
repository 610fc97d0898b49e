"""EILD: the Weibull MLE, edge lengths of constructed images, a real photograph, and the specimen."""

import json
import math

import numpy as np
import pytest
from scipy import optimize, stats

from eild_lmp.image.edges import edge_lengths
from eild_lmp.image.grains import grain_geometry
from eild_lmp.image.weibull import fit_weibull, weibull_shape_mle
from eild_lmp.errors import InputError




def _tight(f, x0, args=(), disp=0):
    return optimize.fmin(f, x0, args=args, disp=0, xtol=1e-13, ftol=1e-15, maxiter=200000, maxfun=200000)


@pytest.mark.parametrize("shape", [0.5, 0.8, 1.5, 3.0, 6.0, 10.0, 20.0])
def test_mle_agrees_with_scipy(shape):
    x = stats.weibull_min(c=shape, scale=2.5).rvs(400, random_state=np.random.default_rng(int(shape * 10)))
    g, t, _ = weibull_shape_mle(x)
    # scipy's fit run to convergence
    c, _, sc = stats.weibull_min.fit(x, floc=0, optimizer=_tight)
    assert g == pytest.approx(c, rel=1e-6) and t == pytest.approx(sc, rel=1e-6)
    # its default optimizer stops near 1e-5; ours is the exact root: no lower likelihood
    c0, _, sc0 = stats.weibull_min.fit(x, floc=0)
    assert g == pytest.approx(c0, rel=1e-4)
    ll = lambda k, s: stats.weibull_min(c=k, scale=s).logpdf(x).sum()  # noqa: E731
    assert ll(g, t) >= ll(c0, sc0) - 1e-9


def test_mle_recovers_large_samples():
    rng = np.random.default_rng(5)
    for shape, scale in [(0.7, 3.0), (2.0, 1.0), (4.0, 150.0), (12.0, 0.01)]:
        x = stats.weibull_min(c=shape, scale=scale).rvs(50000, random_state=rng)
        fit = fit_weibull(x)
        assert fit.shape == pytest.approx(shape, rel=0.02) and fit.scale == pytest.approx(scale, rel=0.02)
        assert fit.ks_statistic < 0.01


def test_bootstrap_interval_brackets_the_estimate():
    x = stats.weibull_min(c=3.0, scale=1.0).rvs(300, random_state=np.random.default_rng(9))
    fit = fit_weibull(x, bootstrap=300, seed=1)
    lo, hi = fit.shape_ci95
    assert lo < fit.shape < hi and lo < 3.0 < hi


@pytest.mark.parametrize("bad, msg", [([1.0, 2.0], "at least 3"), ([2.0, 2.0, 2.0], "all values are equal"),
                                      ([1.0, -1.0, 3.0], "must be > 0"), ([1.0, np.nan, 2.0], "non-finite")])
def test_degenerate_data(bad, msg):
    with pytest.raises(InputError, match=msg):
        fit_weibull(bad)


def _two_rectangles(w, h, gap, offset=0):
    img = np.zeros((h + offset + 40, 2 * w + gap + 40), np.int32)
    img[20:20 + h, 20:20 + w] = 1
    img[20 + offset:20 + offset + h, 20 + w + gap:20 + 2 * w + gap] = 2
    return img


PX = 2.5  # um per pixel


def test_facing_rectangles_by_hand():
    w, h, g, s = 40, 30, 3, 0.2
    grains = grain_geometry(_two_rectangles(w, h, g), PX)
    d = grains[0].feret / PX
    reach = s * d
    # the facing side (h) plus, on the top and bottom sides, the run within reach of the other
    # grain's corner: u < reach - g
    expected = h + 2 * (reach - g)
    e = edge_lengths(grains, s)
    assert len(e) == 1
    for col in ("length_12_um", "length_21_um"):
        assert abs(e[col].iloc[0] / PX - expected) <= 2.0  # one pixel per edge end


def test_offset_rectangles_by_hand():
    w, h, g, off, s = 40, 30, 3, 12, 0.2
    grains = grain_geometry(_two_rectangles(w, h, g, off), PX)
    reach = s * grains[0].feret / PX
    # grain 1: the overlap (h - off), its right side above grain 2 within sqrt(R^2 - g^2),
    # and its bottom side within R - g of grain 2's left side
    expected = (h - off) + math.sqrt(reach**2 - g**2) + (reach - g)
    e = edge_lengths(grains, s)
    assert abs(e["length_12_um"].iloc[0] / PX - expected) <= 2.0


def test_rectangles_too_far_apart_have_no_edge():
    grains = grain_geometry(_two_rectangles(40, 30, 15), PX)  # reach = 0.2 x 50 = 10 px < 15
    assert len(edge_lengths(grains, 0.2)) == 0


def test_scene_with_eild_builds_alpha_of_the_fitted_shape(scene_dict, tmp_path):
    from eild_lmp.scene import scene_from_dict
    from eild_lmp.model.specimen import build_specimen

    (tmp_path / "eild.json").write_text(json.dumps({"shape": 3.5, "scale": 120.0, "edge_lengths_um": [1, 2, 3]}))
    scene_dict["heterogeneity"] = {"eild": "eild.json", "seed": 3}
    spec = build_specimen(scene_from_dict(scene_dict, base=tmp_path))
    a = spec.bonds.alpha
    inside = a[(a > 0.1) & (a < 10)]  # the clamped ones are few at shape 3.5
    fit = fit_weibull(inside)
    assert fit.shape == pytest.approx(3.5, rel=0.1)
    assert fit.scale == pytest.approx(1.0, rel=0.05)  # alpha_w scale 1, as Yade
    assert spec.info["alpha_source"].startswith("weibull shape 3.5")


def test_empirical_sampling_resamples_normalised_lengths(scene_dict, tmp_path):
    from eild_lmp.scene import scene_from_dict
    from eild_lmp.model.specimen import build_specimen

    lengths = [50.0, 100.0, 150.0]
    (tmp_path / "eild.json").write_text(json.dumps({"shape": 2.0, "scale": 110.0, "edge_lengths_um": lengths}))
    scene_dict["heterogeneity"] = {"eild": "eild.json", "sampling": "empirical"}
    a = build_specimen(scene_from_dict(scene_dict, base=tmp_path)).bonds.alpha
    assert set(np.unique(a)) == {0.5, 1.0, 1.5}


def test_the_image_guard_reads_the_size_from_the_header_and_refuses_what_does_not_fit(tmp_path):
    from skimage import io

    from eild_lmp.image.pipeline import check_image_size, image_pixels

    p = tmp_path / "wide.png"
    io.imsave(p, np.zeros((300, 2000), np.uint8), check_contrast=False)
    assert image_pixels(p) == 600_000
    mb, s = check_image_size(p)
    assert 250 < mb < 400 and s > 0
    with pytest.raises(InputError, match="would need about .* GiB of memory"):
        check_image_size(p, limit_mb=200)
    (tmp_path / "junk.png").write_bytes(b"not an image")
    assert image_pixels(tmp_path / "junk.png") is None    # left for the reader to name
