"""The study report: the paper's figures, its claims against our numbers, run times.

``write_report(STUDY_DIR)`` reads the completed cases of a study directory
(:func:`eild_lmp.results.load_study`), draws figures 3-13 into
``STUDY_DIR/figures/``, and writes ``report.md`` and ``report.html``. The
claims table is computed by :func:`claims`, a pure function of the cases:
each row gives the paper's value, ours, the criterion used and the verdict.
The verdict is a measurement: where ours differs, the table says so.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .results import RunResults, load_study

#: the Yade reference of the paper-size beam, read (never copied) when ../shared is present
YADE_PAPER_SIZE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "yade" / "paper_size" / "runs"


@dataclass
class Claim:
    """One row of the claims table."""

    claim: str
    paper: str
    ours: str
    criterion: str
    verdict: str  # "holds", "differs", "n/a"


def _fmt(x, f="{:.3g}") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f.format(x)


def _per_shape(cases, fn, f="{:.3g}") -> str:
    return ", ".join(f"{k}: {_fmt(fn(r), f)}" for k, r in cases.items())


def _verdict(ok) -> str:
    return "n/a" if ok is None else ("holds" if ok else "differs")


def _ae(r: RunResults, key, default=None):
    return (r.ae_summary or {}).get(key, default)


def _b_value(r: RunResults):
    return ((r.ae_summary or {}).get("b_value", {}).get("aki", {}) or {}).get("b")


def _on_plane_share(r: RunResults, min_breaks: int) -> float | None:
    from .study_figures import rupture_plane

    if r.events is None:
        return None
    big = r.events[r.events["n_breaks"] >= min_breaks]
    band = rupture_plane(r)
    if not len(big) or band is None:
        return None
    # the band is widened by one mean particle diameter: an event's centroid can sit at a bond's edge
    d = 2 * float(r.particles["r_m"].mean())
    x = big["x_m"].to_numpy()
    return float(np.mean((x >= band[0] - d) & (x <= band[1] + d)))


def claims(cases: dict[str, RunResults], figure_shape: str = "4", min_breaks: int = 10) -> list[Claim]:
    """The paper's claims, our values and whether they hold.

    Parameters
    ----------
    cases
        ``{shape label: RunResults}`` of a study, increasing shape (``"inf"`` last).
    figure_shape
        The shape the paper quotes single values for (4).
    min_breaks
        Breaks that make an event a rupture event.
    """
    out: list[Claim] = []
    within = lambda v, lo, hi: None if v is None else bool(lo <= v <= hi)  # noqa: E731

    d = {k: r.summary.get("deflection_at_peak_mm") for k, r in cases.items()}
    out.append(Claim("Peak load at 0.15-0.2 mm deflection", "0.15-0.2 mm", _per_shape(cases, lambda r: r.summary.get("deflection_at_peak_mm"), "{:.3f}") + " mm",
                     "every shape in [0.15, 0.20] mm", _verdict(all(within(v, 0.15, 0.20) for v in d.values()))))

    st = {k: r.summary.get("tensile_strength_MPa") for k, r in cases.items()}
    out.append(Claim("Tensile strength 7-8 MPa for all shapes", "7-8 MPa",
                     _per_shape(cases, lambda r: r.summary.get("tensile_strength_MPa"), "{:.2f}") + " MPa",
                     "every shape in [7, 8] MPa (3PS/2BH^2 of the raw peak)",
                     _verdict(all(within(v, 7.0, 8.0) for v in st.values()))))

    k_load = {k: r.initial_stiffness_N_mm() for k, r in cases.items()}
    ok = None
    if "2" in k_load and len(k_load) > 1:
        ok = all(k_load["2"] < v for k, v in k_load.items() if k != "2")
    out.append(Claim("Lower stiffness for shape 2", "shape 2 softest",
                     ", ".join(f"{k}: {v / 1e3:.1f}" for k, v in k_load.items()) + " kN/mm",
                     "slope of load-deflection between 20 and 60 % of the peak is lowest for shape 2",
                     _verdict(ok)))

    f = cases.get(figure_shape)
    mm = _ae(f, "magnitude_mean") if f else None
    out.append(Claim(f"Mean AE magnitude (shape {figure_shape})", "-12", _fmt(mm, "{:.2f}"), "within +-0.5",
                     _verdict(None if mm is None else abs(mm + 12.0) <= 0.5)))
    mx = _ae(f, "magnitude_max") if f else None
    out.append(Claim(f"Maximum AE magnitude (shape {figure_shape})", "-6.8", _fmt(mx, "{:.2f}"), "within +-0.5",
                     _verdict(None if mx is None else abs(mx + 6.8) <= 0.5)))
    b = _b_value(f) if f else None
    out.append(Claim(f"b-value (shape {figure_shape})", "0.84",
                     _fmt(b, "{:.2f}") + " (Aki, Mc by maximum curvature)", "within +-0.1",
                     _verdict(None if b is None else abs(b - 0.84) <= 0.1)))

    fr = {k: (_ae(r, "frac_90_95"), _ae(r, "frac_95_100"), _ae(r, "n_at_90_100")) for k, r in cases.items()}
    ok = [within(a, 0.30, 0.40) and within(c, 0.60, 0.70) for a, c, _ in fr.values() if a is not None]
    out.append(Claim("Of the AE at 90-100 % of the peak load: 30-40 % at 90-95 %, 60-70 % at 95-100 %",
                     "30-40 % / 60-70 %",
                     ", ".join(f"{k}: {_fmt(a and 100 * a, '{:.0f}')} / {_fmt(c and 100 * c, '{:.0f}')} % (n {n})"
                               for k, (a, c, n) in fr.items()),
                     "every shape with events in both ranges (pre-peak events, raw load)",
                     _verdict(all(ok) if ok else None)))

    n_ev = [len(r.events) if r.events is not None else None for r in cases.values()]
    ok = None if None in n_ev or len(n_ev) < 2 else all(a > b for a, b in zip(n_ev, n_ev[1:]))
    out.append(Claim("AE count falls as the shape parameter grows", "decreasing",
                     ", ".join(f"{k}: {n}" for k, n in zip(cases, n_ev)), "strictly decreasing with the shape",
                     _verdict(ok)))

    ipz = {k: _ae(r, "ipz_width_mm") for k, r in cases.items()}
    out.append(Claim("IPZ width 30-40 mm for shape 2", "30-40 mm", _fmt(ipz.get("2"), "{:.1f}") + " mm",
                     "in [30, 40] mm (90 % of the pre-peak events at >= 95 % of the peak)",
                     _verdict(within(ipz.get("2"), 30, 40))))
    out.append(Claim("IPZ width <= 5 mm for shape inf", "<= 5 mm", _fmt(ipz.get("inf"), "{:.1f}") + " mm",
                     "<= 5 mm", _verdict(None if ipz.get("inf") is None else ipz["inf"] <= 5.0)))

    share = {k: _on_plane_share(r, min_breaks) for k, r in cases.items()}
    vals = [v for v in share.values() if v is not None]
    out.append(Claim(f"Events with >= {min_breaks} breaks lie on the rupture plane", "on the plane",
                     ", ".join(f"{k}: {_fmt(v and 100 * v, '{:.0f}')} %" for k, v in share.items()),
                     "share inside the band of 90 % of the post-peak breaks (+- one diameter) >= 80 % for every shape with such events",
                     _verdict(all(v >= 0.8 for v in vals) if vals else None)))

    r2 = {k: (_ae(r, "rupture", {}) or {}).get("r2") for k, r in cases.items()}
    vals = [v for k, v in r2.items() if v is not None and _ae(cases[k], "n_rupture_events", 0) >= 3]
    out.append(Claim("Their magnitude is linear in log(breaks)", "linear",
                     ", ".join(f"{k}: r2 {_fmt(v, '{:.2f}')}" for k, v in r2.items()),
                     "r2 >= 0.8 for every shape with >= 3 such events", _verdict(all(v >= 0.8 for v in vals) if vals else None)))

    paper_counts = {"2": 19, "4": 12, "6": 5}
    ours = {k: _ae(cases[k], "n_rupture_events") for k in paper_counts if k in cases}
    ok = None
    if len(ours) == 3 and None not in ours.values():
        o = [ours[k] for k in ("2", "4", "6")]
        ok = o[0] > o[1] > o[2] and all(
            paper_counts[k] / 1.5 <= ours[k] <= paper_counts[k] * 1.5 for k in paper_counts)
    out.append(Claim(f"19 / 12 / 5 events with >= {min_breaks} breaks, shapes 2 / 4 / 6", "19 / 12 / 5",
                     " / ".join(str(ours.get(k, "-")) for k in ("2", "4", "6")),
                     "same decreasing order and each within a factor 1.5", _verdict(ok)))
    return out


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    esc = lambda s: str(s).replace("|", "\\|")  # noqa: E731
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(esc(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _yade_reference() -> str:
    if not YADE_PAPER_SIZE.is_dir():
        return ""
    rows = []
    for d in sorted(YADE_PAPER_SIZE.iterdir()):
        p = d / "summary.json"
        if not p.is_file():
            continue
        s = json.loads(p.read_text())
        rows.append([d.name, str(s.get("n_spheres")), _fmt(s.get("peak_load_N"), "{:.0f}"),
                     _fmt(s.get("defl_at_peak_mm"), "{:.3f}"), _fmt(s.get("tensile_strength_MPa"), "{:.2f}"),
                     str(s.get("n_ae_events")), _fmt(s.get("ae_mag_mean"), "{:.2f}"), _fmt(s.get("ae_mag_max"), "{:.2f}"),
                     _fmt(s.get("wall_s"), "{:.0f}")])
    if not rows:
        return ""
    return ("\n## The Yade reference of the paper-size beam\n\n"
            "Yade 2023.02a, JCFpm, its own packing (read from `../shared/reference/yade/paper_size/`; "
            "another packing and alpha_w draw than ours, so a context, not a target):\n\n"
            + _md_table(["run", "spheres", "peak N", "deflection at peak mm", "strength MPa", "AE events",
                         "mean M", "max M", "wall s"], rows) + "\n")


def write_report(study_dir: str | Path) -> Path:
    """Draw the figures and write ``report.md`` and ``report.html`` of a study directory.

    Returns
    -------
    Path
        ``report.html``.

    Raises
    ------
    InputError
        Not a study directory or no completed case.
    """
    import markdown

    from . import plots
    from . import study_figures as sf

    study_dir = Path(study_dir)
    cases = load_study(study_dir)
    if not cases:
        raise InputError(f"{study_dir} has no completed case to report on")
    meta = json.loads((study_dir / "study.json").read_text())
    fshape = str(meta["study"].get("figure_shape", "4"))
    if fshape not in cases:
        fshape = next(iter(cases))
    figdir = study_dir / "figures"
    figdir.mkdir(exist_ok=True)
    figs = {
        "fig03_alpha_pdfs.png": ("Fig. 3: Weibull densities of alpha_w and the drawn values", sf.alpha_distributions(cases)),
        "fig04_bond_strengths.png": ("Fig. 4: bond tensile strengths", sf.bond_strengths(cases)),
        "fig06a_load_deflection.png": ("Fig. 6a: load against deflection", sf.load_deflection(cases)),
        "fig07_load_ae_count.png": ("Fig. 7: load and cumulative AE count against time", sf.load_and_ae_count(cases)),
        "fig08_magnitudes.png": ("Fig. 8: AE magnitude distributions and b-values", sf.magnitude_distributions(cases)),
        "fig09_ae_locations.png": ("Fig. 9: AE at 90-95 % (triangles) and 95-100 % (circles) of the peak load",
                                   sf.ae_locations(cases)),
        "fig10_magnitude_map.png": (f"Fig. 10: AE magnitudes and broken bonds, shape {fshape}",
                                    sf.magnitude_map(cases[fshape])),
    }
    for label, r in cases.items():
        figs[f"fig11-13_rupture_shape{label}.png"] = (
            f"Figs. 11-13: events with >= 10 breaks and magnitude against breaks, shape {label}", sf.rupture_events(r))
    for name, (_, fig) in figs.items():
        plots.save(fig, figdir / name)

    scale = meta.get("scale")
    cl = claims(cases, figure_shape=fshape)
    holds = sum(c.verdict == "holds" for c in cl)
    differs = sum(c.verdict == "differs" for c in cl)
    first = next(iter(cases.values()))
    md = [f"# {meta['study']['name']}: the paper's shape-parameter study, measured\n",
          meta["study"].get("description", ""), "",
          f"Specimen: {first.summary['specimen'].get('packing_source', '')}; "
          f"{first.summary['n_particles']} spheres, {first.summary['n_bonds']} bonds, "
          f"{first.summary['height_mm']:.1f} x {first.summary['span_mm']:.1f} (span) x {first.summary['depth_mm']:.1f} mm; "
          f"bond law {first.summary['plan']['bond_law']}; dt {first.summary['dt_s']:.3g} s."
          + (f" **Scaled by {scale:g}**: the paper's numbers are for the full specimen; on this beam the "
             "deflections, loads and IPZ widths are not comparable." if scale not in (None, 1) else ""), "",
          f"**{holds} of {len(cl)} claims hold, {differs} differ, {len(cl) - holds - differs} cannot be evaluated.**", "",
          "## The paper's claims against this study\n",
          _md_table(["claim", "paper", "ours", "criterion", "verdict"],
                    [[c.claim, c.paper, c.ours, c.criterion, f"**{c.verdict}**" if c.verdict == "differs" else c.verdict]
                     for c in cl]), "",
          "## Cases\n",
          _md_table(["shape", "peak load N", "deflection at peak mm", "strength MPa", "breaks (tensile/shear)",
                     "AE events", "mean / max M", "b (Aki)", "IPZ mm", "steps", "ranks", "wall s", "us/particle-step"],
                    [[k, _fmt(r.summary["peak_load_N"], "{:.0f}"), _fmt(r.summary["deflection_at_peak_mm"], "{:.3f}"),
                      _fmt(r.summary["tensile_strength_MPa"], "{:.2f}"),
                      f"{r.summary['broken_tensile']}/{r.summary['broken_shear']}",
                      str(len(r.events)) if r.events is not None else "-",
                      f"{_fmt(_ae(r, 'magnitude_mean'), '{:.2f}')} / {_fmt(_ae(r, 'magnitude_max'), '{:.2f}')}",
                      _fmt(_b_value(r), "{:.2f}"), _fmt(_ae(r, "ipz_width_mm"), "{:.1f}"), str(r.summary["steps"]),
                      str(r.summary["n_ranks"]), _fmt(r.summary.get("wall_s"), "{:.0f}"),
                      _fmt(r.summary.get("us_per_particle_step"), "{:.3f}")]
                     for k, r in cases.items()]), "",
          f"Total wall time of the cases: {sum(r.summary.get('wall_s', 0) for r in cases.values()) / 60:.1f} min "
          "(a resumed case counts its last part only).", "",
          _yade_reference(),
          "## Figures\n"]
    for name, (caption, _) in figs.items():
        md += [f"### {caption}\n", f"![{caption}](figures/{name})\n"]
    md += ["## How the numbers are made\n",
           "Strength `3 P S / (2 B H^2)` with the raw peak load P, span S, depth B, height H. AE events by Yade's "
           "clustered-moment algorithm (docs/ae.md), magnitude `(2/3) ln(dE) - 3.2`; b-value by Aki's maximum "
           "likelihood above the completeness magnitude of maximum curvature; load windows use the raw load at "
           "an event's first break, pre-peak events only; IPZ width: the shortest interval along the beam "
           "holding 90 % of the pre-peak events at >= 95 % of the peak load; rupture band: the shortest "
           "interval holding 90 % of the post-peak breaks.\n"]
    text = "\n".join(md)
    from .rundir import write_text

    write_text(study_dir / "report.md", text)
    body = markdown.markdown(text, extensions=["tables"])
    html = ("<!doctype html><html><head><meta charset='utf-8'><title>" + meta["study"]["name"] + " report</title>"
            "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
            "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #bbb;padding:3px 6px}"
            "img{max-width:100%}</style></head><body>" + body + "</body></html>")
    write_text(study_dir / "report.html", html)
    return study_dir / "report.html"
