"""Replay the stop rule on recorded runs with other settings (no simulation).

    python benchmarks/stop_rule_replay.py STUDY_OR_RUN_DIR... [--min-breaks 1,3,10,30]

The stop rule (eild_lmp.lammps.reporters.StopRule) sees one (load, broken) pair per load
record; load.csv holds the same records, so the rule can be run again on them with another
``[loading.stop] min_breaks``. For every run directory found, prints the step the run stopped
at, the replayed stop step per setting, and whether a setting would have gone past the
recorded data (then only a new run can say where it stops). The first column replays the
run's own setting: it must reproduce the recorded stop step (load.csv keeps 6 digits, so a
load at the threshold could flip; the table counts such cases).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
from eild_lmp.loadings.validity import Validity

from _common import table


class _Replay:
    """What StopRule reads from an engine, fed from load.csv."""

    def __init__(self):
        self.values, self.stop = {}, None

    def variable(self, name):
        return self.values[name]

    def request_stop(self, reason):
        self.stop = reason


def replay(load: pd.DataFrame, plan: dict, min_breaks: int) -> int | None:
    """The step the stop rule ends the loading at with ``min_breaks``, or None within the records."""
    from eild_lmp.lammps.reporters import StopRule

    rule = StopRule(SimpleNamespace(record_every=plan["record_every"], smooth_records=plan["smooth_records"],
                                    stop_fraction=plan["stop_fraction"], persist_records=plan["persist_records"],
                                    min_breaks=min_breaks))
    eng = _Replay()
    broken = (load["broken_tensile"] + load["broken_shear"]).to_numpy(float)
    for step, f, b in zip(load["step"].to_numpy(int), load["load_N"].to_numpy(float), broken):
        if step == 0:
            continue  # the hook's first call is at the first record after step 0
        eng.values = {"load": f, "broken": b}
        rule.on_step(eng, int(step))
        if rule.stopped_at is not None:
            return rule.stopped_at
    return None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--min-breaks", default="1,3,10,30")
    args = ap.parse_args()
    settings = [int(x) for x in args.min_breaks.split(",")]
    runs = sorted({p.parent for d in args.dirs for p in d.rglob("summary.json") if (p.parent / "load.csv").is_file()})
    rows, changed = [], {m: 0 for m in settings}
    for rd in runs:
        s = json.loads((rd / "summary.json").read_text())
        if s.get("test", "three_point_bending") != "three_point_bending" or s.get("stopped_by") != "stop_rule":
            continue
        load = pd.read_csv(rd / "load.csv")
        plan = s["plan"]
        row = {"run": str(rd), "stop": int(s["steps"]) - int(plan["post_steps"]),
               "own": replay(load, plan, int(plan["min_breaks"])), "peak": s["peak_load_N"],
               "valid": Validity.holds(s)}
        for m in settings:
            r = replay(load, plan, m)
            row[f"m{m}"] = "past the data" if r is None else r
            changed[m] += r != row["own"]
        rows.append(row)
    cols = [("run", "run", "{}"), ("valid", "valid", "{}"), ("peak", "peak N", "{:.1f}"), ("stop", "stopped at", "{}"),
            ("own", "replay, own setting", "{}")] + [(f"m{m}", f"min_breaks {m}", "{}") for m in settings]
    print(table(rows, cols))
    print()
    print(f"{len(rows)} runs stopped by the stop rule; replays that differ from the own setting's: "
          + ", ".join(f"min_breaks {m}: {changed[m]}" for m in settings))
    print("own setting reproduces the recorded stop step:", sum(r["own"] == r["stop"] for r in rows), "of", len(rows))


if __name__ == "__main__":
    main()
