"""The AE algorithm on hand-made break and energy histories (natural order)."""

import math

import numpy as np
import pandas as pd
import pytest

from eild_lmp.ae.events import detect_events, magnitude
from eild_lmp.ae.tables import EnergyTable, TableView

VP, DT, LAM, RSUM = 3000.0, 1e-7, 3.0, 3e-3
TW = math.floor(LAM * RSUM / (VP * DT))  # 30 steps


def make_view(breaks, nearby, energy_fn, steps):
    """breaks: [(step, bond, (x, y, z))]; nearby: {break_bond: [(bond, (x, y, z))]};
    energy_fn(step, bond) -> J for every bond named in nearby, at every step in `steps`."""
    b = pd.DataFrame([(s, k, *p, RSUM) for s, k, p in breaks],
                     columns=["step", "bond_id", "x_m", "y_m", "z_m", "radius_sum_m"])
    rows = [(bb, j, *p) for bb, lst in nearby.items() for j, p in lst]
    nb = pd.DataFrame(rows, columns=["break_bond", "bond_id", "x_m", "y_m", "z_m"])
    bonds = sorted({j for lst in nearby.values() for j, _ in lst})
    broken_at = {k: s for s, k, _ in breaks}
    es = [(s, j, energy_fn(s, j)) for s in steps for j in bonds if broken_at.get(j, 1 << 60) > s]
    e = pd.DataFrame(es, columns=["step", "bond_id", "energy_J"])
    return TableView(b, nb, EnergyTable.from_samples(e["step"], e["bond_id"], e["energy_J"]))


def run(view, **kw):
    cat = detect_events(view, kw.pop("lam", LAM), VP, DT, **kw)
    return cat, cat.written()


def test_window_length_is_yade_formula():
    """floor(lambda (R1 + R2) / (vp dt)), as Yade's: the library's, not this file's constant."""
    from eild_lmp.plan import temporal_window

    assert temporal_window(LAM, RSUM, VP, DT) == TW == 30
    assert temporal_window(LAM, RSUM * (1 - 1e-9), VP, DT) == 29    # floored, not rounded
    assert list(temporal_window(2.0, np.array([3e-3, 4.5e-3]), VP, DT)) == [20, 30]


def test_single_break():
    # neighbours 1 and 2 carry 1 uJ each; after the break bond 1 rises by 0.2 uJ and stays
    e = lambda s, j: 1e-6 + (0.2e-6 if (j == 1 and s >= 12) else 0.0)
    view = make_view([(10, 0, (0, 0, 0))], {0: [(1, (1e-3, 0, 0)), (2, (0, 1e-3, 0))]}, e, range(10, 80))
    cat, ev = run(view)
    assert cat.started == 1 and len(ev) == 1
    x = ev[0]
    assert x.begin_step == 10 and x.end_step == 10 + TW - 2  # TW-1 evaluations: steps 10 .. 10+TW-2
    assert x.de_max == pytest.approx(0.2e-6, rel=1e-9)
    assert x.magnitude == pytest.approx((2 / 3) * math.log(0.2e-6) - 3.2)
    assert len(x.breaks) == 1 and np.allclose(x.centroid, 0)


def test_rise_and_fall_keeps_the_maximum():
    def e(s, j):
        if j != 1:
            return 1e-6
        return 1e-6 + (0.3e-6 if 14 <= s < 18 else (-0.5e-6 if s >= 18 else 0.0))
    view = make_view([(10, 0, (0, 0, 0))], {0: [(1, (1e-3, 0, 0)), (2, (0, 1e-3, 0))]}, e, range(10, 80))
    _, ev = run(view)
    assert ev[0].de_max == pytest.approx(0.3e-6, rel=1e-9)


def test_no_energy_rise_is_not_written():
    e = lambda s, j: 1e-6 - 1e-9 * (s - 10)
    view = make_view([(10, 0, (0, 0, 0))], {0: [(1, (1e-3, 0, 0))]}, e, range(10, 80))
    cat, ev = run(view)
    assert cat.started == 1 and ev == [] and cat.events[0].closed and cat.events[0].de_max == 0


def test_two_breaks_cluster_and_restart_the_window():
    e = lambda s, j: 1e-6 + (1e-7 if (j == 3 and s >= 25) else 0.0)
    view = make_view(
        [(10, 0, (0, 0, 0)), (20, 5, (2e-3, 0, 0))],
        {0: [(1, (1e-3, 0, 0)), (5, (2e-3, 0, 0))], 5: [(0, (0, 0, 0)), (1, (1e-3, 0, 0)), (3, (3e-3, 0, 0))]},
        e, range(10, 120),
    )
    cat, ev = run(view)
    assert cat.started == 1 and len(ev) == 1
    x = ev[0]
    assert x.breaks == [0, 5] and x.end_step == 20 + TW - 2
    assert np.allclose(x.centroid, [1e-3, 0, 0])
    # neighbours: 1, 5 (intact when 0 broke), then 3 added by the second break; bond 3's
    # reference is its energy at the join, so only its later rise counts
    assert x.nearby == [1, 5, 3]
    assert x.de_max == pytest.approx(1e-7, rel=1e-6)


def test_third_break_extends_the_window_again():
    pts = [(0, 0, 0), (2e-3, 0, 0), (4e-3, 0, 0)]
    near = {b: [(j, p) for j, p in zip((0, 5, 9, 1), pts + [(1e-3, 0, 0)]) if j != b] for b in (0, 5, 9)}
    e = lambda s, j: 1e-6 + 1e-9 * s
    view = make_view([(10, 0, pts[0]), (30, 5, pts[1]), (50, 9, pts[2])], near, e, range(10, 150))
    _, ev = run(view)
    assert len(ev) == 1 and ev[0].breaks == [0, 5, 9] and ev[0].end_step == 50 + TW - 2


def test_a_break_after_the_window_starts_a_new_event():
    pts = [(0, 0, 0), (2e-3, 0, 0)]
    near = {0: [(5, pts[1]), (1, (1e-3, 0, 0))], 5: [(0, pts[0]), (1, (1e-3, 0, 0))]}
    e = lambda s, j: 1e-6 + 1e-9 * s
    closes = 10 + TW - 2
    view = make_view([(10, 0, pts[0]), (closes + 1, 5, pts[1])], near, e, range(10, 150))
    cat, ev = run(view)
    assert cat.started == 2 and [x.breaks for x in ev] == [[0], [5]]
    view = make_view([(10, 0, pts[0]), (closes, 5, pts[1])], near, e, range(10, 150))
    cat, ev = run(view)
    assert cat.started == 1  # still open at its last evaluation step: it joins


def test_spatial_window_is_strict():
    r = LAM * RSUM
    e = lambda s, j: 1e-6 + 1e-9 * s
    near = {0: [(1, (r, 0, 0)), (2, (r * (1 - 1e-9), 0, 0))]}
    _, ev = run(make_view([(10, 0, (0, 0, 0))], near, e, range(10, 80)))
    assert ev[0].nearby == [2]  # at exactly lambda (R1+R2) a bond is outside


def test_smaller_lambda_shrinks_window_and_neighbourhood():
    e = lambda s, j: 1e-6 + 1e-9 * s
    near = {0: [(1, (2e-3, 0, 0)), (2, (5e-3, 0, 0))]}
    _, ev = run(make_view([(10, 0, (0, 0, 0))], near, e, range(10, 80)), lam=1.0)
    assert ev[0].nearby == [1] and ev[0].end_step == 10 + math.floor(RSUM / (VP * DT)) - 2


def test_no_cluster_keeps_breaks_apart():
    pts = [(0, 0, 0), (2e-3, 0, 0)]
    near = {0: [(5, pts[1]), (1, (1e-3, 0, 0))], 5: [(0, pts[0]), (1, (1e-3, 0, 0))]}
    e = lambda s, j: 1e-6 + 1e-9 * s
    cat, ev = run(make_view([(10, 0, pts[0]), (20, 5, pts[1])], near, e, range(10, 150)), cluster=False)
    assert cat.started == 2 and len(ev) == 2


def test_log10_option():
    assert magnitude(1e-7, "log10") == pytest.approx((2 / 3) * -7 - 3.2)
    # FINDINGS.md: "dE = 1.007e-7 J gives -13.9406" (dE printed rounded)
    assert magnitude(1.007e-7, "ln") == pytest.approx(-13.9406, abs=2e-4)
