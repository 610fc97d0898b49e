"""AE catalogue statistics on synthetic Gutenberg-Richter catalogues with a known b-value."""

import math

import numpy as np
import pytest

from eild_lmp.ae import stats


def gr_catalogue(b: float, n: int, m_min: float, seed: int, incomplete_below: float | None = None):
    """Magnitudes with N(>= M) ~ 10^(-b M) above ``m_min``; optionally thinned below a magnitude."""
    rng = np.random.default_rng(seed)
    m = m_min + rng.exponential(1.0 / (b * math.log(10.0)), n)
    if incomplete_below is not None:  # detect only a share of the small events, as a real catalogue
        keep = (m >= incomplete_below) | (rng.random(n) < (m - m_min) / (incomplete_below - m_min))
        m = m[keep]
    return m


@pytest.mark.parametrize("b", [0.3, 0.84, 1.5])
def test_aki_utsu_recovers_b_within_its_interval(b):
    # ln-unit magnitudes as Yade writes them, around -12: b is estimated in the same units
    m = gr_catalogue(b, 4000, -15.0, seed=1)
    r = stats.b_value(m, "aki_utsu", "ln", bootstrap=200, seed=2)
    assert r["b"] == pytest.approx(b, rel=0.08)
    assert r["ci95"][0] < b < r["ci95"][1]
    assert r["n"] <= len(m) and r["mc"] >= -15.0 - 0.05


def test_completeness_magnitude_skips_the_incomplete_part():
    m = gr_catalogue(1.0, 8000, -15.0, seed=3, incomplete_below=-14.0)
    mc = stats.completeness_magnitude(m)
    assert -14.4 < mc < -13.5
    biased = stats.b_value(m, "aki_utsu_mc_min", "ln")["b"]
    assert stats.b_value(m, "aki_utsu", "ln")["b"] == pytest.approx(1.0, rel=0.1)
    assert biased < 0.9  # Mc = min(M), as the Yade reference's analysis, underestimates b


def test_b_positive_uses_the_time_order():
    m = gr_catalogue(1.0, 8000, -15.0, seed=4)
    rng = np.random.default_rng(5)
    t = rng.random(len(m))
    assert stats.b_value(m, "b_positive", "ln", times=t)["b"] == pytest.approx(1.0, rel=0.06)
    # the order is the catalogue's time order: sorting the magnitudes by size breaks the estimator
    assert stats.b_value(np.sort(m), "b_positive", "ln")["b"] > 1.5


def test_least_squares_and_units():
    m = gr_catalogue(0.8, 6000, -15.0, seed=6)
    assert stats.b_value(m, "lsq", "ln")["b"] == pytest.approx(0.8, rel=0.15)
    # log10 magnitudes are the ln ones / ln(10) (plus a shift): b is ln(10) times larger
    b_ln = stats.b_value(m, "aki_utsu", "ln")["b"]
    b_10 = stats.b_value(m, "aki_utsu", "log10")["b"]
    assert b_10 / b_ln == pytest.approx(math.log(10.0), rel=0.1)
    assert stats.log10_magnitudes(np.array([-3.2]))[0] == pytest.approx(-3.2)


def test_too_few_events_and_bad_arguments():
    assert math.isnan(stats.b_value(np.array([-12.0]), "aki_utsu")["b"])
    with pytest.raises(ValueError, match="method"):
        stats.b_value(np.array([-12.0, -11.0]), "maximum_likelihood")
    with pytest.raises(ValueError, match="units"):
        stats.b_value(np.array([-12.0, -11.0]), units="log2")


# ---------------------------------------------------------------- against SeismoStats
def _seismostats_b_value(m, method, times):
    """The b-value as eild-lmp computed it through SeismoStats 1.0 (before 2026-12-22): the oracle."""
    import warnings

    ss_utils = pytest.importorskip("seismostats.utils")
    ss = pytest.importorskip("seismostats.analysis")
    m = np.asarray(m, float)
    if times is not None:
        m = m[np.argsort(times, kind="stable")]
    shift = math.floor(float(m.min()))
    m = np.asarray(ss_utils.bin_to_precision(m - shift, 0.1), float)
    if method == "aki_utsu":
        mc, _ = ss.estimate_mc_maxc(np.asarray(ss_utils.bin_to_precision(m, 0.1), float), fmd_bin=0.1,
                                    correction_factor=0.2)
    else:
        mc = float(m.min())
    mc_out = float(ss_utils.bin_to_precision(np.array([mc + shift]), 0.1)[0])
    if np.sum(m >= mc - 0.05) < 2:
        return math.nan, mc_out
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if method == "b_positive":
            # times=None: the magnitudes are in time order already, ties in the catalogue's order
            b = ss.BPositiveBValueEstimator().calculate(m, mc=mc, delta_m=0.1, dmc=0.1)
        else:
            b = ss.ClassicBValueEstimator().calculate(m, mc=mc, delta_m=0.1)
    return (float(b) if np.isfinite(b) else math.nan), mc_out


@pytest.mark.parametrize("seed", range(40))
def test_estimators_equal_seismostats_bit_for_bit(seed):
    rng = np.random.default_rng(100 + seed)
    n = int(rng.choice([3, 7, 20, 60, 166, 400, 2000]))
    m = gr_catalogue(float(rng.uniform(0.2, 1.5)), n, float(rng.uniform(-16.0, 2.0)), seed=seed)
    if seed % 3 == 0:
        m = np.round(m, 1) + 0.05  # values on the bins' halves, where the rounding rule shows
    times = rng.integers(0, max(2, n // 3), n).astype(float)  # many events share a step
    for method in ("aki_utsu", "aki_utsu_mc_min", "b_positive"):
        ours = stats.b_value(m, method, "ln", times=times)
        b, mc = _seismostats_b_value(m, method, times)
        assert ours["mc"] == mc, method
        assert (math.isnan(ours["b"]) and math.isnan(b)) or ours["b"] == b, method
    ss_utils = pytest.importorskip("seismostats.utils")
    assert np.array_equal(stats.bin_magnitudes(m, 0.1), np.asarray(ss_utils.bin_to_precision(m, 0.1), float))
    assert np.array_equal(stats.bin_magnitudes(m, 0.05), np.asarray(ss_utils.bin_to_precision(m, 0.05), float))
