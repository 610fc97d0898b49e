"""The calibration round trip (issue 16): Table 1's macro-properties, then Table 1 recovered from them.

    mpirun -np 2 python benchmarks/calibration_roundtrip.py --out runs/roundtrip

1. Runs benchmarks/roundtrip_table1.toml's tests at its ``[reference]`` micro-parameters
   (Table 1) and records what they measure.
2. Writes OUT/roundtrip.toml: the same calibration with those values as the targets.
3. Calibrates (``eild-lmp calibrate``'s loop) from the file's ``[start]``, far away, and
   prints how well each micro-parameter came back, which were not identifiable, and the
   cost (evaluations, wall time). Resumable: run it again to continue.
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> int:
    from eild_lmp.calibration.config import load_calibration
    from eild_lmp.calibration.search import evaluate_params, run_calibration
    from eild_lmp.lammps import runtime as rt

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--template", type=Path, default=HERE / "roundtrip_table1.toml")
    args = ap.parse_args()
    t0 = time.perf_counter()
    cfg, path = load_calibration(args.template)
    ref = evaluate_params(path, cfg.reference, args.out / "reference")
    cal = args.out / "roundtrip.toml"
    if rt.rank() == 0:
        text = path.read_text().replace('"../inputs/', f'"{(HERE.parent / "inputs").as_posix()}/')
        for t in cfg.target:
            m = ref[f"{t.test}.{t.key}"]
            if m["mean"] is None:
                raise SystemExit(f"the reference did not measure {t.test}.{t.key}")
            # the placeholder of this target's block
            text = re.sub(rf'(key = "{t.key}"\ntest = "{t.test}"\nvalue = )1\.0', rf"\g<1>{m['mean']!r}", text)
        args.out.mkdir(parents=True, exist_ok=True)
        cal.write_text(text)
        print("reference (Table 1):", {k: round(v["mean"], 4) for k, v in ref.items()})
    rt.comm().Barrier()
    t1 = time.perf_counter()
    res = run_calibration(cal, args.out / "search")
    if rt.rank() == 0:
        print(f"reference measured in {t1 - t0:.0f} s; search {time.perf_counter() - t1:.0f} s wall, "
              f"{res['trials']} trials, first within every tolerance: {res['first_converged']}")
        for k, v in res["best"]["params"].items():
            r = cfg.reference[k]
            print(f"  {k:14s} {v:10.4g}  reference {r:8.4g}  {100 * (v - r) / r:+6.1f} %")
        print(f"  report {res['report']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
