"""What in-run AE costs: the same scene to failure with [ae] off, recorded, and detected online.

    python benchmarks/ae_overhead.py [--scene inputs/three_point_bending_small.toml] [--repeats 2] [--ranks 1]

The three settings run interleaved, --repeats times; the per-step cost is the best of each.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from _common import ROOT, run, scene_variant, table


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "inputs" / "three_point_bending_small.toml"))
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--ranks", type=int, default=1)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="eild_aeov_"))
    rows = []
    modes = {"off": {"enabled": False}, "record": {"enabled": True, "mode": "record"},
             "online": {"enabled": True, "mode": "online"}}
    scenes = {label: scene_variant(Path(args.scene), {"ae": ae}, tmp, f"ae_{label}") for label, ae in modes.items()}
    # interleaved (off, record, online, off, ...): the machine's speed drifts within minutes
    for k in range(args.repeats):
        for label, sc in scenes.items():
            s = run(sc, args.ranks, tmp / f"ae_{label}_{k}")
            rec = s.get("ae_recording", {}) or {}
            rows.append({"ae": label, "repeat": k, "steps": s["steps"], "wall": s["wall_run_s"],
                         "hook": s.get("wall_reporters_s"),
                         "breaks": s["broken_total"], "probed": rec.get("probed_steps"),
                         "samples": rec.get("n_energy_samples"), "mb": max(s["memory_peak_mb_per_rank"])})
            print(rows[-1], flush=True)
    best = {m: min(r["wall"] / r["steps"] for r in rows if r["ae"] == m) for m in modes}
    print()
    print(table(rows, [("ae", "AE", "{}"), ("repeat", "run", "{}"), ("steps", "steps", "{}"),
                       ("wall", "run s", "{:.2f}"), ("hook", "in the hook s", "{:.2f}"), ("breaks", "breaks", "{}"), ("probed", "probed steps", "{}"),
                       ("samples", "energy samples", "{}"), ("mb", "peak MB/rank", "{:.0f}")]))
    print(f"\nper-step cost, best of {args.repeats}: off {1e6 * best['off']:.1f} us; record "
          f"{1e6 * best['record']:.1f} us ({100 * (best['record'] / best['off'] - 1):+.1f} %); online "
          f"{1e6 * best['online']:.1f} us ({100 * (best['online'] / best['off'] - 1):+.1f} %)")


if __name__ == "__main__":
    main()
