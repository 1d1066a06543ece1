"""Built-in generated shapes: test fixtures and the shape demo, needing no data.

:func:`demo_pair` makes the pair the shape demo runs on: a model outline and a target that is the
same outline smoothly deformed (as another member of a class would be) with part of it occluded by
a rectangle, together with the exact truth of which target points lie on the occluder.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from recontour.io import contour_from_mask

__all__ = ["ShapePair", "deform", "demo_pair", "fourier_shape", "rasterize", "run_shape_demo"]

FloatArray = NDArray[np.float64]


def fourier_shape(
    n: int = 400,
    *,
    radius: float = 100.0,
    harmonics: tuple[tuple[int, float, float], ...] = (
        (2, 0.18, 0.3),
        (3, 0.12, 1.1),
        (5, 0.06, 2.0),
    ),
    center: tuple[float, float] = (0.0, 0.0),
) -> FloatArray:
    """A smooth star-shaped closed contour ``r(a) = radius (1 + sum c cos(k a + phase))``.

    Parameters
    ----------
    n : int
        Number of points.
    radius : float
        Mean radius.
    harmonics : tuple of (k, c, phase)
        Harmonic number, relative amplitude and phase of each term.
    center : (float, float)
        Centre.

    Returns
    -------
    ndarray of shape (n, 2)
    """
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = np.ones_like(a)
    for k, c, phase in harmonics:
        r += c * np.cos(k * a + phase)
    r *= radius
    out: FloatArray = np.c_[center[0] + r * np.cos(a), center[1] + r * np.sin(a)]
    return out


def deform(contour: FloatArray, *, amount: float = 0.04, seed: int = 0) -> FloatArray:
    """A smooth, non-rigid deformation: a random low-frequency displacement field.

    ``amount`` is the field's amplitude relative to the contour's sqrt(area).
    """
    rng = np.random.default_rng(seed)
    c = np.asarray(contour, dtype=np.float64)
    scale = float(np.sqrt(abs(cv2.contourArea(c.astype(np.float32)))))
    center = c.mean(axis=0)
    u = (c - center) / scale
    out = c.copy()
    for axis in range(2):
        kx, ky = rng.uniform(1.0, 3.0, size=2)
        phase = rng.uniform(0.0, 2.0 * np.pi)
        out[:, axis] += amount * scale * np.sin(kx * u[:, 0] + ky * u[:, 1] + phase)
    return out


def rasterize(contour: FloatArray, shape: tuple[int, int]) -> NDArray[np.uint8]:
    """Fill a closed contour into a mask of the given (height, width): 255 inside."""
    mask = np.zeros(shape, np.uint8)
    cv2.fillPoly(mask, [np.round(contour).astype(np.int32).reshape(-1, 1, 2)], 255)
    return mask


@dataclass(frozen=True, slots=True)
class ShapePair:
    """A model, its occluded deformed copy, and the truth.

    Attributes
    ----------
    model : ndarray of shape (N, 2)
        The model outline (pixel coordinates).
    target : ndarray of shape (M, 2)
        The occluded target outline, as ``cv2.findContours`` traces it.
    truth : ndarray of shape (M,), bool
        Target points that lie on the occluder (off the unoccluded target's boundary).
    unoccluded : ndarray of shape (K, 2)
        The deformed target before occlusion: what a perfect recovery gives.
    mode : {"add", "cut"}
        Whether the occluder joined the foreground or hid part of it.
    """

    model: FloatArray
    target: FloatArray
    truth: NDArray[np.bool_]
    unoccluded: FloatArray
    mode: Literal["add", "cut"]


def demo_pair(*, mode: Literal["add", "cut"] = "add", seed: int = 0) -> ShapePair:
    """The built-in demo pair: a smooth shape, and a deformed copy with a rectangle occluding
    about a third of its outline.

    Parameters
    ----------
    mode : {"add", "cut"}
        ``"add"``: the rectangle joins the foreground (another object in front); ``"cut"``: it
        hides part of the shape (a pole in front).
    seed : int
        Seed of the deformation.

    Returns
    -------
    ShapePair
    """
    size = (320, 320)
    model = fourier_shape(center=(160.0, 160.0))
    deformed = deform(model, seed=seed)
    clean = rasterize(deformed, size)
    occluded = clean.copy()
    # A rectangle over the upper right of the shape.
    value = 255 if mode == "add" else 0
    cv2.rectangle(occluded, (190, 40), (300, 150), value, thickness=-1)
    target = contour_from_mask(occluded)
    unoccluded = contour_from_mask(clean)
    assert target is not None and unoccluded is not None  # a filled 200-px shape always has one
    d = np.sqrt(((target[:, None, :] - unoccluded[None, :, :]) ** 2).sum(-1)).min(axis=1)
    return ShapePair(model=model, target=target, truth=d > 1.5, unoccluded=unoccluded, mode=mode)


def run_shape_demo(out: str | Path, *, method: str = "ours") -> dict[str, Any]:
    """Detect and recover the built-in pairs (add and cut) and write a picture of each.

    Parameters
    ----------
    out : str or Path
        Folder for ``shape-demo-add.png`` and ``shape-demo-cut.png`` (created if needed).
    method : str
        The detector (see :class:`recontour.Params`).

    Returns
    -------
    dict
        Per mode: the picture's path, the regions, and the per-point precision and recall of
        the detected occluded part against the truth.
    """
    from recontour._api import detect
    from recontour.plotting import save_detection

    out = Path(out)
    report: dict[str, Any] = {}
    for mode in ("add", "cut"):
        pair = demo_pair(mode=mode)
        det = detect(pair.model, pair.target, method=method)
        # Truth on the resampled target: nearest original target point.
        d2 = ((det.target_points[:, None, :] - pair.target[None, :, :]) ** 2).sum(-1)
        true = pair.truth[d2.argmin(axis=1)]
        hit = int((true & det.target_occluded).sum())
        path = save_detection(
            det,
            out / f"shape-demo-{mode}.png",
            truth=pair.target[pair.truth],
            title=f"recontour demo ({mode} occlusion, method={method})",
        )
        report[mode] = {
            "picture": str(path),
            "regions": det.regions,
            "precision": hit / max(int(det.target_occluded.sum()), 1),
            "recall": hit / max(int(true.sum()), 1),
        }
    return report
