"""The shared Yade small beam (same packing, alpha_w, dt, damping and loader shape) in eild-lmp.

Yade 2023.02a's results are read from ../shared/reference/yade/small/runs/*/summary.json and
compared; nothing of them is copied into the package.

Near its peak a three-point bending test is chaotic: a change of 1e-9 in the piston speed can
move the raw peak of this three-sphere-thick beam from one of two near-equal load maxima to the
other (benchmarks/yade_parity.py). jcfpm is therefore compared with Yade through the mean of
a small ensemble of such runs, the quantity a chaotic system defines; Yade's own run is one
member of its ensemble, whose spread is a few tenths of a per cent in peak load (FINDINGS.md).
"""

import json

import numpy as np
import pytest

from eild_lmp.lammps import plugin as jcfpm_plugin

from ..conftest import INPUTS, SHARED, requires_shared, run_cli

pytestmark = [requires_shared(), pytest.mark.mpi, pytest.mark.slow,
              pytest.mark.skipif(not jcfpm_plugin.available(), reason="polygon loaders need the plugin")]

SHAPES = ["inf", "2", "4"]
MEMBERS = 3  # piston speed 0.03 (1 + k 1e-9) m/s, k = 0, 1, 2


def yade(shape):
    return json.loads((SHARED / "small" / "runs" / f"shape{shape}" / "summary.json").read_text())


def _scene(shape, suffix, k, tmp):
    f = INPUTS / "yade_small" / f"yade_small_shape{shape}{suffix}.toml"
    if k == 0:
        return f
    import tomllib

    import tomli_w

    data = tomllib.loads(f.read_text())
    data["loading"]["piston_velocity_m_s"] = 0.03 * (1 + k * 1e-9)
    for sec, key in (("specimen", "packing_file"), ("heterogeneity", "alpha_file")):
        data[sec][key] = str((f.parent / data[sec][key]).resolve())
    data["name"] = f"{data['name']}_m{k}"
    out = tmp / f"{data['name']}.toml"
    out.write_text(tomli_w.dumps(data))
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The 12 runs in one `mpirun -np 2 eild-lmp batch` (two one-rank cases at a time)."""
    base = tmp_path_factory.mktemp("yade_small")
    files = {(shape, law): [_scene(shape, suffix, k, base) for k in range(members)]
             for shape in SHAPES for law, suffix, members in (("jcfpm", "", MEMBERS), ("bpm_rotational", "_bpm", 1))}
    run_cli("batch", *[f for fs in files.values() for f in fs], "--out", base / "runs", ranks=2, timeout=1800)
    return {key: [json.loads((base / "runs" / f.stem / "summary.json").read_text()) for f in fs]
            for key, fs in files.items()}


def rel(a, b):
    return abs(a - b) / abs(b)


def mean(runs_, key):
    return float(np.mean([s[key] for s in runs_]))


def test_bpm_rotational_matches_yade_for_alpha_1(runs):
    s, y = runs["inf", "bpm_rotational"][0], yade("inf")
    assert rel(s["peak_load_N"], y["peak_load_N"]) < 0.10
    assert rel(s["deflection_at_peak_mm"], y["defl_at_peak_mm"]) < 0.15


def test_jcfpm_matches_yade_closely(runs):
    for shape in SHAPES:
        r, y = runs[shape, "jcfpm"], yade(shape)
        assert rel(mean(r, "peak_load_N"), y["peak_load_N"]) < 0.05, shape
        # the load averaged over one flexural period peaks once; its peak and where it comes
        assert rel(mean(r, "peak_load_smoothed_N"), y["peak_load_smoothed_N"]) < 0.05, shape
        assert rel(mean(r, "deflection_at_smoothed_peak_mm"), y["defl_at_smoothed_peak_mm"]) < 0.10, shape
        # the raw load can have two near-equal spikes (shape 2: 0.040 and 0.051 mm, 1.5 % apart):
        # Yade's raw peak must be where one of the members has its own
        d = np.array([s["deflection_at_peak_mm"] for s in r])
        assert np.min(np.abs(d - y["defl_at_peak_mm"]) / y["defl_at_peak_mm"]) < 0.10, (shape, d)
        n_ours = np.mean([s["broken_tensile"] + s["broken_shear"] for s in r])
        n_yade = y["n_tens_end"] + y["n_shear_end"]
        assert rel(n_ours, n_yade) < 0.15, shape


def test_jcfpm_is_closer_to_yade_than_bpm(runs):
    err = {law: sum(rel(mean(runs[s, law], "peak_load_N"), yade(s)["peak_load_N"]) for s in SHAPES)
           for law in ("jcfpm", "bpm_rotational")}
    assert err["jcfpm"] < err["bpm_rotational"]
