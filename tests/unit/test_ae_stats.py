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
