"""Small polygon helpers shared by the Python layer (the compiled core has its own)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def signed_area(points: ArrayLike) -> float:
    """Shoelace area of a closed polygon (no closing point needed); positive when
    counter-clockwise in a y-up frame (clockwise on screen in image axes)."""
    p = np.asarray(points, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * (float(np.dot(x, np.roll(y, -1))) - float(np.dot(np.roll(x, -1), y)))


def distances_to_polygon(points: ArrayLike, polygon: ArrayLike) -> FloatArray:
    """Each point's distance to a closed polygon's segments (O(len(points) len(polygon)) time
    and memory)."""
    p = np.asarray(points, dtype=np.float64)
    a = np.asarray(polygon, dtype=np.float64)
    ab = np.roll(a, -1, axis=0) - a
    length2 = np.maximum((ab**2).sum(axis=1), np.finfo(float).tiny)
    ap = p[:, None, :] - a[None, :, :]
    u = np.clip((ap * ab[None]).sum(axis=-1) / length2[None], 0.0, 1.0)
    gap = ap - u[..., None] * ab[None]
    return np.asarray(np.sqrt((gap**2).sum(axis=-1)).min(axis=1), dtype=np.float64)


def inside_polygon(points: ArrayLike, polygon: ArrayLike) -> NDArray[np.bool_]:
    """Whether each point lies inside a closed polygon, by the even-odd rule (crossings of a ray
    towards +x; O(len(points) len(polygon)) time and memory). Points on an edge fall either way."""
    p = np.asarray(points, dtype=np.float64)
    a = np.asarray(polygon, dtype=np.float64)
    b = np.roll(a, -1, axis=0)
    x, y = p[:, 0, None], p[:, 1, None]
    straddles = (a[None, :, 1] > y) != (b[None, :, 1] > y)
    dy = np.where(straddles, b[:, 1] - a[:, 1], 1.0)
    cross_x = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / dy
    crossings = np.count_nonzero(straddles & (x < cross_x), axis=1)
    return np.asarray(crossings % 2 == 1, dtype=np.bool_)
