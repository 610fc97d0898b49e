"""The failure envelope of a material: one specimen in UCS and in triaxial compression at several confinements.

``eild-lmp envelope SCENE --confining 0,5,10,20 --out DIR`` derives one case per confinement
(and per replicate) from a triaxial scene: ``0`` is the UCS test of the same specimen, every
other value the triaxial test at that ``confining_MPa``. The cases run on MPI rank groups
(:mod:`eild_lmp.batch`), each into ``DIR/p<confinement>_rep<NN>``; the valid ones are fitted
with Mohr-Coulomb and Hoek-Brown (:mod:`eild_lmp.labtests.envelope`) into ``DIR/envelope.json`` and
``DIR/envelope.png``.
A directory is resumable: a completed case is skipped, one with a checkpoint resumed.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Sequence

from eild_lmp._io import write_text
from eild_lmp.batch import RankGroups, offset_seeds, run_case
from eild_lmp.errors import InputError, OutputExistsError
from eild_lmp.labtests.envelope import fit_hoek_brown, fit_mohr_coulomb
from eild_lmp.loadings.triaxial import envelope_loading
from eild_lmp.loadings.validity import Validity
from eild_lmp.rundir import ended_summary
from eild_lmp.scene import Scene, as_resolved_now, load_scene, merge_updates, scene_from_dict


def case_label(confining: float, replicate: int) -> str:
    """``p5_rep00``: a case's directory name."""
    return f"p{confining:g}_rep{replicate:02d}"


def envelope_cases(scene: Scene, confinements: Sequence[float], replicates: int = 1,
                   source: str = "scene") -> dict[str, Scene]:
    """The case scenes of an envelope by their labels: a UCS case at 0, a triaxial one at every other value [MPa].

    Raises
    ------
    InputError
        A scene that is neither triaxial nor UCS, a confinement below 0 or repeated, fewer than two.
    """
    try:
        envelope_loading(scene.loading.test, 1.0)
    except ValueError as err:
        raise InputError(str(err), source) from None
    if replicates < 1:
        raise InputError(f"--replicates must be at least 1, got {replicates}", source)
    values = [float(p) for p in confinements]
    if len(values) < 2 or len(set(values)) != len(values) or any(not math.isfinite(p) or p < 0 for p in values):
        raise InputError(f"--confining needs two or more distinct confinements >= 0 [MPa], got {confinements}", source)
    base = scene.to_toml_dict()
    out = {}
    for k in range(replicates):
        for p in sorted(values):
            data = offset_seeds(merge_updates(json.loads(json.dumps(base)),
                                              {"loading": envelope_loading(scene.loading.test, p)}), k)
            label = case_label(p, k)
            data["name"] = f"{scene.name}_{label}"
            data["description"] = f"envelope of {scene.name}: " + (
                "UCS" if p == 0 else f"triaxial at {p:g} MPa") + f", replicate {k}"
            out[label] = scene_from_dict(data, source=f"{source} (envelope case {label})")
    return out


def cost_order(cases: dict[str, Scene]) -> list[tuple[str, Scene]]:
    """The cases costliest first, for dealing to rank groups in turn: the highest confinement first.

    A run's length grows with its confinement (a higher peak is reached later and more bonds
    break before it; 185 s at 0 MPa against 1 721 s at 20 MPa, docs/labtests.md), so dealt in
    replicate order one group would get every other confinement's cases.
    """
    def confinement(item: tuple[str, Scene]) -> float:
        return float(getattr(item[1].loading, "confining_MPa", 0.0))

    return sorted(cases.items(), key=confinement, reverse=True)


def prepare_envelope_dir(out: Path, cases: dict[str, Scene]) -> None:
    """Create the envelope's directory, or check that an existing one holds these cases.

    Raises
    ------
    OutputExistsError
        ``out`` is not empty and not an envelope directory, or holds a case of the same label with
        another scene.
    """
    marker = out / "envelope_cases.json"
    want = {k: json.loads(json.dumps(s.to_toml_dict())) for k, s in cases.items()}
    if out.exists():
        if not out.is_dir():
            raise OutputExistsError(f"{out} exists and is not a directory")
        if marker.is_file():
            have = json.loads(marker.read_text())
            # a case written by an earlier version, as this one resolves it (a key added since takes its default)
            differ = sorted(k for k in set(want) & set(have)
                            if want[k] != json.loads(json.dumps(as_resolved_now(have[k]))))
            if differ:
                raise OutputExistsError(f"{out} holds another envelope (case {differ[0]} differs); choose another --out")
            want = {**have, **want}
        elif any(out.iterdir()):
            raise OutputExistsError(f"{out} exists, is not empty and is not an envelope directory")
    out.mkdir(parents=True, exist_ok=True)
    write_text(marker, json.dumps(want, indent=1, sort_keys=True) + "\n")


def strength_point(summary: dict[str, Any]) -> tuple[float, float] | None:
    """``(sigma_3, sigma_1)`` at the peak of a completed UCS or triaxial run [MPa], None without one."""
    if summary.get("status") != "completed":
        return None
    if "sigma1_peak_MPa" in summary:
        return float(summary["confining_MPa"]), float(summary["sigma1_peak_MPa"])
    if "ucs_MPa" in summary:
        return 0.0, float(summary["ucs_MPa"])
    return None


def fit_envelope(summaries: dict[str, dict[str, Any] | None]) -> dict[str, Any]:
    """The envelope of the valid runs: the points, Mohr-Coulomb and Hoek-Brown fits (or why not)."""
    points, excluded = [], {}
    for label, s in sorted(summaries.items()):
        pt = strength_point(s or {})
        v = Validity.of(s)
        if pt is None:
            excluded[label] = (s or {}).get("status", "missing")
        elif not (v and v.valid):
            excluded[label] = v.describe() if v else "invalid: no validity"
        else:
            points.append({"case": label, "sigma3_MPa": pt[0], "sigma1_MPa": pt[1]})
    out: dict[str, Any] = {"points": points, "excluded": excluded}
    s3 = [p["sigma3_MPa"] * 1e6 for p in points]
    s1 = [p["sigma1_MPa"] * 1e6 for p in points]
    for name, fit in (("mohr_coulomb", fit_mohr_coulomb), ("hoek_brown", fit_hoek_brown)):
        try:
            f = fit(s3, s1)
        except InputError as err:
            out[name] = {"error": str(err)}
            continue
        if name == "mohr_coulomb":
            out[name] = {"friction_deg": f.friction_deg, "friction_se_deg": _num(f.friction_se_deg),
                         "cohesion_MPa": f.cohesion_Pa / 1e6, "cohesion_se_MPa": _num(f.cohesion_se_Pa / 1e6),
                         "sigma_c_MPa": f.sigma_c_Pa / 1e6, "slope_k": f.k, "r2": _num(f.r2), "n": f.n}
        else:
            out[name] = {"m_i": f.m_i, "m_i_se": _num(f.m_i_se), "sigma_ci_MPa": f.sigma_ci_Pa / 1e6,
                         "sigma_ci_se_MPa": _num(f.sigma_ci_se_Pa / 1e6), "r2": _num(f.r2), "n": f.n}
    return out


def _num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def run_envelope(scene_file: str | Path, confinements: Sequence[float], out: str | Path, replicates: int = 1,
                 ranks_per_case: int = 1, checkpoint_every: int | None = None,
                 retry_failed: bool = False) -> dict[str, Any]:
    """Run an envelope's cases (every rank calls this) and fit them; the envelope (on every rank).

    Every case scene is derived and checked, and the directory claimed, before the first case runs.
    """
    from eild_lmp.lammps.runtime import collective
    from eild_lmp.run.runner import check_checkpoint_interval

    check_checkpoint_interval(checkpoint_every)
    scene = load_scene(scene_file)
    cases = envelope_cases(scene, confinements, replicates, source=str(scene_file))
    out = Path(out)
    with RankGroups(ranks_per_case, f"envelope {scene.name}") as rg:
        collective(lambda: prepare_envelope_dir(out, cases), rg.world)
        statuses = {label: run_case(case, out / label, rg.comm, rg.say, label, checkpoint_every=checkpoint_every,
                                    retry_failed=retry_failed) for label, case in rg.mine(cost_order(cases))}
        merged = rg.gather(statuses)

        def conclude():
            result = fit_envelope({label: ended_summary(out / label) for label in cases})
            result["statuses"] = {label: merged.get(label, "missing") for label in cases}
            write_text(out / "envelope.json", json.dumps(result, indent=1) + "\n")
            if result["points"]:
                from eild_lmp.viz.plots import envelope, save

                save(envelope(result), out / "envelope.png")
            return result

        # through collective: a fit or a figure that fails on rank 0 must not leave the others waiting
        return collective(conclude, rg.world)


def envelope_lines(env: dict[str, Any]) -> list[str]:
    """The envelope as lines of text: the points, then each fit."""
    lines = ["  case            sigma_3 MPa  sigma_1 MPa"]
    lines += [f"  {p['case']:<14s}  {p['sigma3_MPa']:11.3f}  {p['sigma1_MPa']:11.3f}" for p in env["points"]]
    lines += [f"  {k:<14s}  excluded: {v}" for k, v in env["excluded"].items()]
    mc, hb = env["mohr_coulomb"], env["hoek_brown"]

    def se(v):
        return "n/a" if v is None else f"{v:.3g}"

    lines.append("  Mohr-Coulomb    " + (mc["error"] if "error" in mc else
                 f"phi {mc['friction_deg']:.2f} deg (se {se(mc['friction_se_deg'])}), c {mc['cohesion_MPa']:.3f} MPa "
                 f"(se {se(mc['cohesion_se_MPa'])}), r2 {se(mc['r2'])}, {mc['n']} points"))
    lines.append("  Hoek-Brown      " + (hb["error"] if "error" in hb else
                 f"m_i {hb['m_i']:.2f} (se {se(hb['m_i_se'])}), sigma_ci {hb['sigma_ci_MPa']:.3f} MPa "
                 f"(se {se(hb['sigma_ci_se_MPa'])}), r2 {se(hb['r2'])}, {hb['n']} points"))
    return lines


__all__ = ["case_label", "envelope_cases", "cost_order", "prepare_envelope_dir", "strength_point",
           "fit_envelope", "run_envelope", "envelope_lines"]
