"""eild-lmp against Yade 2023.02a on the same packing, bonds, alpha_w and dt, in one session.

    python benchmarks/yade_side_by_side.py [--cases small2,small4,smallinf,paper] [--paper-steps 3000]

Needs `yade` (Debian: apt-get install yade) and ../shared/reference/yade/ beside the project.
Yade runs the reference script (`scripts/run_3pb.py`, -j2: 2 OpenMP threads); eild-lmp runs
`inputs/yade_small/yade_small_shape*.toml` and `inputs/yade_paper/yade_paper_shape4.toml`
(jcfpm, Yade's facet loaders, the same fixed dt) on 2 MPI ranks. The small beams run to the end
of the test; the paper-size beam runs --paper-steps loading steps in both (the full test takes
Yade about 45 minutes: its full-run numbers come from the shared reference). Prints wall times,
the speed-up and the agreement of peak load, deflection at peak, breaks and AE events.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from _common import BIN, ROOT, scene_variant, table

REF = ROOT.parent / "shared" / "reference" / "yade"
CASES = {
    "small2": ("small/beam_20x60x10.txt", "small/alpha_20x60x10_shape2.txt", "yade_small/yade_small_shape2.toml"),
    "small4": ("small/beam_20x60x10.txt", "small/alpha_20x60x10_shape4.txt", "yade_small/yade_small_shape4.toml"),
    "smallinf": ("small/beam_20x60x10.txt", "small/alpha_20x60x10_shapeinf.txt",
                 "yade_small/yade_small_shapeinf.toml"),
    "paper": ("paper_size/beam_80x240x40.txt", "paper_size/alpha_80x240x40_shape4.txt",
              "yade_paper/yade_paper_shape4.toml"),
}


def run_yade(packing: Path, alpha: Path, out: Path, max_iter: int | None, threads: int) -> dict:
    cmd = ["yade", f"-j{threads}", "-x", "-n", str(REF / "scripts" / "run_3pb.py"), "--packing", str(packing),
           "--alpha", str(alpha), "--out", str(out)]
    if max_iter:
        cmd += ["--max-iter", str(max_iter)]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0 or not (out / "run_info.json").is_file():
        raise RuntimeError(f"yade failed:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    info = json.loads((out / "run_info.json").read_text())
    summ = json.loads((out / "summary.json").read_text()) if (out / "summary.json").is_file() else {}
    return {"wall": wall, "loop": info.get("wall_loading_s"), "iters": summ.get("iterations") or info.get("iterations"),
            "peak": summ.get("peak_load_N"), "defl": summ.get("defl_at_peak_mm"),
            "breaks": (summ.get("n_tens_end") or 0) + (summ.get("n_shear_end") or 0) if summ else None,
            "events": summ.get("n_ae_events")}


def run_ours(scene: Path, out: Path, ranks: int) -> dict:
    cmd = [str(BIN / "eild-lmp"), "run", str(scene), "--out", str(out), "--no-progress", "--force"]
    if ranks > 1:
        cmd = [str(BIN / "mpirun"), "-np", str(ranks), *cmd]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(f"eild-lmp failed:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    s = json.loads((out / "summary.json").read_text())
    ae = json.loads((out / "ae_summary.json").read_text()) if (out / "ae_summary.json").is_file() else {}
    return {"wall": wall, "loop": s["wall_run_s"], "iters": s["steps"], "peak": s["peak_load_N"],
            "defl": s["deflection_at_peak_mm"], "breaks": s["broken_total"], "events": ae.get("n_events")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="small2,small4,smallinf,paper")
    ap.add_argument("--paper-steps", type=int, default=3000)
    ap.add_argument("--threads", type=int, default=2, help="Yade OpenMP threads (-jN)")
    ap.add_argument("--ranks", type=int, default=2, help="eild-lmp MPI ranks")
    args = ap.parse_args()
    if not shutil.which("yade"):
        raise SystemExit("yade not found: apt-get install yade")
    if not REF.is_dir():
        raise SystemExit(f"{REF} not found")
    tmp = Path(tempfile.mkdtemp(prefix="eild_yade_"))
    rows = []
    for name in args.cases.split(","):
        pack, alpha, scene = CASES[name]
        scene = ROOT / "inputs" / scene
        limit = args.paper_steps if name == "paper" else None
        if limit:
            scene = scene_variant(scene, {"solver": {"max_steps": limit}, "loading": {"stop": {"post_steps": 0}}},
                                  tmp, f"{name}_truncated")
        y = run_yade(REF / pack, REF / alpha, tmp / f"yade_{name}", limit, args.threads)
        o = run_ours(scene, tmp / f"ours_{name}", args.ranks)
        for who, r in (("Yade", y), ("eild-lmp", o)):
            rows.append({"case": name, "who": who, **r})
            print(rows[-1], flush=True)
        rows.append({"case": name, "who": "ratio Yade/ours", "wall": y["wall"] / o["wall"],
                     "loop": (y["loop"] or float("nan")) / o["loop"]})
        print(rows[-1], flush=True)
    print()
    print(table(rows, [("case", "case", "{}"), ("who", "", "{}"), ("iters", "steps", "{}"),
                       ("wall", "wall s (ratio)", "{:.2f}"), ("loop", "loading loop s (ratio)", "{:.2f}"),
                       ("peak", "peak N", "{:.1f}"), ("defl", "defl at peak mm", "{:.4f}"),
                       ("breaks", "breaks", "{}"), ("events", "AE events", "{}")]))


if __name__ == "__main__":
    main()
