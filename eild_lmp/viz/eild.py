"""Figures of an EILD measurement: the grains over the image, and the edge-length histogram."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from eild_lmp.image.pipeline import EildRun, interacting_points
from eild_lmp.viz.plots import save, subplots


def write_eild_figures(run: EildRun) -> list[Path]:
    """``overlay.png`` and ``histogram.png`` in the run's output directory."""
    p = run.params
    out = [run.out / "overlay.png", run.out / "histogram.png"]
    save(overlay_figure(run.image, run.grains, p.s, p.pixel_size_um), out[0], dpi=110)
    save(histogram_figure(run.edges["length_um"].to_numpy(), run.fit), out[1])
    return out


def overlay_figure(image: np.ndarray, grains, s: float, pixel_size_um: float):
    """Grains outlined (white), interacting perimeter points (orange), centroids (cyan)."""
    h, w = image.shape
    fig, ax = subplots(figsize=(8, 8 * h / max(w, 1)))
    ax.imshow(image, cmap="gray", interpolation="nearest")
    for g, m in zip(grains, interacting_points(grains, s)):
        p = g.perimeter / pixel_size_um
        ax.plot(np.append(p[:, 0], p[0, 0]), np.append(p[:, 1], p[0, 1]), color="w", lw=0.4)
        ax.scatter(p[m, 0], p[m, 1], s=1.5, color="tab:orange", linewidths=0)
    c = np.array([g.centroid for g in grains]) / pixel_size_um
    ax.scatter(c[:, 0], c[:, 1], s=4, color="tab:cyan")
    ax.set_title(f"{len(grains)} grains; interacting perimeter (s = {s}) in orange")
    ax.set_axis_off()
    return fig


def histogram_figure(lengths: np.ndarray, fit):
    """Edge-length histogram (density) with the fitted Weibull density."""
    fig, ax = subplots(figsize=(6, 4))
    ax.hist(lengths, bins="auto", density=True, color="0.75", edgecolor="0.4", label=f"{len(lengths)} edges")
    x = np.linspace(0, lengths.max() * 1.05, 300)[1:]
    ax.plot(x, fit.pdf(x), "r-", label=f"Weibull shape {fit.shape:.3g}, scale {fit.scale:.3g} um")
    ax.set_xlabel("edge-interaction length [um]")
    ax.set_ylabel("density")
    ax.legend(fontsize=8)
    return fig
