"""Which loader contact treatment makes the paper's three-point bending test valid? (the table behind the default)

    mpirun -np 2 python benchmarks/loader_treatment.py --out runs/loader_treatment [--scale 0.5]
        [--replicates 4] [--options none,zone0.5,zone1,zone2] [--study inputs/paper_study.toml]

For each option it runs the study (`eild-lmp study`, the shapes of the study file, --replicates
seed replicates, on --scale of the paper specimen) with `[loading] loader_contact` and
`elastic_zone_radii` set by the option, into OUT/<option>/, and prints, per option and shape,
how many cases are valid flexural tests and the three validity criteria (mean, and the worst
case): the share of the post-peak breaks within H/2 of mid-span, the least support-reaction
share before the peak, the share of pre-peak breaks near a loader. Everything else is the
study's. A study directory that exists is continued (finished cases are kept), so the table can
be extended with more replicates later. Options (parts joined by `+`): `none` (Yade's: every
bond may break, a vertex of each prism touches the beam, fixed supports), `zoneR` (bonds within
R loader radii of a loader's contact line stay elastic), `padW` (a flat bearing face W loader
radii wide on each loader), `engage` (the author's support engagement), `caps` (bearing caps), `roll<which>` (`rollpiston`,
`rollsupports`, `rollall`: those loaders without friction), `rampN` (the piston's speed ramped up over N flexural periods), `predicted` (Yade's
damping velocity).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from _common import BIN, ROOT, table


def option_overrides(option: str) -> dict:
    """``[loading]`` keys of an option: ``none``, or ``+``-joined parts ``zoneR``, ``padW``, ``engage``,
    ``caps`` (bearing caps), ``roll<which>`` (rolling_loaders), ``rampN`` (``predicted`` is a ``[solver]`` part: :func:`solver_overrides`)."""
    out = {"loader_contact": "none", "bearing_pad_radii": 0.0, "support_engagement": False,
           "rolling_loaders": "none", "piston_ramp_periods": 0.0, "bearings": "prisms"}
    if option == "none":
        return out
    for part in option.split("+"):
        if part.startswith("zone"):
            out.update(loader_contact="elastic_zone", elastic_zone_radii=float(part[4:]))
        elif part.startswith("pad"):
            out["bearing_pad_radii"] = float(part[3:])
        elif part == "engage":
            out["support_engagement"] = True
        elif part == "caps":
            out["bearings"] = "caps"
        elif part.startswith("roll"):
            out["rolling_loaders"] = part[4:]
        elif part.startswith("ramp"):
            out["piston_ramp_periods"] = float(part[4:])
        elif part != "predicted":
            raise SystemExit(f"unknown option part {part!r} (none, zoneR, padW, engage, caps, rollpiston|rollsupports|rollall, rampN, predicted, "
                             "joined by +)")
    return out


def solver_overrides(option: str) -> dict:
    """``[solver]`` keys of an option: Yade's damping velocity with the part ``predicted``."""
    return {"damping_velocity": "predicted" if "predicted" in option.split("+") else "half_step"}


def study_file(base_study: Path, option: str, directory: Path) -> Path:
    """A copy of the study file whose overrides set the option (paths made absolute)."""
    import tomllib

    import tomli_w

    data = tomllib.loads(base_study.read_text())
    st = data["study"]
    st["name"] = f"{st['name']}_{option.replace('.', 'p').replace('+', '_')}"
    for key in ("base_scene", "claims", "yade_reference"):
        if st.get(key):
            st[key] = str((base_study.parent / st[key]).resolve())
    data.setdefault("overrides", {}).setdefault("loading", {}).update(option_overrides(option))
    data["overrides"].setdefault("solver", {}).update(solver_overrides(option))
    data["overrides"].pop("output", None)  # no trajectories: the table needs none
    path = directory / f"study_{option}.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def summarize(study_dir: Path) -> list[dict]:
    rows = {}
    for summ in sorted(study_dir.glob("cases/*/*/summary.json")):
        s = json.loads(summ.read_text())
        if s.get("status") != "completed":
            continue
        shape = summ.parent.name[len("shape_"):]
        v = s["validity"]
        r = rows.setdefault(shape, {"n": 0, "valid": 0, "mid": [], "sup": [], "load": []})
        r["n"] += 1
        r["valid"] += bool(v["valid"])
        r["mid"].append(v["midspan_break_fraction"] if v["midspan_break_fraction"] is not None else 0.0)
        r["sup"].append(v["support_reaction_min_share"] if v["support_reaction_min_share"] is not None else 0.0)
        r["load"].append(v["loader_zone_break_fraction"])
    out = []
    for shape, r in rows.items():
        mean = lambda xs: sum(xs) / len(xs)  # noqa: E731
        out.append({"shape": shape, "valid": f"{r['valid']}/{r['n']}",
                    "mid": f"{mean(r['mid']):.2f} ({min(r['mid']):.2f})",
                    "sup": f"{mean(r['sup']):.2f} ({min(r['sup']):.2f})",
                    "load": f"{mean(r['load']):.2f} ({max(r['load']):.2f})"})
    key = lambda row: float("inf") if row["shape"] == "inf" else float(row["shape"])  # noqa: E731
    return sorted(out, key=key)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--study", default=str(ROOT / "inputs" / "paper_study.toml"))
    ap.add_argument("--scale", type=float, default=0.5)
    ap.add_argument("--replicates", type=int, default=4)
    ap.add_argument("--options", default="none,zone0.5,zone1,zone2")
    ap.add_argument("--ranks", type=int, default=2, help="MPI ranks (one-rank cases run side by side)")
    ap.add_argument("--summary-only", action="store_true", help="print the table of what has run")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for option in args.options.split(","):
        sdir = out / option
        if not args.summary_only:
            f = study_file(Path(args.study), option, out)
            cmd = [str(BIN / "eild-lmp"), "study", str(f), "--out", str(sdir), "--replicates", str(args.replicates),
                   "--no-progress", "--no-report"]
            if args.scale != 1:
                cmd += ["--scale", str(args.scale)]
            if args.ranks > 1:
                cmd = [str(BIN / "mpirun"), "-np", str(args.ranks), *cmd]
            print(" ".join(cmd), flush=True)
            subprocess.run(cmd, check=False, stdout=sys.stdout, stderr=sys.stderr)
        for r in summarize(sdir):
            rows.append({"option": option, **r})
    print()
    print(f"scale {args.scale}, {args.replicates} replicates; validity: mean (worst case) of each criterion")
    print(table(rows, [("option", "loader contact", "{}"), ("shape", "shape", "{}"), ("valid", "valid", "{}"),
                       ("mid", "mid-span share of post-peak breaks", "{}"),
                       ("sup", "least support share", "{}"), ("load", "pre-peak breaks near loaders", "{}")]))


if __name__ == "__main__":
    main()
