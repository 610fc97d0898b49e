"""The plugin's AE fix (fix JCFPM/AE) against the Python side: the online detector's energy sums
and the recorder's energies, each on one small run with both attached."""

import pandas as pd
import pytest

from eild_lmp.lammps import plugin as jcfpm_plugin
from eild_lmp.errors import RunFailedError

from ..conftest import SMALL_SCENE

pytestmark = pytest.mark.skipif(not jcfpm_plugin.available(), reason="jcfpm plugin not built")


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    """One run with the Python detector and the plugin-backed one attached side by side."""
    from eild_lmp.ae.live.online import OnlineAE
    from eild_lmp.ae.live.online_plugin import PluginOnlineAE
    from eild_lmp.lammps.engine import Engine
    from eild_lmp.plan import make_plan
    from eild_lmp.lammps.reporters import StopRule
    from eild_lmp.run.runner import write_deck_dir
    from eild_lmp.scene import load_scene
    from eild_lmp.model.specimen import build_specimen

    d = tmp_path_factory.mktemp("aeplugin")
    scene = load_scene(SMALL_SCENE)
    rd = write_deck_dir(scene, d / "run")
    specimen = build_specimen(scene)
    plan = make_plan(scene, specimen)
    assert plan.bond_law == "jcfpm"
    eng = Engine(specimen, plan, rd.deck / "setup.lmp", rd.path, variables={"brk_every": 1})
    args = (specimen, scene.ae.lambda_analysis, scene.ae.cluster, plan.vp, plan.dt)
    python, plugin = OnlineAE(*args), PluginOnlineAE(*args)
    eng.attach(python, plugin, StopRule(plan))
    eng.run()
    yield eng, python, plugin
    eng.close()


def test_plugin_sums_give_the_python_detectors_events_bit_for_bit(both):
    from eild_lmp.ae.replay import events_frame

    eng, python, plugin = both
    a = events_frame(python.det.catalogue(), python.dt)
    b = events_frame(plugin.det.catalogue(), plugin.dt)
    assert len(a) > 5 and (a["n_breaks"] > 1).any()  # clustered events, joins included
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert plugin.det.n_started == python.det.n_started
    # the fix evaluated exactly the steps at which the Python detector probed (its watch list
    # differs: it holds a break's nearest candidates too, the fix the broken neighbours)
    evaluated, watched, seconds = plugin.fix.counts()
    assert evaluated == python.probed_steps and watched > 0 and seconds > 0


def test_the_fix_refuses_unknown_events_and_bonds(both):
    eng, _, plugin = both
    n_bonds = len(eng.specimen.bonds)
    with pytest.raises(RunFailedError, match="unknown event number"):
        plugin.fix.join(10**6, [0])
    with pytest.raises(RunFailedError, match="bond id out of range"):
        plugin.fix.open(10**6, 5, [n_bonds])
    with pytest.raises(RunFailedError, match="no fix JCFPM/AE 'nope'"):
        from eild_lmp.ae.live.online_plugin import AEFix

        AEFix(eng, "nope").join(1, [0])


@pytest.fixture(scope="module")
def recorders(tmp_path_factory):
    """One run with the Python recorder and the plugin-sampled one attached side by side."""
    from eild_lmp.ae.live.recorder import AERecorder
    from eild_lmp.ae.live.recorder_plugin import PluginAERecorder
    from eild_lmp.lammps.engine import Engine
    from eild_lmp.lammps.reporters import StopRule
    from eild_lmp.model.specimen import build_specimen
    from eild_lmp.plan import make_plan
    from eild_lmp.run.runner import write_deck_dir
    from eild_lmp.scene import load_scene

    class Twin(PluginAERecorder):
        name = "PluginAERecorder"  # checkpoints key by name: the two must differ here

    d = tmp_path_factory.mktemp("aerecorders")
    scene = load_scene(SMALL_SCENE)
    rd = write_deck_dir(scene, d / "run")
    specimen = build_specimen(scene)
    plan = make_plan(scene, specimen)
    assert plan.ae_mode == "record"  # the small scene's "auto"
    eng = Engine(specimen, plan, rd.deck / "setup.lmp", rd.path, variables={"brk_every": 1})
    args = (specimen, plan.ae_lambda_max, plan.ae_window_steps)
    python, plugin = AERecorder(*args, d / "python"), Twin(*args, d / "plugin")
    eng.attach(python, plugin, StopRule(plan))
    eng.run()
    for r in (python, plugin):
        r.write(r.directory, r.gathered_nearby(eng), plan.vp, plan.dt)
    yield d
    eng.close()


def _files(d):
    return {f.name: f.read_bytes() for f in sorted(d.iterdir())}


def test_plugin_recording_is_the_python_recording_bit_for_bit(recorders, small_run):
    python, plugin = _files(recorders / "python"), _files(recorders / "plugin")
    chunks = [n for n in python if n.startswith("energy_")]
    assert len(chunks) >= 2 and "nearby.npz" in python and "recording.json" in python
    assert plugin == python
    # the run command's recorder is called only at breaks, group closes and chunk boundaries
    # (the fix's trigger), not at every step as here: the same chunks
    run = _files(small_run / "ae")
    assert {n: run[n] for n in chunks} == {n: python[n] for n in chunks}
    assert set(run) >= set(chunks) | {"nearby.npz", "recording.json"}


def test_the_recording_fix_refuses_unsorted_and_unknown_bonds(both):
    from eild_lmp.ae.live.recorder_plugin import RecordingFix

    eng, _, _ = both
    fix = RecordingFix(eng)
    with pytest.raises(RunFailedError, match="bond id out of range"):
        fix.record_set([3, 2], -1)
    with pytest.raises(RunFailedError, match="bond id out of range"):
        fix.record_set([len(eng.specimen.bonds)], -1)
