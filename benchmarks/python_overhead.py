"""What the Python layer adds to the bare LAMMPS run of the same steps.

    python benchmarks/python_overhead.py [--scene inputs/three_point_bending_medium.toml] [--ranks 2]

1. `eild-lmp deck`: specimen and deck only (deck generation);
2. the plain LAMMPS executable on that deck (`lmp -in deck/in.eild`): the bare run, no AE;
3. `eild-lmp run` of the same scene: deck generation, the run with every reporter (break log,
   stop rule, stability guard, AE sampling or online detection) and the AE analysis;
4. `eild-lmp run` with `[ae] enabled = false`: the Python layer alone (break log, stop rule,
   stability guard), the same work as the bare run.
All runs stop by the same rule at the same step (checked). The overhead is (3) / (2) - 1 and
(4) / (2) - 1.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import tempfile
import time
from pathlib import Path


from _common import BIN, ROOT, scene_variant


def timed(cmd, cwd=None):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{cmd} failed:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "inputs" / "three_point_bending_medium.toml"))
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--no-ae-off", action="store_true",
                    help="skip the AE-off run (4): halves the time of a paper-size benchmark")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="eild_pyov_"))
    noae_scene = scene_variant(Path(args.scene), {"ae": {"enabled": False}}, tmp, "ae_off")
    mpi = [str(BIN / "mpirun"), "-np", str(args.ranks)] if args.ranks > 1 else []
    rows = []
    for k in range(args.repeats):
        deck = tmp / f"deck{k}"
        t_deck = timed([str(BIN / "eild-lmp"), "deck", args.scene, "--out", str(deck)])
        t_lmp = timed(mpi + [str(BIN / "lmp"), "-in", "deck/in.eild", "-log", "log.bare"], cwd=deck)
        loops = re.findall(r"Loop time of ([\d.eE+-]+) on \d+ procs for (\d+) steps", (deck / "log.bare").read_text())
        bare_steps = sum(int(n) for _, n in loops)
        bare_loop = sum(float(t) for t, _ in loops)
        run_dir = tmp / f"run{k}"
        t_run = timed(mpi + [str(BIN / "eild-lmp"), "run", args.scene, "--out", str(run_dir), "--no-progress"])
        s = json.loads((run_dir / "summary.json").read_text())
        if args.no_ae_off:
            t_noae, s0 = float("nan"), {"steps": bare_steps, "wall_run_s": float("nan")}
        else:
            noae_dir = tmp / f"noae{k}"
            t_noae = timed(mpi + [str(BIN / "eild-lmp"), "run", str(noae_scene), "--out", str(noae_dir), "--no-progress"])
            s0 = json.loads((noae_dir / "summary.json").read_text())
        rows.append((t_deck, t_lmp, bare_loop, bare_steps, t_run, s, t_noae, s0))
        # summary "steps" counts every step run, the post-peak steps included
        print(f"deck {t_deck:.1f} s; bare lmp {t_lmp:.1f} s ({bare_steps} steps, loop {bare_loop:.1f} s); "
              f"eild-lmp run {t_run:.1f} s ({s['steps']} steps, loop {s['wall_run_s']:.1f} s); "
              f"AE off {t_noae:.1f} s ({s0['steps']} steps, loop {s0['wall_run_s']:.1f} s)", flush=True)
    # the machine's speed drifts by 10-20 % over minutes: pair each run with the bare run of its
    # own repeat, and report every pair as well as the best
    for k, (_, lmp_k, loop_k, _, run_k, s_k, _, _) in enumerate(rows):
        print(f"repeat {k}: whole {100 * (run_k / lmp_k - 1):+.1f} %, loop {100 * (s_k['wall_run_s'] / loop_k - 1):+.1f} %")
    t_deck, t_lmp, bare_loop, bare_steps, t_run, s, t_noae, s0 = min(rows, key=lambda r: r[4])
    t_lmp, bare_loop = min(r[1] for r in rows), min(r[2] for r in rows)
    if not args.no_ae_off:
        _, _, _, _, _, _, t_noae, s0 = min(rows, key=lambda r: r[6])
    for name, summ in (("AE on", s), ("AE off", s0)):
        same = "yes" if summ["steps"] == bare_steps else f"no ({summ['steps']} vs {bare_steps})"
        print(f"same steps as bare, {name}: {same}")
    print(f"AE mode of the default run: {s['plan'].get('ae_mode', '?')}")
    print(f"bare LAMMPS, whole process:     {t_lmp:8.1f} s")
    print(f"eild-lmp run, whole process:    {t_run:8.1f} s  -> Python layer adds {100 * (t_run / t_lmp - 1):+.1f} %")
    print(f"  of which deck generation:     {s['wall_setup_s']:8.1f} s (eild-lmp deck alone: {t_deck:.1f} s)")
    print(f"  loop with reporters vs bare:  {s['wall_run_s']:8.1f} s vs {bare_loop:.1f} s "
          f"({100 * (s['wall_run_s'] / bare_loop - 1):+.1f} %)")
    # the same split inside one run, so the machine's drift between runs cancels: the hook's
    # time (rank 0, collectives' waits included) and the plugin's AE energy sums
    # (the least over ranks: a rank that arrives first at a collective waits for the others)
    hooks = s.get("wall_reporters_min_s")
    sums = (s.get("ae_recording") or {}).get("wall_energy_sums_s", 0.0)
    if hooks is not None:
        extra = hooks + sums
        rest = s["wall_run_s"] - extra
        print(f"  inside that loop: reporters {hooks:.1f} s (rank 0 {s['wall_reporters_s']:.1f} s, waits "
              f"included) + AE energy sums in the plugin {sums:.1f} s = {100 * extra / rest:+.1f} % over "
              f"the loop without them ({rest:.1f} s); with deck generation and output "
              f"{100 * (t_run - rest) / rest:+.1f} % over it")
    print(f"eild-lmp run, AE off:           {t_noae:8.1f} s  -> Python layer adds {100 * (t_noae / t_lmp - 1):+.1f} %")
    print(f"  loop with reporters vs bare:  {s0['wall_run_s']:8.1f} s vs {bare_loop:.1f} s "
          f"({100 * (s0['wall_run_s'] / bare_loop - 1):+.1f} %)")


if __name__ == "__main__":
    main()
