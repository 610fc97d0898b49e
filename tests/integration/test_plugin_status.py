"""The compiled plugin is refused when its sources changed after the build."""

import shutil

import pytest

from eild_lmp import _plugin_sources
from eild_lmp.lammps import plugin as jcfpm_plugin
from eild_lmp.errors import PluginUnavailableError

from ..conftest import run_cli


def test_fingerprint_follows_the_sources(tmp_path):
    src = tmp_path / "plugin"
    shutil.copytree(_plugin_sources.PLUGIN_DIR, src)
    before = _plugin_sources.fingerprint(src)
    assert before == _plugin_sources.fingerprint()
    cpp = sorted(src.glob("*.cpp"))[0]
    cpp.write_text(cpp.read_text() + "\n// edited\n")
    assert _plugin_sources.fingerprint(src) != before


@pytest.mark.skipif(not jcfpm_plugin.available(), reason="jcfpm plugin not built")
def test_a_stale_plugin_is_refused_with_the_way_out(monkeypatch):
    assert jcfpm_plugin.plugin_path().is_file()  # the installed one is current
    monkeypatch.setattr(jcfpm_plugin, "fingerprint", lambda: "sources edited since")
    with pytest.raises(PluginUnavailableError, match="older than its sources.*eild-lmp plugin --build"):
        jcfpm_plugin.plugin_path()


def test_plugin_command_reports_status():
    proc = run_cli("plugin", check=False)
    assert proc.returncode == (0 if jcfpm_plugin.available() else 1)
    assert "jcfpm plugin" in proc.stdout
