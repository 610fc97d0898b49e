"""Run time against error: which settings buy speed, and what does it cost in accuracy?

    python benchmarks/pareto.py [--scene inputs/three_point_bending_medium.toml] [--ranks 2]
                                [--reference-fraction 0.05] [--markdown docs/pareto.md]

Every variant changes one setting of the scene: the time-step fraction (0.05-0.4 of the
critical step), local damping, the neighbour-list skin, the load-record interval, and the
AE mode (online detection or recording). Each is compared with the converged reference
(the smallest time step) in peak load, deflection at peak, broken bonds at the peak, AE
event count and b-value. Prints the table and the Pareto front of (wall time, peak-load
error) and, with --markdown, writes them as a Markdown page.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from _common import ROOT, run, scene_variant, table


def variants(ref_fraction: float) -> list[tuple[str, dict]]:
    # every variant records AE (the mode the table was first measured in) except the last, so
    # the AE mode is one setting like the others whatever `auto` picks for the scene
    rec = {"ae": {"mode": "record"}}
    v = [(f"dt {f:g} dt_crit", {"solver": {"dt_s": None, "timestep_fraction": f}, **rec})
         for f in (ref_fraction, 0.1, 0.2, 0.3, 0.4)]
    v += [(f"damping {d:g}", {"solver": {"dt_s": None, "damping": d}, **rec}) for d in (0.1, 0.3)]
    v += [(f"skin {k:g} Rmin", {"solver": {"dt_s": None, "neighbor_skin_mm": k * 1.125}, **rec})
          for k in (0.03, 0.3)]
    v += [(f"record every {n}", {"solver": {"dt_s": None, "record_every": n}, **rec}) for n in (1, 50)]
    v += [("AE online", {"solver": {"dt_s": None}, "ae": {"mode": "online"}})]
    return v


def metrics(s: dict) -> dict:
    d = Path(s["_run_dir"])
    ae = json.loads((d / "ae_summary.json").read_text()) if (d / "ae_summary.json").is_file() else {}
    return {"peak": s["peak_load_N"], "defl": s["deflection_at_peak_mm"],
            "breaks_pk": s["broken_tensile_at_peak"] + s["broken_shear_at_peak"],
            "events": ae.get("n_events"), "b": (ae.get("b_value", {}).get("aki_utsu") or {}).get("b"),
            "wall": s["wall_s"], "steps": s["steps"], "dt": s["dt_s"]}


def rel(a, b):
    return None if a is None or b in (None, 0) else 100.0 * (a / b - 1.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "inputs" / "three_point_bending_medium.toml"))
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--reference-fraction", type=float, default=0.05)
    ap.add_argument("--markdown", default=None, help="write the tables to this Markdown file")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="eild_pareto_"))
    rows = []
    for k, (label, upd) in enumerate(variants(args.reference_fraction)):
        sc = scene_variant(Path(args.scene), upd, tmp, f"v{k}")
        m = metrics(run(sc, args.ranks, tmp / f"v{k}"))
        m["variant"] = label
        rows.append(m)
        print(m, flush=True)
    ref = rows[0]
    for r in rows:
        r["e_peak"] = rel(r["peak"], ref["peak"])
        r["e_defl"] = rel(r["defl"], ref["defl"])
        r["e_brk"] = rel(r["breaks_pk"], ref["breaks_pk"])
        r["e_ev"] = rel(r["events"], ref["events"])
        r["e_b"] = None if r["b"] is None or ref["b"] is None else r["b"] - ref["b"]
        r["speed"] = ref["wall"] / r["wall"]
    # Pareto front in (wall, |peak error|); the reference itself has error 0 and the largest wall
    front = [r for r in rows if not any(
        (o["wall"] <= r["wall"] and abs(o["e_peak"]) <= abs(r["e_peak"])) and
        (o["wall"] < r["wall"] or abs(o["e_peak"]) < abs(r["e_peak"])) for o in rows)]
    for r in rows:
        r["front"] = "yes" if r in front else ""
    cols = [("variant", "variant", "{}"), ("dt", "dt s", "{:.3g}"), ("steps", "steps", "{}"), ("wall", "wall s", "{:.1f}"),
            ("speed", "speed-up", "{:.2f}"), ("peak", "peak N", "{:.1f}"), ("e_peak", "peak err %", "{:+.2f}"),
            ("e_defl", "defl err %", "{:+.2f}"), ("e_brk", "breaks@peak err %", "{:+.1f}"),
            ("e_ev", "AE events err %", "{:+.1f}"), ("e_b", "b diff", "{:+.3f}"), ("front", "Pareto", "{}")]
    print()
    print(table(rows, cols))
    if args.markdown:
        head = "| " + " | ".join(h for _, h, _ in cols) + " |\n|" + "---|" * len(cols) + "\n"
        body = "".join("| " + " | ".join((f.format(r[k]) if r.get(k) not in (None, "") else "") for k, _, f in cols)
                       + " |\n" for r in rows)
        Path(args.markdown).write_text(
            f"Scene `{Path(args.scene).name}`, {args.ranks} rank(s); reference: dt = {args.reference_fraction:g} "
            f"dt_crit. Errors are relative to the reference (b: difference).\n\n" + head + body)
        print(f"\nwritten to {args.markdown}")


if __name__ == "__main__":
    main()
