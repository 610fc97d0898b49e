"""Reporters on a stand-in engine (no LAMMPS): the stop rule, the break log, the hook dispatch rule."""

import copy
from types import SimpleNamespace

import numpy as np
import pytest

from eild_lmp.lammps.reporter import Breaks, BreakState, Reporter, overrides
from eild_lmp.lammps.reporters import BreakLog, StopRule


class _Engine:
    def __init__(self):
        self.load, self.broken, self.defl, self.stopped = 0.0, 0.0, 0.0, None

    def variable(self, name):
        return {"load": self.load, "broken": self.broken, "defl": self.defl}[name]

    def request_stop(self, reason):
        self.stopped = reason


PLAN = SimpleNamespace(record_every=10, smooth_records=3, stop_fraction=0.5, persist_records=2, min_breaks=5,
                       loading=SimpleNamespace(stop_travel_factor=None), stop_armed_step=30)


def _loads():
    # up to 100 N at record 20, then down to 10 N; one break per record after the peak
    up = np.linspace(5, 100, 20)
    down = np.linspace(95, 10, 20)
    return np.concatenate([up, down]), np.concatenate([np.zeros(20), np.arange(1, 21)])


def _drive(rule, eng, loads, broken, start=0):
    for k in range(start, len(loads)):
        eng.load, eng.broken, eng.defl = float(loads[k]), float(broken[k]), float(k + 1)
        rule.on_step(eng, (k + 1) * PLAN.record_every)
        if eng.stopped:
            return k
    return None


def test_the_stop_rule_stops_after_the_smoothed_load_stays_under_the_fraction():
    loads, broken = _loads()
    eng = _Engine()
    rule = StopRule(PLAN)
    k = _drive(rule, eng, loads, broken)
    assert eng.stopped == "stop_rule"
    smooth = np.convolve(loads, np.ones(3) / 3, "valid")  # the window average, once full
    peak = smooth.max()
    below = [j for j in range(2, len(loads)) if smooth[j - 2] < 0.5 * peak and broken[j] >= 5]
    # two consecutive records below the half of the peak, with five breaks since it
    assert k == below[1] and below[1] == below[0] + 1
    assert rule.peak == pytest.approx(peak)


def test_the_stop_rule_needs_breaks_since_the_peak():
    loads, _ = _loads()
    eng = _Engine()
    assert _drive(StopRule(PLAN), eng, loads, np.zeros(len(loads))) is None


def test_a_residual_load_stops_on_the_travel_beyond_the_peak():
    # confined compression: after the peak the load settles at 80 % of it and never falls to half
    up, rest = np.linspace(5, 100, 20), np.full(40, 80.0)
    loads, broken = np.concatenate([up, rest]), np.concatenate([np.zeros(20), np.arange(1, 41)])
    assert _drive(StopRule(PLAN), _Engine(), loads, broken) is None
    plan = SimpleNamespace(**{**vars(PLAN), "loading": SimpleNamespace(stop_travel_factor=1.5)})
    rule, eng = StopRule(plan), _Engine()
    k = _drive(rule, eng, loads, broken)
    # the smoothed peak is the last rising record (displacement 20: the window then takes in the 80 N);
    # below beyond displacement 30, and the second record below (displacement 32) stops the run
    assert rule.defl_at_peak == 20.0
    assert eng.stopped == "stop_rule" and k + 1 == 32
    state = copy.deepcopy(rule.checkpoint(eng))
    assert state["defl_at_peak"] == 20.0 and "defl_at_peak" not in StopRule(PLAN).checkpoint(eng)


def test_the_stop_rule_ignores_a_stage_before_the_loading():
    # a triaxial confinement: 20 records of a deviatoric load near zero that rises to 2 N and falls back,
    # with breaks; then the loading as above
    pre = np.concatenate([np.linspace(0, 2, 10), np.linspace(2, 0, 10)])
    up, down = np.linspace(5, 100, 20), np.linspace(95, 10, 20)
    loads = np.concatenate([pre, up, down])
    broken = np.concatenate([np.arange(20), 20 + np.zeros(20), 20 + np.arange(1, 21)]).astype(float)
    # armed from step 0's window on, the noise is a peak and its breaks stop the run in the stage
    assert _drive(StopRule(PLAN), _Engine(), loads, broken) < 20
    plan = SimpleNamespace(**{**vars(PLAN), "stop_armed_step": 200 + 30})
    rule, eng = StopRule(plan), _Engine()
    k = _drive(rule, eng, loads, broken)
    assert eng.stopped == "stop_rule" and k > 40 and rule.peak > 90


def test_a_restored_stop_rule_stops_where_the_unbroken_one_does():
    loads, broken = _loads()
    a, ea = StopRule(PLAN), _Engine()
    whole = _drive(a, ea, loads, broken)
    b, eb = StopRule(PLAN), _Engine()
    _drive(b, eb, loads[:25], broken[:25])
    state = copy.deepcopy(b.checkpoint(eb))
    c, ec = StopRule(PLAN), _Engine()
    c.restore(ec, state)
    assert _drive(c, ec, loads, broken, start=25) == whole


def test_the_engine_calls_only_the_hooks_a_reporter_has():
    class OnlyBreaks(Reporter):
        def on_breaks(self, eng, step, breaks):
            pass

    r = OnlyBreaks()
    assert overrides(r, "on_breaks") and not overrides(r, "on_step") and not overrides(r, "watch")
    assert overrides(StopRule(PLAN), "on_step") and overrides(StopRule(PLAN), "checkpoint")
    assert r.name == "OnlyBreaks" and r.checkpoint(None) is None and len(r.watch(None, 0)) == 0
    with pytest.raises(ValueError, match="unknown hook"):
        overrides(r, "on_tuesday")


def test_the_break_log_keeps_the_laws_states_by_bond():
    log = BreakLog()
    log.on_breaks(None, 30, Breaks(30, np.array([4, 9]), np.zeros((2, 3)), mode=np.array([1, 2]),
                                   fn=np.array([5.0, -1.0]), fs=np.array([0.5, 8.0])))
    log.on_breaks(None, 40, Breaks(40, np.array([2]), np.ones((1, 3)), mode=np.array([1]),
                                   fn=np.array([6.0]), fs=np.array([0.0])))
    steps, bonds, points = log.arrays()
    assert steps.tolist() == [30, 30, 40] and bonds.tolist() == [4, 9, 2] and points.shape == (3, 3)
    st = log.law_states()
    assert st[9] == BreakState(-1.0, 8.0, 30, 2) and st[2].mode == 1
    assert BreakLog().law_states() is None
