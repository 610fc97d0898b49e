"""What in-run AE recording costs: the same scene to failure with [ae] on and off.

    python benchmarks/ae_overhead.py [--scene inputs/three_point_bending_small.toml] [--repeats 2] [--ranks 1]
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
    for ae in (False, True):
        sc = scene_variant(Path(args.scene), {"ae": {"enabled": ae}}, tmp, f"ae_{'on' if ae else 'off'}")
        for k in range(args.repeats):
            s = run(sc, args.ranks, tmp / f"ae{int(ae)}_{k}")
            rec = s.get("ae_recording", {})
            rows.append({"ae": "on" if ae else "off", "repeat": k, "steps": s["steps"], "wall": s["wall_run_s"],
                         "breaks": s["broken_total"], "probed": rec.get("probed_steps"),
                         "samples": rec.get("n_energy_samples")})
            print(rows[-1], flush=True)
    off = min(r["wall"] / r["steps"] for r in rows if r["ae"] == "off")
    on = min(r["wall"] / r["steps"] for r in rows if r["ae"] == "on")
    print()
    print(table(rows, [("ae", "AE", "{}"), ("repeat", "run", "{}"), ("steps", "steps", "{}"),
                       ("wall", "run s", "{:.2f}"), ("breaks", "breaks", "{}"), ("probed", "probed steps", "{}"),
                       ("samples", "energy samples", "{}")]))
    print(f"\nper-step cost, best of {args.repeats}: AE off {1e6 * off:.1f} us, AE on {1e6 * on:.1f} us "
          f"-> AE overhead {100 * (on / off - 1):.1f} %")


if __name__ == "__main__":
    main()
