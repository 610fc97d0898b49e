"""What the Python layer adds to the bare LAMMPS run of the same steps.

    python benchmarks/python_overhead.py [--scene inputs/three_point_bending_medium.toml] [--ranks 2]

1. `eild-lmp deck`: specimen and deck only (deck generation);
2. the plain LAMMPS executable on that deck (`lmp -in deck/in.eild`): the bare run, no AE;
3. `eild-lmp run` of the same scene: deck generation, the run with every reporter (break log,
   stop rule, stability guard, AE sampling or online detection) and the AE analysis.
Both runs stop by the same rule at the same step (checked). The overhead is (3) / (2) - 1.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import tempfile
import time
from pathlib import Path

from _common import BIN, ROOT


def timed(cmd, cwd=None):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{cmd} failed:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "inputs" / "three_point_bending_medium.toml"))
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="eild_pyov_"))
    mpi = [str(BIN / "mpirun"), "-np", str(args.ranks)] if args.ranks > 1 else []
    rows = []
    for k in range(args.repeats):
        deck = tmp / f"deck{k}"
        t_deck = timed([str(BIN / "eild-lmp"), "deck", args.scene, "--out", str(deck)])
        t_lmp = timed(mpi + [str(BIN / "lmp"), "-in", "deck/in.eild", "-log", "log.bare"], cwd=deck)
        loops = re.findall(r"Loop time of ([\d.eE+-]+) on \d+ procs for (\d+) steps", (deck / "log.bare").read_text())
        bare_steps = sum(int(n) for _, n in loops)
        bare_loop = sum(float(t) for t, _ in loops)
        run_dir = tmp / f"run{k}"
        t_run = timed(mpi + [str(BIN / "eild-lmp"), "run", args.scene, "--out", str(run_dir), "--no-progress"])
        s = json.loads((run_dir / "summary.json").read_text())
        rows.append((t_deck, t_lmp, bare_loop, bare_steps, t_run, s))
        print(f"deck {t_deck:.1f} s; bare lmp {t_lmp:.1f} s ({bare_steps} steps, loop {bare_loop:.1f} s); "
              f"eild-lmp run {t_run:.1f} s ({s['steps'] + (s['plan']['post_steps'] or 0)} steps, "
              f"LAMMPS loop incl. reporters {s['wall_run_s']:.1f} s)", flush=True)
    t_deck, t_lmp, bare_loop, bare_steps, t_run, s = min(rows, key=lambda r: r[4])
    steps = s["steps"] + s["plan"]["post_steps"]
    print(f"\nsame steps: {'yes' if steps == bare_steps else f'no ({steps} vs {bare_steps})'}")
    print(f"bare LAMMPS, whole process:     {t_lmp:8.1f} s")
    print(f"eild-lmp run, whole process:    {t_run:8.1f} s  -> Python layer adds {100 * (t_run / t_lmp - 1):+.1f} %")
    print(f"  of which deck generation:     {s['wall_setup_s']:8.1f} s (eild-lmp deck alone: {t_deck:.1f} s)")
    print(f"  loop with reporters vs bare:  {s['wall_run_s']:8.1f} s vs {bare_loop:.1f} s "
          f"({100 * (s['wall_run_s'] / bare_loop - 1):+.1f} %)")


if __name__ == "__main__":
    main()
