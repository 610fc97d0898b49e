"""The paper's claims, defined before the runs, evaluated over seed replicates (pure functions).

A claim file (``inputs/claims.toml``, versioned) lists each claim of the
paper's sections 3 and 4 with a *primary* definition and named alternatives
(variants). A definition names a metric of :mod:`eild_lmp.study.metrics`, its
parameters, the shapes it concerns, the paper's value and how the value is
compared. :func:`evaluate_claims` measures every variant on the completed
cases of a study and decides, by rules fixed here:

``kind = "range"``
    The paper gives an interval ``[lo, hi]`` (7-8 MPa). Per shape, the 95 %
    prediction interval of one new specimen (mean +- t s sqrt(1 + 1/n) over
    the replicates) must overlap it: some value the paper reports is then a
    plausible specimen of ours.
``kind = "point"``
    The paper gives one value (per shape, or one for all): it must lie inside
    that prediction interval.
``kind = "direction"``
    The paper states an effect (shape 2 is the softest, the count falls as
    the shape grows, magnitudes fall away from the rupture). Per pair of
    shapes the per-replicate paired difference ``metric(b) - metric(a)``, or
    per shape the metric against a ``threshold``, must have its 95 %
    confidence interval of the mean (mean +- t s / sqrt(n)) wholly on the
    stated side: the effect is systematic, not one specimen's.

A claim holds when every shape (or pair) it concerns holds; it is
undetermined (``None``) when a shape has fewer than two replicates with a
value. With ``combine = "max_over_min"`` a range or point claim is tested on
the per-replicate ratio of the largest to the smallest value over its shapes.
Every variant is reported; the report marks the primary one and never picks
the variant that passes.

These are the rules of version 1 (``holds``). They cannot fail at small n: a
prediction interval of three specimens is about +-5 standard deviations wide,
and "holds" then means "cannot tell". Version 2 (``verdict``, claim files of
``version = 2``, each claim with a pre-registered ``tolerance`` and its
reason) gives three verdicts that each some outcome could contradict; every
interval is the 95 % confidence interval of the mean over the replicates:

range and point claims (an equivalence test)
    The claim's region is the paper's range (or value) widened by the
    tolerance on both sides. ``"holds"`` when the interval lies inside it,
    ``"does not hold"`` when it lies wholly outside, ``"undetermined"`` when
    it straddles an edge.
direction claims (an effect of at least the tolerance)
    The threshold (0 for paired differences) moved by the tolerance in the
    stated direction is the smallest effect that counts. ``"holds"`` when
    the interval lies wholly beyond it, ``"does not hold"`` when it lies
    wholly short of it (a smaller effect, none, or the reverse),
    ``"undetermined"`` when it straddles it. With ``relative = true`` the tolerance is a
    fraction of the mean of the metric over the pair's first shape (or over
    the shape, against a threshold).

A claim holds when every shape (or pair) holds, does not hold when one does
not, and is undetermined otherwise; ``n_to_decide`` is, for an undetermined
one, the number of replicates whose interval would decide it if the mean
and standard deviation stayed as measured (None: not at this mean).
"""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from eild_lmp.errors import InputError
from eild_lmp.loadings.validity import Validity

Kind = Literal["range", "point", "direction"]


class _Definition(BaseModel):
    """The keys a claim sets and a variant may override."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    definition: str | None = None
    kind: Kind | None = None
    metric: str | None = None
    params: dict[str, Any] = Field(default_factory=dict)
    paper: Any = None
    paper_text: str | None = None
    shapes: list[str] | None = None
    pairs: list[tuple[str, str]] | None = None
    direction: Literal[">", "<"] | None = None
    threshold: float | None = None
    combine: Literal["max_over_min"] | None = None
    tolerance: float | None = Field(None, ge=0)
    relative: bool | None = None


class ClaimSpec(_Definition):
    id: str = Field(pattern=r"^[a-z0-9_]+$")
    claim: str
    source: str
    primary: str
    tolerance_reason: str | None = None
    variants: dict[str, _Definition]


class ClaimFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    version: int
    registered: str
    note: str = ""
    claim: list[ClaimSpec]


def _resolve(spec: ClaimSpec, name: str) -> dict:
    """A variant's full definition: the claim's keys with the variant's on top (params merged)."""
    base = spec.model_dump(exclude={"variants", "id", "claim", "source", "primary", "tolerance_reason"})
    over = spec.variants[name].model_dump(exclude_unset=True)
    params = {**base.get("params", {}), **over.pop("params", {})}
    return {**base, **over, "params": params}


def _check(spec: ClaimSpec, name: str, d: dict, where: str) -> None:
    from eild_lmp.study.metrics import METRICS

    def bad(msg):
        raise InputError(f"claim {spec.id!r}, variant {name!r}: {msg}", where)

    if d["metric"] not in METRICS:
        bad(f"unknown metric {d['metric']!r} (one of {sorted(METRICS)})")
    sig = inspect.signature(METRICS[d["metric"]])
    unknown = set(d["params"]) - set(list(sig.parameters)[1:])
    if unknown:
        bad(f"metric {d['metric']} takes no parameter {sorted(unknown)}")
    if not d["definition"]:
        bad("has no definition text")
    if d["kind"] is None:
        bad("has no kind")
    if d["kind"] == "direction":
        if d["direction"] is None:
            bad("a direction claim needs direction = '>' or '<'")
        if (d["pairs"] is None) == (d["threshold"] is None):
            bad("a direction claim needs either pairs (paired differences) or a threshold")
    else:
        if d["paper"] is None:
            bad("needs the paper's value")
        if d["kind"] == "range" and not (isinstance(d["paper"], list) and len(d["paper"]) == 2):
            bad("a range claim's paper value is [lo, hi]")
        if d["shapes"] is None:
            bad("needs the shapes it concerns")


def load_claims(path: str | Path) -> ClaimFile:
    """Read and check a claim file; every variant must name a known metric and its parameters.

    Raises
    ------
    InputError
        The file is missing, not TOML, or a claim is malformed (the claim and key are named).
    """
    from eild_lmp.scene import load_validated

    path = Path(path)
    cf = load_validated(path, "claims file", ClaimFile)
    seen = set()
    for spec in cf.claim:
        if spec.id in seen:
            raise InputError(f"claim id {spec.id!r} appears twice", str(path))
        seen.add(spec.id)
        if cf.version >= 2 and (spec.tolerance is None or not spec.tolerance_reason):
            raise InputError(f"claim {spec.id!r}: a version-2 claim file gives every claim a tolerance and a "
                             "tolerance_reason, registered before the runs", str(path))
        if spec.primary not in spec.variants:
            raise InputError(f"claim {spec.id!r}: primary {spec.primary!r} is not one of its variants "
                             f"{sorted(spec.variants)}", str(path))
        for name in spec.variants:
            _check(spec, name, _resolve(spec, name), str(path))
    return cf


# ---------------------------------------------------------------------- statistics
def interval_stats(values, level: float = 0.95) -> dict:
    """Mean, standard deviation, CI of the mean and prediction interval of one more value.

    Student's t with ``n - 1`` degrees of freedom; intervals are None for fewer than two values.
    ``level`` is the intervals' coverage (the keys keep their names ``ci95``/``pi95``: the
    claims use 0.95; a test asking whether one more run belongs to an ensemble may ask 0.99).
    """
    from scipy.stats import t

    v = np.array([x for x in values if x is not None and np.isfinite(x)], float)
    n = len(v)
    out = {"n": int(n), "mean": float(v.mean()) if n else None, "sd": None, "ci95": None, "pi95": None,
           "values": [float(x) for x in v]}
    if n >= 2:
        sd = float(v.std(ddof=1))
        q = float(t.ppf(0.5 + level / 2, n - 1))
        out.update(sd=sd, ci95=[out["mean"] - q * sd / math.sqrt(n), out["mean"] + q * sd / math.sqrt(n)],
                   pi95=[out["mean"] - q * sd * math.sqrt(1 + 1 / n), out["mean"] + q * sd * math.sqrt(1 + 1 / n)])
    return out


def _paper_for(paper, shape: str):
    return paper.get(shape) if isinstance(paper, dict) else paper


def _holds_value(kind: str, paper, st: dict) -> bool | None:
    if st["pi95"] is None:
        return None
    lo, hi = st["pi95"]
    if kind == "range":
        return bool(hi >= paper[0] and lo <= paper[1])
    return bool(lo <= paper <= hi)


def _holds_direction(direction: str, st: dict, threshold: float = 0.0) -> bool | None:
    if st["ci95"] is None:
        return None
    lo, hi = st["ci95"]
    return bool(lo > threshold) if direction == ">" else bool(hi < threshold)


HOLDS, FAILS, UNDETERMINED = "holds", "does not hold", "undetermined"


def _half_width(sd: float, n: int) -> float:
    from scipy.stats import t

    return float(t.ppf(0.975, n - 1)) * sd / math.sqrt(n)


def replicates_to_decide(st: dict, distance: float, n_max: int = 10000) -> int | None:
    """The fewest replicates whose 95 % CI half-width falls below ``distance`` at the measured sd.

    None when ``distance <= 0`` (the mean sits on a decision boundary) or beyond ``n_max``.
    """
    if st.get("sd") is None or distance <= 0:
        return None
    if st["sd"] == 0:
        return 2
    lo, hi = 2, n_max
    if _half_width(st["sd"], hi) >= distance:
        return None
    while lo < hi:  # the half-width falls with n
        mid = (lo + hi) // 2
        if _half_width(st["sd"], mid) < distance:
            hi = mid
        else:
            lo = mid + 1
    return lo


def verdict_region(st: dict, region: tuple[float, float]) -> tuple[str, int | None]:
    """Version 2, range and point claims: the CI95 against the claim's region ``[lo, hi]``.

    Returns the verdict and, when undetermined, the replicates that would decide it.
    """
    if st["ci95"] is None:
        return UNDETERMINED, None
    (lo, hi), (rlo, rhi), m = st["ci95"], region, st["mean"]
    if rlo <= lo and hi <= rhi:
        return HOLDS, None
    if hi < rlo or lo > rhi:
        return FAILS, None
    inside = rlo <= m <= rhi
    return UNDETERMINED, replicates_to_decide(st, min(m - rlo, rhi - m) if inside else max(rlo - m, m - rhi))


def verdict_direction(st: dict, direction: str, threshold: float, tolerance: float) -> tuple[str, int | None]:
    """Version 2, direction claims: the CI95 against the smallest effect that counts (threshold + tolerance)."""
    if st["ci95"] is None:
        return UNDETERMINED, None
    sign = 1.0 if direction == ">" else -1.0
    lo, hi = sorted((sign * st["ci95"][0], sign * st["ci95"][1]))  # as if the claim were ">"
    edge = sign * threshold + tolerance
    if lo > edge:
        return HOLDS, None
    if hi < edge:
        return FAILS, None
    return UNDETERMINED, replicates_to_decide(st, abs(sign * st["mean"] - edge))


def _combine(parts) -> tuple[str, int | None]:
    """A claim's v2 verdict from its shapes' or pairs' ``(verdict, n_to_decide)``."""
    parts = list(parts)
    verdicts = [v for v, _ in parts]
    if FAILS in verdicts:
        return FAILS, None
    if parts and all(v == HOLDS for v in verdicts):
        return HOLDS, None
    need = [n for v, n in parts if v == UNDETERMINED]
    return UNDETERMINED, (None if not need or any(n is None for n in need) else max(need))


def _all(verdicts) -> bool | None:
    verdicts = list(verdicts)
    if any(v is False for v in verdicts):
        return False
    if not verdicts or any(v is None for v in verdicts):
        return None
    return True


def evaluate_claims(claims: ClaimFile, runs: dict[tuple[int, str], Any], cases: str = "valid") -> list[dict]:
    """Every variant of every claim measured on a study's runs.

    Parameters
    ----------
    claims
        A checked claim file.
    runs
        ``{(replicate, shape label): RunResults}`` of the completed cases.
    cases
        ``"valid"``: only the runs whose ``summary["validity"]["valid"]`` is true (an invalid
        flexural test measures no flexural property); ``"all"``: every completed run.

    Returns
    -------
    list of dict
        One entry per claim and variant: ``id``, ``claim``, ``source``, ``paper``, ``definition``,
        ``variant``, ``primary``, ``kind``, ``cases``, ``per_shape`` (``{shape: interval_stats + holds}``,
        with ``verdict`` and ``n_to_decide`` under version 2), ``pairs`` (direction claims with pairs),
        ``n_excluded_invalid``, ``holds`` (version 1), ``verdict`` and ``n_to_decide`` (version 2; None
        without a tolerance), ``tolerance``, ``relative``, ``tolerance_reason``.
    """
    from eild_lmp.study.metrics import METRICS

    if cases not in ("valid", "all"):
        raise ValueError(f"cases must be 'valid' or 'all', got {cases!r}")
    use = {k: r for k, r in runs.items()
           if cases == "all" or Validity.holds(r.summary)}
    excluded = {}
    for (_, shape), r in runs.items():
        if (_, shape) not in use:
            excluded[shape] = excluded.get(shape, 0) + 1
    reps = sorted({rep for rep, _ in runs})
    cache: dict = {}

    def value(metric, params, rep, shape):
        key = (metric, tuple(sorted(params.items())), rep, shape)
        if key not in cache:
            r = use.get((rep, shape))
            cache[key] = None if r is None else METRICS[metric](r, **params)
        return cache[key]

    out = []
    for spec in claims.claim:
        for name in spec.variants:
            d = _resolve(spec, name)
            entry = {"id": spec.id, "claim": spec.claim, "source": spec.source,
                     "paper": d["paper"], "paper_text": d["paper_text"], "definition": d["definition"], "variant": name,
                     "primary": name == spec.primary, "kind": d["kind"], "metric": d["metric"],
                     "params": d["params"], "direction": d["direction"], "threshold": d["threshold"],
                     "cases": cases, "per_shape": {}, "pairs": None}
            if entry["paper_text"] is None and d["kind"] == "direction":
                entry["paper_text"] = (f"paired difference {d['direction']} 0" if d["pairs"]
                                       else f"{d['metric']} {d['direction']} {d['threshold']:g}")
            shapes = d["shapes"] or sorted({s for pair in (d["pairs"] or []) for s in pair})
            entry["n_excluded_invalid"] = {s: excluded.get(s, 0) for s in shapes}
            series = {s: {rep: value(d["metric"], d["params"], rep, s) for rep in reps} for s in shapes}
            tol = d["tolerance"]
            entry.update(tolerance=tol, relative=bool(d["relative"]), tolerance_reason=spec.tolerance_reason)

            def v2_direction(st, reference, threshold=0.0):
                if tol is None:
                    return None
                t = tol * abs(reference) if d["relative"] and reference is not None else tol
                st["verdict"], st["n_to_decide"] = verdict_direction(st, d["direction"], threshold, t)
                return st["verdict"], st["n_to_decide"]

            def v2_region(st, paper):
                if tol is None or paper is None:
                    return None
                lo, hi = (paper if isinstance(paper, list) else (paper, paper))
                st["verdict"], st["n_to_decide"] = verdict_region(st, (lo - tol, hi + tol))
                return st["verdict"], st["n_to_decide"]

            if d["kind"] == "direction" and d["pairs"]:
                entry["pairs"] = {}
                for s in shapes:
                    entry["per_shape"][s] = interval_stats(series[s].values())
                parts = []
                for a, b in d["pairs"]:
                    diffs = [series[b][rep] - series[a][rep] for rep in reps
                             if series[a][rep] is not None and series[b][rep] is not None]
                    st = interval_stats(diffs)
                    st["holds"] = _holds_direction(d["direction"], st)
                    parts.append(v2_direction(st, entry["per_shape"][a]["mean"]))
                    entry["pairs"][f"{b} - {a}"] = st
                entry["holds"] = _all(p["holds"] for p in entry["pairs"].values())
            elif d["kind"] == "direction":
                parts = []
                for s in shapes:
                    st = interval_stats(series[s].values())
                    st["holds"] = _holds_direction(d["direction"], st, d["threshold"])
                    parts.append(v2_direction(st, st["mean"], d["threshold"]))
                    entry["per_shape"][s] = st
                entry["holds"] = _all(st["holds"] for st in entry["per_shape"].values())
            elif d["combine"] == "max_over_min":
                vals = []
                for rep in reps:
                    v = [series[s][rep] for s in shapes]
                    if all(x is not None and x > 0 for x in v):
                        vals.append(max(v) / min(v))
                st = interval_stats(vals)
                st["holds"] = _holds_value(d["kind"], d["paper"], st)
                parts = [v2_region(st, d["paper"])]
                entry["per_shape"]["max/min over " + ", ".join(shapes)] = st
                entry["holds"] = st["holds"]
            else:
                parts = []
                for s in shapes:
                    st = interval_stats(series[s].values())
                    paper = _paper_for(d["paper"], s)
                    st["holds"] = None if paper is None else _holds_value(d["kind"], paper, st)
                    parts.append(v2_region(st, paper))
                    entry["per_shape"][s] = st
                entry["holds"] = _all(st["holds"] for st in entry["per_shape"].values())
            parts = [p for p in parts if p is not None]
            entry["verdict"], entry["n_to_decide"] = _combine(parts) if tol is not None else (None, None)
            out.append(entry)
    return out


__all__ = ["ClaimFile", "ClaimSpec", "load_claims", "evaluate_claims", "interval_stats", "verdict_region",
           "verdict_direction", "replicates_to_decide", "HOLDS", "FAILS", "UNDETERMINED"]
