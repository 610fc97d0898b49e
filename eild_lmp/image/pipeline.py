"""The EILD pipeline: image -> grains -> edge lengths -> Weibull fit -> files.

``eild-lmp eild IMAGE --pixel-size-um P --out DIR`` writes

``grains.csv``     grain, x_um, y_um, feret_um, area_um2, perimeter_um, touches_border
``edges.csv``      grain1, grain2, length_um (+ the two directed lengths)
``eild.json``      shape, scale, n_edges, n_grains, ks_statistic, shape_ci95, parameters,
                   edge_lengths_um (for ``sampling = "empirical"`` in a scene)
``overlay.png``    grains outlined, interacting perimeter coloured (the paper's figure 1b)
``histogram.png``  edge lengths with the fitted density (the paper's figure 2)

:func:`run_eild` writes the three data files and returns an :class:`EildRun`; the two figures
are drawn from it by :func:`eild_lmp.viz.eild.write_eild_figures` (figures are a later room than
the measurement).
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import cKDTree

from eild_lmp.errors import InputError
from eild_lmp._io import claim_output_dir, write_csv, write_json
from eild_lmp.image.edges import edge_lengths
from eild_lmp.image.grains import grain_geometry, grains_frame, read_image, read_labels, segment_grains
from eild_lmp.image.weibull import fit_weibull

if TYPE_CHECKING:
    import pandas as pd

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class EildParameters:
    """Everything that determines an EILD result."""

    pixel_size_um: float
    s: float = 0.2
    threshold: float | str = "otsu"
    watershed: bool = True
    min_area_px: int = 30
    min_distance_px: int = 7
    bright_grains: bool = True
    labels_input: bool = False
    bootstrap: int = 1000
    seed: int = 0

    def __post_init__(self):
        # checked before the image is read: a bad option must not cost a segmentation
        if not self.pixel_size_um > 0:
            raise InputError(f"pixel_size_um (--pixel-size-um) must be > 0, got {self.pixel_size_um}")
        if not 0 < self.s <= 1:
            raise InputError(f"s (--s, the interaction factor of eq. 10) must be in (0, 1], got {self.s}")
        if self.threshold != "otsu" and not (isinstance(self.threshold, float) and 0 <= self.threshold <= 1):
            raise InputError(f"threshold (--threshold) must be 'otsu' or a gray value in [0, 1], got {self.threshold!r}")
        if self.min_area_px < 1 or self.min_distance_px < 1:
            raise InputError("min_area_px and min_distance_px (--min-area-px, --min-distance-px) must be >= 1")
        if self.bootstrap < 0:
            raise InputError(f"bootstrap (--bootstrap) must be >= 0, got {self.bootstrap}")


def analyse(image_or_labels: np.ndarray, params: EildParameters):
    """Grains, edges and fit of an image (or label image) in memory.

    Returns
    -------
    labels, grains, edges (DataFrame), fit (WeibullFit)
    """
    if params.labels_input:
        labels = image_or_labels
    else:
        labels = segment_grains(image_or_labels, params.threshold, params.watershed, params.min_area_px,
                                params.min_distance_px, params.bright_grains)
    grains = grain_geometry(labels, params.pixel_size_um)
    edges = edge_lengths(grains, params.s)
    if len(edges) < 3:
        raise InputError(f"only {len(edges)} grain edges found: too few to fit a distribution "
                         "(check the segmentation: --threshold, --min-area-px, --no-watershed)")
    fit = fit_weibull(edges["length_um"].to_numpy(), bootstrap=params.bootstrap, seed=params.seed)
    return labels, grains, edges, fit


#: measured 2026-12-21 on Voronoi grain images of 1 and 4 megapixels (`eild-lmp eild`, this 2-core
#: machine, 1 rank): peak memory 328 and 611 MB, 19 and 64 s. A conservative line through them.
BASE_MB, MB_PER_MEGAPIXEL, S_PER_MEGAPIXEL = 250.0, 100.0, 16.0


def image_pixels(path: str | Path) -> int | None:
    """Pixels of an image file from its header, without decoding it (None if the header says nothing)."""
    try:
        from PIL import Image

        with Image.open(path) as im:
            return int(im.size[0]) * int(im.size[1]) * max(1, int(getattr(im, "n_frames", 1)))
    except Exception:  # noqa: BLE001 - an unreadable file is the reader's to name
        return None


def check_image_size(path: str | Path, limit_mb: float | None = None) -> tuple[float, float] | None:
    """Memory [MB] and time [s] the pipeline would take on an image; InputError where memory would not fit.

    The guard the scene has for a specimen (:func:`eild_lmp.model.resources.check_resources`),
    applied before the image is decoded.
    """
    from eild_lmp.model.resources import machine_memory_mb

    px = image_pixels(path)
    if px is None:
        return None
    mpx = px / 1e6
    mb, s = BASE_MB + MB_PER_MEGAPIXEL * mpx, S_PER_MEGAPIXEL * mpx
    limit = machine_memory_mb() if limit_mb is None else limit_mb
    if mb > limit:
        raise InputError(f"the image has {mpx:,.0f} megapixels and would need about {mb / 1024:.3g} GiB of memory "
                         f"(this machine has {limit / 1024:.3g} GiB): crop it or scale it down (the grain "
                         "statistics need a few hundred grains, not the whole section)", str(path))
    if s > 120:
        logger.warning(f"{Path(path).name}: {mpx:,.0f} megapixels, about {s / 60:.0f} min and "
                       f"{mb / 1024:.2g} GiB on a machine like the one measured (a few hundred grains suffice)")
    return mb, s


@dataclass(frozen=True)
class EildRun:
    """What :func:`run_eild` measured and wrote, with what its figures are drawn from."""

    out: Path                 #: the output directory
    summary: dict             #: what eild.json holds
    image: np.ndarray         #: the image the grains were outlined on (labels > 0 for a label input)
    grains: list              #: the grains (:func:`eild_lmp.image.grains.grain_geometry`)
    edges: "pd.DataFrame"     #: the edges, as in edges.csv
    fit: object               #: the Weibull fit (:class:`eild_lmp.image.weibull.WeibullFit`)
    params: EildParameters


def run_eild(path: str | Path, out: str | Path, params: EildParameters, force: bool = False) -> EildRun:
    """Run the pipeline on an image file and write its data files (see the module docstring)."""
    rd = claim_output_dir(out, force, ("eild.json",), "an EILD output directory")  # before any work
    check_image_size(path)
    data = read_labels(path) if params.labels_input else read_image(path)
    labels, grains, edges, fit = analyse(data, params)
    rd.mkdir(parents=True, exist_ok=True)
    write_csv(rd / "grains.csv", grains_frame(grains))
    write_csv(rd / "edges.csv", edges)
    result = {
        "shape": fit.shape,
        "scale": fit.scale,
        "scale_unit": "um",
        "n_edges": fit.n,
        "n_grains": len(grains),
        "ks_statistic": fit.ks_statistic,
        "shape_ci95": list(fit.shape_ci95) if fit.shape_ci95 else None,
        "newton_iterations": fit.iterations,
        "image": str(Path(path).resolve()),
        "parameters": asdict(params),
        "edge_length_definition": "mean of the two directed lengths of eq. 11 for each neighbouring pair",
        "edge_lengths_um": edges["length_um"].round(6).tolist(),
    }
    write_json(rd / "eild.json", result)
    img = data if not params.labels_input else (labels > 0).astype(float)
    return EildRun(Path(rd), result, img, grains, edges, fit, params)


def interacting_points(grains, s: float) -> list[np.ndarray]:
    """For each grain, which perimeter points interact with some neighbour (eq. 9-10)."""
    c = np.array([g.centroid for g in grains])
    d = np.array([g.feret for g in grains])
    trees = [cKDTree(g.perimeter) for g in grains]
    hot = [np.zeros(len(g.perimeter), bool) for g in grains]
    if len(grains) > 1:
        for i, j in cKDTree(c).query_pairs(float(d.max()), output_type="ndarray"):
            if np.linalg.norm(c[i] - c[j]) >= 0.5 * (d[i] + d[j]):
                continue
            hot[i] |= trees[j].query(grains[i].perimeter)[0] < s * d[i]
            hot[j] |= trees[i].query(grains[j].perimeter)[0] < s * d[j]
    return hot
