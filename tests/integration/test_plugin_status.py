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


def _fake_compiler(monkeypatch):
    """compile_command stand-in that copies the installed library: the loader's logic, without a compile."""
    src = jcfpm_plugin._library(_plugin_sources.PACKAGE_DIR)
    monkeypatch.setattr(jcfpm_plugin, "compile_command", lambda cxx, out: ["cp", str(src), str(out)])


@pytest.mark.skipif(not jcfpm_plugin.available(), reason="jcfpm plugin not built")
def test_a_rebuild_goes_to_the_user_cache_and_is_preferred(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    package_files = sorted(p.name for p in _plugin_sources.PACKAGE_DIR.iterdir())
    assert jcfpm_plugin.status()["where"] == "package"
    _fake_compiler(monkeypatch)
    out = jcfpm_plugin.build(compiler="true")
    assert out.is_relative_to(tmp_path / "cache" / "eild-lmp")
    assert sorted(p.name for p in _plugin_sources.PACKAGE_DIR.iterdir()) == package_files  # nothing written there
    st = jcfpm_plugin.status()
    assert (st["where"], st["path"]) == ("user cache", out)
    # a cached build of other sources is ignored, the installed one used
    monkeypatch.setattr(jcfpm_plugin, "fingerprint", lambda: "0" * 64)
    assert jcfpm_plugin.status()["path"] is None  # neither matches these "sources"


@pytest.mark.skipif(not jcfpm_plugin.available(), reason="jcfpm plugin not built")
def test_a_cached_build_without_its_record_is_not_used(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    _fake_compiler(monkeypatch)
    out = jcfpm_plugin.build(compiler="true")
    (out.parent / _plugin_sources.RECORD_NAME).unlink()
    assert jcfpm_plugin.status()["where"] == "package"


def test_without_a_usable_plugin_nothing_is_written(monkeypatch, tmp_path, capsys):
    from eild_lmp import cli

    from ..conftest import SMALL_SCENE

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(jcfpm_plugin, "fingerprint", lambda: "sources edited since")
    for cmd in ("deck", "run"):
        assert cli.main([cmd, str(SMALL_SCENE), "--out", str(tmp_path / cmd)]) == 1
        assert "eild-lmp plugin --build" in capsys.readouterr().err
        assert not (tmp_path / cmd).exists()
