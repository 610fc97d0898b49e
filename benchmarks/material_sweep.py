"""UCS, sigma_t, BTS, E, nu and UCS / sigma_t against one [material] key (issue 28).

    python benchmarks/material_sweep.py --key interaction_range --values 1.329,1.45,1.55
    python benchmarks/material_sweep.py --key rolling_friction --values 0,0.1,0.3 [--with twisting_resistance=true]
        [--tests ucs,direct_tension,brazilian] [--replicates 3] [--out runs/material_sweep]

What a micro-parameter does to the compressive-to-tensile ratio. For each value of ``--key``
(with the ``--with`` settings beside it) this runs the shipped laboratory examples
(ucs_cylinder, direct_tension_prism, brazilian_disc) as studies of Weibull shape 4 with
``--replicates`` specimens each (the replicates' packing and alpha_w seeds are those of the
macros_* studies, so the examples' own value repeats their shape-4 cases), Table 1 otherwise,
one rank, one case after another; studies already in ``--out`` are kept (resumable). It prints
the coordination number (bonds per sphere x 2), the macro-properties (mean +- sd over the
valid replicates; BTS over all of them, as docs/labtests.md explains), the ratios and the
wall time of the cases.

The interaction range gamma_int (Scholtes & Donze 2013: bonds to near neighbours that do not
touch raise the coordination number) must stay below (Rmin + Rmax) / Rmax = 1.6 (the scene
refuses it otherwise); rolling_friction and twisting_resistance act on the sphere-sphere
contacts only (broken bonds, new contacts), as pair granular's rolling and twisting terms.
"""

from __future__ import annotations

import argparse
import json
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


def _value(text: str):
    """A TOML value from the command line: true/false, a number."""
    t = text.strip().lower()
    return t == "true" if t in ("true", "false") else float(t)


def study_file(out: Path, test: str, material: dict, replicates: int, solver: dict | None = None) -> Path:
    tag = "_".join(f"{k}{str(v).replace('.', 'p')}" for k, v in {**material, **(solver or {})}.items())
    name = f"ms_{test}_{tag}"
    p = out / f"{name}.toml"
    overrides = ", ".join(f"{k} = {json.dumps(v)}" for k, v in material.items())
    text = (f'[study]\nname = "{name}"\ndescription = "{test} at {overrides}"\n'
            f'base_scene = "{ROOT / "inputs" / TESTS[test]}"\nshapes = [4]\nreplicates = {replicates}\n'
            f'figure_shape = 4\ncheckpoint_every = 20000\nclaims = "none"\n\n'
            f'[overrides]\nmaterial = {{ {overrides} }}\n')
    if solver:
        text += "solver = { " + ", ".join(f"{k} = {json.dumps(v)}" for k, v in solver.items()) + " }\n"
    p.write_text(text)
    return p


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--key", default="interaction_range", help="the [material] key swept")
    ap.add_argument("--values", default="1.329,1.45,1.55", help="its values, comma-separated")
    ap.add_argument("--with", dest="also", action="append", default=[], metavar="KEY=VALUE",
                    help="another [material] setting of every case (repeatable)")
    ap.add_argument("--solver", action="append", default=[], metavar="KEY=VALUE",
                    help="a [solver] setting of every case, e.g. bond_law=bpm_rotational (repeatable)")
    ap.add_argument("--tests", default=",".join(TESTS))
    ap.add_argument("--replicates", type=int, default=3)
    ap.add_argument("--out", default="runs/material_sweep")
    args = ap.parse_args()
    from eild_lmp.loadings.validity import Validity
    from eild_lmp.study.results import load_study

    tests = args.tests.split(",")
    unknown = sorted(set(tests) - set(TESTS))
    if unknown:
        ap.error(f"--tests: unknown {unknown}; one of {sorted(TESTS)}")
    def pairs(items, option, text=False):
        out = {}
        for item in items:
            k, sep, v = item.partition("=")
            if not sep:
                ap.error(f"{option} needs KEY=VALUE, got {item!r}")
            out[k] = v if text else _value(v)
        return out

    also = pairs(args.also, "--with")
    solver = pairs(args.solver, "--solver", text=True)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    values = [_value(x) for x in args.values.split(",")]
    results = {}
    for x in values:
        for test in tests:
            f = study_file(out, test, {args.key: x, **also}, args.replicates, solver)
            d = out / f.stem
            print(f"{args.key} {x}: {test} ...", flush=True)
            subprocess.run([str(BIN / "eild-lmp"), "study", str(f), "--out", str(d), "--no-progress"], check=True,
                           stdout=subprocess.DEVNULL)
            results[x, test] = load_study(d).cases
    print()
    print(f"{', '.join(f'{k} = {v}' for k, v in also.items())}" if also else "")
    print("| | " + " | ".join(f"{args.key} {x}" for x in values) + " |")
    print("|---|" + "---|" * len(values))

    def vals(x, test, key):
        v = []
        for r in results[x, test].values():
            if test != "brazilian" and not Validity.holds(r.summary):
                continue
            y = r.summary.get(key)
            if isinstance(y, (int, float)) and math.isfinite(y):
                v.append(y)
        return np.array(v)

    first = tests[0]
    coord = [np.mean([2 * r.summary["n_bonds"] / r.summary["n_particles"] for r in results[x, first].values()])
             for x in values]
    print(f"| coordination ({first}) | " + " | ".join(f"{c:.2f}" for c in coord) + " |")
    means = {}
    for test, key, label in ROWS:
        if test not in tests:
            continue
        cells = []
        for x in values:
            v = vals(x, test, key)
            means[x, key] = v.mean() if len(v) else float("nan")
            n_all = len(results[x, test])
            cells.append("-" if not len(v) else f"{v.mean():.3g} +- {v.std(ddof=1) if len(v) > 1 else 0:.2g} "
                         f"({len(v)} of {n_all})")
        print(f"| {label} | " + " | ".join(cells) + " |")
    for num, den, label in (("ucs_MPa", "tensile_strength_MPa", "UCS / sigma_t"), ("ucs_MPa", "bts_MPa", "UCS / BTS")):
        if all((x, num) in means and (x, den) in means for x in values):
            print(f"| {label} | " + " | ".join(f"{means[x, num] / means[x, den]:.3g}" for x in values) + " |")
    for test in tests:
        wall = [sum(r.summary.get("wall_s", 0) for r in results[x, test].values()) for x in values]
        steps = [sum(r.summary.get("steps", 0) for r in results[x, test].values()) for x in values]
        print(f"| {test}: wall s of the cases (1 rank), us per step | "
              + " | ".join(f"{w:.0f}, {1e6 * w / max(s, 1):.0f}" for w, s in zip(wall, steps)) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
