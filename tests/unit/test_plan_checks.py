"""A time step LAMMPS could not count to is refused before anything is written (issue 26)."""

import pytest

from eild_lmp.errors import InputError
from eild_lmp.plan import MAX_RUN_STEPS, make_plan
from eild_lmp.model.specimen import build_specimen
from eild_lmp.scene import scene_from_dict

from ..conftest import SMALL_SCENE


@pytest.fixture(scope="module")
def small(scene_dict_module):
    scene = scene_from_dict(scene_dict_module, base=SMALL_SCENE.parent)
    return scene_dict_module, build_specimen(scene)


@pytest.fixture(scope="module")
def scene_dict_module():
    import tomllib

    return tomllib.loads(SMALL_SCENE.read_text())


def _plan(data, specimen, **solver):
    d = {**data, "solver": {**data.get("solver", {}), **solver}}
    return make_plan(scene_from_dict(d, base=SMALL_SCENE.parent), specimen)


def test_dt_s_above_the_critical_step_is_allowed(small):
    """Above the critical step a run is warned about and guarded at every step, not refused
    (docs/robustness.md measures completed runs at 1.5 dt_crit)."""
    data, specimen = small
    assert _plan(data, specimen, dt_s=1.5 * specimen.dt_critical).dt == 1.5 * specimen.dt_critical


def test_a_step_too_small_to_count_is_refused(small):
    data, specimen = small
    with pytest.raises(InputError, match=r"dt_s = 1e-30 s needs .* steps .*more than LAMMPS can count"):
        _plan(data, specimen, dt_s=1e-30)
    # max_steps bounds the run, but the stop rule's smoothing window still needs counting
    with pytest.raises(InputError, match="the stop rule window"):
        _plan(data, specimen, dt_s=1e-30, max_steps=1000)
    plan = _plan(data, specimen, dt_s=specimen.dt_critical * 1e-3)
    assert plan.max_steps <= MAX_RUN_STEPS
