"""The report of a laboratory-test study: the test's macro-properties per Weibull shape, with seed scatter.

A study whose base scene is a UCS, Brazilian or direct-tension test (``eild-lmp study``
with such a base scene) has no paper claims to evaluate; its report is the table of
the test's own summary numbers (:attr:`eild_lmp.loadings.base.LoadingTest.summary_keys`):
per shape, the mean, the standard deviation and the range over the replicates, and how
many cases were valid. Invalid cases are counted in a second table, never silently.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from eild_lmp.loadings.validity import Validity


def macro_keys(test: str) -> list[str]:
    """The test's scalar summary keys (those of its ``summary_keys`` that are numbers)."""
    from eild_lmp.loadings import loading_test

    skip = {"step_at_peak", "validity", "peak_load_N", "peak_load_smoothed_N"}
    keys = []
    for k in loading_test(test).summary_keys:
        keys += [x.strip() for x in k.split(",") if x.strip() not in skip]
    return keys


def macro_table(cases: dict, test: str, valid_only: bool) -> pd.DataFrame:
    """Rows per (shape, key): mean, sd, min, max, n over the replicates."""
    keys = macro_keys(test)
    rows = []
    shapes = sorted({s for _, s in cases}, key=lambda s: math.inf if s == "inf" else float(s))
    for shape in shapes:
        runs = [r for (rep, s), r in sorted(cases.items()) if s == shape]
        if valid_only:
            runs = [r for r in runs if Validity.holds(r.summary)]
        for k in keys:
            v = np.array([r.summary.get(k) for r in runs if isinstance(r.summary.get(k), (int, float))], float)
            v = v[np.isfinite(v)]
            rows.append({"shape": shape, "key": k, "n": len(v), "mean": v.mean() if len(v) else np.nan,
                         "sd": v.std(ddof=1) if len(v) > 1 else np.nan, "min": v.min() if len(v) else np.nan,
                         "max": v.max() if len(v) else np.nan})
    return pd.DataFrame(rows)


def _cell(df, shape, key):
    r = df[(df["shape"] == shape) & (df["key"] == key)].iloc[0]
    if not r["n"]:
        return "-"
    sd = "" if not np.isfinite(r["sd"]) else f" +- {r['sd']:.3g}"
    return f"{r['mean']:.4g}{sd} (n {int(r['n'])})"


def write_macro_report(study_dir: Path, st) -> Path:
    """``macros.csv`` and ``report.md`` of a laboratory-test study."""
    from eild_lmp._io import write_csv, write_text

    first = next(iter(st.cases.values()))
    test = first.summary.get("test")
    valid = macro_table(st.cases, test, valid_only=True)
    every = macro_table(st.cases, test, valid_only=False)
    write_csv(study_dir / "macros.csv", valid.assign(cases="valid"))
    shapes = list(dict.fromkeys(valid["shape"]))
    n_valid = {s: sum(Validity.holds(r.summary) for (_, sh), r in st.cases.items()
                      if sh == s) for s in shapes}
    n_all = {s: sum(1 for (_, sh) in st.cases if sh == s) for s in shapes}
    head = "| key | " + " | ".join(f"shape {s}" for s in shapes) + " |"
    sep = "|---|" + "---|" * len(shapes)
    lines = [f"# {st.meta['study']['name']}: {test.replace('_', ' ')}", "",
             f"Base scene `{st.meta['study']['base_scene']}`, {len(st.cases)} completed cases. Mean +- standard "
             "deviation over the replicates (each its own packing and alpha_w seeds), valid cases only:", "",
             "| valid cases | " + " | ".join(f"{n_valid[s]} of {n_all[s]}" for s in shapes) + " |", sep, "", head, sep]
    lines += [f"| {k} | " + " | ".join(_cell(valid, s, k) for s in shapes) + " |" for k in macro_keys(test)]
    lines += ["", "All cases (invalid ones included):", "", head, sep]
    lines += [f"| {k} | " + " | ".join(_cell(every, s, k) for s in shapes) + " |" for k in macro_keys(test)]
    verdicts = {key: Validity.of(r.summary) for key, r in sorted(st.cases.items())}
    bad = [(key, v.reasons) for key, v in verdicts.items() if v and not v.valid]
    if bad:
        lines += ["", "Invalid cases:", ""] + [f"- replicate {k[0]} shape {k[1]}: {'; '.join(v)}" for k, v in bad]
    path = study_dir / "report.md"
    write_text(path, "\n".join(lines) + "\n")
    return path
