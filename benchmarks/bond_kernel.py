"""The bond kernel alone: nanoseconds per bond-step of jcfpm, its baseline, and LAMMPS's own bonds on one bond list.

    python benchmarks/bond_kernel.py [--scenes small,medium] [--steps 3000] [--repeats 3]
                                     [--baseline 98e067e]

For each scene, writes its deck once and runs `setup.lmp` plus N loading steps through
LAMMPS on 1 rank (no eild-lmp reporters), reading LAMMPS's own "Bond" timing section:

* jcfpm: this checkout's plugin;
* jcfpm at the baseline commit: the plugin compiled from that commit's sources (and flags),
  on the same deck: the speed-up of the kernel in one invocation;
* LAMMPS's bpm/spring and harmonic on the same bond list (the deck with its bond style
  swapped: bpm/spring with the bonds' normal stiffness and no breaking, harmonic with
  zero stiffness): the floor a bond kernel of LAMMPS reaches on this machine today;
* bond_law = "bpm_rotational": eild-lmp's other law, its own deck of the scene.

The cases run interleaved, --repeats times, and each row reports its best (least) time:
the machine's speed drifts, so only ratios within one invocation mean anything.
"""

from __future__ import annotations

import argparse
import ast
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import ROOT, table

SCENES = {
    "small": ROOT / "inputs" / "three_point_bending_small.toml",
    "medium": ROOT / "inputs" / "three_point_bending_medium.toml",
    "paper": ROOT / "inputs" / "three_point_bending_paper.toml",
}

RUN = """
import sys
from eild_lmp.lammps import runtime as rt
so, deck, setup, out, steps = sys.argv[1:6]
lmp = rt.new_lammps(log=out + '/log.lammps', args=['-var', 'plugin', so, '-var', 'deckdir', deck, '-var', 'outdir', out])
lmp.file(setup)
lmp.command('run ' + steps)
"""


def timing(log: Path) -> dict:
    text = log.read_text()
    loop = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", text)[-1]
    bond = re.findall(r"^Bond\s+\|\s*([0-9.eE+-]+)\s*\|\s*([0-9.eE+-]+)", text, re.M)[-1]
    return {"loop": float(loop[0]), "steps": int(loop[2]), "bond": float(bond[1])}


def build_plugin(sources: Path, flags: list[str], out: Path) -> Path:
    """Compile the plugin's sources in ``sources`` with ``flags`` (the recipe of eild_lmp._plugin_sources)."""
    from eild_lmp._plugin_sources import DEFINES, lammps_paths

    includes, libdirs = lammps_paths()
    defines = [f"-D{k}" if v is None else f"-D{k}={v}" for k, v in DEFINES]
    cmd = ["g++", *flags, "-fPIC", "-shared", *defines, *[f"-I{p}" for p in includes],
           *map(str, sorted(sources.glob("*.cpp"))), *[f"-L{p}" for p in libdirs], "-llammps", "-o", str(out)]
    subprocess.run(cmd, check=True)
    return out


def baseline_plugin(rev: str, tmp: Path) -> Path:
    """The plugin of commit ``rev``, compiled with that commit's own flags."""
    src = tmp / f"plugin_{rev}"
    src.mkdir()
    names = subprocess.run(["git", "-C", str(ROOT), "ls-tree", "--name-only", f"{rev}:eild_lmp/lammps/plugin_src"],
                           check=True, capture_output=True, text=True).stdout.split()
    for name in names:
        text = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:eild_lmp/lammps/plugin_src/{name}"],
                              check=True, capture_output=True, text=True).stdout
        (src / name).write_text(text)
    recipe = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:eild_lmp/_plugin_sources.py"],
                            check=True, capture_output=True, text=True).stdout
    flags = ast.literal_eval(re.search(r"^CXXFLAGS = (\[.*\])", recipe, re.M).group(1))
    return build_plugin(src, flags, tmp / f"jcfpm_{rev}.so")


def swap_bond_style(setup: Path, style: str, coeff: str) -> Path:
    """A copy of a jcfpm deck's setup.lmp with another bond style on the same bond list."""
    text = setup.read_text()
    text = re.sub(r"^bond_style\s+jcfpm.*$", f"bond_style      {style}", text, flags=re.M)
    text = re.sub(r"^include\s+\$\{deckdir\}/bond_coeffs\.lmp$", f"bond_coeff      * {coeff}", text, flags=re.M)
    text = re.sub(r"f_brk\[\d\]", "0", text)    # the jcfpm break log is not there
    out = setup.with_name(f"setup_{style.split()[0].replace('/', '_')}.lmp")
    out.write_text(text)
    return out


def first_kn(deck: Path) -> float:
    line = next(l for l in (deck / "bond_coeffs.lmp").read_text().splitlines() if l.startswith("bond_coeff"))
    return float(line.split()[2])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="small,medium")
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--baseline", default="98e067e", help="commit whose plugin is the baseline ('' for none)")
    args = ap.parse_args()
    from eild_lmp.lammps.plugin import plugin_path
    from eild_lmp.plan import make_plan
    from eild_lmp.model.specimen import build_specimen
    from eild_lmp.rundir import RunDirectory
    from eild_lmp.run.runner import write_outputs_of_specimen
    from eild_lmp.scene import load_scene

    tmp = Path(tempfile.mkdtemp(prefix="eild_kernel_"))
    this = plugin_path()
    base = baseline_plugin(args.baseline, tmp) if args.baseline else None
    cases = []    # (scene, label, plugin, deck dir, setup file, bonds)
    for name in args.scenes.split(","):
        scene = load_scene(SCENES[name])
        for law in ("jcfpm", "bpm_rotational"):
            sc = scene.with_updates({"solver": {"bond_law": law}})
            spec = build_specimen(sc)
            rd = RunDirectory(tmp / f"{name}_{law}")
            rd.path.mkdir(parents=True)
            files = write_outputs_of_specimen(rd, sc, spec, make_plan(sc, spec))
            deck = files.directory
            if law == "bpm_rotational":
                cases.append((name, "eild-lmp bpm_rotational", this, deck, files.setup, spec.n_bonds))
                continue
            cases.append((name, "eild-lmp jcfpm", this, deck, files.setup, spec.n_bonds))
            if base is not None:
                cases.append((name, f"eild-lmp jcfpm at {args.baseline}", base, deck, files.setup, spec.n_bonds))
            k = first_kn(deck) * 2 * float(scene.specimen.radius_min_mm) * 1e-3
            cases.append((name, "LAMMPS bpm/spring", this, deck,
                          swap_bond_style(files.setup, "bpm/spring break no smooth no", f"{k!r} 1.0 0.0"), spec.n_bonds))
            cases.append((name, "LAMMPS harmonic", this, deck,
                          swap_bond_style(files.setup, "harmonic", "0.0 0.0"), spec.n_bonds))
    best: dict[tuple, dict] = {}
    for rep in range(args.repeats):
        for i, (name, label, so, deck, setup, nb) in enumerate(cases):
            out = tmp / f"run_{i}_{rep}"
            out.mkdir()
            subprocess.run([sys.executable, "-c", RUN, str(so), str(deck), str(setup), str(out), str(args.steps)],
                           check=True)
            t = timing(out / "log.lammps")
            ns = 1e9 * t["bond"] / (nb * t["steps"])
            print(f"  {name} {label}: {ns:.1f} ns per bond-step (repeat {rep + 1})", flush=True)
            key = (name, label)
            if key not in best or ns < best[key]["ns"]:
                best[key] = {"scene": name, "law": label, "bonds": nb, "ns": ns, "share": 100 * t["bond"] / t["loop"]}
    rows = list(best.values())
    for r in rows:
        spring = best[(r["scene"], "LAMMPS bpm/spring")]["ns"]
        r["x_spring"] = r["ns"] / spring
        b = best.get((r["scene"], f"eild-lmp jcfpm at {args.baseline}"))
        r["speedup"] = b["ns"] / r["ns"] if b else None
    print()
    print(table(rows, [("scene", "scene", "{}"), ("law", "bond kernel", "{}"), ("bonds", "bonds", "{}"),
                       ("ns", "ns per bond-step (best)", "{:.1f}"), ("share", "Bond % of loop", "{:.0f}"),
                       ("x_spring", "x bpm/spring", "{:.2f}"), ("speedup", "baseline / this", "{:.2f}")]))
    for name in args.scenes.split(","):
        j, r = best[(name, "eild-lmp jcfpm")], best[(name, "eild-lmp bpm_rotational")]
        print(f"{name}: jcfpm is {r['ns'] / j['ns']:.1f} x cheaper per bond-step than bpm_rotational")


if __name__ == "__main__":
    main()
