"""One scene run by this checkout and by an earlier commit, side by side in one invocation.

    python benchmarks/versus_commit.py [--rev 98e067e] [--scene-at-rev inputs/three_point_bending_paper.toml]
                                       [--ranks 1] [--repeats 1] [--steps N] [--out DIR]

The earlier commit is checked out into a git worktree under --out and runs with its own
plugin (built into the per-user cache from its sources, with its flags). Both run the scene
file as it was at that commit (so that both accept it), the same way (`eild-lmp run`, AE as
the scene says), alternately, --repeats times each; `--steps N` stops both after N loading
steps (no post-peak steps), otherwise both run to the scene's stop rule. Prints wall time,
loading-loop time and microseconds per particle-step of each, their ratios, and whether
the breaks and load records are byte-identical (the change should not change results).
Run it on a quiet machine: it measures time.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import tomli_w

from _common import ROOT, table


def checkout(rev: str, out: Path) -> Path:
    wt = out / f"worktree_{rev}"
    if not wt.exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(wt), rev], check=True,
                       capture_output=True)
    return wt


def env_for(tree: Path) -> dict:
    return {**os.environ, "PYTHONPATH": str(tree)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rev", default="98e067e")
    ap.add_argument("--scene-at-rev", default="inputs/three_point_bending_paper.toml")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    import tomllib

    out = Path(args.out or tempfile.mkdtemp(prefix="eild_versus_")).resolve()
    out.mkdir(parents=True, exist_ok=True)
    wt = checkout(args.rev, out)
    subprocess.run([sys.executable, "-m", "eild_lmp", "plugin", "--build"], check=True, env=env_for(wt),
                   cwd=wt, capture_output=True)
    scene = tomllib.loads((wt / args.scene_at_rev).read_text())
    for key in ("packing_file", "alpha_file"):    # paths relative to the scene file
        for section in scene.values():
            if isinstance(section, dict) and isinstance(section.get(key), str):
                section[key] = str((wt / args.scene_at_rev).parent / section[key])
    if args.steps:
        scene.setdefault("solver", {})["max_steps"] = args.steps
        scene.setdefault("loading", {}).setdefault("stop", {})["post_steps"] = 0
    scene_file = out / "scene.toml"
    scene_file.write_text(tomli_w.dumps(scene))
    sides = {"this checkout": ROOT, args.rev: wt}
    runs: dict[str, list[dict]] = {k: [] for k in sides}
    for rep in range(args.repeats):
        for label, tree in sides.items():
            rd = out / f"{label.replace(' ', '_')}_{rep}"
            cmd = [sys.executable, "-m", "eild_lmp", "run", str(scene_file), "--out", str(rd), "--no-progress",
                   "--force"]
            if args.ranks > 1:
                cmd = ["mpirun", "-np", str(args.ranks), *cmd]
            subprocess.run(cmd, check=True, env=env_for(tree), cwd=tree, capture_output=True)
            s = json.loads((rd / "summary.json").read_text())
            s["_dir"] = rd
            runs[label].append(s)
            print(f"  {label} repeat {rep + 1}: wall {s['wall_s']:.1f} s, loop {s['wall_loading_s']:.1f} s, "
                  f"{s['us_per_particle_step']:.3f} us per particle-step", flush=True)
    rows = []
    for label in sides:
        best = min(runs[label], key=lambda s: s["wall_s"])
        rows.append({"code": label, "wall": best["wall_s"], "loop": best["wall_loading_s"],
                     "us": best["us_per_particle_step"], "steps": best.get("steps"), "dir": best["_dir"]})
    base = rows[1]
    for r in rows:
        r["x_wall"] = base["wall"] / r["wall"]
        r["x_loop"] = base["loop"] / r["loop"]
    # the run's text records (breaks.raw is merged into breaks.csv when a run ends)
    same = all(filecmp.cmp(rows[0]["dir"] / f, rows[1]["dir"] / f, shallow=False) for f in ("load.raw", "breaks.csv"))
    print()
    print(table(rows, [("code", "code", "{}"), ("wall", "wall s (best)", "{:.1f}"), ("loop", "loading loop s", "{:.1f}"),
                       ("us", "us per particle-step", "{:.3f}"), ("x_wall", f"speed-up vs {args.rev} (wall)", "{:.2f}"),
                       ("x_loop", "(loop)", "{:.2f}")]))
    print(f"\nload.raw and breaks.csv byte-identical: {'yes' if same else 'NO'}; {args.ranks} rank(s); scene "
          f"{args.scene_at_rev} at {args.rev}" + (f", {args.steps} steps" if args.steps else ", to the stop rule"))


if __name__ == "__main__":
    main()
