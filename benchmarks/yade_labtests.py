"""UCS and Brazilian side by side with Yade 2023.02a on identical inputs (issue 16).

    python benchmarks/yade_labtests.py --out runs/yade_lab [--cases ucs,brazilian] [--yade yade]

For each case: builds eild-lmp's specimen of the shipped example (smaller, Table 1,
shape 4, seed 1), writes its packing and per-bond alpha_w as files, runs eild-lmp on a
scene that reads those files (platens with two triangular facets each, as Yade; or the
end spheres held, the UCS caps or the Brazilian jaws, `lateral` fixed or free), and
Yade (benchmarks/yade_platens.py, one thread) on the same files, dt, damping, platen
speed, stop rule and strain gauges; then prints peak stress, Young's modulus (UCS: the
tangent at 40-60 % of the peak against the gauge strain, the same function on both
records) and the wall times. Needs `yade` on the PATH (apt-get install yade).
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import tomli_w

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BIN = Path(sys.executable).parent

_UCS_SIZE = {"length_mm": 30.0, "depth_mm": 30.0, "height_mm": 60.0}
#: case -> (example, its updates): flat platens, the caps of issue 28 both ways, the example's jaws both ways
CASES = {
    "ucs": ("ucs_cylinder.toml", {"specimen": _UCS_SIZE}),
    "ucs_capped_fixed": ("ucs_cylinder.toml", {"specimen": _UCS_SIZE, "loading": {"platens": "capped"}}),
    "ucs_capped_free": ("ucs_cylinder.toml", {"specimen": _UCS_SIZE,
                                              "loading": {"platens": "capped", "lateral": "free"}}),
    "brazilian": ("brazilian_disc.toml", {}),
    "brazilian_free": ("brazilian_disc.toml", {"loading": {"lateral": "free"}}),
    "brazilian_free30": ("brazilian_disc.toml", {"loading": {"lateral": "free", "jaw_arc_deg": 30.0}}),
}


def _file_scene(name: str, updates: dict, out: Path):
    """The example on its own specimen written to files: the packing and alpha_w both codes read."""
    from eild_lmp.model.packing import write_packing_file
    from eild_lmp.model.specimen import build_specimen
    from eild_lmp.scene import load_scene, merge_updates, scene_from_dict

    base = load_scene(ROOT / "inputs" / name)
    data = merge_updates(base.to_toml_dict(), {**updates, "loading": {**updates.get("loading", {}),
                                                                     "polygon_contacts": "facets"}})
    sp = build_specimen(scene_from_dict(data, base=ROOT / "inputs"))
    out.mkdir(parents=True, exist_ok=True)
    write_packing_file(sp.packing, out / "packing.txt")
    b = sp.bonds
    np.savetxt(out / "alpha.txt", np.column_stack([b.id1, b.id2, b.alpha]), fmt=["%d", "%d", "%.17g"],
               header="id1 id2 alpha_w")
    data["specimen"].update({"packing_file": str(out / "packing.txt")})
    data["specimen"].pop("packing", None)
    data["specimen"].pop("packing_fraction", None)
    het = data["heterogeneity"]
    het.pop("weibull_shape", None)
    het["alpha_file"] = str(out / "alpha.txt")
    data["name"] = f"yade_side_{Path(name).stem}"
    path = out / "scene.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def _setup(run: Path, out: Path) -> Path:
    """setup.json for the Yade script, from eild-lmp's run directory (the same numbers both codes use)."""
    from eild_lmp.loadings.brazilian import BrazilianGeometry
    from eild_lmp.loadings.ucs import UcsGeometry, gauge_groups, mantle_groups
    from eild_lmp.model.specimen import build_specimen
    from eild_lmp.scene import load_scene

    s = json.loads((run / "summary.json").read_text())
    scene = load_scene(run / "scene.toml")
    plan, mat = s["plan"], scene.material
    g = plan["geometry"]
    setup = {
        "packing": str(out / "packing.txt"), "alpha": str(out / "alpha.txt"),
        "material": {"young": mat.young_GPa * 1e9, "ks_over_kn": mat.ks_over_kn, "friction_deg": mat.friction_deg,
                     "cohesion": mat.cohesion_MPa * 1e6, "tensile": mat.tensile_MPa * 1e6,
                     "density": mat.density_kg_m3, "gamma": mat.interaction_range},
        "dt": plan["dt"], "damping": plan["damping"], "velocity": plan["piston_velocity"],
        "record_every": plan["record_every"], "smoothing_window_s": plan["smoothing_window"],
        "max_steps": plan["max_steps"], "platens": g, "gauge_lo": [], "gauge_hi": [], "mantle": [],
    }
    # the packing file's frame: eild-lmp moved the read packing to start at the origin
    ours = pd.read_csv(run / "particles.csv").iloc[0]
    f = np.loadtxt(out / "packing.txt", max_rows=1)  # (height, length, depth)
    off = {"x": f[1] - ours["x_m"], "y": f[2] - ours["y_m"], "z": f[0] - ours["z_m"]}
    g = dict(g, xc=g["xc"] + off["x"], yc=g["yc"] + off["y"], y_lo=g["y_lo"] + off["y"], y_hi=g["y_hi"] + off["y"],
             z_top=g["z_top"] + off["z"], z_bottom=g["z_bottom"] + off["z"])
    setup["platens"] = g
    sp = build_specimen(scene)
    ours_g = plan["geometry"]  # the groups in eild-lmp's own frame
    held = None
    if s["test"] == "ucs" and ours_g.get("cap_thickness"):
        held = UcsGeometry(**{k: ours_g[k] for k in UcsGeometry.__dataclass_fields__}).cap_members(
            sp.packing.positions, sp.packing.radii)
    elif s["test"] == "brazilian" and ours_g.get("jaw_arc_deg"):
        held = BrazilianGeometry(**{k: ours_g[k] for k in BrazilianGeometry.__dataclass_fields__}).jaw_members(
            sp.packing.positions)
    if held is not None:
        # the spheres moved with the platens instead of the facets (sphere indices are the file's)
        setup["held"] = {"lo": held[0].tolist(), "hi": held[1].tolist(), "lateral": ours_g["lateral"]}
    if s["test"] == "ucs":
        geom = UcsGeometry(**{k: ours_g[k] for k in UcsGeometry.__dataclass_fields__})
        (lo, zl), (hi, zh) = gauge_groups(sp.packing.positions, sp.packing.radii, geom).values()
        (mantle, rho0), = mantle_groups(sp.packing.positions, sp.packing.radii, geom).values()
        # the mantle's distances about the axis do not move with the frame, nor the gauge length
        setup.update({"gauge_lo": lo.tolist(), "gauge_hi": hi.tolist(), "gauge_length": zh - zl,
                      "mantle": mantle.tolist(), "mantle_reference": rho0})
    path = out / "setup.json"
    path.write_text(json.dumps(setup, indent=1))
    return path


def _numbers(test: str, stress: np.ndarray, gauge: np.ndarray) -> dict:
    from eild_lmp.labtests.stress_strain import elastic_constants

    i = int(np.argmax(stress))
    out = {"peak_MPa": float(stress[i] / 1e6)}
    if gauge is not None:
        out["E_GPa"] = elastic_constants(stress[: i + 1], gauge[: i + 1]).young_tangent_Pa / 1e9
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--cases", default=",".join(CASES), help=f"comma-separated, of {', '.join(CASES)}")
    ap.add_argument("--yade", default="yade")
    args = ap.parse_args()
    rows = []
    args.out = args.out.resolve()  # the scene names its files by path, read from the scene's directory
    cases = args.cases.split(",")
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        ap.error(f"--cases: unknown {unknown}; of {', '.join(CASES)}")
    for case in cases:
        name, updates = CASES[case]
        d = args.out / case
        scene = _file_scene(name, updates, d)
        t0 = time.perf_counter()
        subprocess.run([str(BIN / "eild-lmp"), "-q", "run", str(scene), "--out", str(d / "ours"), "--no-progress",
                        "--force"], check=True)
        t_ours = time.perf_counter() - t0
        setup = _setup(d / "ours", d)
        t0 = time.perf_counter()
        subprocess.run([args.yade, "-j1", "-x", "-n", str(HERE / "yade_platens.py"), "--setup", str(setup),
                        "--out", str(d / "yade")], check=True, stdout=subprocess.DEVNULL)
        t_yade = time.perf_counter() - t0
        s = json.loads((d / "ours" / "summary.json").read_text())
        ours = pd.read_csv(d / "ours" / "load.csv")
        yade = np.loadtxt(d / "yade" / "load.txt", ndmin=2)
        g = s["plan"]["geometry"]
        if s["test"] == "ucs":
            area = g["area"]
            a = _numbers(case, ours["load_N"].to_numpy() / area, ours["axial_strain"].to_numpy())
            b = _numbers(case, yade[:, 3] / area, yade[:, 5])
        else:
            k = 2.0 / (math.pi * g["diameter"] * g["thickness"])
            a = _numbers(case, ours["load_N"].to_numpy() * k, None)
            b = _numbers(case, yade[:, 3] * k, None)
        info = json.loads((d / "yade" / "run_info.json").read_text())
        rows.append((case, s["n_particles"], s["n_bonds"], info["n_bonds"], a, b, t_ours, t_yade))
    print("| case | spheres | bonds ours / Yade | peak stress MPa ours / Yade (diff) | E GPa ours / Yade (diff) "
          "| wall s ours / Yade (1 rank, 1 thread) |")
    print("|---|---|---|---|---|---|")
    for case, n, nb, nby, a, b, to, ty in rows:
        pk = f"{a['peak_MPa']:.3f} / {b['peak_MPa']:.3f} ({100 * (a['peak_MPa'] / b['peak_MPa'] - 1):+.1f} %)"
        e = (f"{a['E_GPa']:.2f} / {b['E_GPa']:.2f} ({100 * (a['E_GPa'] / b['E_GPa'] - 1):+.1f} %)" if "E_GPa" in a
             else "-")
        print(f"| {case} | {n} | {nb} / {nby} | {pk} | {e} | {to:.0f} / {ty:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
