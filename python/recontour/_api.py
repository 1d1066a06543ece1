"""The public Python API: input coercion, parameters, result objects.

The compiled core (:mod:`recontour._core`) takes ``float64`` arrays of shape ``(N, 2)`` and a dict
of parameters; this module turns array-likes into those, with a clear :class:`ContourError` or
:class:`TypeError` for anything it cannot use, and wraps the results in small typed objects.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Final, Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from recontour import _core
from recontour._core import ContourError
from recontour._geometry import (
    carry_flags,
    contour_size,
    cyclic_runs,
    distances_to_polygon,
    inside_polygon,
    nearest_points,
    signed_area,
)

__all__ = [
    "BestDetection",
    "ContourError",
    "Detection",
    "Match",
    "Params",
    "as_contour",
    "detect",
    "detect_best",
    "detect_many",
    "laii",
    "match",
    "misfit",
    "misfits",
    "occluder_added",
    "resample",
    "shortlist",
    "size_range",
    "with_hidden",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, kw_only=True, slots=True)
class Params:
    """Every parameter of the method; the defaults are the paper's configuration.

    The paper's constants (Zhang et al. 2012): ``n = 100``, ``alpha = 1`` (eq. 2), ``t = 1.1``
    (eq. 3), ``beta = 0.1`` (eq. 4), ``ts_sigmas = 2`` (T_s = mu + 2 sigma, eq. 11),
    ``tv_factor = 2`` (T_v = 2 mean(v)), ``tn_fraction = 0.1`` (T_n = n / 10). The rest are the
    choices the paper leaves open (see ``METHOD.md``), documented in the Rust crate's ``params``
    module; ``Params()`` equals the crate's ``Params::default()`` (a test checks it).

    Attributes
    ----------
    n : int
        Points the model is resampled to.
    target_n : int or None
        Points the target is resampled to (None: ``n``). With several templates
        (:func:`detect_best`) a finer target than the models ranks better; with one it does
        not (see :func:`detect_best`).
    radii : tuple of float
        LAII radii relative to sqrt(area), strictly ascending, in (0, 2].
    allow_mirror : bool
        Also match the target mirrored.
    upright : bool
        Also try the model as it stands (placed by centroid and scale, refined by trimmed ICP)
        beside the LAII candidates; the best geometric fit wins.
    match_candidates : int
        Cyclic start points per direction given a full dynamic-programming match.
    arc_candidates : int
        ``method="ours"``: alignments hypothesised from single arcs of the outline (a fifth of
        the target each, fitted by Procrustes to every model arc) refined beside the
        whole-contour candidates; 0 turns them off.
    refine_lambda, recover_lambda : float
        Thin-plate-spline regularisation of the refinement (§3.2) and recovery (§3.4) warps.
    tps_max_controls : int
        At most this many control points per spline fit.
    stiffness : {"self-similarity", "uniform"}
        Spring stiffness by eqs. 1-3 (self-similarity reading) or all ``alpha``.
    alpha, t, beta : float
        Eqs. 2, 3 and 4.
    mass, friction, dt : float
        Point mass, friction coefficient and time step of the spring-mass ODE (eqs. 5-6).
    max_steps : int
        Upper bound on integration steps.
    smooth_sigma : float
        Gaussian smoothing of the displacement after each step, in points (0: none).
    morph : bool
        False: abrupt changes from the single pair (aligned model, target), an ablation.
    k : int
        Half-width of eq. 9's window.
    robust_change : bool
        Use eq. 9 (True) or eq. 8's raw changes (False, an ablation).
    ts_sigmas, tv_factor, tn_fraction : float
        The thresholds T_s, T_v and T_n.
    method : {"ours", "paper", "crude"}
        recontour's own detector (robust registration residuals), the paper's morphing detector,
        or the paper's "crude method" baseline (§3).
    register_iterations, register_lambda, inlier_sigmas : int, float, float
        ``"ours"``: iterations, spline regularisation and inlier cut-off (robust sigmas) of the
        robust registration of the model onto the visible outline.
    residual_high, residual_low : float
        ``"ours"``: residual (relative to sqrt(area)) that seeds an occluded run, and that it
        extends through.
    residual_sigmas : float
        ``"ours"``: raise both thresholds, if need be, so that ``residual_high`` is at least this
        many robust standard deviations of the model's residuals (0: fixed thresholds).
    junction_angle : float
        ``"ours"``: a target run counts only if the outline turns by at least this many radians
        near one of its ends (an occluder meets the object at a corner; 0: no test); a run that
        reads added and holds at least three times T_n points is also tested at its ends once
        grown as ``grow_residual`` grows it.
    opposite_sides : bool
        ``"ours"``: call the target occluded only when most flagged target points and most
        flagged model points lie on opposite sides of each other's outline (added: the target's
        outside the model, the model's inside the target; cut: the reverse); both outside is a
        part in another pose.
    pairing_angle : float
        ``"ours"``: the registration pairs a model point only with target edges within this
        many radians of its own direction (an occluder's edge near a junction runs across the
        model's hidden part, not along it; pi: any edge); so does the count of the model points
        a candidate alignment explains.
    grow_residual : float
        ``"ours"``: when the occlusion found is an added one, its target runs grow through
        neighbouring points outside the similarity-aligned model by more than this (relative to
        sqrt(area); 0: no growing): where the occluder's outline runs along the hidden part,
        the registration bends the model onto it and the run would stop short.
    cut_inlier_factor : float
        ``"ours"``: when the occlusion found reads as a cut, the model is registered again with
        the registration's largest inlier cut-off (``residual_high``) this many times larger,
        and the runs are found again (kept unless they vanish); 1: one registration. Nothing
        lies beside a cut's hidden part to pull the model onto, so a looser cut-off only lets
        it follow a visible outline that differs more from the template.
    added_inlier_factor : float
        ``"ours"``: the same for an added occlusion whose runs cover at least 45 % of the
        target's points, with a cut-off this many times ``residual_high`` (1: one
        registration): an occluder's outline that runs beside the model's hidden part pulls
        the model onto it a little further at each iteration, less with a tighter cut-off.
    cut_edges : bool
        ``"ours"``: also count the short edge a cut leaves across a protrusion it removed (a
        tail, a handle, a tip), where a model run at least three times as long lies outside
        the target and the edge meets the outline at corners at both ends. Off by default: one
        template cannot tell a member whose part is shorter from one whose part was cut (a
        shorter hammer handle reads as cut); with several templates (:func:`detect_best`, as
        the evaluation's ``ours-13``) one in the member's own proportions explains it.
    size_range : tuple of (float, float) or None
        Bounds ``(lo, hi)`` on the aligned model's size, the square root of its area in the
        target's units (None: any size). Where the object's unoccluded size is known from
        elsewhere (a tracked person's size in the frames before), alignments that place the
        model smaller or larger are not considered: one image cannot tell the visible half of
        an object from a smaller whole one, nor an object and its occluder from a larger one.
    """

    n: int = 100
    target_n: int | None = None
    radii: tuple[float, ...] = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4)
    allow_mirror: bool = True
    upright: bool = False
    match_candidates: int = 3
    arc_candidates: int = 8
    refine_lambda: float = 0.05
    recover_lambda: float = 0.01
    tps_max_controls: int = 50
    stiffness: Literal["self-similarity", "uniform"] = "self-similarity"
    alpha: float = 1.0
    t: float = 1.1
    beta: float = 0.1
    mass: float = 1.0
    friction: float = 0.63
    dt: float = 0.5
    max_steps: int = 400
    smooth_sigma: float = 1.0
    morph: bool = True
    k: int = 2
    robust_change: bool = True
    ts_sigmas: float = 2.0
    tv_factor: float = 2.0
    tn_fraction: float = 0.1
    method: Literal["ours", "paper", "crude"] = "ours"
    register_iterations: int = 6
    register_lambda: float = 0.1
    inlier_sigmas: float = 3.0
    residual_high: float = 0.05
    residual_low: float = 0.015
    residual_sigmas: float = 0.0
    junction_angle: float = 0.6
    opposite_sides: bool = True
    pairing_angle: float = math.pi / 4
    grow_residual: float = 0.03
    cut_inlier_factor: float = 1.4
    added_inlier_factor: float = 0.6
    cut_edges: bool = False
    size_range: tuple[float, float] | None = None

    def replace(self, **changes: Any) -> Params:
        """A copy with some fields changed (unknown names raise :class:`TypeError`)."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        """The parameters as the dict the compiled core takes."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["radii"] = tuple(float(r) for r in self.radii)
        if self.size_range is not None:
            d["size_range"] = _pair(self.size_range, "size_range")
        return d


#: The names of :class:`Params`' fields: what ``**overrides`` may hold.
PARAM_NAMES = frozenset(f.name for f in dataclasses.fields(Params))

#: :func:`size_range`'s default: the aligned model may be this many times smaller or larger than
#: the size given. On the real people held out of the pose models (``recontour evaluate people``,
#: ``poses-13``), the aligned model's size lies within 0.94-1.14 of an unoccluded person's own
#: (5th-95th percentile over every third of the 88), and the gain a known size brings holds
#: when the size given is 10 % off at 1.25 but not at 1.1 (first four people of each group:
#: README, *Held-out pedestrians*).
SIZE_TOLERANCE = 1.25


def size_range(size: float, *, tolerance: float = SIZE_TOLERANCE) -> tuple[float, float]:
    """:attr:`Params.size_range` for an object of known size: ``(size / tolerance, size *
    tolerance)``.

    Parameters
    ----------
    size : float
        The object's unoccluded size, the square root of its area in the target's units (a
        tracked person's in the frames before, say).
    tolerance : float, keyword-only
        How many times smaller or larger the aligned model may be, at least 1.

    Returns
    -------
    tuple of (float, float)

    Raises
    ------
    ContourError
        If ``size`` is not a positive finite number or ``tolerance`` is below 1.

    Examples
    --------
    >>> from recontour import size_range
    >>> size_range(100.0)
    (80.0, 125.0)
    """
    size, tolerance = float(size), float(tolerance)
    if not (math.isfinite(size) and size > 0):
        raise ContourError(f"size must be a positive finite number (sqrt of an area), got {size}")
    if not (math.isfinite(tolerance) and tolerance >= 1):
        raise ContourError(f"tolerance must be a finite number >= 1, got {tolerance}")
    return size / tolerance, size * tolerance


def _params(params: Params | None, overrides: dict[str, Any]) -> dict[str, Any]:
    if params is not None and not isinstance(params, Params):
        raise TypeError(f"params must be a recontour.Params, got {type(params).__name__}")
    p = params or Params()
    if overrides:
        unknown = sorted(set(overrides) - PARAM_NAMES)
        if unknown:
            raise TypeError(f"unknown parameter(s) {', '.join(unknown)}; see recontour.Params")
        p = p.replace(**overrides)
    return p.as_dict()


def as_contour(contour: ArrayLike, *, name: str = "contour") -> FloatArray:
    """Coerce a closed contour to a C-contiguous ``float64`` array of shape ``(N, 2)``.

    Accepts any array-like of ``(x, y)`` pairs: shape ``(N, 2)``, or OpenCV's ``(N, 1, 2)``
    (``int32`` from ``cv2.findContours``, or float). Validation of the values (finite, at least 3
    distinct points, non-zero area) happens in the core, which raises :class:`ContourError`.

    Raises
    ------
    TypeError
        If it is not numeric (e.g. strings, objects, complex numbers) or not of shape (N, 2) or
        (N, 1, 2).
    ContourError
        If it is empty.
    """
    if hasattr(contour, "points") and not isinstance(contour, np.ndarray):
        contour = contour.points  # a model object (recontour.models.PedestrianModel)
    try:
        a = np.asarray(contour)
    except (ValueError, TypeError) as exc:  # ragged nested sequences
        raise TypeError(f"{name} must be an array of (x, y) points: {exc}") from None
    if a.dtype == np.bool_ or not (
        np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)
    ):
        raise TypeError(f"{name} must hold real numbers, got dtype {a.dtype}")
    if a.ndim == 3 and a.shape[1:] == (1, 2):
        a = a.reshape(-1, 2)
    if a.size == 0:
        raise ContourError(f"{name} is empty; a closed contour needs at least 3 distinct points")
    if a.ndim != 2 or a.shape[1] != 2:
        raise TypeError(f"{name} must have shape (N, 2) or (N, 1, 2), got {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float64)


@dataclass(frozen=True, slots=True)
class Match:
    """The LAII match of a model to a target.

    Attributes
    ----------
    dissimilarity : float
        Mean absolute LAII difference along the best alignment, in [0, 1].
    correspondence : ndarray of shape (n,), int64
        For each model point, the index of its point in ``target_points``.
    mirrored : bool
        Whether the target matched the model's mirror image.
    model_points, target_points : ndarray of shape (n, 2) and (m, 2)
        The resampled contours the correspondence refers to.
    """

    dissimilarity: float
    correspondence: NDArray[np.int64]
    mirrored: bool
    model_points: FloatArray
    target_points: FloatArray


@dataclass(frozen=True, slots=True)
class Detection:
    """What :func:`detect` finds.

    Attributes
    ----------
    model_points : ndarray of shape (n, 2)
        The resampled model, in the model's frame.
    target_points : ndarray of shape (m, 2)
        The resampled target: the points ``target_occluded`` refers to.
    aligned_model : ndarray of shape (n, 2)
        The model similarity-aligned onto the target: where the morph starts.
    correspondence : ndarray of shape (n,), int64
        Each model point's target point after refinement.
    dissimilarity : float
        LAII dissimilarity of model and target, in [0, 1].
    mirrored : bool
        Whether the target matched the mirrored model.
    stiffness : ndarray of shape (n,)
        Spring stiffness of each model segment (eqs. 1-3).
    evidence : ndarray of shape (n,)
        Accumulated abrupt-change evidence v_i per model point (eq. 10).
    model_occluded : ndarray of shape (n,), bool
        Model points inside an occluded region.
    target_occluded : ndarray of shape (m,), bool
        Target points on the occluded part (its pseudo-contour or cut edge).
    regions : list of (int, int)
        Occluded regions on ``model_points``, half-open and cyclic: ``(95, 5)`` wraps past the end.
    recovered : ndarray of shape (k, 2)
        The recovered closed contour, in target coordinates.
    intermediate : ndarray of shape (h, n, 2)
        The morphing path.
    """

    model_points: FloatArray
    target_points: FloatArray
    aligned_model: FloatArray
    correspondence: NDArray[np.int64]
    dissimilarity: float
    mirrored: bool
    stiffness: FloatArray
    evidence: FloatArray
    model_occluded: NDArray[np.bool_]
    target_occluded: NDArray[np.bool_]
    regions: list[tuple[int, int]] = field(default_factory=list)
    recovered: FloatArray = field(default_factory=lambda: np.empty((0, 2)))
    intermediate: FloatArray = field(default_factory=lambda: np.empty((0, 0, 2)))

    @property
    def occluded(self) -> bool:
        """Whether at least one occluded region was found."""
        return bool(self.regions)


def _detection(d: dict[str, Any]) -> Detection:
    d["regions"] = [(int(a), int(b)) for a, b in d["regions"]]
    return Detection(**d)


def resample(contour: ArrayLike, n: int) -> FloatArray:
    """Resample a closed contour to ``n`` points equally spaced along its perimeter.

    Parameters
    ----------
    contour : array-like of shape (N, 2) or (N, 1, 2)
        A closed contour, either orientation, with or without a repeated closing point.
    n : int
        Number of output points (at least 3).

    Returns
    -------
    ndarray of shape (n, 2)
        The points, starting at the first input point (or the last, for a clockwise contour,
        which is reversed to positive orientation first); no closing point.

    Examples
    --------
    >>> import recontour
    >>> recontour.resample([[0, 0], [4, 0], [4, 4], [0, 4]], 8)[:3]
    array([[0., 0.],
           [2., 0.],
           [4., 0.]])
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer):
        raise TypeError(f"n must be an int, got {type(n).__name__}")
    if n < 3:
        raise ContourError(f"n must be at least 3, got {n}")
    return _core.resample(as_contour(contour), int(n))


def laii(contour: ArrayLike, radii: ArrayLike, *, relative: bool = True) -> FloatArray:
    """Local area integral invariants of a closed contour, computed exactly on the polygon.

    The LAII of a contour point p at radius r is the area of the disk B(p, r) inside the shape,
    divided by pi r^2 (Manay et al. 2006): 0.5 on a straight edge, less on a convex part, more on a
    concave one.

    Parameters
    ----------
    contour : array-like of shape (N, 2) or (N, 1, 2)
        A closed contour.
    radii : array-like of shape (K,)
        The radii, positive.
    relative : bool, optional
        Radii relative to the shape's scale sqrt(area) (default; scale invariant), or absolute.

    Returns
    -------
    ndarray of shape (N, K)
        Values in [0, 1], one row per input point, in the input's order.

    Examples
    --------
    >>> import recontour
    >>> square = [[0, 0], [10, 0], [10, 10], [0, 10]]
    >>> recontour.laii(square, [1.0], relative=False).ravel()
    array([0.25, 0.25, 0.25, 0.25])
    """
    r = np.asarray(radii, dtype=np.float64).ravel()
    if r.size == 0 or not np.all(np.isfinite(r)) or np.any(r <= 0):
        raise ContourError(f"radii must be finite and positive, got {r.tolist()}")
    return _core.laii(as_contour(contour), r.tolist(), relative=bool(relative))


def match(
    model: ArrayLike, target: ArrayLike, *, params: Params | None = None, **overrides: Any
) -> Match:
    """Match two closed contours by their LAII signatures.

    Every cyclic start point and both orientations of the target are tried, so the result does
    not depend on where either contour starts or which way it runs.

    Parameters
    ----------
    model, target : array-like of shape (N, 2) or (N, 1, 2)
        Closed contours.
    params : Params, optional
        Parameters (``n``, ``target_n``, ``radii``, ``allow_mirror``, ``match_candidates`` matter).
    **overrides
        Fields of :class:`Params` to change.

    Returns
    -------
    Match
    """
    d = _core.match_(
        as_contour(model, name="model"),
        as_contour(target, name="target"),
        _params(params, overrides),
    )
    return Match(
        dissimilarity=float(d["dissimilarity"]),
        correspondence=d["correspondence"],
        mirrored=bool(d["mirrored"]),
        model_points=d["model_points"],
        target_points=d["target_points"],
    )


def detect(
    model: ArrayLike, target: ArrayLike, *, params: Params | None = None, **overrides: Any
) -> Detection:
    """Detect where ``target`` is occluded, relative to ``model``, and recover it.

    The model is matched to the target by LAII, aligned, and morphed into it by a spring-mass
    model; the points that change abruptly again and again along the way are occluded (Zhang et
    al. 2012, §3). The occluded part is recovered by a thin plate spline of the model on the
    visible anchors (§3.4).

    Parameters
    ----------
    model : array-like of shape (N, 2) or (N, 1, 2), or a model object with ``.points``
        The unoccluded model contour.
    target : array-like of shape (M, 2) or (M, 1, 2)
        The possibly occluded target contour (e.g. from ``cv2.findContours``).
    params : Params, optional
        Parameters; defaults are the paper's.
    **overrides
        Fields of :class:`Params` to change, e.g. ``n=128``.

    Returns
    -------
    Detection

    Raises
    ------
    ContourError
        For a contour with fewer than 3 distinct points, a non-finite coordinate or zero area,
        or a parameter out of range.
    TypeError
        For a non-numeric array, a wrong shape, or an unknown parameter.

    Examples
    --------
    >>> import numpy as np, recontour
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> blob = np.c_[(1 + 0.3 * np.cos(3 * t)) * np.cos(t), (1 + 0.3 * np.cos(3 * t)) * np.sin(t)]
    >>> recontour.detect(blob, 2 * blob + 5).occluded
    False
    """
    d = _core.detect(
        as_contour(model, name="model"),
        as_contour(target, name="target"),
        _params(params, overrides),
    )
    return _detection(d)


def detect_many(
    models: ArrayLike | Sequence[ArrayLike],
    targets: Sequence[ArrayLike],
    *,
    params: Params | None = None,
    threads: int | None = None,
    size_ranges: Sequence[tuple[float, float] | None] | None = None,
    **overrides: Any,
) -> list[Detection]:
    """:func:`detect` over many targets in parallel (Rust threads, the GIL released).

    Parameters
    ----------
    models : array-like of shape (N, 2), or a sequence of them
        One model for every target, or one model per target.
    targets : sequence of array-like
        The targets.
    params : Params, optional
        Parameters, shared by every pair.
    threads : int, optional
        Worker threads (default: one per core).
    size_ranges : sequence of (float, float) or None, optional
        One per target: its own :attr:`Params.size_range` (the objects of a video frame each
        of a size known from the frames before, :func:`size_range`), or None for the params'.
    **overrides
        Fields of :class:`Params` to change.

    Returns
    -------
    list of Detection
        In the order of ``targets``.
    """
    _check_threads(threads)
    if hasattr(models, "points") or _is_single_contour(models):
        model_list = [as_contour(cast(ArrayLike, models), name="model")]
    else:
        seq = cast(Sequence[ArrayLike], models)
        model_list = [as_contour(m, name=f"models[{i}]") for i, m in enumerate(seq)]
    target_list = [as_contour(t, name=f"targets[{i}]") for i, t in enumerate(targets)]
    if not target_list:
        return []
    ranges = None
    if size_ranges is not None:
        ranges = [
            None if r is None else _pair(r, f"size_ranges[{i}]") for i, r in enumerate(size_ranges)
        ]
    p = _params(params, overrides)
    out = _core.detect_many(model_list, target_list, p, threads=threads, size_ranges=ranges)
    return [_detection(d) for d in out]


def _pair(value: Any, name: str) -> tuple[float, float]:
    """``value`` as a pair of floats, or a :class:`TypeError` naming it."""
    try:
        lo, hi = value
        return float(lo), float(hi)
    except (TypeError, ValueError):
        raise TypeError(
            f"{name} must be None or a pair of floats (lo, hi), got {value!r}"
        ) from None


def _check_threads(threads: object) -> None:
    if threads is not None and (
        isinstance(threads, bool) or not isinstance(threads, int) or threads < 1
    ):
        raise ContourError(f"threads must be a positive int or None, got {threads!r}")


def shortlist(
    models: Sequence[ArrayLike],
    target: ArrayLike,
    count: int,
    *,
    params: Params | None = None,
    **overrides: Any,
) -> NDArray[np.intp]:
    """The ``count`` models least dissimilar to the target by LAII matching (:func:`match`'s
    dissimilarity), most similar first: the paper's model selection (§2), as a shortlist for
    :func:`detect_best`.

    Matching a model costs a small part of a detection against it (20 MPEG-7 templates at
    ``n = 100``: 12 ms, 1.7 detections; ``benches/bench_python.py``), so a shortlist of a large
    model set saves most of the detections. Over the other members of a class it picks templates
    in the target's own proportions: on the occluded MPEG-7 benchmark, member 1 and the two least
    dissimilar others judge more unoccluded members unoccluded, and find more of the lighter
    occlusions, than member 1 and two fixed others (``docs/evaluation.md`` has the numbers).

    Parameters
    ----------
    models : sequence of array-like of shape (N, 2)
        At least one model contour.
    target : array-like of shape (M, 2)
        The target contour.
    count : int
        How many to keep (at least 1; all of them when there are fewer).
    params : Params, optional
        Matching parameters.
    **overrides
        Fields of :class:`Params` to change.

    Returns
    -------
    ndarray of int, shape (min(count, len(models)),)
        Indices into ``models``, least dissimilar first (ties by index).

    Examples
    --------
    >>> import numpy as np, recontour
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> circle = np.c_[np.cos(t), np.sin(t)] * 50
    >>> square = np.array([[-50, -50], [50, -50], [50, 50], [-50, 50]], float)
    >>> recontour.shortlist([square, circle], 1.5 * circle + 3, 1)
    array([1])
    """
    return _shortlist(
        _model_list(models), as_contour(target, name="target"), count, _params(params, overrides)
    )


def _shortlist(
    models: list[FloatArray], target: FloatArray, count: object, params: dict[str, Any]
) -> NDArray[np.intp]:
    keep = _shortlist_count(count)
    return _least(_core.dissimilarities(models, target, params), keep)


def _shortlist_count(count: object) -> int:
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ContourError(f"shortlist count must be a positive int, got {count!r}")
    return int(count)


def _least(dissimilarities: FloatArray, count: int) -> NDArray[np.intp]:
    """:func:`shortlist`'s answer from the dissimilarities: the ``count`` least, ties by index."""
    return np.argsort(dissimilarities, kind="stable")[:count].astype(np.intp)


def _model_list(models: Sequence[ArrayLike]) -> list[FloatArray]:
    """``models`` as contours, refusing a single contour and an empty sequence."""
    if isinstance(models, np.ndarray) or _is_single_contour(models):
        raise ContourError("models must be a sequence of contours; for one model use detect()")
    model_list = [as_contour(m, name=f"models[{i}]") for i, m in enumerate(models)]
    if not model_list:
        raise ContourError("models is empty: give at least one model contour")
    return model_list


#: Distance (relative to the aligned model's sqrt(area)) at which a target point costs as much in
#: :func:`misfit` as an occluded one.
MISFIT_TOLERANCE = 0.05


def _check_tolerance(tolerance: object, name: str = "tolerance") -> None:
    ok = isinstance(tolerance, int | float) and not isinstance(tolerance, bool)
    if not (ok and math.isfinite(cast(float, tolerance)) and cast(float, tolerance) > 0):
        raise ContourError(f"{name} must be a positive finite number, got {tolerance!r}")


#: What :func:`misfits` charges, on the model's side, for a model point a detection calls
#: occluded that lies inside the target, when at least :data:`HIDDEN_QUORUM` of the detections
#: find an occlusion (an unexplained point costs 1).
HIDDEN_COST = 0.75

#: The share of detections that must find an occlusion for :data:`HIDDEN_COST` to apply.
HIDDEN_QUORUM = 0.75


def _check_unit(value: object, name: str) -> None:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not (ok and 0.0 <= cast(float, value) <= 1.0):
        raise ContourError(f"{name} must be a number in [0, 1], got {value!r}")


#: Which contour :func:`misfit` measures: the target's points against the aligned model, or the
#: model's against the target.
MisfitSide = Literal["target", "model"]
_SIDES = ("target", "model")


def _check_side(side: object, allowed: tuple[str, ...]) -> None:
    if side not in allowed:
        raise ContourError(f"side must be one of {', '.join(allowed)}; got {side!r}")


def misfit(
    detection: Detection,
    *,
    tolerance: float = MISFIT_TOLERANCE,
    side: MisfitSide = "target",
    hidden_cost: float = 1.0,
) -> float:
    """How badly a detection's model, as placed, explains its target: lower is better.

    On the target's side, the mean over the resampled target points of
    ``min((d / (tolerance * s))^2, 1)``, ``d`` the point's distance to the similarity-aligned
    model and ``s`` that model's sqrt(area), where a point the detection calls occluded costs 1:
    every point either fits the model as aligned, or costs as much as an occluded one. On the
    model's side, the same over the aligned model's points and their distances to the target, an
    occluded model point costing 1. The aligned model, not the registered one, is measured, so a
    model that must bend to explain the target scores worse than one that need not.
    :func:`misfits` ranks several detections of one target by it.

    Parameters
    ----------
    detection : Detection
        A result of :func:`detect`.
    tolerance : float, keyword-only
        Distance, relative to the aligned model's sqrt(area), at which a point costs 1.
    side : {"target", "model"}, keyword-only
        Which contour's points are measured.
    hidden_cost : float, keyword-only
        On the model's side, what an occluded model point costs when it lies inside the target,
        where an added occluder would hide it; in [0, 1]. On the target's side every occluded
        point costs 1: those are the occluder's outline, which no model explains.

    Returns
    -------
    float
        In [0, 1]: 0 when every measured point lies on the other contour, 1 when none is within
        ``tolerance`` or all are occluded (and ``hidden_cost`` is 1).
    """
    _check_tolerance(tolerance)
    _check_side(side, _SIDES)
    _check_unit(hidden_cost, "hidden_cost")
    model = np.asarray(detection.aligned_model, dtype=np.float64)
    target = np.asarray(detection.target_points, dtype=np.float64)
    size = contour_size(model)
    if not size > 0:
        return 1.0
    if side == "target":
        points, other = target, model
        occluded = np.asarray(detection.target_occluded, dtype=np.bool_)
    else:
        points, other = model, target
        occluded = np.asarray(detection.model_occluded, dtype=np.bool_)
    cost = np.minimum((distances_to_polygon(points, other) / (tolerance * size)) ** 2, 1.0)
    if detection.occluded:
        cost[occluded] = 1.0
        if side == "model" and hidden_cost != 1.0 and occluded.any():
            hidden = inside_polygon(points[occluded], other)
            cost[np.flatnonzero(occluded)[hidden]] = hidden_cost
    return float(cost.mean())


def occluder_added(detection: Detection) -> bool:
    """Whether a detection reads its occlusion as *added* (something joined the foreground, as
    another person would) rather than *cut* (something hid part of the object, as a pole would).

    True when most of the target points the detection calls occluded lie outside its registered
    model (the end of ``intermediate``; the aligned model when there is none): an added
    occluder's outline runs outside the object, a cut's edge inside it. False when nothing is
    occluded.

    Parameters
    ----------
    detection : Detection
        A result of :func:`detect`.

    Returns
    -------
    bool
    """
    if not detection.occluded:
        return False
    flagged = np.asarray(detection.target_points, dtype=np.float64)[
        np.asarray(detection.target_occluded, dtype=np.bool_)
    ]
    if len(flagged) == 0:
        return False
    shape = _path_end(detection)
    if shape is None:
        shape = np.asarray(detection.aligned_model, dtype=np.float64)
    return bool(np.mean(~inside_polygon(flagged, shape)) > 0.5)


def _path_end(detection: Detection) -> FloatArray | None:
    """The last contour of ``intermediate`` (ours: the registered model), or None without one."""
    path = np.asarray(detection.intermediate, dtype=np.float64)
    return path[-1] if path.ndim == 3 and len(path) > 0 and path.shape[1] >= 3 else None


#: :func:`occluded_points`: where an added occlusion's run ends, a contour point within one
#: resampled spacing of the end is occluded when farther than this from the registered model,
#: relative to the target's sqrt(area) (1.5 px on a 150 px shape).
END_TOLERANCE = 0.01

#: :func:`occluded_points`: where a cut's run ends, a contour point within one resampled spacing
#: of the end is occluded when farther than this many of the contour's mean steps from the
#: visible outline beyond the end, extended in a straight line (1.5 px on an outline traced
#: pixel by pixel, whose steps average 1.1-1.2 px). Measured on the 5-member sweep (ten
#: templates, members 2-6, cut mode, 20-60 %) against the flags as carried: six paper classes
#: .62 .71 .75 .73 .42 -> .64 .72 .75 .73 .45; three more sets of six classes .37 .36 .43 .42
#: .45 -> .37 .40 .50 .47 .48, .30 .38 .40 .30 .21 -> .29 .38 .40 .31 .23 and .51 .45 .50 .42
#: .49 -> .50 .54 .58 .50 .48. With 0.01 x sqrt(area) instead (as for an added occlusion's
#: ends; 2-4 px on these shapes) the paper classes fell to .51 .61 .67 .57 .41; the same rule
#: for an added run's ends, instead of the registered model or beside it, lost up to .03.
CUT_END_STEPS = 1.3


def _refined_ends(
    detection: Detection, contour: FloatArray, flags: NDArray[np.bool_], end_tolerance: float
) -> NDArray[np.bool_]:
    """``flags`` (``detection.target_occluded`` carried over to ``contour``'s points) with the
    ends of the occlusion's runs decided at the contour's own resolution: an added one's
    against the registered model, a cut's against the visible outline (:func:`_cut_ends`)."""
    if not detection.occluded or flags.all() or not flags.any():
        return flags
    points = np.asarray(detection.target_points, dtype=np.float64)
    n = len(contour)
    reach = math.ceil(n / max(len(points), 1))  # one resampled spacing, in contour points
    if not occluder_added(detection):
        return _cut_ends(contour, flags, reach)
    registered = _path_end(detection)
    if registered is None:
        return flags
    scale = contour_size(points)
    ends = np.flatnonzero(flags != np.roll(flags, -1))
    near = np.zeros(n, np.bool_)
    for k in range(-reach + 1, reach + 1):
        near[(ends + k) % n] = True
    out = flags.copy()
    far = distances_to_polygon(contour[near], registered) > end_tolerance * scale
    out[near] = far
    return out


def _cut_ends(contour: FloatArray, flags: NDArray[np.bool_], reach: int) -> NDArray[np.bool_]:
    """``flags`` with each end of a cut's runs decided on the contour's own points.

    Where a cut's edge meets the visible outline, the outline beyond the junction, extended,
    is where the hidden outline runs (the edge starts on it and leaves it), and the registered
    model is no judge (it is off the traced outline there by more than a pixel). So the outline
    is extended by the line through the ``reach + 1`` unflagged points just past the end's
    window (the ``reach`` points either side of the end), and walking out from the run's inside
    the window's points are occluded while farther from that line than :data:`CUT_END_STEPS`
    mean steps of the contour. Left as carried: runs shorter than three windows, ends whose
    line would pass through another run, and ends whose innermost window point lies on the
    line (an edge meeting the outline too gently to tell)."""
    n = len(contour)
    steps = np.hypot(*np.diff(contour, axis=0, append=contour[:1]).T)
    tolerance = CUT_END_STEPS * float(steps.mean())
    out = flags.copy()
    window = np.arange(-reach + 1, reach + 1)  # inside the run to outside, from its end
    for start, stop in cyclic_runs(flags):
        if (stop - start) % n < 3 * reach:
            continue
        for end, outward in (((stop - 1) % n, 1), (start, -1)):
            beyond = (end + outward * np.arange(reach + 1, 2 * reach + 2)) % n
            if flags[beyond].any():
                continue
            line = contour[beyond]
            centre = line.mean(axis=0)
            normal = np.linalg.svd(line - centre)[2][1]
            at = (end + outward * window) % n
            far = np.abs((contour[at] - centre) @ normal) > tolerance
            if not far[0]:
                continue
            last = len(far) - 1 if far.all() else int(np.argmin(far)) - 1
            out[at] = np.arange(len(at)) <= last
    return out


def occluded_points(
    detection: Detection, contour: ArrayLike, *, end_tolerance: float | None = END_TOLERANCE
) -> NDArray[np.bool_]:
    """Which of the target's own points a detection calls occluded.

    :func:`detect` resamples the target (``detection.target_points``); this carries
    ``target_occluded`` back to the contour as given, at any resolution: each point takes the
    flag of the resampled point nearest to it along the contour. Where a run ends, the
    resampling puts the end anywhere within half a spacing of the junction; the points within
    one spacing of each end are therefore decided at the contour's own resolution. Where an
    *added* occlusion's run ends (:func:`occluder_added`), they are occluded when farther than
    ``end_tolerance`` (relative to the target's sqrt(area)) from the registered model (the last
    contour of ``intermediate``). A cut's edge runs inside the model, where that distance does
    not tell: there they are occluded when farther than :data:`CUT_END_STEPS` of the contour's
    mean steps from the visible outline beyond the end, extended in a straight line.

    Parameters
    ----------
    detection : Detection
        A result of :func:`detect` (``method="ours"``: ``intermediate`` ends with the registered
        model) for ``contour``.
    contour : array-like of shape (N, 2) or (N, 1, 2)
        The target as given to :func:`detect`.
    end_tolerance : float or None, keyword-only
        Positive; ``None`` only carries the flags over (an added occlusion's and a cut's).

    Returns
    -------
    ndarray of shape (N,), bool

    Examples
    --------
    >>> import numpy as np, recontour
    >>> t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    >>> circle = np.c_[np.cos(t), np.sin(t)] * 50
    >>> recontour.occluded_points(recontour.detect(circle, circle), circle).any()
    np.False_
    """
    c = _target_checked(contour, end_tolerance)
    return _occluded_points(detection, c, nearest_points, end_tolerance)


def _target_checked(contour: ArrayLike, end_tolerance: float | None) -> FloatArray:
    """The validated ``contour`` of :func:`occluded_points` and :func:`recovered_contour`, its
    ``end_tolerance`` checked too."""
    c = as_contour(contour, name="contour")
    if end_tolerance is not None:
        _check_tolerance(end_tolerance, "end_tolerance")
    return c


#: Each resampled point's nearest contour point: ``nearest(contour, points)``.
Nearest = Callable[[FloatArray, FloatArray], NDArray[np.intp]]


def _asked_once(nearest: Nearest) -> Nearest:
    """``nearest``, computed at the first call and given back at every later one: carrying the
    flags over (:func:`occluded_points`) and placing the spliced parts
    (:func:`recovered_contour`) both ask for the resampled target points' nearest points on the
    same contour, a brute-force search on a large one. Only for calls with the same arguments."""
    memo: list[NDArray[np.intp]] = []

    def once(contour: FloatArray, points: FloatArray) -> NDArray[np.intp]:
        if not memo:
            memo.append(nearest(contour, points))
        return memo[0]

    return once


def _occluded_points(
    detection: Detection,
    contour: FloatArray,
    nearest: Nearest,
    end_tolerance: float | None,
) -> NDArray[np.bool_]:
    """:func:`occluded_points` on a validated contour; ``nearest(contour, points)`` gives each
    resampled point's nearest contour point (the evaluation passes a faster one)."""
    points = np.asarray(detection.target_points, dtype=np.float64).reshape(-1, 2)
    flags = np.asarray(detection.target_occluded, dtype=np.bool_).reshape(-1)
    if len(points) != len(flags):
        raise ContourError(
            f"detection has {len(points)} target points but {len(flags)} target flags"
        )
    if not detection.occluded or not flags.any():
        return np.zeros(len(contour), np.bool_)
    carried = carry_flags(contour, nearest(contour, points), flags)
    if end_tolerance is None:
        return carried
    return _refined_ends(detection, contour, carried, float(end_tolerance))


def recovered_contour(
    detection: Detection,
    contour: ArrayLike,
    *,
    end_tolerance: float | None = END_TOLERANCE,
    flags: ArrayLike | None = None,
) -> FloatArray:
    """The recovered contour at the resolution of the target as given.

    ``detection.recovered`` is built on :func:`detect`'s resampling of the target (100 points by
    default), which cuts the corners of the visible outline too. This keeps every point of
    ``contour`` that :func:`occluded_points` does not flag, as given, and puts in place of each
    run of flagged points the part of ``detection.recovered`` that replaced the resampled
    points there (the model the detection spliced in). Without an occlusion it is the contour
    itself; a flagged run that no spliced part lies on keeps its own points.

    Parameters
    ----------
    detection : Detection
        A result of :func:`detect` (any method) for ``contour``.
    contour : array-like of shape (N, 2) or (N, 1, 2)
        The target as given to :func:`detect`.
    end_tolerance : float or None, keyword-only
        As for :func:`occluded_points`.
    flags : array-like of bool of shape (N,), optional, keyword-only
        The points of ``contour`` to replace, where the caller knows better than the detection
        which part is hidden (the tracker does, at the bridges it fills across a pole); default:
        :func:`occluded_points`'s (``end_tolerance`` is then unused).

    Returns
    -------
    ndarray of shape (K, 2)
        Closed, no closing point, walked the way ``detection.recovered`` is (positive
        orientation), whatever the orientation of ``contour``.

    Examples
    --------
    >>> import numpy as np, recontour
    >>> t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    >>> circle = np.c_[np.cos(t), np.sin(t)] * 50
    >>> det = recontour.detect(circle, circle)
    >>> recontour.recovered_contour(det, circle).shape
    (400, 2)
    """
    c = _target_checked(contour, end_tolerance)
    nearest = _asked_once(nearest_points)
    if flags is None:
        chosen = _occluded_points(detection, c, nearest, end_tolerance)
    else:
        chosen = _point_flags(flags, len(c), "flags")
    return _recovered_contour(detection, c, chosen, nearest)


def _point_flags(flags: ArrayLike, n: int, name: str) -> NDArray[np.bool_]:
    """``flags`` as one boolean per point of a contour of ``n``; ContourError otherwise."""
    out = np.asarray(flags)
    if out.dtype != np.bool_ or out.shape != (n,):
        raise ContourError(
            f"{name} must be {n} booleans, one per point of contour; got "
            f"{out.dtype} of shape {out.shape}"
        )
    return out


def with_hidden(
    detection: Detection,
    contour: ArrayLike,
    hidden: ArrayLike,
    *,
    params: Params | None = None,
    **overrides: Any,
) -> Detection:
    """A detection's recovery redone with the hidden part of its target known.

    Where the caller knows which part of ``contour`` is hidden (another person's instance mask
    touches it, a tracker bridged a pole's gap across it), the detection's own alignment is
    kept and the model registered onto the rest of the outline only, so that the hidden edge
    (the front person's side, the bridge) does not pull it, then spliced in over the hidden
    part. The alignment stays the detection's (e.g. :func:`detect_best`'s choice among several
    templates): on the tracker's benchmark that was the better start than a new alignment
    counted on the visible outline only.

    Parameters
    ----------
    detection : Detection
        A result of :func:`detect` (any method) for ``contour``.
    contour : array-like of shape (N, 2) or (N, 1, 2)
        The target as given to :func:`detect`.
    hidden : array-like of bool of shape (N,)
        Its points known to be hidden; a resampled target point is hidden when its nearest
        point of ``contour`` is.
    params : Params, optional, keyword-only
        The registration's parameters (:attr:`Params.register_iterations`, ...), as detected.
    **overrides
        Fields of :class:`Params` to change.

    Returns
    -------
    Detection
        ``target_occluded`` the hidden resampled points, ``model_occluded`` and ``regions`` the
        model points nearest a hidden edge, ``evidence`` each registered point's distance to the
        visible outline over sqrt(area), ``recovered`` the splice, ``intermediate`` the
        registered model; the rest as ``detection``'s. Nothing hidden: ``detection`` itself.

    Raises
    ------
    ContourError
        For ``hidden`` of another length or dtype, or one that leaves too little of the outline
        visible to register onto.

    Examples
    --------
    >>> import numpy as np, recontour
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> blob = np.c_[(1 + 0.3 * np.cos(3 * t)) * np.cos(t), (1 + 0.3 * np.cos(3 * t)) * np.sin(t)]
    >>> cut = np.minimum(blob, [0.9, 2.0])
    >>> det = recontour.detect(blob, cut)
    >>> known = recontour.with_hidden(det, cut, np.isclose(cut[:, 0], 0.9))
    >>> bool(known.recovered[:, 0].max() > 1.2)
    True
    """
    c = as_contour(contour, name="contour")
    flags = _point_flags(hidden, len(c), "hidden")
    tp = np.ascontiguousarray(detection.target_points, dtype=np.float64)
    on_target = np.ascontiguousarray(flags[nearest_points(c, tp)])
    found = _core.recover_hidden(
        np.ascontiguousarray(detection.aligned_model, dtype=np.float64),
        tp,
        on_target,
        bool(detection.mirrored),
        _params(params, overrides),
    )
    if not found:
        return detection
    return dataclasses.replace(
        detection,
        target_occluded=on_target,
        model_occluded=np.asarray(found["model_occluded"], dtype=np.bool_),
        regions=[(int(a), int(b)) for a, b in found["regions"]],
        evidence=np.asarray(found["evidence"], dtype=np.float64),
        recovered=np.asarray(found["recovered"], dtype=np.float64),
        intermediate=np.asarray(found["intermediate"], dtype=np.float64)[None],
    )


def _along(contour: FloatArray, near: NDArray[np.intp]) -> NDArray[np.intp]:
    """The contour point of each of m resampled points, equally spaced along ``contour`` from
    an unknown start, given each one's nearest contour point ``near``: the start is the median
    offset of those (on a contour that runs past itself, as a cut's thin slivers do, a point's
    nearest contour point can lie on the other side), and each point is put where its arc
    length falls."""
    m, n = len(near), len(contour)
    seg = np.linalg.norm(np.roll(contour, -1, axis=0) - contour, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    length = float(cum[-1])
    if m == 0 or length <= 0:
        return np.asarray(near, dtype=np.intp)
    step = length / m
    offsets = (cum[near] - step * np.arange(m)) % length
    # The median on the circle: around the circular mean, deviations wrapped to half a turn.
    angle = 2 * np.pi * offsets / length
    centre = float(np.arctan2(np.sin(angle).mean(), np.cos(angle).mean())) % (2 * np.pi)
    ref = centre / (2 * np.pi) * length
    start = ref + float(np.median((offsets - ref + length / 2) % length - length / 2))
    at = (start + step * np.arange(m)) % length
    k = np.clip(np.searchsorted(cum, at, side="right") - 1, 0, n - 1)
    nxt = np.minimum(k + 1, n)
    closer = (cum[nxt] - at) < (at - cum[k])
    return np.asarray(np.where(closer, nxt % n, k), dtype=np.intp)


def _recovered_contour(
    detection: Detection,
    contour: FloatArray,
    flags: NDArray[np.bool_],
    nearest: Nearest,
) -> FloatArray:
    """:func:`recovered_contour` from the flags on ``contour``'s points (the evaluation passes
    the ones it scores, and a faster ``nearest``).

    ``detection.recovered`` holds the visible resampled points verbatim, in order, with each
    run of occluded ones replaced by a spliced part; the resampled points give every such part
    its place on ``contour`` (where the run's middle falls along it, :func:`_along`), and each
    flagged run of ``contour`` takes the parts placed on it, in order."""
    recovered = np.asarray(detection.recovered, np.float64).reshape(-1, 2)
    points = np.asarray(detection.target_points, np.float64).reshape(-1, 2)
    occluded = np.asarray(detection.target_occluded, np.bool_).reshape(-1)
    given = np.asarray(contour, dtype=np.float64).reshape(-1, 2)
    f = np.asarray(flags, dtype=np.bool_).reshape(-1)
    reverse = np.sign(signed_area(given)) * np.sign(signed_area(points)) < 0
    c, f = (given[::-1], f[::-1]) if reverse else (given, f)
    if not f.any():
        return np.array(c)
    if f.all() or not occluded.any() or occluded.all() or len(points) != len(occluded):
        return np.array(recovered)
    n = len(c)
    near = nearest(given, points)  # indexes the contour as given
    on_contour = _along(c, n - 1 - near if reverse else near)
    # Where each visible resampled point sits in `recovered` (walked from the first visible one).
    m = len(points)
    first = int(np.flatnonzero(~occluded)[0])
    visible = [(first + k) % m for k in range(m) if not occluded[(first + k) % m]]
    where: dict[tuple[float, float], list[int]] = {}
    for k, q in enumerate(recovered.tolist()):
        where.setdefault((q[0], q[1]), []).append(k)
    at = np.full(m, -1)
    i = 0
    for j in visible:
        found = where.get((float(points[j, 0]), float(points[j, 1])), [])
        k = bisect.bisect_left(found, i)
        if k == len(found):
            return np.array(recovered)  # not a splice of these points: keep it as it is
        at[j] = i = found[k]
        i += 1
    # Each resampled run's spliced part, placed where its middle falls on the contour.
    parts: dict[int, list[tuple[int, FloatArray]]] = {}
    owner = np.full(n, -1)
    runs = [(u, (stop - u) % n) for u, stop in cyclic_runs(f)]  # (first, length): not all
    for r, (u, length) in enumerate(runs):
        owner[(u + np.arange(length)) % n] = r
    for u, stop in cyclic_runs(occluded):
        length = (stop - u) % m
        before, after = at[(u - 1) % m], at[(u + length) % m]
        part = recovered[
            (before + 1 + np.arange((after - before - 1) % len(recovered))) % len(recovered)
        ]
        middle = int(on_contour[(u + length // 2) % m])
        if owner[middle] >= 0:
            r = int(owner[middle])
            offset = (middle - runs[r][0]) % n
            parts.setdefault(r, []).append((offset, part))
    out: list[FloatArray] = []
    for r, (u, length) in enumerate(runs):
        end = (u + length) % n
        nxt = runs[(r + 1) % len(runs)][0]
        gap = (nxt - end) % n  # runs are maximal: at least one visible point between
        if r in parts:
            out.extend(part for _, part in sorted(parts[r], key=lambda x: x[0]))
        else:
            out.append(c[(u + np.arange(length)) % n])
        out.append(c[(end + np.arange(gap)) % n])
    return np.concatenate(out) if out else np.array(c)


#: How :func:`misfits` and :func:`detect_best` choose the side: ``"auto"`` or a :data:`MisfitSide`.
RankSide = Literal["auto", "target", "model"]
_RANK_SIDES = ("auto", *_SIDES)


def misfits(
    detections: Sequence[Detection],
    *,
    tolerance: float = MISFIT_TOLERANCE,
    side: RankSide = "auto",
    hidden_cost: float = HIDDEN_COST,
) -> FloatArray:
    """:func:`misfit` of several detections of one target (e.g. against several templates), all
    on the same side, so that the least is the model that explains the target best.

    The sides differ when something joined the foreground: its outline is target contour that no
    model should explain, yet a model that happens to run along it explains it on the target's
    side, while on the model's side that model's extra contour costs and the occlusion costs only
    the model's hidden part. When the occluder cuts the object, its edge lies inside the model and
    the target's side is the fairer judge. ``side="auto"`` measures every detection on the model's
    side when most of those that find an occlusion read it as added (:func:`occluder_added`), on
    the target's side otherwise. On the occluded MPEG-7 benchmark with three templates per class
    it lifts success in add mode and leaves cut mode and unoccluded members about as they were
    (``docs/evaluation.md`` has the numbers).

    On the model's side, once at least :data:`HIDDEN_QUORUM` of the detections find an
    occlusion, a model point a detection calls hidden costs ``hidden_cost`` instead of 1 when it
    lies inside the target, where an added occluder would hide it: with the templates agreeing
    that something is hidden, a template that fits the visible part and hides the rest behind
    the occluder should beat one stretched over the occluder's outline, which explains more
    points loosely. Below the quorum every occluded point costs 1, so that a deformation one
    template reads as occlusion does not pay. With five templates per class it lifts success in
    add mode at 40-60 % occlusion on every class set measured and leaves cut mode and unoccluded
    members about as they were (``docs/evaluation.md`` has the numbers).

    Parameters
    ----------
    detections : sequence of Detection
        Results of :func:`detect` for the same target.
    tolerance : float, keyword-only
        See :func:`misfit`.
    side : {"auto", "target", "model"}, keyword-only
        The side, or how it is chosen (see above).
    hidden_cost : float, keyword-only
        In [0, 1]; 1 charges hidden points as unexplained ones (see above and :func:`misfit`).

    Returns
    -------
    ndarray of shape (k,)
        One misfit per detection, in order.
    """
    _check_tolerance(tolerance)
    _check_side(side, _RANK_SIDES)
    _check_unit(hidden_cost, "hidden_cost")
    chosen: MisfitSide
    if side == "auto":
        votes = [occluder_added(d) for d in detections if d.occluded]
        chosen = "model" if 2 * sum(votes) > len(votes) else "target"
    else:
        chosen = side
    occluded = sum(bool(d.occluded) for d in detections)
    cost = hidden_cost if occluded >= HIDDEN_QUORUM * len(detections) else 1.0
    return np.array(
        [misfit(d, tolerance=tolerance, side=chosen, hidden_cost=cost) for d in detections], float
    )


#: Weight, in :func:`detect_best`'s ranking, of a detection's :func:`recovered_dissimilarity`
#: to the other models, added to its misfit.
RECOVERY_WEIGHT = 8.0

#: How far above the least misfit a detection may be and still be ranked by its recovered
#: contour too (:data:`RECOVERY_WEIGHT`); farther ones are out of the running. 0.1 (it was
#: 0.05): on the occluded MPEG-7 sweep with seven templates (members 2-6, levels 20-60 %) 15
#: of 40 level-and-mode cells of four class sets gained 0.01-0.03, one lost 0.01, the
#: unoccluded members were judged as before; margins up to 0.2 did about as well.
RECOVERY_MARGIN = 0.1


def _check_nonnegative(value: object, name: str) -> None:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not (ok and math.isfinite(cast(float, value)) and cast(float, value) >= 0):
        raise ContourError(f"{name} must be a finite number >= 0, got {value!r}")


def recovered_dissimilarity(
    detection: Detection,
    models: Sequence[ArrayLike],
    *,
    params: Params | None = None,
    **overrides: Any,
) -> float:
    """The least LAII dissimilarity (:func:`match`'s) of the detection's recovered contour to
    any of ``models``: how much the contour it recovers looks like a member of the class.

    Two detections of one occluded target can explain it about equally well, one hiding the
    right part and the other absorbing some of the occluder into the object, or hiding a part
    that is there; the contour the first recovers is the one that looks like the other models.
    :func:`detect_best` adds :data:`RECOVERY_WEIGHT` times this, measured against the models
    other than the detection's own, to the misfits of the detections within
    :data:`RECOVERY_MARGIN` of the least. LAII matching is blind to scale, so this cannot judge
    a model placed at the wrong size; the misfit does.

    Parameters
    ----------
    detection : Detection
        A result of :func:`detect`.
    models : sequence of array-like of shape (N, 2)
        At least one model contour; for a fair comparison, not the detection's own model.
    params : Params, optional
        Matching parameters.
    **overrides
        Fields of :class:`Params` to change.

    Returns
    -------
    float
        In [0, 1]; 1 when the recovered contour cannot be matched (degenerate).

    Examples
    --------
    >>> import numpy as np, recontour
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> circle = np.c_[np.cos(t), np.sin(t)] * 50
    >>> det = recontour.detect(circle, 2 * circle + 5)
    >>> round(recontour.recovered_dissimilarity(det, [circle * 0.5]), 3)
    0.0
    """
    models_ = _model_list(models)
    compare = _comparer(models_, _params(params, overrides))
    return _recovered_dissimilarity(detection, compare, list(range(len(models_))))


#: ``compare(target, indices)``: the LAII dissimilarity of a contour to each of some models
#: (by index), as ``_core.dissimilarities`` or a ``_core.ModelSet``'s gives it.
Compare = Callable[[FloatArray, list[int]], FloatArray]


def _pool_compare(pool: Any, where: Sequence[int]) -> Compare:
    """The ranking's ``compare`` over a compiled model set (``_core.ModelSet``): the
    dissimilarities of a contour to the set's models ``where[i]`` for the ranking's indices
    ``i``."""

    def compare(contour: FloatArray, indices: list[int]) -> FloatArray:
        return np.asarray(pool.dissimilarities(contour, [where[i] for i in indices]))

    return compare


def _comparer(models: list[FloatArray], params: dict[str, Any]) -> Compare:
    """``models`` compared with ``_core.dissimilarities`` (described again at each call)."""

    def compare(target: FloatArray, indices: list[int]) -> FloatArray:
        return _core.dissimilarities([models[i] for i in indices], target, params)

    return compare


def _recovered_dissimilarities(
    detection: Detection, compare: Compare, indices: list[int]
) -> FloatArray:
    """The dissimilarity of the detection's recovered contour to each model of ``indices``
    (all 1 when that contour is degenerate: as unlike as can be)."""
    recovered = np.ascontiguousarray(np.asarray(detection.recovered, np.float64).reshape(-1, 2))
    try:
        return np.asarray(compare(recovered, indices), np.float64)
    except ContourError as exc:
        if str(exc).startswith("target"):
            return np.ones(len(indices))
        raise


def _recovered_dissimilarity(detection: Detection, compare: Compare, indices: list[int]) -> float:
    return float(np.min(_recovered_dissimilarities(detection, compare, indices)))


def _least_to_others(
    dets: Sequence[Detection], at: list[int], own: Sequence[int], count: int, compare: Compare
) -> dict[int, float]:
    """:func:`_recovered_dissimilarity` of each ``dets[j]``, ``j`` in ``at``, to the ``count``
    models other than its own (``own[j]``). Detections that recover the same contour (every
    unoccluded one gives back the resampled target) share one comparison with all the models,
    each taking the least over the others: the same numbers, fewer matchings."""
    groups: dict[bytes, list[int]] = {}
    for j in at:
        key = np.ascontiguousarray(np.asarray(dets[j].recovered, np.float64)).tobytes()
        groups.setdefault(key, []).append(j)
    out: dict[int, float] = {}
    for group in groups.values():
        if len(group) == 1:
            j = group[0]
            out[j] = _recovered_dissimilarity(
                dets[j], compare, [i for i in range(count) if i != own[j]]
            )
            continue
        every = _recovered_dissimilarities(dets[group[0]], compare, list(range(count)))
        for j in group:
            out[j] = float(np.min(np.delete(every, own[j])))
    return out


#: :func:`detect_best`'s agreement check: an occluded winner whose flagged target points overlap
#: those of the other occluded detections by less than this (mean intersection over union) gives
#: way to the best unoccluded detection when that one's misfit is within
#: :data:`AGREEMENT_MARGIN` of the winner's: an occlusion no other template sees where it does is
#: more likely the template's own difference from the target. 0 turns the check off.
AGREEMENT = 0.3

#: See :data:`AGREEMENT`.
AGREEMENT_MARGIN = 0.05


def _agreement(dets: Sequence[Detection], at: int) -> float:
    """The mean intersection over union of ``dets[at]``'s flagged target points with those of
    every other occluded detection (0 when there is none); NaN when the detections do not share
    one resampled target."""
    own = np.asarray(dets[at].target_occluded, dtype=np.bool_)
    others = [
        np.asarray(d.target_occluded, dtype=np.bool_)
        for j, d in enumerate(dets)
        if j != at and d.occluded
    ]
    if any(o.shape != own.shape for o in others):
        return math.nan
    ious = [float((own & o).sum()) / max(int((own | o).sum()), 1) for o in others]
    return float(np.mean(ious)) if ious else 0.0


def _agreed(
    dets: Sequence[Detection], scores: FloatArray, at: int, agreement: float, margin: float
) -> int:
    """``at``, or the best unoccluded detection when ``dets[at]`` fails the agreement check
    (:data:`AGREEMENT`)."""
    clear = [j for j, d in enumerate(dets) if not d.occluded]
    if agreement == 0 or not dets[at].occluded or not clear:
        return at
    alt = min(clear, key=lambda j: float(scores[j]))
    if scores[alt] > scores[at] + margin or not _agreement(dets, at) < agreement:
        return at
    return alt


#: :func:`detect_best`'s consensus (``consensus=k``): a detection's vote in the consensus of
#: flagged target points weighs ``exp(-(misfit - least misfit) / CONSENSUS_SCALE)``.
CONSENSUS_SCALE = 0.05

#: See :data:`CONSENSUS_SCALE`: a target point is in the consensus when the votes that flag it
#: weigh more than this share of all.
CONSENSUS_SHARE = 0.5


def _check_consensus(value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ContourError(f"consensus must be an int >= 0, got {value!r}")
    return int(value)


def _consensus(dets: Sequence[Detection], scores: FloatArray, order: Sequence[int]) -> int:
    """Of ``order`` (positions in ``dets``, best ranked first), the detection whose flagged
    target points overlap the consensus of every detection most (intersection over union; 1
    when both are empty), the best ranked of equals; ``order[0]`` when the detections do not
    share one resampled target. The consensus: the target points flagged by votes weighing
    more than :data:`CONSENSUS_SHARE` of all, each detection's vote weighing
    ``exp(-(misfit - least) / CONSENSUS_SCALE)``."""
    flags = [np.asarray(d.target_occluded, dtype=np.bool_) for d in dets]
    if len({f.shape for f in flags}) != 1:
        return order[0]
    f = np.stack(flags)
    w = np.exp(-(scores - scores.min()) / CONSENSUS_SCALE)
    vote = (w[:, None] * f).sum(axis=0) > CONSENSUS_SHARE * w.sum()

    def overlap(j: int) -> float:
        union = int(np.count_nonzero(f[j] | vote))
        return 1.0 if union == 0 else np.count_nonzero(f[j] & vote) / union

    return max(order, key=overlap)  # max keeps the first of equals


#: :func:`detect_best`'s ranking options, each by the name of :func:`_best`'s argument it
#: becomes (the evaluation's method specs hold them beside :class:`Params` fields).
RANKING_ARGUMENTS: Final[dict[str, str]] = {
    "tolerance": "tolerance",
    "side": "side",
    "hidden_cost": "hidden_cost",
    "recovery_weight": "weight",
    "recovery_margin": "margin",
    "agreement": "agreement",
    "agreement_margin": "agreement_margin",
    "consensus": "consensus",
}


def _best(
    dets: Sequence[Detection],
    models: list[FloatArray],
    own: Sequence[int],
    params: dict[str, Any],
    *,
    tolerance: float = MISFIT_TOLERANCE,
    side: RankSide = "auto",
    hidden_cost: float = HIDDEN_COST,
    weight: float = RECOVERY_WEIGHT,
    margin: float = RECOVERY_MARGIN,
    agreement: float = AGREEMENT,
    agreement_margin: float = AGREEMENT_MARGIN,
    consensus: int = 0,
    compare: Compare | None = None,
) -> tuple[int, FloatArray, FloatArray]:
    """The ranking of :func:`detect_best`: ``dets[j]`` is the detection against
    ``models[own[j]]``. Returns the winner's position in ``dets``, the misfits, and the
    recovered dissimilarities (NaN for detections outside the margin, or when there is no
    other model to compare with). ``compare`` matches against ``models`` by index (default:
    :func:`_comparer`; the evaluation passes one whose models are described once)."""
    scores = misfits(dets, tolerance=tolerance, side=side, hidden_cost=hidden_cost)
    recovered = np.full(len(dets), np.nan)
    near = np.flatnonzero(scores <= scores.min() + margin)
    if weight == 0 or len(near) < 2 or len(models) < 2:
        order = near[np.argsort(scores[near], kind="stable")]  # the first is argmin(scores)
    else:
        compare = compare or _comparer(models, params)
        for j, value in _least_to_others(dets, near.tolist(), own, len(models), compare).items():
            recovered[j] = value
        ranked = scores[near] + weight * recovered[near]
        order = near[np.argsort(ranked, kind="stable")]
    at = int(order[0])
    if consensus > 1 and len(order) > 1:
        at = _consensus(dets, scores, [int(j) for j in order[:consensus]])
    return _agreed(dets, scores, at, agreement, agreement_margin), scores, recovered


def _best_in_set(
    pool: Any,
    shapes: Sequence[FloatArray],
    target: FloatArray,
    count: int,
    params: dict[str, Any],
    *,
    bounds: tuple[float, float] | None = None,
    threads: int | None = 1,
    **ranking: Any,
) -> tuple[Detection, list[Detection]]:
    """:func:`detect_best` over the ``count`` models of a compiled set (``pool``, a
    ``_core.ModelSet`` of ``shapes`` with ``params``) least dissimilar to ``target``: the same
    detections and ranking, the models described once for every target. ``bounds``: the
    target's own ``size_range``; ``threads``: as :func:`_ranked_in_set`'s; ``ranking``:
    :func:`_best`'s options. Returns the winner and the shortlisted models' detections, in
    shortlist order."""
    t = np.ascontiguousarray(target, dtype=np.float64)
    chosen = _set_shortlist(pool, t, count)
    at, dets, _, _ = _ranked_in_set(
        pool, shapes, t, chosen, params, bounds=bounds, threads=threads, **ranking
    )
    return dets[at], dets


def _set_shortlist(pool: Any, target: FloatArray, count: int | None) -> list[int]:
    """:func:`shortlist` over a compiled set: the ``count`` of its models least dissimilar to
    ``target`` (ties by index), or all of them in order when ``count`` is None."""
    every = list(range(len(pool)))
    if count is None:
        return every
    return [int(i) for i in _least(pool.dissimilarities(target, every), count)]


def _ranked_in_set(
    pool: Any,
    shapes: Sequence[FloatArray],
    target: FloatArray,
    chosen: Sequence[int],
    params: dict[str, Any],
    *,
    bounds: tuple[float, float] | None = None,
    threads: int | None = 1,
    **ranking: Any,
) -> tuple[int, list[Detection], FloatArray, FloatArray]:
    """The detections of ``target`` against the models ``chosen`` of a compiled set (``pool``,
    a ``_core.ModelSet`` of ``shapes`` with ``params``), on ``threads`` threads (None: one per
    core), and :func:`_best`'s ranking of them (``ranking``: its options), compared against the
    chosen models only: the winner's position in ``chosen``, the detections, the misfits and
    the recovered dissimilarities."""
    workers = threads if threads is not None else os.cpu_count() or 1
    dets = [_detection(d) for d in pool.detect(target, list(chosen), bounds, workers)]
    at, scores, recovered = _best(
        dets,
        [shapes[i] for i in chosen],
        range(len(chosen)),
        params,
        compare=_pool_compare(pool, chosen),
        **ranking,
    )
    return at, dets, scores, recovered


@dataclass(frozen=True, slots=True)
class BestDetection:
    """What :func:`detect_best` finds.

    Attributes
    ----------
    index : int
        The chosen model's position in ``models``.
    detection : Detection
        Its detection.
    misfits : ndarray of shape (k,)
        :func:`misfits` of the models' detections, in the order of ``models``.
    recovered_dissimilarities : ndarray of shape (k,)
        :func:`recovered_dissimilarity` of the detections ranked by it (those within
        ``recovery_margin`` of the least misfit) against the other models; NaN for the rest.
    """

    index: int
    detection: Detection
    misfits: FloatArray
    recovered_dissimilarities: FloatArray


def detect_best(
    models: Sequence[ArrayLike],
    target: ArrayLike,
    *,
    params: Params | None = None,
    threads: int | None = None,
    tolerance: float = MISFIT_TOLERANCE,
    side: RankSide = "auto",
    hidden_cost: float = HIDDEN_COST,
    shortlist: int | None = None,
    recovery_weight: float = RECOVERY_WEIGHT,
    recovery_margin: float = RECOVERY_MARGIN,
    agreement: float = AGREEMENT,
    agreement_margin: float = AGREEMENT_MARGIN,
    consensus: int = 0,
    **overrides: Any,
) -> BestDetection:
    """:func:`detect` against several models (e.g. several templates of a class), keeping the
    detection whose model explains the target best (least :func:`misfits`) and whose recovered
    contour looks most like the other models.

    Several templates cover a class's variation that one cannot: with one, a member's own
    proportions read as occlusion. The detections run in parallel (as :func:`detect_many`'s,
    the target described once for all of them). Among
    those whose misfit is within ``recovery_margin`` of the least, the winner is the one of
    least misfit plus ``recovery_weight`` times its :func:`recovered_dissimilarity` to the
    models other than its own: of two readings that explain the target about equally, the one
    whose recovered contour is a plausible member of the class. On the occluded MPEG-7
    benchmark with five templates it lifts success at most levels of both modes on every class
    set measured and leaves unoccluded members about as they were (``docs/evaluation.md`` has
    the numbers).

    An occluded winner must agree with the other templates' readings: when its flagged target
    points overlap those of the other occluded detections by less than ``agreement`` (mean
    intersection over union; none at all when it is the only one) and the best unoccluded
    detection's misfit is within ``agreement_margin`` of its own, that one wins instead. A
    template's own difference from the target (a longer fin, a thinner leg) is read as occlusion
    where that template differs; a real occluder hides the same part from all of them.

    With ``consensus=k`` (k >= 2), before the agreement check, the winner is the one of the
    ``k`` best ranked (misfit plus recovered dissimilarity, among those within the margin)
    whose flagged target points overlap most the points that the detections, weighted by their
    misfits (:data:`CONSENSUS_SCALE`), flag by a majority (:data:`CONSENSUS_SHARE`). With the
    shipped pose models as templates of real people it found more added and cut parts and
    judged more unoccluded people so (:data:`recontour.recover.PEOPLE_RANKING` has the numbers).
    Off by default: on the occluded MPEG-7 benchmark's 5-member sweep (six classes, 13 class
    templates, levels 20-60 %) ``consensus=3`` found fewer added parts (.79 .77 .71 .55 .27 ->
    .77 .75 .64 .51 .23) and about as many cut ones (.63 .74 .80 .74 .56 -> .63 .71 .80 .72
    .57), the unoccluded members all judged so either way.

    With ten templates, resampling the target finer than the models (``target_n=150`` with
    the default ``n=100``, as the evaluation's ``ours-13`` does) lifted success on all four
    class sets of the benchmark's 5-member sweep, cut mode most, and judged as many or more
    unoccluded members so; with a single template (:func:`detect`) the same change misread
    more unoccluded members (``docs/evaluation.md`` has the numbers), so it is not the default.

    Parameters
    ----------
    models : sequence of array-like of shape (N, 2)
        At least one model contour.
    target : array-like of shape (M, 2)
        The target contour.
    params : Params, optional
        Parameters, shared by every model.
    threads : int, optional
        Worker threads (default: one per core).
    tolerance : float, keyword-only
        See :func:`misfit`.
    side : {"auto", "target", "model"}, keyword-only
        See :func:`misfits`.
    hidden_cost : float, keyword-only
        See :func:`misfits`.
    shortlist : int, optional, keyword-only
        Detect against only this many models, those least dissimilar to the target by LAII
        matching (the function :func:`shortlist`); default: every model.
    recovery_weight : float, keyword-only
        At least 0; 0 ranks by misfit alone (see above).
    recovery_margin : float, keyword-only
        At least 0: how far above the least misfit a detection stays in the running (see above).
    agreement : float, keyword-only
        In [0, 1]; 0 turns the agreement check off (see above and :data:`AGREEMENT`).
    agreement_margin : float, keyword-only
        At least 0: how far above the winner's misfit the best unoccluded detection may be and
        still replace a winner that fails the agreement check.
    consensus : int, keyword-only
        At least 0: the number of best-ranked detections the consensus chooses among (see
        above); 0 or 1 turns it off.
    **overrides
        Fields of :class:`Params` to change.

    Returns
    -------
    BestDetection
        The chosen model's index, its detection, every model's misfit and the recovered
        dissimilarities that decided (NaN for a model left off the shortlist).

    Examples
    --------
    >>> import numpy as np, recontour
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> circle = np.c_[np.cos(t), np.sin(t)] * 50
    >>> square = np.array([[-50, -50], [50, -50], [50, 50], [-50, 50]], float)
    >>> recontour.detect_best([square, circle], circle).index
    1
    """
    model_list = _model_list(models)
    one = as_contour(target, name="target")
    _check_tolerance(tolerance)
    _check_side(side, _RANK_SIDES)
    _check_unit(hidden_cost, "hidden_cost")
    _check_nonnegative(recovery_weight, "recovery_weight")
    _check_nonnegative(recovery_margin, "recovery_margin")
    _check_unit(agreement, "agreement")
    _check_nonnegative(agreement_margin, "agreement_margin")
    consensus = _check_consensus(consensus)
    _check_threads(threads)
    options = _params(params, overrides)
    keep = None if shortlist is None else _shortlist_count(shortlist)
    # The models described once for their detections and the ranking's comparisons, the target
    # once for every model (detect_many would describe it once a model).
    pool = _core.ModelSet(model_list, options)
    chosen = _set_shortlist(pool, one, keep)
    at, dets, scores, recovered = _ranked_in_set(
        pool,
        model_list,
        one,
        chosen,
        options,
        threads=threads,
        tolerance=tolerance,
        side=side,
        hidden_cost=hidden_cost,
        weight=recovery_weight,
        margin=recovery_margin,
        agreement=agreement,
        agreement_margin=agreement_margin,
        consensus=consensus,
    )
    every, every_recovered = np.full(len(model_list), np.nan), np.full(len(model_list), np.nan)
    every[chosen], every_recovered[chosen] = scores, recovered
    return BestDetection(int(chosen[at]), dets[at], every, every_recovered)


def _is_single_contour(x: Any) -> bool:
    if isinstance(x, np.ndarray):
        return x.ndim in (2, 3) and x.dtype != object
    try:
        first = x[0]
        return np.ndim(first) == 1  # a list of (x, y) pairs
    except (TypeError, IndexError, KeyError):
        return False
