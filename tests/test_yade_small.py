"""The shared Yade small beam (same packing, alpha_w, dt, damping and loader shape) in eild-lmp.

Yade 2023.02a's results are read from ../shared/reference/yade/small/runs/*/summary.json and
compared; nothing of them is copied into the package.
"""

import json

import pytest

from eild_lmp import jcfpm_plugin

from .conftest import INPUTS, SHARED, requires_shared, run_cli

pytestmark = [requires_shared(),
              pytest.mark.skipif(not jcfpm_plugin.available(), reason="polygon loaders need the plugin")]

SHAPES = ["inf", "2", "4"]


def yade(shape):
    return json.loads((SHARED / "small" / "runs" / f"shape{shape}" / "summary.json").read_text())


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    base = tmp_path_factory.mktemp("yade_small")
    for shape in SHAPES:
        for law, suffix in (("jcfpm", ""), ("bpm_rotational", "_bpm")):
            d = base / f"{shape}{suffix}"
            run_cli("run", INPUTS / "yade_small" / f"yade_small_shape{shape}{suffix}.toml", "--out", d, "--no-progress")
            out[shape, law] = json.loads((d / "summary.json").read_text())
    return out


def rel(a, b):
    return abs(a - b) / abs(b)


def test_bpm_rotational_matches_yade_for_alpha_1(runs):
    s, y = runs["inf", "bpm_rotational"], yade("inf")
    assert rel(s["peak_load_N"], y["peak_load_N"]) < 0.10
    assert rel(s["deflection_at_peak_mm"], y["defl_at_peak_mm"]) < 0.15


def test_jcfpm_matches_yade_closely(runs):
    for shape in SHAPES:
        s, y = runs[shape, "jcfpm"], yade(shape)
        assert rel(s["peak_load_N"], y["peak_load_N"]) < 0.05, shape
        assert rel(s["deflection_at_peak_mm"], y["defl_at_peak_mm"]) < 0.10, shape
        n_ours = s["broken_tensile"] + s["broken_shear"]
        n_yade = y["n_tens_end"] + y["n_shear_end"]
        assert rel(n_ours, n_yade) < 0.15, shape


def test_jcfpm_is_closer_to_yade_than_bpm(runs):
    err = {law: sum(rel(runs[s, law]["peak_load_N"], yade(s)["peak_load_N"]) for s in SHAPES)
           for law in ("jcfpm", "bpm_rotational")}
    assert err["jcfpm"] < err["bpm_rotational"]
