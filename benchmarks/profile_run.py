"""Where the time goes: LAMMPS's own timing breakdown and a py-spy profile of the Python side.

    python benchmarks/profile_run.py [--scene inputs/three_point_bending_medium.toml] [--top 15]

Runs the scene once under `py-spy record --native --format raw` (pip install py-spy) and
prints (1) the MPI task timing breakdown LAMMPS writes at the end of each run (Pair, Bond,
Neigh, Comm, Output, Modify, Other; the Python reporters run inside `fix external`, so they
appear in Modify), summed over the run's segments, and (2) the functions with the most samples
(self time), grouped into LAMMPS (C++), the reporters and the rest.
"""

from __future__ import annotations

import argparse
import collections
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from _common import BIN, ROOT


def lammps_breakdown(log: Path) -> dict[str, float]:
    total: dict[str, float] = collections.Counter()
    for sec, avg in re.findall(r"^(\w+)\s+\|\s+[\d.eE+-]+\s+\|\s+([\d.eE+-]+)\s+\|", log.read_text(), re.M):
        total[sec] += float(avg)
    return dict(total)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "inputs" / "three_point_bending_medium.toml"))
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--rate", type=int, default=200, help="py-spy samples per second")
    args = ap.parse_args()
    spy = shutil.which("py-spy") or str(BIN / "py-spy")
    tmp = Path(tempfile.mkdtemp(prefix="eild_prof_"))
    raw = tmp / "profile.txt"
    cmd = [spy, "record", "--native", "--rate", str(args.rate), "--format", "raw", "-o", str(raw), "--",
           str(BIN / "eild-lmp"), "run", args.scene, "--out", str(tmp / "run"), "--no-progress"]
    subprocess.run(cmd, check=True, capture_output=True)

    b = lammps_breakdown(tmp / "run" / "log.lammps")
    tot = sum(b.values())
    print("LAMMPS timing breakdown (all run segments; Modify includes the Python reporters):")
    for k, v in sorted(b.items(), key=lambda kv: -kv[1]):
        print(f"  {k:8s} {v:8.2f} s  {100 * v / tot:5.1f} %")

    self_time: collections.Counter = collections.Counter()
    inclusive: collections.Counter = collections.Counter()
    n = 0
    for line in raw.read_text().splitlines():
        stack, _, count = line.rpartition(" ")
        c = int(count)
        frames = stack.split(";")
        n += c
        self_time[frames[-1]] += c
        for f in set(frames):
            inclusive[f] += c

    def kind(f: str) -> str:
        if "eild_lmp/reporters" in f or "eild_lmp/ae/" in f or "eild_lmp/engine" in f:
            return "reporters/engine"
        if "liblammps" in f or "LAMMPS_NS" in f or "_jcfpm" in f:
            return "LAMMPS"
        return "other"

    groups: collections.Counter = collections.Counter()
    for f, c in self_time.items():
        groups[kind(f)] += c
    print(f"\npy-spy: {n} samples at {args.rate}/s; self time by kind:")
    for k, c in groups.most_common():
        print(f"  {k:18s} {100 * c / n:5.1f} %")
    print(f"\ntop {args.top} functions by self time:")
    for f, c in self_time.most_common(args.top):
        print(f"  {100 * c / n:5.1f} %  {f[:150]}")
    print("\neild-lmp functions by inclusive time:")
    ours = [(f, c) for f, c in inclusive.items() if "eild_lmp/" in f]
    for f, c in sorted(ours, key=lambda x: -x[1])[: args.top]:
        print(f"  {100 * c / n:5.1f} %  {f[:150]}")


if __name__ == "__main__":
    main()
