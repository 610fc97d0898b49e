"""At which time step does the three-point bending test go unstable, and how far is the default from it?

    python benchmarks/dt_stability.py [--scene inputs/three_point_bending_small.toml] [--fractions 0.3,1,2,3]

Runs the scene with dt = f x dt_crit (dt_crit: the smallest sqrt(m/K) of eild_lmp.model.timestep)
for each fraction f and prints, per run: completed or failed (and why, at which step), the
peak load and its change from the smallest f, breaks, steps and wall time. The stability
guard stops a run at the first non-finite value, runaway particle speed or (above the
critical step) a burst of breaks; LAMMPS stops one whose bonded atoms fly out of the ghost
cutoff.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
import time
from pathlib import Path

from _common import BIN, ROOT, scene_variant, table


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "inputs" / "three_point_bending_small.toml"))
    ap.add_argument("--fractions", default="0.1,0.2,0.3,0.5,0.7,0.9,1.0,1.2,1.5,2.0,3.0")
    ap.add_argument("--ranks", type=int, default=1)
    args = ap.parse_args()
    from eild_lmp.plan import make_plan
    from eild_lmp.scene import load_scene
    from eild_lmp.model.specimen import build_specimen

    base = load_scene(args.scene)
    plan = make_plan(base, build_specimen(base))
    default_f = plan.dt / plan.dt_critical
    print(f"{base.name}: dt_crit = {plan.dt_critical:.4g} s; the scene's dt = {plan.dt:.4g} s = {default_f:.3f} dt_crit")
    tmp = Path(tempfile.mkdtemp(prefix="eild_dt_"))
    rows = []
    for f in [float(x) for x in args.fractions.split(",")]:
        sc = scene_variant(Path(args.scene), {"solver": {"dt_s": f * plan.dt_critical}}, tmp, f"dt{f:g}")
        out = tmp / f"dt{f:g}"
        cmd = [str(BIN / "eild-lmp"), "run", str(sc), "--out", str(out), "--no-progress", "--force"]
        if args.ranks > 1:
            cmd = [str(BIN / "mpirun"), "-np", str(args.ranks), *cmd]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        s = json.loads((out / "summary.json").read_text()) if (out / "summary.json").is_file() else {}
        rows.append({"f": f, "dt": f * plan.dt_critical, "rc": proc.returncode, "status": s.get("status", "?"),
                     "peak": s.get("peak_load_N"), "breaks": s.get("broken_total"), "steps": s.get("steps"),
                     "wall": wall, "why": (s.get("failure") or "")[:90]})
        print(rows[-1], flush=True)
    ref = next((r["peak"] for r in rows if r["status"] == "completed" and r["peak"]), None)
    for r in rows:
        r["dpeak"] = 100 * (r["peak"] / ref - 1) if (ref and r["peak"] and r["status"] == "completed") else None
    print()
    print(table(rows, [("f", "dt/dt_crit", "{:g}"), ("dt", "dt s", "{:.3g}"), ("status", "status", "{}"),
                       ("peak", "peak N", "{:.2f}"), ("dpeak", "peak vs smallest dt %", "{:+.2f}"),
                       ("breaks", "breaks", "{}"), ("steps", "steps", "{}"), ("wall", "wall s", "{:.1f}"),
                       ("why", "failure", "{}")]))
    stable = [r["f"] for r in rows if r["status"] == "completed"]
    unstable = [r["f"] for r in rows if r["status"] != "completed"]
    if unstable:
        first = min(unstable)
        print(f"\nfirst unstable fraction: {first:g} (largest stable below it: "
              f"{max([f for f in stable if f < first], default=float('nan')):g}); "
              f"the scene's default {default_f:.3f} has a margin of {first / default_f:.2f}x")
    else:
        print("\nno fraction went unstable")


if __name__ == "__main__":
    main()
