"""Does the atoms' memory order matter? LAMMPS's spatial sort against the packing's own order, by size.

    python benchmarks/memory_order.py [--particles 35000,200000] [--steps 500] [--sort-every 1000] [--repeats 1]

The paper's beam scaled to each sphere count (as benchmarks/scaling.py), run for --steps
loading steps on one rank twice, interleaved: with the deck as eild-lmp writes it
(`atom_modify sort 0`: the atoms stay in the packing's order, which is the order the
packing was built in) and with LAMMPS's spatial sort every --sort-every steps (atoms in
bins of half the neighbour cutoff, so that neighbours sit near each other in memory).
The sort changes the order of the force sums, so its results are not byte-identical;
this script only asks whether the order costs time. It prints microseconds per
particle-step of the loop and the ratio; measure on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import scaled_paper, table

CHILD = """
import sys
import eild_lmp.lammps.deck as deck
write = deck.setup_script
every = int(sys.argv[3])
if every:
    def setup_script(*args, **kwargs):
        text = write(*args, **kwargs)
        assert "atom_modify     map array sort 0 0.0" in text
        return text.replace("atom_modify     map array sort 0 0.0", f"atom_modify     map array sort {every} 0.0")
    deck.setup_script = setup_script
from eild_lmp.cli import main
sys.exit(main(["run", sys.argv[1], "--out", sys.argv[2], "--no-progress", "--force"]))
"""


def run_once(scene: Path, out: Path, sort_every: int) -> dict:
    proc = subprocess.run([sys.executable, "-c", CHILD, str(scene), str(out), str(sort_every)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"run of {scene} (sort {sort_every}) failed:\n{proc.stderr[-3000:]}")
    return json.loads((out / "summary.json").read_text())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", default="35000,200000")
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--sort-every", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="eild_order_"))
    rows = []
    for n in map(int, args.particles.split(",")):
        sc = scaled_paper(n, args.steps, tmp, {"output": {"figures": False}})
        us = {0: [], args.sort_every: []}
        for k in range(args.repeats):
            for every in (0, args.sort_every) if k % 2 == 0 else (args.sort_every, 0):
                s = run_once(sc, tmp / f"n{n}_sort{every}_{k}", every)
                us[every].append(s["us_per_particle_step"])
                print(n, every, s["n_particles"], round(s["us_per_particle_step"], 4), flush=True)
        row = {"particles": s["n_particles"], "bonds": s["n_bonds"], "packing": min(us[0]),
               "sorted": min(us[args.sort_every])}
        row["ratio"] = row["packing"] / row["sorted"]
        rows.append(row)
    print()
    print(table(rows, [("particles", "spheres", "{}"), ("bonds", "bonds", "{}"),
                       ("packing", "us/particle-step, packing order (sort 0)", "{:.3f}"),
                       ("sorted", f"us/particle-step, sort every {args.sort_every}", "{:.3f}"),
                       ("ratio", "speed-up of the sort", "{:.3f}")]))


if __name__ == "__main__":
    main()
