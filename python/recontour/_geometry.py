"""Small polygon helpers shared by the Python layer (the distances come from the compiled core)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from recontour import _core

FloatArray = NDArray[np.float64]


def signed_area(points: ArrayLike) -> float:
    """Shoelace area of a closed polygon (no closing point needed); positive when
    counter-clockwise in a y-up frame (clockwise on screen in image axes)."""
    p = np.asarray(points, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * (float(np.dot(x, np.roll(y, -1))) - float(np.dot(np.roll(x, -1), y)))


def contour_size(points: ArrayLike) -> float:
    """A closed contour's size: the square root of its area (the scale the detector's
    residuals and :attr:`recontour.Params.size_range` are measured in)."""
    return float(np.sqrt(abs(signed_area(points))))


def distances_to_polygon(points: ArrayLike, polygon: ArrayLike) -> FloatArray:
    """Each point's distance to a closed polygon's segments (exact; the compiled core's grid
    index, O(len(points) + len(polygon)) for points near a resampled contour); NaN for a
    non-finite point."""
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    a = np.ascontiguousarray(np.asarray(polygon, dtype=np.float64).reshape(-1, 2))
    return _core.distances_to_polygon(p, a)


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


def arc_weights(contour: ArrayLike) -> FloatArray:
    """Length of a closed contour attributed to each point: half of each adjacent edge
    (non-negative; sums to the perimeter)."""
    p = np.asarray(contour, dtype=np.float64)
    if len(p) == 0:
        return np.zeros(0)
    edge = np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1)
    return np.asarray(0.5 * (edge + np.roll(edge, 1)), dtype=np.float64)


def nearest_points(contour: ArrayLike, points: ArrayLike) -> NDArray[np.intp]:
    """Index of the contour point nearest to each point (brute force in chunks: O(len(points)
    len(contour)) time, O(256 len(contour)) memory)."""
    c = np.asarray(contour, dtype=np.float64)
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    idx = np.empty(len(p), np.intp)
    for s in range(0, len(p), 256):
        chunk = p[s : s + 256]
        idx[s : s + 256] = ((chunk[:, None, :] - c[None, :, :]) ** 2).sum(-1).argmin(1)
    return idx


def carry_flags(
    contour: ArrayLike, nearest: NDArray[np.intp], flags: NDArray[np.bool_]
) -> NDArray[np.bool_]:
    """Flags given on points near a closed contour (``nearest``: each one's nearest contour
    point) carried over to the contour's own points: each takes the flag of the point nearest
    to it along the contour, so a flagged point covers half the way to each neighbour."""
    c = np.asarray(contour, dtype=np.float64)
    f = np.asarray(flags, dtype=np.bool_).reshape(-1)
    if len(f) == 0 or not f.any():
        return np.zeros(len(c), np.bool_)
    if f.all():
        return np.ones(len(c), np.bool_)
    w = arc_weights(c)
    pos = np.concatenate([[0.0], np.cumsum(w[:-1])])  # arc position
    length = float(w.sum())
    at = pos[nearest]
    order = np.argsort(at, kind="stable")
    at, fl = at[order], f[order]
    # For each contour point, the nearest projected point along the (cyclic) contour.
    k = np.searchsorted(at, pos)
    prev = (k - 1) % len(at)
    nxt = k % len(at)
    d_prev = (pos - at[prev]) % length
    d_next = (at[nxt] - pos) % length
    return np.asarray(np.where(d_prev <= d_next, fl[prev], fl[nxt]), dtype=np.bool_)


def cyclic_runs(flags: ArrayLike) -> list[tuple[int, int]]:
    """Cyclic runs of True as half-open (start, stop), in order from the first False; stop may
    wrap past the end (stop < start); ``[(0, n)]`` when all are True, ``[]`` when none is."""
    f = np.asarray(flags, dtype=np.bool_).reshape(-1)
    n = len(f)
    if n == 0 or not f.any():
        return []
    if f.all():
        return [(0, n)]
    start_at = int(np.flatnonzero(~f)[0])
    rolled = np.roll(f, -start_at)
    runs = []
    i = 0
    while i < n:
        if rolled[i]:
            j = i
            while j < n and rolled[j]:
                j += 1
            runs.append(((i + start_at) % n, (j + start_at) % n))
            i = j
        else:
            i += 1
    return runs
