"""The analyzer against Yade's own AE events on every shared replay scene."""

from pathlib import Path

import pytest

from eild_lmp.ae.replay import match_events, read_yade_moments, replay

from ..conftest import SHARED

SCENES = sorted(p.parent for p in (SHARED / "replay").glob("*/replay.npz")) if SHARED.is_dir() else []


@pytest.mark.skipif(not SCENES, reason="no shared replay scenes")
@pytest.mark.parametrize("folder", SCENES, ids=[p.name for p in SCENES])
def test_yade_order_reproduces_every_event(folder: Path):
    data, cat, ours = replay(folder, "yade")
    yade = read_yade_moments(data.moments_file)
    m = match_events(ours, yade, data.dt)
    assert m["matched"] == len(yade) and m["extra"] == 0 and m["missed"] == 0
    assert m["exact"] == len(yade)
    assert m["max_abs_dM"] < 1e-9
    assert m["n_breaks_equal"] == len(yade)


@pytest.mark.skipif(not SCENES, reason="no shared replay scenes")
def test_natural_order_differs_only_in_small_events():
    for folder in SCENES:
        data, cat, ours = replay(folder, "natural")
        m = match_events(ours, read_yade_moments(data.moments_file), data.dt)
        assert m["matched"] >= 0.6 * m["yade_events"]
        assert m["max_abs_dM"] < 2.0


