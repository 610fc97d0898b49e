"""How much do results move under round-off-sized perturbations, and is 2-rank MPI inside that?

    python benchmarks/chaos_ensemble.py [--scene inputs/three_point_bending_small.toml] [--members 6]

Runs the scene on 1 rank with the piston speed scaled by (1 + k 1e-12), k = 0..members,
and once on 2 ranks, analyses AE (lambda 3) and prints peak load, break and event counts.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from _common import BIN, ROOT, run, scene_variant, table


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "inputs" / "three_point_bending_small.toml"))
    ap.add_argument("--members", type=int, default=6)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="eild_chaos_"))
    from eild_lmp.scene import load_scene

    v = load_scene(args.scene).loading.piston_velocity_m_s
    cases = [(k, 1) for k in range(args.members + 1)] + [(0, 2)]
    rows = []
    for k, ranks in cases:
        sc = scene_variant(Path(args.scene), {"loading": {"piston_velocity_m_s": v * (1 + k * 1e-12)}}, tmp,
                           f"member{k}_np{ranks}")
        s = run(sc, ranks, tmp / f"m{k}_np{ranks}")
        subprocess.run([str(BIN / "eild-lmp"), "ae", s["_run_dir"], "--no-plots", "--force"], check=True,
                       capture_output=True)
        ev = pd.read_csv(Path(s["_run_dir"]) / "ae_events.csv")
        ae = json.loads((Path(s["_run_dir"]) / "ae_summary.json").read_text())
        rows.append({"k": k, "ranks": ranks, "peak": s["peak_load_N"], "breaks": s["broken_total"],
                     "breaks_pk": s["broken_tensile_at_peak"] + s["broken_shear_at_peak"],
                     "events": len(ev), "events_pre": int(ev["pre_peak"].sum()),
                     "b": ae.get("b_value", {}).get("aki_utsu", {}).get("b")})
        print(rows[-1], flush=True)
    print()
    print(table(rows, [("k", "perturbation k", "{}"), ("ranks", "ranks", "{}"), ("peak", "peak N", "{:.3f}"),
                       ("breaks", "breaks", "{}"), ("breaks_pk", "breaks at peak", "{}"),
                       ("events", "AE events", "{}"), ("events_pre", "pre-peak events", "{}"),
                       ("b", "Aki b", "{:.3f}")]))
    one = [r for r in rows if r["ranks"] == 1]
    for key in ("peak", "breaks", "events"):
        x = np.array([r[key] for r in one], float)
        print(f"1-rank ensemble {key}: min {x.min():.4g} max {x.max():.4g} mean {x.mean():.4g} "
              f"std {100 * x.std() / x.mean():.2f} %")


if __name__ == "__main__":
    main()
