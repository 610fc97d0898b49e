"""Figures (matplotlib, no screen needed). Each function returns a Figure.

The AE figures follow the paper: the magnitude distribution with its
b-value (its figure 8) and AE locations on the beam face by load window
(90-95 % triangles, 95-100 % circles; its figure 9).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, **kwargs):
    """A figure and its axes, made without pyplot.

    A library must not choose the user's backend or fill pyplot's figure
    registry: these figures belong to nobody but the caller, render with Agg
    when saved, and show inline in a notebook like any other.
    """
    # constrained layout fits labels in one draw; bbox_inches="tight" on saving costs a second one
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(nrows, ncols, **kwargs)


def save(fig, path: str | Path, dpi: int = 130) -> Path:
    """Write a figure (atomically)."""
    from eild_lmp._io import atomic_write

    path = Path(path)
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png"))
    return path


def magnitude_distribution(events: pd.DataFrame, summary: dict, ax=None):
    """Histogram of magnitudes, cumulative counts and the Aki b-value line."""
    fig = None
    if ax is None:
        fig, ax = subplots(figsize=(6, 4))
    m = events["magnitude"].to_numpy()
    bins = np.arange(np.floor(m.min() * 2) / 2, m.max() + 0.5, 0.25)
    ax.hist(m, bins=bins, color="0.75", edgecolor="0.4", label="events per bin")
    ms = np.sort(m)
    cum = len(ms) - np.arange(len(ms))
    ax.step(ms, cum, where="post", color="k", label="N(>= M)")
    bv = summary.get("b_value", {}).get("aki_utsu", {})
    if bv and np.isfinite(bv.get("b", np.nan)):
        mc, b, n = bv["mc"], bv["b"], bv["n"]
        grid = np.linspace(mc, ms.max(), 50)
        ax.plot(grid, n * 10 ** (-b * (grid - mc)), "r--", label=f"Aki b = {b:.3g} (Mc = {mc:.2f})")
    ax.set_yscale("log")
    ax.set_xlabel(f"magnitude ({summary.get('magnitude_log', 'ln')})")
    ax.set_ylabel("number of events")
    ax.legend(fontsize=8)
    return fig or ax.figure


def ae_map(events: pd.DataFrame, ax=None, title: str = ""):
    """Event locations on the beam face (x along the beam, z up) by load window."""
    fig = None
    if ax is None:
        fig, ax = subplots(figsize=(8, 3.5))
    lf, pre = events["load_fraction"].to_numpy(), events["pre_peak"].to_numpy(bool)
    x, z = events["x_m"].to_numpy() * 1e3, events["z_m"].to_numpy() * 1e3
    groups = [
        (pre & (lf < 0.90), dict(marker=".", color="0.6", label="pre-peak < 90 %")),
        (pre & (lf >= 0.90) & (lf < 0.95), dict(marker="^", color="tab:blue", label="90-95 % of peak")),
        (pre & (lf >= 0.95), dict(marker="o", color="tab:red", label="95-100 % of peak")),
        (~pre, dict(marker="x", color="0.3", label="post-peak")),
    ]
    for sel, style in groups:
        if sel.any():
            ax.scatter(x[sel], z[sel], s=18, linewidths=0.8, **style)
    ax.set_xlabel("x along the beam [mm]")
    ax.set_ylabel("z (height) [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=7, loc="upper right")
    if title:
        ax.set_title(title)
    return fig or ax.figure


def record(load: pd.DataFrame, summary: dict, ax=None):
    """The test's record as its loading test draws it (load-deflection, stress-strain), with its marks."""
    from eild_lmp.loadings import loading_test

    test = loading_test(summary.get("test", "three_point_bending"))
    fig = None
    if ax is None:
        fig, ax = subplots(figsize=(6, 4))
    for x, y, label in test.curves:
        if x in load and y in load:
            ax.plot(load[x], load[y], lw=1.0, label=label)
    for key, label in test.marks:
        v = summary.get(key)
        if v is not None and np.isfinite(v):
            ax.axhline(v, ls="--", lw=0.8, color="0.4")
            ax.annotate(f"{label} {v:.3g}", (ax.get_xlim()[0], v), fontsize=7, va="bottom")
    ax.set_xlabel(test.axis_labels[0])
    ax.set_ylabel(test.axis_labels[1])
    ax.set_title(f"{summary.get('scene', '')} ({test.name.replace('_', ' ')})", fontsize=9)
    ax.legend(fontsize=8)
    return fig or ax.figure


def write_record(run_dir) -> Path:
    """``record.png`` of a finished run directory (:func:`record`)."""
    import json

    run_dir = Path(run_dir)
    summary = json.loads((run_dir / "summary.json").read_text())
    return save(record(pd.read_csv(run_dir / "load.csv"), summary), run_dir / "record.png")


def write_ae_figures(run_dir, events: pd.DataFrame, summary: dict, title: str = "", suffix: str = "") -> dict:
    """``ae_magnitudes{_suffix}.png`` and ``ae_map{_suffix}.png`` of an AE analysis (none without events)."""
    run_dir, tag = Path(run_dir), f"_{suffix}" if suffix else ""
    if not len(events):
        return {}
    paths = {"magnitudes": run_dir / f"ae_magnitudes{tag}.png", "map": run_dir / f"ae_map{tag}.png"}
    save(magnitude_distribution(events, summary), paths["magnitudes"])
    save(ae_map(events, title=title), paths["map"])
    return paths


FIGURES = ("record.png", "ae_magnitudes.png", "ae_map.png")
"""The figures of a run directory (:func:`write_figures`)."""


def write_figures(run_dir) -> list[Path]:
    """Every figure of a completed run directory, drawn from its files (``eild-lmp plot``).

    ``record.png``, and ``ae_magnitudes.png`` / ``ae_map.png`` when the run has
    an AE analysis (``ae_events.csv`` with ``ae_summary.json``). A run with
    ``[output] figures = false`` gets its figures this way, later.
    """
    import json

    from eild_lmp.rundir import RunDirectory

    rd = RunDirectory(run_dir)
    run_summary = rd.read_summary()  # refuses a directory that is not a finished run
    out = [write_record(rd.path)]
    ev, su = rd.path / "ae_events.csv", rd.path / "ae_summary.json"
    if ev.is_file() and su.is_file():
        out += write_ae_figures(rd.path, pd.read_csv(ev), json.loads(su.read_text()),
                                title=run_summary.get("scene", "")).values()
    return out


def envelope(env: dict, ax=None):
    """A failure envelope (:func:`eild_lmp.study.envelope.fit_envelope`): sigma_1 against sigma_3 of the
    valid runs, the Mohr-Coulomb line and the Hoek-Brown curve [MPa]."""
    fig = None
    if ax is None:
        fig, ax = subplots(figsize=(6, 4.5))
    s3 = np.array([p["sigma3_MPa"] for p in env["points"]], float)
    s1 = np.array([p["sigma1_MPa"] for p in env["points"]], float)
    ax.plot(s3, s1, "ko", label=f"valid runs ({len(s3)})")
    grid = np.linspace(0.0, max(float(s3.max(initial=0.0)) * 1.1, 1.0), 100)
    mc, hb = env.get("mohr_coulomb", {}), env.get("hoek_brown", {})
    if "error" not in mc and mc:
        ax.plot(grid, mc["sigma_c_MPa"] + mc["slope_k"] * grid, "C0-",
                label=f"Mohr-Coulomb: phi {mc['friction_deg']:.1f} deg, c {mc['cohesion_MPa']:.2f} MPa")
    if "error" not in hb and hb:
        sci = hb["sigma_ci_MPa"]
        ax.plot(grid, grid + sci * np.sqrt(np.maximum(hb["m_i"] * grid / sci + 1.0, 0.0)), "C3--",
                label=f"Hoek-Brown: m_i {hb['m_i']:.1f}, sigma_ci {sci:.1f} MPa")
    ax.set_xlabel("sigma_3, confinement [MPa]")
    ax.set_ylabel("sigma_1 at the peak [MPa]")
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    return fig if fig is not None else ax.figure
