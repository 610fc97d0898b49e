"""Cost of a step: microseconds per particle-step and per bond-step, and memory.

    python benchmarks/kernel_cost.py [--scenes small,medium,paper] [--laws jcfpm,bpm_rotational]
                                     [--ranks 1,2] [--steps 2000]

Each case runs the scene for a fixed number of loading steps (before the peak,
so every case of a scene does about the same work) through `eild-lmp run`, AE
on, and reads the timings eild-lmp records. Prints one row per case.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from _common import ROOT, run, scene_variant, table

SCENES = {
    "small": ROOT / "inputs" / "three_point_bending_small.toml",
    "medium": ROOT / "inputs" / "three_point_bending_medium.toml",
    "paper": ROOT / "inputs" / "three_point_bending_paper.toml",
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="small,medium,paper")
    ap.add_argument("--laws", default="jcfpm,bpm_rotational")
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="eild_kernel_"))
    rows = []
    cases = [(n, law, r) for n in args.scenes.split(",") for law in args.laws.split(",")
             for r in map(int, args.ranks.split(","))]
    for name, law, ranks in cases:
        sc = scene_variant(SCENES[name], {"solver": {"max_steps": args.steps, "bond_law": law},
                                          "loading": {"stop": {"post_steps": 0}}}, tmp, f"kernel_{name}_{law}")
        s = run(sc, ranks, tmp / f"{name}_{law}_np{ranks}")
        steps = s["steps"]
        rows.append({
            "scene": name, "law": law, "ranks": ranks, "particles": s["n_particles"], "bonds": s["n_bonds"],
            "steps": steps, "wall": s["wall_run_s"], "setup": s["wall_setup_s"],
            "us_pstep": 1e6 * s["wall_run_s"] / (s["n_particles"] * steps),
            "us_bstep": 1e6 * s["wall_run_s"] / (s["n_bonds"] * steps),
            "mb": max(s["memory_peak_mb_per_rank"]),
        })
        print(rows[-1], flush=True)
    print()
    print(table(rows, [("scene", "scene", "{}"), ("law", "bond law", "{}"), ("ranks", "ranks", "{}"), ("particles", "particles", "{}"),
                       ("bonds", "bonds", "{}"), ("steps", "steps", "{}"), ("setup", "setup s", "{:.1f}"),
                       ("wall", "run s", "{:.2f}"), ("us_pstep", "us/particle-step", "{:.3f}"),
                       ("us_bstep", "us/bond-step", "{:.3f}"), ("mb", "peak MB/rank", "{:.0f}")]))


if __name__ == "__main__":
    main()
