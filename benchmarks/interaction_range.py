"""UCS, sigma_t, BTS, E, nu and UCS / sigma_t against the interaction range gamma_int (issue 28).

    python benchmarks/interaction_range.py [--ranges 1.329,1.45,1.55] [--replicates 3] [--out runs/interaction_range]

Scholtes & Donze (2013) raise the compressive-to-tensile ratio of JCFpm by bonding near
neighbours that do not touch (gamma_int above 1), which raises the initial coordination
number. For each interaction range this runs the three shipped laboratory examples
(ucs_cylinder, direct_tension_prism, brazilian_disc) as studies of Weibull shape 4 with
`--replicates` specimens each (the replicates' packing and alpha_w seeds are those of the
macros_* studies, so gamma_int = 1.329 repeats their shape-4 cases), Table 1 otherwise, one
rank, one case after another; studies already in --out are kept (resumable). It prints the
coordination number (bonds per sphere x 2), the macro-properties (mean +- sd over the
valid replicates; BTS over all of them, as docs/labtests.md explains) and the ratios.
gamma_int must stay below (Rmin + Rmax) / Rmax = 1.6 (the scene refuses it otherwise).
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

from _common import BIN, ROOT

TESTS = {"ucs": "ucs_cylinder.toml", "direct_tension": "direct_tension_prism.toml", "brazilian": "brazilian_disc.toml"}
ROWS = [("ucs", "ucs_MPa", "UCS MPa"), ("direct_tension", "tensile_strength_MPa", "sigma_t MPa"),
        ("brazilian", "bts_MPa", "BTS MPa (all cases)"), ("ucs", "young_modulus_GPa", "E (UCS) GPa"),
        ("ucs", "poisson_ratio", "Poisson's ratio")]


def study_file(out: Path, test: str, gamma: float, replicates: int) -> Path:
    name = f"ir_{test}_{str(gamma).replace('.', 'p')}"
    p = out / f"{name}.toml"
    p.write_text(f'[study]\nname = "{name}"\ndescription = "{test} at interaction_range {gamma}"\n'
                 f'base_scene = "{ROOT / "inputs" / TESTS[test]}"\nshapes = [4]\nreplicates = {replicates}\n'
                 f'figure_shape = 4\ncheckpoint_every = 20000\nclaims = "none"\n\n'
                 f'[overrides]\nmaterial = {{ interaction_range = {gamma} }}\n')
    return p


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranges", default="1.329,1.45,1.55")
    ap.add_argument("--replicates", type=int, default=3)
    ap.add_argument("--out", default="runs/interaction_range")
    args = ap.parse_args()
    from eild_lmp.study.results import load_study

    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    ranges = [float(x) for x in args.ranges.split(",")]
    results = {}
    for gamma in ranges:
        for test in TESTS:
            f = study_file(out, test, gamma, args.replicates)
            d = out / f.stem
            print(f"gamma_int {gamma}: {test} ...", flush=True)
            subprocess.run([str(BIN / "eild-lmp"), "study", str(f), "--out", str(d), "--no-progress"], check=True,
                           stdout=subprocess.DEVNULL)
            results[gamma, test] = load_study(d).cases
    print()
    print("| | " + " | ".join(f"gamma_int {g}" for g in ranges) + " |")
    print("|---|" + "---|" * len(ranges))

    def vals(gamma, test, key):
        v = []
        for r in results[gamma, test].values():
            if test != "brazilian" and not (r.summary.get("validity") or {}).get("valid", True):
                continue
            x = r.summary.get(key)
            if isinstance(x, (int, float)) and math.isfinite(x):
                v.append(x)
        return np.array(v)

    coord = [np.mean([2 * r.summary["n_bonds"] / r.summary["n_particles"] for r in results[g, "ucs"].values()])
             for g in ranges]
    print("| coordination (UCS cylinder) | " + " | ".join(f"{c:.2f}" for c in coord) + " |")
    means = {}
    for test, key, label in ROWS:
        cells = []
        for g in ranges:
            v = vals(g, test, key)
            means[g, key] = v.mean() if len(v) else float("nan")
            n_all = len(results[g, test])
            cells.append("-" if not len(v) else f"{v.mean():.3g} +- {v.std(ddof=1) if len(v) > 1 else 0:.2g} "
                         f"({len(v)} of {n_all})")
        print(f"| {label} | " + " | ".join(cells) + " |")
    print("| UCS / sigma_t | " + " | ".join(f"{means[g, 'ucs_MPa'] / means[g, 'tensile_strength_MPa']:.3g}"
                                           for g in ranges) + " |")
    print("| UCS / BTS | " + " | ".join(f"{means[g, 'ucs_MPa'] / means[g, 'bts_MPa']:.3g}" for g in ranges) + " |")
    wall = [sum(r.summary.get("wall_s", 0) for t in TESTS for r in results[g, t].values()) for g in ranges]
    print("| wall s, all cases (1 rank) | " + " | ".join(f"{w:.0f}" for w in wall) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
