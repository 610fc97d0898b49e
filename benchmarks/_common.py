"""Helpers shared by the benchmark scripts (they print tables; nothing here is a test)."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import tomli_w

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def scene_variant(scene_file: Path, updates: dict, directory: Path, name: str) -> Path:
    """A copy of a scene with some keys replaced (paths made absolute)."""
    import tomllib

    from eild_lmp.scene import load_scene, merge_updates

    data = merge_updates(load_scene(scene_file).to_toml_dict(), {**updates, "name": name})
    out = directory / f"{name}.toml"
    out.write_text(tomli_w.dumps(data))
    tomllib.loads(out.read_text())
    return out


#: the paper's beam, and its sphere count, which benchmarks scale to a target count
PAPER = ROOT / "inputs" / "three_point_bending_paper.toml"
PAPER_SPHERES = 30577


def scaled_paper(n: int, steps: int, directory: Path, extra: dict | None = None) -> Path:
    """The paper's beam scaled in all three dimensions to about ``n`` spheres (sphere sizes unchanged), run for
    ``steps`` loading steps without post-peak steps; ``extra`` scene updates on top."""
    from eild_lmp.scene import load_scene, merge_updates

    base = load_scene(PAPER).specimen
    f = (n / PAPER_SPHERES) ** (1 / 3)
    upd = {"specimen": {"length_mm": base.length_mm * f, "height_mm": base.height_mm * f,
                        "depth_mm": base.depth_mm * f},
           "solver": {"max_steps": steps}, "loading": {"stop": {"post_steps": 0}}}
    return scene_variant(PAPER, merge_updates(upd, extra or {}), directory, f"n{n}")


def parse_settings(items: list[str]) -> dict:
    """``--set section.key=value`` options as scene updates (values read as TOML when they look like it)."""
    import tomllib

    updates: dict = {}
    for text in items:
        key, _, value = text.partition("=")
        section, _, name = key.rpartition(".")
        if not section or not name:
            raise SystemExit(f"--set wants section.key=value, got {text!r}")
        node = updates
        for part in section.split("."):
            node = node.setdefault(part, {})
        node[name] = tomllib.loads(f"v = {value}")["v"] if value[:1] in '"[0123456789-tf' else value
    return updates


def run(scene: Path, ranks: int = 1, out: Path | None = None) -> dict:
    """Run a scene through the CLI and return its summary.json."""
    out = out or Path(tempfile.mkdtemp(prefix="eild_bench_")) / "run"
    cmd = [str(BIN / "eild-lmp"), "run", str(scene), "--out", str(out), "--no-progress", "--force"]
    if ranks > 1:
        cmd = [str(BIN / "mpirun"), "-np", str(ranks)] + cmd
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{cmd} failed:\n{proc.stdout}\n{proc.stderr}")
    s = json.loads((out / "summary.json").read_text())
    s["_run_dir"] = str(out)
    return s


def table(rows: list[dict], cols: list[tuple[str, str, str]]) -> str:
    """Plain-text table: cols = (key, header, format)."""
    head = " | ".join(h for _, h, _ in cols)
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(" | ".join((f.format(r[k]) if r.get(k) is not None else "n/a") for k, _, f in cols))
    return "\n".join(lines)
