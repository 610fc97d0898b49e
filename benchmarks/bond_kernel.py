"""The bond kernel alone: microseconds per bond-step of jcfpm and bpm/rotational on one specimen.

    python benchmarks/bond_kernel.py [--scene inputs/three_point_bending_medium.toml] [--steps 3000]

Writes the scene's deck for each law, runs `setup.lmp` plus N loading steps
through LAMMPS (no eild-lmp reporters) and reads LAMMPS's own timing
breakdown ("Bond" section, and the whole loop). Also runs each law with all
bonds sharing one bond type ("1 type"), which measures what one-type-per-bond
(the exact per-bond coefficients) costs.
"""

from __future__ import annotations

import argparse
import re
import tempfile
from pathlib import Path

from _common import ROOT, table


def timing(log: Path) -> dict:
    text = log.read_text()
    loop = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", text)[-1]
    sections = {}
    for name in ("Pair", "Bond", "Neigh", "Comm", "Output", "Modify", "Other"):
        m = re.findall(rf"^{name}\s+\|\s*([0-9.eE+-]+)\s*\|\s*([0-9.eE+-]+)", text, re.M)
        if m:
            sections[name] = float(m[-1][1])  # average over ranks
    return {"loop": float(loop[0]), "steps": int(loop[2]), **sections}


def one_type(deck: Path) -> None:
    """Rewrite a deck so that every bond has type 1 (coefficients of bond 1)."""
    data = (deck / "specimen.data").read_text().splitlines()
    out, section = [], None
    for line in data:
        s = line.strip()
        if s.endswith("bond types"):
            line = "1 bond types"
        if s in ("Bonds",):
            section = "bonds"
        elif s and s.split()[0].isalpha():
            section = None
        if section == "bonds" and s and s[0].isdigit():
            p = s.split()
            line = f"{p[0]} 1 {p[2]} {p[3]}"
        out.append(line)
    (deck / "specimen.data").write_text("\n".join(out) + "\n")
    lines = [l for l in (deck / "bond_coeffs.lmp").read_text().splitlines() if l.startswith("bond_coeff")]
    (deck / "bond_coeffs.lmp").write_text(lines[0] + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "inputs" / "three_point_bending_medium.toml"))
    ap.add_argument("--steps", type=int, default=3000)
    args = ap.parse_args()
    from eild_lmp.lammps import runtime as rt
    from eild_lmp.model.plan import make_plan
    from eild_lmp.run.runner import write_outputs_of_specimen
    from eild_lmp.run.rundir import RunDirectory
    from eild_lmp.scene import load_scene
    from eild_lmp.model.specimen import build_specimen

    tmp = Path(tempfile.mkdtemp(prefix="eild_kernel_"))
    base = load_scene(args.scene)
    rows = []
    for law in ("jcfpm", "bpm_rotational"):
        scene = base.with_updates({"solver": {"bond_law": law}})
        spec = build_specimen(scene)
        plan = make_plan(scene, spec)
        for layout in ("one type per bond", "1 type"):
            rd = RunDirectory(tmp / f"{law}_{layout.replace(' ', '_')}")
            rd.path.mkdir(parents=True)
            files = write_outputs_of_specimen(rd, scene, spec, plan)
            if layout == "1 type":
                one_type(files.directory)
            lmp = rt.new_lammps(log=rd.log, args=["-var", "deckdir", str(files.directory), "-var", "outdir", str(rd.path)])
            lmp.file(str(files.setup))
            lmp.command(f"run {args.steps}")
            lmp.close()
            t = timing(rd.log)
            nb = spec.n_bonds
            rows.append({"law": law, "layout": layout, "bonds": nb, "steps": t["steps"],
                         "bond_us": 1e6 * t["Bond"] / (nb * t["steps"]),
                         "loop_us": 1e6 * t["loop"] / (spec.n_particles * t["steps"]),
                         "bond_share": 100 * t["Bond"] / t["loop"]})
            print(rows[-1], flush=True)
    print()
    print(table(rows, [("law", "bond law", "{}"), ("layout", "coefficients", "{}"), ("bonds", "bonds", "{}"),
                       ("steps", "steps", "{}"), ("bond_us", "us per bond-step (Bond)", "{:.4f}"),
                       ("bond_share", "Bond % of loop", "{:.0f}"), ("loop_us", "us per particle-step", "{:.3f}")]))
    j = next(r for r in rows if r["law"] == "jcfpm" and r["layout"] == "one type per bond")
    b = next(r for r in rows if r["law"] == "bpm_rotational" and r["layout"] == "one type per bond")
    print(f"\njcfpm bond kernel is {b['bond_us'] / j['bond_us']:.2f}x faster than bpm/rotational; "
          f"whole loop {b['loop_us'] / j['loop_us']:.2f}x")


if __name__ == "__main__":
    main()
