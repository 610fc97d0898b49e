"""The paper's figures 3 and 4: alpha_w densities and the resulting bond tensile strengths."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from eild_lmp.model import heterogeneity as het
from eild_lmp.errors import OutputExistsError
from eild_lmp.scene import Scene


def heterogeneity_figures(scene: Scene | None, shapes, out, force: bool = False) -> list[Path]:
    """Write ``alpha_pdfs.png`` (fig. 3) and ``bond_strengths.png`` (fig. 4) into ``out``.

    The bond strengths are ``Fn_max = t A`` over the bonds of the scene's
    specimen, with alpha_w drawn as the scene would draw it for each shape
    (its cutoffs, scale, seed and area rule).
    """
    from eild_lmp.viz.plots import subplots

    from eild_lmp.viz import plots
    from eild_lmp.model.specimen import build_specimen

    if scene is None:
        from eild_lmp.examples import examples_dir
        from eild_lmp.scene import load_scene

        scene = load_scene(examples_dir() / "three_point_bending_small.toml")
    out = Path(out)
    paths = [out / "alpha_pdfs.png", out / "bond_strengths.png"]
    if any(p.exists() for p in paths) and not force:
        raise OutputExistsError(f"{out} already holds these figures (force=True, or --force, replaces them)")
    out.mkdir(parents=True, exist_ok=True)
    h = scene.heterogeneity
    fig, ax = subplots(figsize=(6, 4))
    a = np.linspace(1e-3, 3.0, 600)
    for k in shapes:
        if math.isinf(k):
            ax.axvline(1.0, color="k", lw=1.5, label="inf (alpha_w = 1)")
        else:
            lam = h.weibull_scale
            ax.plot(a, (k / lam) * (a / lam) ** (k - 1) * np.exp(-((a / lam) ** k)), label=f"shape {k:g}")
    ax.set_xlabel("alpha_w")
    ax.set_ylabel("probability density")
    ax.set_title(f"Weibull densities of alpha_w (scale {h.weibull_scale:g}; clamped to [{h.cutoff_min:g}, {h.cutoff_max:g}])")
    ax.legend()
    plots.save(fig, paths[0])

    spec = build_specimen(scene)
    b = spec.bonds
    rmin = np.minimum(b.r1, b.r2)
    t = scene.material.tensile_MPa * 1e6
    fig, ax = subplots(figsize=(6, 4))
    for k in shapes:
        alpha = het.draw_alpha(len(b), k, h.weibull_scale, h.cutoff_min, h.cutoff_max, h.seed)
        fn = t * het.cross_section(alpha, rmin, h.area_rule)
        ax.hist(fn, bins=60, histtype="step", density=True, label=f"shape {k:g}: mean {fn.mean():.1f} N")
    ax.set_xlabel("bond tensile strength Fn_max = t A [N]")
    ax.set_ylabel("density")
    ax.set_title(f"{len(b)} bonds of '{scene.name}', area rule '{h.area_rule}'")
    ax.legend(fontsize=8)
    plots.save(fig, paths[1])
    return paths
