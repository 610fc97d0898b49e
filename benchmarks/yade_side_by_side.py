"""eild-lmp against Yade 2023.02a on the same packing, bonds, alpha_w and dt, in one invocation.

    python benchmarks/yade_side_by_side.py [--cases small4,medium4,paper] [--paper-steps 3000]
        [--yade-threads 2] [--ranks 1,2] [--repeats 1] [--out DIR] [--reuse-yade] [--figures]
        [--set section.key=value ...]

Needs `yade` (Debian: apt-get install yade) and ../shared/reference/yade/ beside the project.
Yade runs the reference harness (`scripts/run_3pb.py`); eild-lmp runs the same packing and alpha_w
files with jcfpm, Yade's facet loaders and the same fixed dt (the Yade-faithful mode).

* small{2,4,inf}: the shared small beam (260 spheres);
* medium{2,4,inf}: a 40 x 120 x 20 mm beam built with the shared harness (`make_packing.py`,
  spheresInCell 4000, seed 2 or --medium-seed; `generate_alpha.py`, seed 12345) into OUT/medium/
  on first use (seed 2: the 2 689-sphere beam of issue 17 and Yade's earlier comparisons);
* paper: the shared paper-size beam, shape 4, truncated to --paper-steps loading steps in both.

Prints per case the wall and loading-loop times of both and their ratios (the figure of merit:
the machine's speed drifts, the ratio measured in one run does not), and the agreement of peak
load, deflection at peak, breaks and AE events. eild-lmp runs on each rank count of --ranks;
the ratio row compares Yade with the fastest (whole process) of them, and names it. `--set` changes a key of eild-lmp's scenes
(e.g. `--set loading.loader_contacts=facets`) to measure what a setting does to the agreement;
`--reuse-yade` keeps Yade runs already in OUT (same inputs) instead of running them again.
`--repeats N` runs each case N times, Yade and eild-lmp in turn (so both meet the machine's
drift alike), prints every round and then, per case, the median of the N wall and loop ratios
with their range: on a machine whose speed moves by 10-20 % from one run to the next, one pair
of runs is a sample, not a measure. The `bond max/min` column is the ratio of the slowest to the
fastest rank's Bond time in the loading loop: well above 1.1, something else held a core.
Both sides do the same work: the run, its text outputs and (for eild-lmp) the AE analysis and
summary; eild-lmp draws no figures (`[output] figures = false`; Yade's harness draws none)
unless `--figures` is given.
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from _common import BIN, ROOT, parse_settings, scene_variant, table

REF = ROOT.parent / "shared" / "reference" / "yade"
SMALL = "yade_small/yade_small_shape4.toml"
MEDIUM = {"mm": (40, 120, 20), "cell": 4000, "seed": 2}


def _small(shape):
    return REF / "small/beam_20x60x10.txt", REF / f"small/alpha_20x60x10_shape{shape}.txt", (20, 60, 10)


def medium_inputs(out: Path, shape: str) -> tuple[Path, Path, tuple]:
    """The medium beam and its alpha_w file, built with the shared harness on first use."""
    d = out / f"medium_seed{MEDIUM['seed']}"
    d.mkdir(parents=True, exist_ok=True)
    x, y, z = MEDIUM["mm"]
    pack = d / f"beam_{x}x{y}x{z}_seed{MEDIUM['seed']}.txt"
    if not pack.is_file():
        subprocess.run(["yade", "-x", "-n", str(REF / "scripts" / "make_packing.py"), str(x), str(y), str(z),
                        str(MEDIUM["cell"]), str(MEDIUM["seed"]), str(pack)], check=True, capture_output=True)
    alpha = d / f"alpha_shape{shape}.txt"
    if not alpha.is_file():
        subprocess.run(["python3", str(REF / "scripts" / "generate_alpha.py"), str(pack), shape, "12345", str(alpha)],
                       check=True, capture_output=True)
    return pack, alpha, (x, y, z)


def case_inputs(name: str, out: Path):
    if name.startswith("small"):
        return _small(name[5:])
    if name.startswith("medium"):
        return medium_inputs(out, name[6:])
    if name == "paper":
        return REF / "paper_size/beam_80x240x40.txt", REF / "paper_size/alpha_80x240x40_shape4.txt", (80, 240, 40)
    raise SystemExit(f"unknown case {name!r}")


def run_yade(packing: Path, alpha: Path, out: Path, max_iter: int | None, threads: int, reuse: bool,
             extra: list[str] | None = None) -> dict:
    marker = out / "inputs.json"
    want = {"packing": str(packing), "alpha": str(alpha), "max_iter": max_iter, "threads": threads,
            "extra": extra or []}
    have = json.loads(marker.read_text()) if marker.is_file() else {}
    if not (reuse and {k: have.get(k) for k in want} == want and (out / "summary.json").is_file()):
        shutil.rmtree(out, ignore_errors=True)
        cmd = ["yade", f"-j{threads}", "-x", "-n", str(REF / "scripts" / "run_3pb.py"), "--packing", str(packing),
               "--alpha", str(alpha), "--out", str(out)]
        if max_iter:
            cmd += ["--max-iter", str(max_iter)]
        cmd += extra or []
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0 or not (out / "run_info.json").is_file():
            raise RuntimeError(f"yade failed:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
        marker.write_text(json.dumps({**want, "wall": wall}))
    wall = json.loads(marker.read_text())["wall"]
    info = json.loads((out / "run_info.json").read_text())
    summ = json.loads((out / "summary.json").read_text())
    return {"wall": wall, "loop": info.get("wall_loading_s"), "iters": summ.get("iterations"),
            "peak": summ.get("peak_load_N"), "defl": summ.get("defl_at_peak_mm"),
            "breaks": (summ.get("n_tens_end") or 0) + (summ.get("n_shear_end") or 0),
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
            "defl": s["deflection_at_peak_mm"], "breaks": s["broken_total"], "events": ae.get("n_events"),
            "bond_spread": bond_spread(out / "log.lammps") if ranks > 1 else None}


def bond_spread(log: Path) -> float | None:
    """Slowest over fastest rank's Bond time in the log's first (the loading) run's timing breakdown."""
    if not log.is_file():
        return None
    text = log.read_text(errors="replace")
    at = text.find("MPI task timing breakdown")
    for line in text[at:].splitlines()[3:12] if at >= 0 else []:
        cells = [c.strip() for c in line.split("|")]
        if cells[0] == "Bond" and len(cells) >= 4:
            lo, hi = float(cells[1]), float(cells[3])
            return hi / lo if lo > 0 else None
    return None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="small4,medium4,paper")
    ap.add_argument("--paper-steps", type=int, default=3000)
    ap.add_argument("--medium-seed", type=int, default=MEDIUM["seed"], help="packing seed of the medium beam")
    ap.add_argument("--yade-threads", type=int, default=2, help="Yade OpenMP threads (-jN)")
    ap.add_argument("--ranks", default="1,2", help="eild-lmp MPI ranks, comma-separated: each is run")
    ap.add_argument("--repeats", type=int, default=1,
                    help="rounds of each case, Yade and eild-lmp in turn; the medians of the ratios close the table")
    ap.add_argument("--out", default=None, help="keep the runs here (default: a temporary directory)")
    ap.add_argument("--reuse-yade", action="store_true", help="reuse Yade runs already in --out")
    ap.add_argument("--figures", action="store_true",
                    help="let eild-lmp draw its figures (default off: Yade's harness draws none)")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="change a key of eild-lmp's scenes (repeatable)")
    args = ap.parse_args()
    if not shutil.which("yade"):
        raise SystemExit("yade not found: apt-get install yade")
    if not REF.is_dir():
        raise SystemExit(f"{REF} not found")
    if args.repeats < 1:
        raise SystemExit(f"--repeats must be at least 1, got {args.repeats}")
    MEDIUM["seed"] = args.medium_seed
    ranks = [int(n) for n in args.ranks.split(",")]
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="eild_yade_"))
    out.mkdir(parents=True, exist_ok=True)
    updates = parse_settings(args.set)
    rows, medians = [], []
    for name in args.cases.split(","):
        pack, alpha, (x, y, z) = case_inputs(name, out)
        limit = args.paper_steps if name == "paper" else None
        scene_up = {"specimen": {"packing_file": str(pack), "height_mm": x, "length_mm": y, "depth_mm": z},
                    "heterogeneity": {"alpha_file": str(alpha)}, "ae": {"mode": "online"},
                    "output": {"figures": args.figures}}
        if limit:
            scene_up.update({"solver": {"max_steps": limit}, "loading": {"stop": {"post_steps": 0}}})
        for section, values in updates.items():
            scene_up.setdefault(section, {}).update(values)
        scene = scene_variant(ROOT / "inputs" / SMALL, scene_up, out, f"side_by_side_{name}")
        tag = f"{name}_seed{args.medium_seed}" if name.startswith("medium") else name
        ratios = []
        for k in range(args.repeats):
            rnd = f"_r{k + 1}" if args.repeats > 1 else ""
            label = f"{name} #{k + 1}" if args.repeats > 1 else name
            y_ = run_yade(pack, alpha, out / f"yade_{tag}{rnd}", limit, args.yade_threads, args.reuse_yade)
            rows.append({"case": label, "who": f"Yade -j{args.yade_threads}", **y_})
            print(rows[-1], flush=True)
            ours = {}
            for n in ranks:
                ours[n] = run_ours(scene, out / f"ours_{tag}_np{n}{rnd}", n)
                rows.append({"case": label, "who": f"eild-lmp {n} rank(s)", **ours[n]})
                print(rows[-1], flush=True)
            best = min(ours, key=lambda n: ours[n]["wall"])
            o = ours[best]
            ratios.append((y_["wall"] / o["wall"], (y_["loop"] or float("nan")) / o["loop"]))
            rows.append({"case": label, "who": f"Yade / eild-lmp {best} rank(s)", "wall": ratios[-1][0],
                         "loop": ratios[-1][1],
                         "peak": 100 * (o["peak"] / y_["peak"] - 1), "defl": 100 * (o["defl"] / y_["defl"] - 1)})
            print(rows[-1], flush=True)
        if args.repeats > 1:
            w, lo = (sorted(r[i] for r in ratios) for i in (0, 1))
            medians.append({"case": name, "n": args.repeats,
                            "wall": statistics.median(w), "wall_range": f"{w[0]:.2f}-{w[-1]:.2f}",
                            "loop": statistics.median(lo), "loop_range": f"{lo[0]:.2f}-{lo[-1]:.2f}"})
    print()
    print(f"Yade -j{args.yade_threads}, eild-lmp on {args.ranks} rank(s), figures {'on' if args.figures else 'off'}; "
          f"settings: {args.set or 'the scene defaults'}; "
          "last row per case: time ratios against the fastest eild-lmp run and its difference to Yade in per cent")
    print(table(rows, [("case", "case", "{}"), ("who", "", "{}"), ("iters", "steps", "{}"),
                       ("wall", "wall s (ratio)", "{:.2f}"), ("loop", "loading loop s (ratio)", "{:.2f}"),
                       ("peak", "peak N (%)", "{:.1f}"), ("defl", "defl at peak mm (%)", "{:.4f}"),
                       ("breaks", "breaks", "{}"), ("events", "AE events", "{}"),
                       ("bond_spread", "bond max/min", "{:.2f}")]))
    if medians:
        print()
        print("Yade / eild-lmp (the fastest rank count of each round): median of the rounds and range")
        print(table(medians, [("case", "case", "{}"), ("n", "rounds", "{}"), ("wall", "wall ratio", "{:.2f}"),
                              ("wall_range", "range", "{}"), ("loop", "loop ratio", "{:.2f}"),
                              ("loop_range", "range", "{}")]))


if __name__ == "__main__":
    main()
