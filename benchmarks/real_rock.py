"""A real rock calibrated (issue 16): its macro-properties on the shipped specimens, and what it gives in 3PB.

    mpirun -np 2 eild-lmp calibrate inputs/calibration_lac_du_bonnet.toml --out runs/cal_ldb
    python benchmarks/real_rock.py --calibration runs/cal_ldb --out runs/real_rock
        [--replicates 3] [--bending-scale 0.5] [--bending-replicates 4] [--ranks 2]

Takes the calibrated material of CAL (``calibrated/*.toml``, the best trial) and runs, with
``mpirun -np RANKS eild-lmp study`` (resumable: finished cases are skipped):

* the shipped laboratory examples (``macros_ucs_cylinder``, ``macros_direct_tension_prism``,
  ``macros_brazilian_disc``) at the calibration's Weibull shape with the calibrated material,
  ``--replicates`` seeds each: the macro-properties on the examples' specimens, which are larger
  than the calibration's (the size effect), with their seed scatter;
* three-point bending, the valid configuration (``paper_study``'s beam at ``--bending-scale``),
  with Table 1's material and with the calibrated one, on the same ``--bending-replicates``
  packings and alpha_w fields.

Prints the laboratory values (from the calibration file's targets, plus the values it predicts
and does not fit: ``--lab KEY=VALUE``), the calibration's best trial on its own specimens, the
examples' specimens (mean +- sd), and the 3PB table of both materials.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import tomli_w
from eild_lmp.loadings.validity import Validity

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LAB_TESTS = {"ucs": "macros_ucs_cylinder", "direct_tension": "macros_direct_tension_prism",
             "brazilian": "macros_brazilian_disc"}
MACROS = [("ucs", "young_modulus_GPa", "E GPa"), ("ucs", "poisson_ratio", "Poisson's ratio"),
          ("ucs", "ucs_MPa", "UCS MPa"), ("ucs", "sigma_ci_MPa", "sigma_ci MPa"), ("ucs", "sigma_cd_MPa", "sigma_cd MPa"),
          ("direct_tension", "tensile_strength_MPa", "sigma_t (direct tension) MPa"), ("brazilian", "bts_MPa", "BTS MPa")]
BENDING = [("peak_load_N", "peak load N"), ("tensile_strength_MPa", "flexural strength MPa"),
           ("deflection_at_peak_mm", "deflection at peak mm"), ("broken_total", "broken bonds")]
AE = [("n_events", "AE events"), ("ipz_width_mm", "IPZ width mm"), ("n_rupture_events", "rupture events")]


def calibrated_material(cal: Path) -> tuple[dict, float]:
    """The best trial's [material] and Weibull shape, from CAL/calibrated/*.toml."""
    files = sorted((cal / "calibrated").glob("*.toml"))
    if not files:
        raise SystemExit(f"{cal}/calibrated/ not found: run `eild-lmp calibrate ... --out {cal}` first")
    data = tomllib.loads(files[0].read_text())
    return data["material"], float(data["heterogeneity"]["weibull_shape"])


def study_file(example: str, directory: Path, shape: float, material: dict | None) -> Path:
    """A shipped study written into ``directory``, reduced to one Weibull shape, with a material."""
    from eild_lmp.examples import write_example

    out = directory / f"{example}.toml"
    if not out.is_file():
        write_example(example, out)
    data = tomllib.loads(out.read_text())
    data["study"]["shapes"] = ["inf" if math.isinf(shape) else shape]
    data["study"]["claims"] = "none"  # one shape: the shape-study claims have nothing to compare
    data["study"].pop("yade_reference", None)
    if material is not None:
        data.setdefault("overrides", {})["material"] = material
    out.write_text(tomli_w.dumps(data))
    return out


def run_study(study: Path, out: Path, replicates: int, ranks: int, scale: float | None = None) -> None:
    cmd = [str(BIN / "eild-lmp"), "study", str(study), "--out", str(out), "--replicates", str(replicates),
           "--no-progress"]
    if scale is not None:
        cmd += ["--scale", str(scale)]
    if ranks > 1:
        cmd = [str(BIN / "mpirun"), "-np", str(ranks), *cmd]
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def cases(study_dir: Path):
    from eild_lmp.study.results import load_study

    return list(load_study(study_dir).cases.values())


def stat(values) -> str:
    v = np.array([x for x in values if isinstance(x, (int, float)) and math.isfinite(x)], float)
    if not len(v):
        return "-"
    return f"{v.mean():.3g}" + (f" +- {v.std(ddof=1):.2g}" if len(v) > 1 else "") + f" (n {len(v)})"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calibration", required=True, help="the calibration directory (eild-lmp calibrate --out)")
    ap.add_argument("--calibration-file", default=str(ROOT / "inputs" / "calibration_lac_du_bonnet.toml"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--replicates", type=int, default=3, help="seeds per laboratory test")
    ap.add_argument("--bending-scale", type=float, default=0.5, help="3PB beam scale (1 = the paper's beam)")
    ap.add_argument("--bending-replicates", type=int, default=4)
    ap.add_argument("--ranks", type=int, default=2, help="mpirun -np for each study")
    ap.add_argument("--material", action="append", default=[], metavar="KEY=VALUE",
                    help="replace a calibrated [material] value (repeatable), e.g. a correction measured on "
                         "the examples' specimens")
    ap.add_argument("--lab", action="append", default=["ucs.ucs_MPa=200", "brazilian.bts_MPa=8.8"],
                    metavar="TEST.KEY=VALUE", help="a laboratory value predicted, not fitted (repeatable)")
    args = ap.parse_args()
    from eild_lmp.calibration.config import load_calibration
    from eild_lmp.calibration.report import read_trials

    cal, out = Path(args.calibration), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg, _ = load_calibration(args.calibration_file)
    material, shape = calibrated_material(cal)
    for item in args.material:
        k, v = item.split("=")
        if k not in material:
            raise SystemExit(f"--material {k}: not a [material] key ({', '.join(material)})")
        material[k] = float(v)
    lab = {f"{t.test}.{t.key}": (t.value, "target") for t in cfg.target}
    for item in args.lab:
        k, v = item.split("=")
        lab.setdefault(k, (float(v), "predicted"))
    best = min(read_trials(cal), key=lambda r: r["loss"])

    for test, example in LAB_TESTS.items():
        run_study(study_file(example, out / "studies", shape, material), out / example, args.replicates, args.ranks)
    bend = {}
    for label, mat in (("table1", None), ("calibrated", material)):
        d = out / "studies" / label
        d.mkdir(parents=True, exist_ok=True)
        run_study(study_file("paper_study", d, shape, mat), out / f"bending_{label}", args.bending_replicates,
                  args.ranks, scale=args.bending_scale)
        bend[label] = cases(out / f"bending_{label}")

    print()
    print(f"material (calibration's best trial {best['number']}" + (f", then {', '.join(args.material)}"
          if args.material else "") + "): " + ", ".join(
        f"{k} {material[k]:.4g}" for k in ("young_GPa", "ks_over_kn", "tensile_MPa", "cohesion_MPa", "friction_deg")))
    print(f"Weibull shape {shape:g}; examples' specimens: {args.replicates} seeds per test "
          "(valid cases; the Brazilian over all, docs/labtests.md)")
    print()
    print("| macro-property | laboratory | calibration's specimens (best trial) | shipped examples' specimens |")
    print("|---|---|---|---|")
    by_test = {t: cases(out / ex) for t, ex in LAB_TESTS.items()}
    for test, key, label in MACROS:
        lv, kind = lab.get(f"{test}.{key}", (None, ""))
        # the best trial's own cases hold every key, targets or not (one seed per case)
        own = [json.loads(p.read_text()).get(key) for c in best["cases"] if c.startswith(f"{test}_")
               for p in [cal / "cases" / c / "summary.json"] if p.is_file()]
        rows = [c.summary for c in by_test[test]
                if test == "brazilian" or Validity.holds(c.summary)]
        cell_best = stat(own)
        print(f"| {label} | {'-' if lv is None else f'{lv:g} ({kind})'} | {cell_best} | "
              f"{stat([r.get(key) for r in rows])} |")
    ucs = np.nanmean([c.summary.get("ucs_MPa", np.nan) for c in by_test["ucs"]])
    st = np.nanmean([c.summary.get("tensile_strength_MPa", np.nan) for c in by_test["direct_tension"]])
    lab_ratio = (lab.get("ucs.ucs_MPa", (np.nan,))[0] / lab.get("direct_tension.tensile_strength_MPa", (np.nan,))[0])
    print(f"| UCS / sigma_t | {lab_ratio:.3g} | | {ucs / st:.3g} |")

    print()
    print(f"three-point bending, beam scale {args.bending_scale:g}, shape {shape:g}, "
          f"{args.bending_replicates} packings (the same for both materials); mean +- sd over valid cases")
    print("| | Table 1 | calibrated |")
    print("|---|---|---|")
    valid = {k: [c for c in v if Validity.holds(c.summary)] for k, v in bend.items()}
    print(f"| valid cases | {len(valid['table1'])} of {len(bend['table1'])} | "
          f"{len(valid['calibrated'])} of {len(bend['calibrated'])} |")
    print("| peak load N, every case (valid or not) | "
          + " | ".join(stat([c.summary.get("peak_load_N") for c in bend[k]]) for k in bend) + " |")
    for key, label in BENDING:
        print(f"| {label} | " + " | ".join(stat([c.summary.get(key) for c in valid[k]]) for k in bend) + " |")
    for key, label in AE:
        print(f"| {label} | " + " | ".join(stat([(c.ae_summary or {}).get(key) for c in valid[k]]) for k in bend)
              + " |")
    print("| Aki b-value | " + " | ".join(stat([((c.ae_summary or {}).get("b_value") or {}).get("aki_utsu", {}).get("b")
                                              for c in valid[k]]) for k in bend) + " |")
    json.dump({"material": material, "shape": shape, "best_trial": best["number"]}, open(out / "real_rock.json", "w"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
