"""How cost grows with the specimen: deck generation, memory and per-step cost from 5 k to 200 k spheres.

    python benchmarks/scaling.py [--particles 5000,35000,200000] [--ranks 1,2] [--steps 500]

The paper's beam (80 x 240 x 40 mm, about 30 600 spheres) is scaled in all three dimensions
to the requested sphere counts (sphere sizes unchanged). For each: `eild-lmp deck` wall time
and peak memory (packing, bonds, data file), then a run of --steps loading steps on 1 and 2
ranks (AE on): set-up time, microseconds per particle-step, peak memory per rank. Linear
growth shows as a constant us/particle-step; strong scaling as the 1 -> 2 rank speed-up.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

from _common import BIN, run, scaled_paper, table


def timed_child(cmd: list[str]) -> tuple[float, float]:
    """Wall time [s] and peak resident memory [MB] of a command."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    if status != 0:
        raise RuntimeError(f"{cmd} failed: {p.stderr.read().decode()[-2000:]}")
    return wall, usage.ru_maxrss / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", default="5000,35000,200000")
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--steps", type=int, default=500)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="eild_scaling_"))
    rows = []
    for n in map(int, args.particles.split(",")):
        sc = scaled_paper(n, args.steps, tmp)
        deck_wall, deck_mb = timed_child([str(BIN / "eild-lmp"), "deck", str(sc), "--out", str(tmp / f"deck{n}")])
        for ranks in map(int, args.ranks.split(",")):
            s = run(sc, ranks, tmp / f"n{n}_np{ranks}")
            rows.append({"target": n, "particles": s["n_particles"], "bonds": s["n_bonds"], "ranks": ranks,
                         "deck_s": deck_wall, "deck_mb": deck_mb, "setup_s": s["wall_setup_s"],
                         "run_s": s["wall_run_s"], "us": s["us_per_particle_step"],
                         "mb": max(s["memory_peak_mb_per_rank"])})
            print(rows[-1], flush=True)
    for r in rows:
        one = next(o for o in rows if o["target"] == r["target"] and o["ranks"] == 1)
        r["speedup"] = one["run_s"] / r["run_s"]
    print()
    print(table(rows, [("particles", "spheres", "{}"), ("bonds", "bonds", "{}"), ("ranks", "ranks", "{}"),
                       ("deck_s", "deck s", "{:.1f}"), ("deck_mb", "deck MB", "{:.0f}"),
                       ("setup_s", "run set-up s", "{:.1f}"), ("run_s", f"{args.steps} steps s", "{:.2f}"),
                       ("us", "us/particle-step", "{:.3f}"), ("speedup", "speed-up vs 1 rank", "{:.2f}"),
                       ("mb", "peak MB/rank", "{:.0f}")]))


if __name__ == "__main__":
    main()
