"""Table 1's macro-properties per Weibull shape, from the three laboratory-test studies (issue 16).

    mpirun -np 2 eild-lmp study inputs/macros_ucs_cylinder.toml --out runs/macros_ucs_cylinder --replicates 3
    (the same for macros_brazilian_disc and macros_direct_tension_prism)
    python benchmarks/macro_table.py runs/macros_ucs_cylinder runs/macros_brazilian_disc runs/macros_direct_tension_prism

Prints one markdown table: mean +- sd over the replicates (valid cases; the count of
valid cases beside each test), and the ratios UCS / sigma_t and UCS / BTS of the means.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from eild_lmp.loadings.validity import Validity

ROWS = [("ucs", "young_modulus_GPa", "E (UCS, tangent) GPa"), ("ucs", "poisson_ratio", "Poisson's ratio"),
        ("ucs", "ucs_MPa", "UCS MPa"), ("ucs", "sigma_ci_MPa", "sigma_ci MPa"), ("ucs", "sigma_cd_MPa", "sigma_cd MPa"),
        ("direct_tension", "tensile_strength_MPa", "sigma_t (direct tension) MPa"),
        ("direct_tension", "young_modulus_GPa", "E (tension) GPa"), ("brazilian", "bts_MPa", "BTS MPa")]


def main(dirs: list[str]) -> int:
    from eild_lmp.study.results import load_study

    by_test = {}
    for d in dirs:
        st = load_study(d)
        test = next(iter(st.cases.values())).summary["test"]
        by_test[test] = st.cases
    shapes = ["2", "4", "6", "inf"]

    def values(test, key, shape, valid=True):
        out = []
        for (_, s), r in by_test.get(test, {}).items():
            if s != shape or (valid and not Validity.holds(r.summary)):
                continue
            v = r.summary.get(key)
            if isinstance(v, (int, float)) and math.isfinite(v):
                out.append(v)
        return np.array(out)

    print("| macro-property | " + " | ".join(f"shape {s}" for s in shapes) + " |")
    print("|---|" + "---|" * len(shapes))
    for test in by_test:
        n = [f"{sum(Validity.holds(r.summary) for (_, s), r in by_test[test].items() if s == sh)}"
             f" of {sum(1 for (_, s) in by_test[test] if s == sh)}" for sh in shapes]
        print(f"| valid {test.replace('_', ' ')} cases | " + " | ".join(n) + " |")
    means = {}
    for test, key, label in ROWS:
        cells = []
        for sh in shapes:
            v = values(test, key, sh, valid=test != "brazilian")
            means[(key, test, sh)] = v.mean() if len(v) else float("nan")
            cells.append("-" if not len(v) else f"{v.mean():.3g}" + (f" +- {v.std(ddof=1):.2g}" if len(v) > 1 else ""))
        note = " (all cases, valid or not: docs/labtests.md)" if test == "brazilian" else ""
        print(f"| {label}{note} | " + " | ".join(cells) + " |")
    for other, okey, label in (("direct_tension", "tensile_strength_MPa", "UCS / sigma_t"), ("brazilian", "bts_MPa", "UCS / BTS")):
        print(f"| {label} | " + " | ".join(f"{means[('ucs_MPa', 'ucs', s)] / means[(okey, other, s)]:.3g}" for s in shapes)
              + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
