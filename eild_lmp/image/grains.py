"""Grains from an image: segmentation and per-grain geometry (scikit-image).

Images are read as grayscale in [0, 1]. Grains are the bright phase (as in a
cathodoluminescence image): ``image > threshold``, the threshold being Otsu's
by default or a given value in [0, 1]. Touching grains can be split by a
watershed on the distance transform. A ready label image (integers, 0 =
background) skips segmentation. Lengths are in micrometres: pixel indices
times the pixel size.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import ndimage as ndi

from eild_lmp.errors import InputError


def read_image(path: str | Path) -> np.ndarray:
    """A grayscale image as floats in [0, 1].

    Raises
    ------
    InputError
        Unreadable, empty, or without contrast.
    """
    from skimage import io
    from skimage.color import rgb2gray, rgba2rgb
    from skimage.util import img_as_float

    path = Path(path)
    if not path.is_file():
        raise InputError(f"image not found: {path}")
    try:
        img = io.imread(path)
    except Exception as err:  # skimage/imageio raise many kinds
        raise InputError(f"cannot read image: {err}", str(path)) from None
    if img.ndim == 3 and img.shape[-1] == 4:
        img = rgba2rgb(img)
    if img.ndim == 3 and img.shape[-1] == 3:
        img = rgb2gray(img)
    if img.ndim != 2 or img.size == 0:
        raise InputError(f"expected a 2-D grayscale or RGB image, got shape {img.shape}", str(path))
    img = img_as_float(img)
    if not np.isfinite(img).all() or np.ptp(img) == 0:
        raise InputError("the image has no contrast (all pixels equal)", str(path))
    return img


def read_labels(path: str | Path) -> np.ndarray:
    """A label image: integer grain ids, 0 = background."""
    from skimage import io

    try:
        lab = io.imread(path)
    except Exception as err:
        raise InputError(f"cannot read label image: {err}", str(path)) from None
    if lab.ndim != 2 or not np.issubdtype(lab.dtype, np.integer):
        raise InputError(f"a label image must be 2-D integers, got {lab.dtype} {lab.shape}", str(path))
    if lab.max() == 0:
        raise InputError("the label image has no grains", str(path))
    return lab


def segment_grains(
    image: np.ndarray,
    threshold: float | str = "otsu",
    watershed: bool = True,
    min_area_px: int = 30,
    min_distance_px: int = 7,
    bright_grains: bool = True,
) -> np.ndarray:
    """Label the grains of a grayscale image.

    Parameters
    ----------
    image
        Grayscale in [0, 1].
    threshold
        ``"otsu"`` or a value in [0, 1].
    watershed
        Split touching grains with a watershed on the distance transform.
    min_area_px
        Grains smaller than this are dropped (also holes smaller are filled).
    min_distance_px
        Smallest distance between two watershed seeds.
    bright_grains
        Grains are the bright phase (False: the dark phase).

    Returns
    -------
    ndarray of int
        Labels 1..n, 0 = background.
    """
    from skimage.feature import peak_local_max
    from skimage.filters import threshold_otsu
    from skimage.measure import label
    from skimage.morphology import remove_small_holes, remove_small_objects
    from skimage.segmentation import relabel_sequential
    from skimage.segmentation import watershed as ws

    img = np.asarray(image, float)
    if threshold == "otsu":
        t = float(threshold_otsu(img))
    else:
        t = float(threshold)
        if not 0.0 <= t <= 1.0:
            raise InputError(f"threshold (--threshold) must be 'otsu' or a value in [0, 1], got {threshold}")
    mask = img > t if bright_grains else img < t
    mask = remove_small_holes(mask, max_size=max(min_area_px - 1, 0))
    mask = remove_small_objects(mask, max_size=max(min_area_px - 1, 0))
    if not mask.any():
        raise InputError("no grains left after thresholding (check threshold / min_area_px, --threshold / --min-area-px)")
    if watershed:
        dist = ndi.distance_transform_edt(mask)
        peaks = peak_local_max(dist, min_distance=min_distance_px, labels=label(mask), exclude_border=False)
        markers = np.zeros(mask.shape, np.int32)
        markers[tuple(peaks.T)] = np.arange(1, len(peaks) + 1)
        lab = ws(-dist, markers, mask=mask)
    else:
        lab = label(mask)
    sizes = np.bincount(lab.ravel())
    small = np.flatnonzero(sizes < min_area_px)
    lab[np.isin(lab, small[small > 0])] = 0
    lab, _, _ = relabel_sequential(lab)
    if lab.max() == 0:
        raise InputError("no grains left after removing the small ones (check min_area_px, --min-area-px)")
    return lab


@dataclass(frozen=True)
class Grain:
    """One grain: id, centroid and Feret diameter [um], ordered perimeter [um]."""

    id: int
    centroid: np.ndarray
    feret: float
    area: float
    perimeter: np.ndarray  # (m, 2) x, y; closed: the last point joins the first
    touches_border: bool


def grain_geometry(labels: np.ndarray, pixel_size_um: float) -> list[Grain]:
    """Centroid, Feret (maximum caliper) diameter and ordered perimeter of each grain.

    The perimeter is the grain's boundary traced at half a pixel (marching
    squares on its mask), so it is closed and ordered; x is the column and y
    the row direction, in micrometres.
    """
    from skimage.measure import find_contours, regionprops

    if not pixel_size_um > 0:
        raise InputError(f"pixel_size_um (--pixel-size-um) must be > 0, got {pixel_size_um}")
    grains = []
    h, w = labels.shape
    for rp in regionprops(labels):
        r0, c0, r1, c1 = rp.bbox
        sub = np.pad(rp.image, 1).astype(float)
        contours = find_contours(sub, 0.5)
        if not contours:
            continue
        cont = max(contours, key=len)
        rows, cols = cont[:, 0] - 1 + r0, cont[:, 1] - 1 + c0
        pts = np.column_stack([cols, rows]) * pixel_size_um
        if np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        cy, cx = rp.centroid
        grains.append(
            Grain(
                id=int(rp.label),
                centroid=np.array([cx, cy]) * pixel_size_um,
                feret=float(rp.feret_diameter_max) * pixel_size_um,
                area=float(rp.area) * pixel_size_um**2,
                perimeter=pts,
                touches_border=bool(r0 == 0 or c0 == 0 or r1 == h or c1 == w),
            )
        )
    return grains


def grains_frame(grains: list[Grain]) -> pd.DataFrame:
    """``grains.csv``: id, centroid, Feret diameter, area, perimeter length."""
    rows = []
    for g in grains:
        seg = np.linalg.norm(np.diff(np.vstack([g.perimeter, g.perimeter[:1]]), axis=0), axis=1).sum()
        rows.append({"grain": g.id, "x_um": g.centroid[0], "y_um": g.centroid[1], "feret_um": g.feret,
                     "area_um2": g.area, "perimeter_um": float(seg), "touches_border": g.touches_border})
    return pd.DataFrame(rows)
