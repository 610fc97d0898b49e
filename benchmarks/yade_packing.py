"""eild-lmp's packings against Yade's randomDensePack: the numbers behind YADE_BULK_FRACTION.

    python benchmarks/yade_packing.py [--yade-dir DIR] [--seeds 2,7] [--sizes medium,paper]

Reads Yade packings made with the shared harness (`scripts/make_packing.py`; the shared small and
paper-size beams, and any `*.txt` in --yade-dir written by it, e.g.
`yade -x -n make_packing.py 40 120 20 4000 7 medium_seed7.txt`), generates eild-lmp's
`yade_like` and `dense` packings of the same boxes for --seeds, and prints for each: spheres,
solid fraction over the box and in the bulk (> 6 mm from the faces; > 4 mm for the medium and
small beams), bonds per sphere at gamma_int 1.329, mean radius and the solid fraction in the
first 3 mm from the faces (0.5 mm slabs, averaged over the six faces), and the generation time.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from _common import ROOT, table

from eild_lmp.model.packing import dense_random_packing, packing_statistics, read_packing_file, yade_like_packing

REF = ROOT.parent / "shared" / "reference" / "yade"
SIZES = {"small": (60e-3, 10e-3, 20e-3), "medium": (120e-3, 20e-3, 40e-3), "paper": (240e-3, 40e-3, 80e-3)}


def _size_of(box_yade_axes) -> str:
    x, y, z = box_yade_axes  # Yade's harness: x height, y length, z depth
    for name, (length, depth, height) in SIZES.items():
        if abs(y - length) < 1e-6 and abs(x - height) < 1e-6 and abs(z - depth) < 1e-6:
            return name
    return "other"


def row(label, size, packing, seconds=None) -> dict:
    margin = 6e-3 if size == "paper" else (4e-3 if size == "medium" else 3e-3)
    s = packing_statistics(packing, bulk_margin_m=margin, profile_depth_m=3e-3)
    return {"packing": label, "size": size, "n": s["n"], "phi_box": s["solid_fraction_box"],
            "phi_bulk": s["solid_fraction_bulk"], "bonds": s["bonds_per_sphere"], "r_mm": 1e3 * s["radius_mean_m"],
            "profile": " ".join(f"{v:.2f}" for v in s["face_profile"]), "s": seconds}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--yade-dir", default=None, help="more Yade packings written by make_packing.py")
    ap.add_argument("--seeds", default="2,7")
    ap.add_argument("--sizes", default="small,medium,paper")
    args = ap.parse_args()
    files = [REF / "small" / "beam_20x60x10.txt", REF / "paper_size" / "beam_80x240x40.txt"]
    if args.yade_dir:
        files += sorted(Path(args.yade_dir).glob("*.txt"))
    rows = []
    for f in files:
        meta = f.with_suffix(".json")
        box = json.loads(meta.read_text())["box"] if meta.is_file() else None
        size = _size_of(box) if box else "other"
        if size not in args.sizes.split(","):
            continue
        rows.append(row(f"Yade {f.name}", size, read_packing_file(f)))
        print(rows[-1], flush=True)
    for size in args.sizes.split(","):
        for seed in (int(s) for s in args.seeds.split(",")):
            for label, gen in (("yade_like", yade_like_packing), ("dense", dense_random_packing)):
                t0 = time.perf_counter()
                p = gen(np.array(SIZES[size]), 1.125e-3, 1.875e-3, seed)
                rows.append(row(f"eild-lmp {label} seed {seed}", size, p, time.perf_counter() - t0))
                print(rows[-1], flush=True)
    print()
    print(table(rows, [("packing", "packing", "{}"), ("size", "beam", "{}"), ("n", "spheres", "{}"),
                       ("phi_box", "solid fraction box", "{:.4f}"), ("phi_bulk", "bulk", "{:.4f}"),
                       ("bonds", "bonds/sphere", "{:.3f}"), ("r_mm", "mean r mm", "{:.4f}"),
                       ("profile", "face profile 0-3 mm", "{}"), ("s", "generation s", "{:.1f}")]))


if __name__ == "__main__":
    main()
