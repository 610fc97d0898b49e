"""fix eild/damping in a run: inert at zero damping, active (and different from LAMMPS's) at 0.2."""

import pytest
import tomli_w

from eild_lmp.lammps import plugin as jcfpm_plugin

from ..conftest import run_cli

pytestmark = pytest.mark.skipif(not jcfpm_plugin.available(), reason="jcfpm plugin not built")


def _run(tmp_path, scene_dict, name, **solver):
    d = {**scene_dict, "name": name, "solver": {**scene_dict.get("solver", {}), **solver}}
    path = tmp_path / f"{name}.toml"
    path.write_text(tomli_w.dumps(d))
    run_cli("run", path, "--out", tmp_path / name, "--no-progress")
    return tmp_path / name


@pytest.mark.slow
def test_predicted_damping_is_inert_at_zero_and_acts_at_point_two(tmp_path, scene_dict, small_run):
    # at gamma 0 both fixes multiply every force by 1: the runs must be the same bit for bit
    a = _run(tmp_path, scene_dict, "half0", damping=0.0, damping_velocity="half_step")
    b = _run(tmp_path, scene_dict, "pred0", damping=0.0, damping_velocity="predicted")
    assert (a / "load.csv").read_bytes() == (b / "load.csv").read_bytes()
    # at the scene's 0.2 the sign is taken half a step later than LAMMPS's: another trajectory
    c = _run(tmp_path, scene_dict, "pred", damping_velocity="predicted")
    assert (c / "load.csv").read_bytes() != (small_run / "load.csv").read_bytes()
