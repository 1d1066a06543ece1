"""Seeded, deterministic occlusions of binary shapes, with their ground truth from geometry.

The occluded MPEG-7 benchmark of Zhang et al. 2012 (§4) hides 20-80 % of an object's contour by
one rectangle, one ellipse, one random shape, or two or three shapes at once. The paper gives
neither its images nor its generator; this module makes that experiment exact and repeatable:

* :func:`occlude` places the occluders on a padded canvas around the object and searches their
  common size until the hidden fraction of the *original* contour is within ``level_tolerance``
  (3 %) of the requested level. It returns ``None`` when no placement reaches it (the caller
  counts such skips).
* Two modes. **add**: occluder pixels become foreground (another person walks in front; the
  union stays one connected component because every occluder contains a point of the object's
  boundary). **cut**: occluder pixels become background (a pole hides part of the object); the
  largest remaining component is the target, and the cut is rejected unless that component keeps
  at least :data:`MIN_MAIN_SHARE` of the remaining foreground area and :data:`MIN_AREA_FRACTION`
  of the original area, so the object stays one big piece.
* :func:`ground_truth` never looks at a detector: the occluded (target) contour is the outer
  contour of the largest component of the occluded mask; one of its points is *occluded*
  (pseudo-contour) when it lies farther than ``tolerance`` (1.5 px) from every pixel of the
  original object's outer contour. Conversely a point of the original contour is *hidden* when it
  lies farther than ``tolerance`` from the occluded contour. On the integer pixel grid that
  contours are traced on, 1.5 px means "not in the 3 x 3 neighbourhood": it forgives the
  one-pixel shift where an occluder meets the boundary and nothing more.

Fractions are by contour length (:func:`arc_weights`), not by point count. Every random choice
comes from a :class:`numpy.random.Generator` seeded by :func:`case_seed`, so a case is the same on
every machine and in every process.

Holes of the object are filled before occluding: the benchmark is about the outer contour.

References
----------
Zhang, Liu, Li and Zhang, "Target Contour Recovering for Tracking People in Complex
Environments", Computational and Mathematical Methods in Medicine 2012, doi:10.1155/2012/506908.

Examples
--------
>>> import numpy as np
>>> mask = np.zeros((120, 120), np.uint8)
>>> mask[30:90, 30:90] = 255
>>> occ = occlude(mask, kind="rectangle", level=0.3, mode="add", seed=case_seed(0, "square", 2,
...               "rectangle", 30, "add"))
>>> occ is not None and abs(occ.achieved - 0.3) <= 0.03
True
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final, Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from recontour._geometry import arc_weights, signed_area
from recontour.io import contour_from_mask

__all__ = [
    "BASE_KINDS",
    "KINDS",
    "LEVELS",
    "LEVEL_TOLERANCE",
    "MIN_AREA_FRACTION",
    "MIN_MAIN_SHARE",
    "MODES",
    "TOLERANCE_PX",
    "GroundTruth",
    "Occlusion",
    "Shape",
    "arc_weights",
    "case_seed",
    "ground_truth",
    "near",
    "occlude",
    "occlude_by",
    "prepare",
]

Kind = Literal["rectangle", "ellipse", "blob", "two", "three"]
Mode = Literal["add", "cut"]

#: Occluder kinds, in the paper's order: one rectangle, one ellipse, one random blob, two shapes,
#: three shapes.
KINDS: Final[tuple[str, ...]] = ("rectangle", "ellipse", "blob", "two", "three")
#: Single shapes that "two" and "three" draw from.
BASE_KINDS: Final[tuple[str, ...]] = ("rectangle", "ellipse", "blob")
#: Occlusion modes: occluder joins the foreground, or hides it.
MODES: Final[tuple[str, ...]] = ("add", "cut")
#: The paper's occlusion levels, in percent of the original contour's length.
LEVELS: Final[tuple[int, ...]] = (20, 30, 40, 50, 60, 70, 80)
#: A contour point farther than this (pixels) from the other contour is off it.
TOLERANCE_PX: Final[float] = 1.5
#: The achieved hidden fraction must be within this of the requested level.
LEVEL_TOLERANCE: Final[float] = 0.03
#: Cut mode: the target component keeps at least this share of the remaining foreground area.
MIN_MAIN_SHARE: Final[float] = 0.9
#: Cut mode: the target component keeps at least this fraction of the original area.
MIN_AREA_FRACTION: Final[float] = 0.05

_SHIFT: Final[int] = 3  # fillPoly's fractional bits: vertices at 1/8 pixel
_SEARCH_STOP: Final[float] = 0.012  # stop searching the size once this close to the level
_MAX_EVALS: Final[int] = 14  # size evaluations per placement
_MAX_PLACEMENTS: Final[int] = 10  # placements tried before a case is skipped

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
Mask = NDArray[np.uint8]


def case_seed(seed: int, class_name: str, member: int, kind: str, level: int, mode: str) -> int:
    """A 64-bit seed for one case, the same in every process and on every machine.

    Parameters
    ----------
    seed : int
        The run's global seed.
    class_name, member, kind, level, mode
        The case: class (case-insensitive), member number, occluder kind, level in percent, mode.

    Returns
    -------
    int
        Derived by BLAKE2b from the arguments (Python's ``hash`` is salted per process).
    """
    key = f"{seed}|{class_name.lower()}|{member}|{kind}|{level}|{mode}".encode()
    return int.from_bytes(hashlib.blake2b(key, digest_size=8).digest(), "little")


def _offsets(tolerance: float) -> NDArray[np.intp]:
    r = math.floor(tolerance)
    d = np.arange(-r, r + 1)
    dx, dy = np.meshgrid(d, d)
    keep = dx**2 + dy**2 <= tolerance**2
    return np.stack([dx[keep], dy[keep]], axis=1).astype(np.intp)


def _marks(contour: NDArray[np.integer], shape: tuple[int, int], pad: int) -> BoolArray:
    marks = np.zeros((shape[0] + 2 * pad, shape[1] + 2 * pad), dtype=np.bool_)
    marks[contour[:, 1] + pad, contour[:, 0] + pad] = True
    return marks


def _sample(
    marks: BoolArray, points: NDArray[np.integer], offsets: NDArray[np.intp], pad: int
) -> BoolArray:
    hit = np.zeros(len(points), dtype=np.bool_)
    h, w = marks.shape
    for dx, dy in offsets:
        x = np.clip(points[:, 0] + pad + dx, 0, w - 1)
        y = np.clip(points[:, 1] + pad + dy, 0, h - 1)
        hit |= marks[y, x]
    return hit


def near(
    points: NDArray[np.floating] | NDArray[np.integer],
    contour: NDArray[np.floating] | NDArray[np.integer],
    *,
    tolerance: float = TOLERANCE_PX,
) -> BoolArray:
    """Which points lie within ``tolerance`` of some pixel of ``contour``.

    Both are rounded to the pixel grid (contours traced from masks already lie on it).

    Parameters
    ----------
    points : ndarray of shape (N, 2)
        Points (x, y).
    contour : ndarray of shape (M, 2)
        Contour pixels (x, y).
    tolerance : float, optional
        Euclidean distance in pixels (1.5: the 3 x 3 neighbourhood).

    Returns
    -------
    ndarray of shape (N,), bool
    """
    p = np.rint(np.asarray(points, dtype=np.float64)).astype(np.intp).reshape(-1, 2)
    c = np.rint(np.asarray(contour, dtype=np.float64)).astype(np.intp).reshape(-1, 2)
    if len(p) == 0 or len(c) == 0:
        return np.zeros(len(p), dtype=np.bool_)
    lo = np.minimum(p.min(axis=0), c.min(axis=0))
    hi = np.maximum(p.max(axis=0), c.max(axis=0))
    pad = math.floor(tolerance) + 1
    p, c = p - lo, c - lo
    shape = (int(hi[1] - lo[1]) + 1, int(hi[0] - lo[0]) + 1)
    return _sample(_marks(c, shape, pad), p, _offsets(tolerance), pad)


@dataclass(frozen=True)
class GroundTruth:
    """The geometric truth of one occluded mask against its original.

    Attributes
    ----------
    original : ndarray of shape (N, 2)
        The original object's outer contour (pixel centres, x, y).
    target : ndarray of shape (M, 2)
        The outer contour of the occluded mask's largest component: what a detector is given.
    target_occluded : ndarray of shape (M,), bool
        True on the target's pseudo-contour: points off the original contour.
    original_hidden : ndarray of shape (N,), bool
        True on the original contour's points that are not on the target contour.
    hidden_fraction : float
        Length fraction of the original contour that is hidden: the controlled level.
    target_fraction : float
        Length fraction of the target contour that is pseudo-contour.
    main_share : float
        Area of the largest occluded component over all occluded foreground (1: one piece).
    """

    original: FloatArray
    target: FloatArray
    target_occluded: BoolArray
    original_hidden: BoolArray
    hidden_fraction: float
    target_fraction: float
    main_share: float


def _outer(mask: Mask) -> tuple[NDArray[np.intp] | None, float, float]:
    """Largest external contour of a 0/1 mask, its area and the total external area."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    best: NDArray[np.intp] | None = None
    best_area, total = -1.0, 0.0
    for c in contours:
        area = float(cv2.contourArea(c)) + 0.5 * len(c)  # polygon area + half the boundary pixels
        total += area
        if len(c) >= 3 and area > best_area:
            best, best_area = c.reshape(-1, 2).astype(np.intp), area
    return best, max(best_area, 0.0), total


def ground_truth(
    original_mask: NDArray[np.generic],
    occluded_mask: NDArray[np.generic],
    *,
    tolerance: float = TOLERANCE_PX,
) -> GroundTruth | None:
    """Ground truth of an occlusion from the two masks alone.

    Parameters
    ----------
    original_mask, occluded_mask : ndarray of shape (H, W)
        Non-zero is foreground. The original's largest component is the object.
    tolerance : float, optional
        Pixels; see the module docstring.

    Returns
    -------
    GroundTruth or None
        ``None`` when either mask has no component.
    """
    original = contour_from_mask(original_mask)
    occ = (np.asarray(occluded_mask) != 0).astype(np.uint8)
    target, main, total = _outer(occ)
    if original is None or target is None:
        return None
    return _truth(original.astype(np.intp), target, occ.shape, main / max(total, 1e-12), tolerance)


def _truth(
    original: NDArray[np.intp],
    target: NDArray[np.intp],
    shape: tuple[int, ...],
    main_share: float,
    tolerance: float,
    original_weights: FloatArray | None = None,
) -> GroundTruth:
    pad = math.floor(tolerance) + 1
    offsets = _offsets(tolerance)
    grid = (int(shape[0]), int(shape[1]))
    on_original = _sample(_marks(original, grid, pad), target, offsets, pad)
    on_target = _sample(_marks(target, grid, pad), original, offsets, pad)
    w_orig = arc_weights(original) if original_weights is None else original_weights
    w_targ = arc_weights(target)
    hidden = ~on_target
    occluded = ~on_original
    return GroundTruth(
        original=original.astype(np.float64),
        target=target.astype(np.float64),
        target_occluded=occluded,
        original_hidden=hidden,
        hidden_fraction=float(w_orig[hidden].sum() / max(w_orig.sum(), 1e-12)),
        target_fraction=float(w_targ[occluded].sum() / max(w_targ.sum(), 1e-12)),
        main_share=float(main_share),
    )


@dataclass(frozen=True)
class Shape:
    """An object prepared for occluding: filled, on a padded canvas.

    Attributes
    ----------
    mask : ndarray of shape (H, W), uint8
        1 on the object (its largest component, holes filled), 0 elsewhere.
    contour : ndarray of shape (N, 2), intp
        Its outer contour in canvas coordinates.
    offset : tuple of int
        (x, y) of the canvas origin in the source image: image = canvas + offset.
    area : float
        Object area in pixels.
    """

    mask: Mask
    contour: NDArray[np.intp]
    offset: tuple[int, int]
    area: float

    @property
    def weights(self) -> FloatArray:
        """Arc-length weights of :attr:`contour`."""
        return arc_weights(self.contour)


def prepare(mask: NDArray[np.generic], *, margin: float = 0.5) -> Shape:
    """Put an object on a canvas padded by ``margin`` times its larger side (plus 3 px).

    Occluders are clipped to the canvas; a large margin costs time, a small one flattens the
    occluders that stick far out.

    Raises
    ------
    ValueError
        If the mask has no foreground component.
    """
    contour = contour_from_mask(mask)
    if contour is None:
        raise ValueError("the mask holds no foreground shape")
    c = contour.astype(np.intp)
    x0, y0 = c.min(axis=0)
    x1, y1 = c.max(axis=0)
    pad = math.ceil(margin * max(x1 - x0 + 1, y1 - y0 + 1)) + 3
    c = c - np.array([x0 - pad, y0 - pad])
    canvas = np.zeros((int(y1 - y0) + 1 + 2 * pad, int(x1 - x0) + 1 + 2 * pad), np.uint8)
    cv2.drawContours(canvas, [c.reshape(-1, 1, 2).astype(np.int32)], -1, 1, thickness=cv2.FILLED)
    traced, _, _ = _outer(canvas)
    assert traced is not None
    return Shape(canvas, traced, (int(x0 - pad), int(y0 - pad)), float(canvas.sum()))


@dataclass(frozen=True)
class Occlusion:
    """One occluded case and its ground truth (all coordinates on the :class:`Shape` canvas).

    Attributes
    ----------
    kind, mode : str
        Occluder kind (:data:`KINDS`) and mode (:data:`MODES`).
    level : float
        Requested hidden fraction of the original contour.
    achieved : float
        Achieved hidden fraction (``truth.hidden_fraction``), within the tolerance of ``level``.
    mask : ndarray of shape (H, W), uint8
        The occluded mask (0/1), before keeping only its largest component.
    occluders : tuple of ndarray of shape (K, 2)
        The occluder polygons (x, y), as drawn.
    truth : GroundTruth
        Contours and flags; ``truth.target`` is the contour to give the detector.
    shape : Shape
        The object this case occludes.
    placements : int
        Placements tried (1 when the first one hit the level).
    """

    kind: str
    mode: str
    level: float
    achieved: float
    mask: Mask
    occluders: tuple[FloatArray, ...]
    truth: GroundTruth
    shape: Shape
    placements: int


def _unit(kind: str, rng: np.random.Generator) -> FloatArray:
    """A unit occluder polygon around the origin, major half-size 1, random rotation."""
    if kind == "rectangle":
        aspect = rng.uniform(0.3, 1.0)
        poly = np.array([[-1.0, -aspect], [1.0, -aspect], [1.0, aspect], [-1.0, aspect]])
    elif kind == "ellipse":
        aspect = rng.uniform(0.35, 1.0)
        t = np.linspace(0.0, 2 * np.pi, 48, endpoint=False)
        poly = np.stack([np.cos(t), aspect * np.sin(t)], axis=1)
    elif kind == "blob":
        # A radial Fourier series: harmonics 2..6 with decaying random amplitudes, rescaled so the
        # radius stays within [0.35, 1] (star-shaped around the origin, smooth, non-convex).
        t = np.linspace(0.0, 2 * np.pi, 96, endpoint=False)
        k = np.arange(2, 7)
        amp = rng.normal(0.0, 1.0, (2, len(k))) / k
        wave = amp[0] @ np.cos(np.outer(k, t)) + amp[1] @ np.sin(np.outer(k, t))
        wave = wave / max(float(np.abs(wave).max()), 1e-9) * rng.uniform(0.2, 0.45)
        r = 1.0 + wave
        poly = np.stack([r * np.cos(t), r * np.sin(t)], axis=1) / r.max()
    else:
        raise ValueError(f"unknown occluder kind {kind!r}; expected one of {BASE_KINDS}")
    a = rng.uniform(0.0, np.pi)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return np.asarray(poly @ rot.T, dtype=np.float64)


def _normals(contour: NDArray[np.intp], step: int = 3) -> FloatArray:
    """Outward unit normals of a closed contour (central differences over ``step`` points)."""
    p = contour.astype(np.float64)
    tangent = np.roll(p, -step, axis=0) - np.roll(p, step, axis=0)
    n = np.stack([tangent[:, 1], -tangent[:, 0]], axis=1)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    # In image coordinates (y down) this rotation points outwards for a positive signed area.
    return n if signed_area(p) > 0 else -n


def _inradius(poly: FloatArray) -> float:
    """Distance from the origin to the nearest edge of a polygon around it."""
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(-np.sum(a * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + t[:, None] * ab, axis=1)))


@dataclass(frozen=True)
class _Placement:
    anchors: FloatArray  # (k, 2)
    units: tuple[FloatArray, ...]  # unit polygons, already offset so the anchor lies inside


def _placement(shape: Shape, kind: str, mode: str, rng: np.random.Generator) -> _Placement:
    count = {"two": 2, "three": 3}.get(kind, 1)
    kinds = [str(k) for k in rng.choice(BASE_KINDS, size=count)] if count > 1 else [kind] * count
    contour = shape.contour
    cum = np.cumsum(shape.weights)
    length = float(cum[-1])
    start = rng.uniform(0.0, 1.0)
    normals = _normals(contour)
    anchors, units = [], []
    for j, k in enumerate(kinds):
        u = (start + j / count + rng.uniform(-0.15, 0.15) / count) % 1.0
        i = int(np.searchsorted(cum, u * length)) % len(contour)
        unit = _unit(k, rng) * (rng.uniform(0.6, 1.0) if count > 1 else 1.0)
        # Shift the shape along the normal by up to half its inradius, inwards or outwards: the
        # anchor stays well inside the shape, so growing the size grows the shape around the
        # anchor and it always overlaps the object.
        unit = unit + rng.uniform(-0.5, 0.5) * _inradius(unit) * normals[i]
        anchors.append(contour[i].astype(np.float64))
        units.append(unit)
    return _Placement(np.array(anchors), tuple(units))


def _draw(
    placement: _Placement, size: float, shape: tuple[int, int]
) -> tuple[Mask, tuple[FloatArray, ...]]:
    occ = np.zeros(shape, np.uint8)
    polys = tuple(a + size * u for a, u in zip(placement.anchors, placement.units, strict=True))
    scale = float(1 << _SHIFT)
    cv2.fillPoly(occ, [np.rint(p * scale).astype(np.int32) for p in polys], 1, shift=_SHIFT)
    return occ, polys


def _compose(shape: Shape, occ: Mask, mode: str) -> Mask:
    out = shape.mask | occ if mode == "add" else shape.mask & (1 - occ)
    out[0, :] = out[-1, :] = 0
    out[:, 0] = out[:, -1] = 0
    return np.asarray(out, dtype=np.uint8)


def _search(
    f: Callable[[float], float | None],
    level: float,
    start: float,
    top: float,
    *,
    stop: float,
    max_evals: int,
) -> float | None:
    """Size with f(size) closest to level, by bracketing then safeguarded regula falsi.

    ``f`` returns ``None`` for an invalid size, treated as "too large" (cuts shatter when big).
    """
    lo, f_lo = 0.0, 0.0
    hi: float | None = None
    f_hi = 1.0
    best, best_err = None, math.inf
    size = min(start, top)
    for _ in range(max_evals):
        value = f(size)
        if value is not None and abs(value - level) < best_err:
            best, best_err = size, abs(value - level)
            if best_err <= stop:
                break
        if value is None or value > level:
            hi, f_hi = size, (1.0 if value is None else value)
        else:
            lo, f_lo = size, value
        if hi is None:
            if size >= top:
                break
            size = min(2.0 * size, top)
            continue
        width = hi - lo
        if width < 0.05:
            break
        guess = lo + (level - f_lo) * width / max(f_hi - f_lo, 1e-12)
        size = float(np.clip(guess, lo + 0.1 * width, hi - 0.1 * width))
    return best


def _check_mode_level(mode: str, level: float) -> None:
    """ValueError unless ``mode`` is one of :data:`MODES` and ``level`` a fraction in (0, 1)."""
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r}; expected one of {MODES}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level is a fraction in (0, 1), got {level}")


@dataclass(frozen=True)
class _Measure:
    """What :func:`occlude` and :func:`occlude_by` measure a candidate occluder with: the
    object, the mode, and the on-contour test's grid, padding, offsets and arc weights."""

    shape: Shape
    mode: str
    grid: tuple[int, int]
    pad: int
    offsets: NDArray[np.intp]
    weights: FloatArray
    tolerance: float

    @classmethod
    def of(cls, shape: Shape, mode: str, tolerance: float) -> _Measure:
        grid = (int(shape.mask.shape[0]), int(shape.mask.shape[1]))
        pad = math.floor(tolerance) + 1
        return cls(shape, mode, grid, pad, _offsets(tolerance), shape.weights, tolerance)

    def hidden(self, occ: Mask) -> float | None:
        """The object's hidden fraction under occluder mask ``occ``; None when the result is
        no target (nothing left, or a cut that shatters the object)."""
        out = _compose(self.shape, occ, self.mode)
        target, main, total = _outer(out)
        if target is None:
            return None
        if self.mode == "cut" and (
            main < MIN_MAIN_SHARE * total or main < MIN_AREA_FRACTION * self.shape.area
        ):
            return None
        on = _sample(
            _marks(target, self.grid, self.pad), self.shape.contour, self.offsets, self.pad
        )
        return float(self.weights[~on].sum() / float(self.weights.sum()))

    def truth(
        self, occ: Mask, level: float, level_tolerance: float
    ) -> tuple[Mask, GroundTruth] | None:
        """The occluded mask and its ground truth, when the hidden fraction is within
        ``level_tolerance`` of ``level``; None otherwise."""
        out = _compose(self.shape, occ, self.mode)
        target, main, total = _outer(out)
        if target is None:
            return None
        truth = _truth(
            self.shape.contour,
            target,
            out.shape,
            main / max(total, 1e-12),
            self.tolerance,
            self.weights,
        )
        return (out, truth) if abs(truth.hidden_fraction - level) <= level_tolerance else None


def occlude(
    mask: NDArray[np.generic] | Shape,
    *,
    kind: str,
    level: float,
    mode: str,
    seed: int | np.random.Generator,
    level_tolerance: float = LEVEL_TOLERANCE,
    tolerance: float = TOLERANCE_PX,
    max_placements: int = _MAX_PLACEMENTS,
) -> Occlusion | None:
    """Occlude an object so that ``level`` of its contour's length is hidden.

    Parameters
    ----------
    mask : ndarray of shape (H, W) or Shape
        The object (non-zero foreground), or one already :func:`prepare`-d (faster when the same
        object is occluded many times).
    kind : {"rectangle", "ellipse", "blob", "two", "three"}
        One shape of that kind, or two or three shapes of random single kinds placed around the
        contour.
    level : float
        Target hidden fraction of the original contour, in (0, 1).
    mode : {"add", "cut"}
        Occluder pixels become foreground, or background.
    seed : int or numpy.random.Generator
        Seed (see :func:`case_seed`) or generator of every random choice.
    level_tolerance : float, optional
        Accept an achieved fraction within this of ``level`` (default 0.03).
    tolerance : float, optional
        On-contour tolerance in pixels (default 1.5).
    max_placements : int, optional
        Random placements tried before giving up.

    Returns
    -------
    Occlusion or None
        ``None`` when no placement reached the level within the tolerance (a skip).

    Raises
    ------
    ValueError
        On an unknown ``kind`` or ``mode``, a ``level`` outside (0, 1), or an empty mask.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown occluder kind {kind!r}; expected one of {KINDS}")
    _check_mode_level(mode, level)
    shape = mask if isinstance(mask, Shape) else prepare(mask)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    measure = _Measure.of(shape, mode, tolerance)
    grid = measure.grid
    total_length = float(measure.weights.sum())
    count = {"two": 2, "three": 3}.get(kind, 1)
    top = 1.5 * max(grid)
    # A convex occluder of half-size s centred on a smooth boundary covers about 2 s of it.
    start = max(2.0, level * total_length / (2.0 * count))

    for attempt in range(1, max_placements + 1):
        placement = _placement(shape, kind, mode, rng)

        def hidden(size: float, placement: _Placement = placement) -> float | None:
            return measure.hidden(_draw(placement, size, grid)[0])

        size = _search(hidden, level, start, top, stop=_SEARCH_STOP, max_evals=_MAX_EVALS)
        if size is None:
            continue
        occ, polys = _draw(placement, size, grid)
        found = measure.truth(occ, level, level_tolerance)
        if found is not None:
            out, truth = found
            return Occlusion(
                kind=kind,
                mode=mode,
                level=float(level),
                achieved=truth.hidden_fraction,
                mask=out,
                occluders=polys,
                truth=truth,
                shape=shape,
                placements=attempt,
            )
    return None


def _pasted(mask: Mask, grid: tuple[int, int], x0: int, y0: int) -> Mask:
    """``mask`` (0/1) on an empty canvas of shape ``grid`` with its top-left corner at
    (``x0``, ``y0``), clipped to the canvas."""
    out = np.zeros(grid, np.uint8)
    h, w = mask.shape
    ys, xs = max(0, -y0), max(0, -x0)
    ye, xe = min(h, grid[0] - y0), min(w, grid[1] - x0)
    if ye > ys and xe > xs:
        out[y0 + ys : y0 + ye, x0 + xs : x0 + xe] = mask[ys:ye, xs:xe]
    return out


def occlude_by(
    mask: NDArray[np.generic] | Shape,
    other: NDArray[np.generic],
    *,
    level: float,
    seed: int | np.random.Generator,
    mode: str = "add",
    level_tolerance: float = LEVEL_TOLERANCE,
    tolerance: float = TOLERANCE_PX,
    max_placements: int = _MAX_PLACEMENTS,
) -> Occlusion | None:
    """Occlude an object by another object's silhouette (another person walking past), moved in
    from the side until ``level`` of the object's contour is hidden.

    The other silhouette is scaled to the object's height times a random 0.85-1.15, mirrored
    or not, stood on the object's bottom row moved by up to a tenth of its height, and slid in
    from a random side: from its box just touching the object's box to its centre over the
    object's, the position searched as :func:`occlude` searches a size. Kind ``"silhouette"``.

    Parameters
    ----------
    mask : ndarray of shape (H, W) or Shape
        The object (see :func:`occlude`).
    other : ndarray of shape (h, w)
        The occluding silhouette (non-zero foreground), tight or not.
    level, seed, mode, level_tolerance, tolerance, max_placements
        As for :func:`occlude`.

    Returns
    -------
    Occlusion or None
        ``None`` when no placement reached the level within the tolerance (a skip).

    Raises
    ------
    ValueError
        On an unknown ``mode``, a ``level`` outside (0, 1), or an empty mask or silhouette.
    """
    _check_mode_level(mode, level)
    shape = mask if isinstance(mask, Shape) else prepare(mask)
    occluder = (np.asarray(other) != 0).astype(np.uint8)
    ys, xs = np.nonzero(occluder)
    if len(ys) == 0:
        raise ValueError("the occluding silhouette has no foreground")
    occluder = occluder[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    measure = _Measure.of(shape, mode, tolerance)
    grid = measure.grid
    x_lo, y_lo = shape.contour.min(axis=0)
    x_hi, y_hi = shape.contour.max(axis=0)
    height = float(y_hi - y_lo + 1)
    centre = 0.5 * (x_lo + x_hi)

    for attempt in range(1, max_placements + 1):
        factor = height * rng.uniform(0.85, 1.15) / occluder.shape[0]
        size = (
            max(1, round(occluder.shape[1] * factor)),
            max(1, round(occluder.shape[0] * factor)),
        )
        placed = cv2.resize(occluder, size, interpolation=cv2.INTER_NEAREST)
        if rng.uniform() < 0.5:
            placed = placed[:, ::-1]
        w = placed.shape[1]
        bottom = y_hi + rng.uniform(-0.1, 0.1) * height
        side = 1.0 if rng.uniform() < 0.5 else -1.0
        reach = 0.5 * ((x_hi - x_lo + 1) + w)

        def occluder_at(d: float, placed: Mask = placed, side: float = side,
                        reach: float = reach, bottom: float = bottom) -> Mask:  # fmt: skip
            cx = centre + side * (reach - d)  # d: pixels slid in from touching
            x0 = round(cx - 0.5 * placed.shape[1])
            y0 = round(bottom - placed.shape[0] + 1)
            return _pasted(placed, grid, x0, y0)

        def hidden(d: float, occluder_at: Callable[[float], Mask] = occluder_at) -> float | None:
            return measure.hidden(occluder_at(d))

        d = _search(hidden, level, reach / 4, reach, stop=_SEARCH_STOP, max_evals=_MAX_EVALS)
        if d is None:
            continue
        occ = occluder_at(d)
        found = measure.truth(occ, level, level_tolerance)
        if found is not None:
            out, truth = found
            outline, _, _ = _outer(occ)
            polygon = (outline if outline is not None else np.zeros((0, 2))).astype(np.float64)
            return Occlusion(
                kind="silhouette",
                mode=mode,
                level=float(level),
                achieved=truth.hidden_fraction,
                mask=out,
                occluders=(polygon,),
                truth=truth,
                shape=shape,
                placements=attempt,
            )
    return None
