"""The occluded MPEG-7 benchmark of Zhang et al. 2012 (§4), made exact; the ``evaluate`` command.

Per class, member 1 is the template (the model); every other member is occluded by
:mod:`recontour.occlusion` (one rectangle, one ellipse, one blob, two shapes, three shapes; 20-80 %
of the contour hidden; **add** and **cut** modes), and also tested unoccluded. Every configuration
in :data:`METHODS` runs on the same cases. Scores, all on the occluded (target) contour and by
contour length:

* **success**, the paper's rule: with T the truly occluded part (pseudo-contour, from the
  geometry) and D the detected one, ``|D & T| >= 0.9 |T|`` and ``|D| <= 1.1 |T|``;
* per-point **precision** ``|D & T| / |D|`` and **recall** ``|D & T| / |T|`` (NaN when the
  denominator is empty);
* unoccluded members **judged unoccluded** (``det.occluded`` is False), per class (Figure 11);
* **recovery error**: the symmetric mean contour distance of the recovered contour at the
  traced contour's own resolution (``recontour.recovered_contour``: its visible pixels as they
  are, ``det.recovered``'s stretch over each detected run) to the unoccluded original contour
  over sqrt(original area), against the same for the occluded contour itself.

``det.target_points`` resample the target contour; each of them is projected to its nearest pixel
of the target contour, and every contour pixel takes the flag of the resampled point nearest to
it along the contour, so D is measured on the same pixels as T. For recontour's detector (the
methods with ``method="ours"``) D is what ``recontour.occluded_points`` gives: an added
occlusion's run ends are then decided on the pixels themselves; the paper's and the crude method
keep the plain carrying.

Outputs in the ``out`` folder: ``cases.csv`` (one row per case and method), ``summary.json``,
``summary.md`` (the headline table; its rates' 95 % intervals, resampling members with all their
cases, :func:`recontour._stats.cluster_interval`, also in ``summary.json`` as ``ci95``; where the
occluded cases end up, :func:`outcome`; for a multi-template method, what a perfect choice
among its templates would reach), and PNG plots:
``figure10_<mode>.png`` (success vs level per class, one panel per method),
``success_vs_level.png`` (methods compared), ``figure11.png`` (unoccluded judged unoccluded),
``recovery_error.png`` and ``gallery_<method>.png``. :mod:`recontour.compare` pairs the cases of
two runs (or two methods of one) to judge a change.

Examples
--------
From the shell::

    recontour evaluate mpeg7 --data ../shared/data/mpeg7 --out out/mpeg7

From Python::

    from recontour.evaluation import evaluate_mpeg7
    summary = evaluate_mpeg7("../shared/data/mpeg7", "out/mpeg7", classes=["bell"], members=3)
    print(summary.table())
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import math
import multiprocessing
import os
import re
import time
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final, Protocol, TypeVar

import cv2
import numpy as np
from numpy.typing import NDArray

from recontour import occlusion as occ_mod
from recontour._geometry import carry_flags, contour_size, distances_to_polygon, nearest_points
from recontour._stats import cluster_interval
from recontour.io import read_mask, read_shape
from recontour.occlusion import KINDS, LEVELS, MODES, Occlusion, Shape, arc_weights

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from recontour._api import Compare, Nearest

__all__ = [
    "DEFAULT_CLASSES",
    "GOALS",
    "METHODS",
    "OUTCOMES",
    "SHALLOW_PX",
    "CaseResult",
    "DetectionLike",
    "Score",
    "Summary",
    "contour_distance",
    "evaluate_mpeg7",
    "find_members",
    "outcome",
    "register",
    "run",
    "score_flags",
    "success_rule",
    "transfer_flags",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
ArrayLikeBool = NDArray[np.bool_] | Sequence[bool]
ArrayLikeFloat = NDArray[np.floating] | Sequence[float]

#: The configurations compared in one run: name -> overrides of ``recontour.Params`` (passed to
#: ``recontour.detect(model, target, **overrides)``). Adding a method is one line. Each entry
#: names its ``method`` explicitly: the ablations are ablations of the paper's method, whatever
#: the library's default is. The key ``templates`` (not a parameter) gives a method k templates
#: per class: member ``template`` and the k - 1 other members (never the target) least
#: dissimilar to the target by LAII matching (``recontour.shortlist``), the detection kept being
#: the one ``recontour.detect_best`` keeps (least ``recontour.misfits``, the recovered contour
#: deciding between near-equals: ``recontour.recovered_dissimilarity``; an occlusion the other
#: templates do not see there giving way to an unoccluded reading nearly as good:
#: ``recontour.AGREEMENT``). The key ``known_size`` (not a parameter either) gives the detector
#: the member's unoccluded size (``size_range`` from the square root of its area,
#: ``recontour.size_range``): an oracle for one image, what a tracker knows of a person.
METHODS: dict[str, dict[str, Any]] = {
    "paper": {"method": "paper"},  # the paper's method as written
    "ours": {"method": "ours"},  # the improved method (recontour's default)
    # ... with thirteen templates per class, the edges cuts leave across protrusions, and the
    # target resampled to 150 points (the models to 100)
    "ours-13": {"method": "ours", "templates": 13, "cut_edges": True, "target_n": 150},
    # ... and the member's unoccluded size known (not run by default: DEFAULT_METHODS)
    "ours-13-sized": {
        "method": "ours",
        "templates": 13,
        "cut_edges": True,
        "target_n": 150,
        "known_size": True,
    },
    "crude": {"method": "crude"},  # §3's crude method: match, threshold displacements
    "no-morph": {"method": "paper", "morph": False},  # ablation: only (aligned model, target)
    "uniform": {"method": "paper", "stiffness": "uniform"},  # ablation: every spring alpha
    "raw-eq8": {"method": "paper", "robust_change": False},  # ablation: eq. 8 without eq. 9
}

#: The methods a run takes by default: all but those given the member's size (an oracle, and
#: a second thirteen-template method would take the six-class run past ten minutes).
DEFAULT_METHODS: Final[tuple[str, ...]] = tuple(
    m for m in METHODS if not METHODS[m].get("known_size")
)

#: The paper's six classes.
DEFAULT_CLASSES: Final[tuple[str, ...]] = (
    "bell",
    "car",
    "children",
    "flatfish",
    "bottle",
    "hammer",
)

#: The goals of issue 3, checked per method in ``summary.json``.
GOALS: Final[dict[str, float]] = {
    "success_30_70": 0.9,  # success at every level 30-70 %, both modes
    "success_20": 0.7,  # success at 20 %, both modes
    "unoccluded_per_class": 0.95,  # unoccluded judged unoccluded, every class
    "recovery_ratio_20_60": 1.0 / 3.0,  # recovered / occluded contour error, at most, 20-60 %
}

_SAMPLES: Final[int] = 256  # points per contour for the mean contour distance
_RULE_LOW: Final[float] = 0.9
_RULE_HIGH: Final[float] = 1.1
_GALLERY_ROWS: Final[int] = 6


class DetectionLike(Protocol):
    """What the evaluation reads of a ``recontour.Detection``."""

    @property
    def model_points(self) -> Any: ...
    @property
    def target_points(self) -> Any: ...
    @property
    def evidence(self) -> Any: ...
    @property
    def model_occluded(self) -> Any: ...
    @property
    def target_occluded(self) -> Any: ...
    @property
    def occluded(self) -> bool: ...
    @property
    def recovered(self) -> Any: ...


#: ``detector(model, target, **overrides)``, e.g. ``recontour.detect``.
Detector = Callable[..., DetectionLike]


# --------------------------------------------------------------------------------------------
# Scoring
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Score:
    """Detected vs true occluded part of one target contour, by length.

    Attributes
    ----------
    true_length, detected_length, overlap : float
        |T|, |D| and |D & T| in pixels of contour length.
    success : bool
        The paper's rule (see :func:`success_rule`).
    precision, recall : float
        ``overlap / detected_length`` and ``overlap / true_length``; NaN when undefined.
    """

    true_length: float
    detected_length: float
    overlap: float
    success: bool
    precision: float
    recall: float


def success_rule(overlap: float, detected: float, true: float) -> bool:
    """The paper's success rule: ``overlap >= 0.9 true`` and ``detected <= 1.1 true``.

    Boundaries count as success (a relative 1e-9 slack absorbs rounding). With nothing truly
    occluded, success means nothing detected.
    """
    found, bounded = _rule_halves(overlap, detected, true)
    return found and bounded


def _rule_halves(overlap: float, detected: float, true: float) -> tuple[bool, bool]:
    """The two halves of :func:`success_rule`: enough of T found, and D not too long."""
    eps = 1e-9 * max(true, detected, 1.0)
    return overlap >= _RULE_LOW * true - eps, detected <= _RULE_HIGH * true + eps


def score_flags(true: ArrayLikeBool, detected: ArrayLikeBool, weights: ArrayLikeFloat) -> Score:
    """Score per-point flags on one contour, weighting each point by its length.

    Parameters
    ----------
    true, detected : array_like of shape (M,), bool
        T and D on the points of a contour.
    weights : array_like of shape (M,)
        Length of each point (:func:`recontour.occlusion.arc_weights`).

    Returns
    -------
    Score

    Raises
    ------
    ValueError
        If the shapes differ.
    """
    t = np.asarray(true, dtype=np.bool_)
    d = np.asarray(detected, dtype=np.bool_)
    w = np.asarray(weights, dtype=np.float64)
    if not t.shape == d.shape == w.shape or t.ndim != 1:
        raise ValueError(
            f"true, detected, weights must be 1-D of one length: {t.shape}, {d.shape}, {w.shape}"
        )
    tl, dl, ov = float(w[t].sum()), float(w[d].sum()), float(w[t & d].sum())
    return Score(
        true_length=tl,
        detected_length=dl,
        overlap=ov,
        success=success_rule(ov, dl, tl),
        precision=ov / dl if dl > 0 else math.nan,
        recall=ov / tl if tl > 0 else math.nan,
    )


class _Field:
    """Distance to, and nearest point of, a pixel contour on a grid (one Euclidean DT)."""

    def __init__(self, contour: NDArray[np.integer], shape: tuple[int, int]) -> None:
        c = np.asarray(contour, dtype=np.intp)
        img = np.ones(shape, np.uint8)
        img[c[:, 1], c[:, 0]] = 0
        dist, labels = cv2.distanceTransformWithLabels(
            img, cv2.DIST_L2, cv2.DIST_MASK_PRECISE, labelType=cv2.DIST_LABEL_PIXEL
        )
        self.dist = np.asarray(dist, dtype=np.float32)
        self.labels = np.asarray(labels, dtype=np.int32)
        table = np.zeros(int(self.labels.max()) + 1, np.intp)
        table[self.labels[c[:, 1], c[:, 0]]] = np.arange(len(c))
        self.table = table
        self.contour = c
        self.shape = shape

    def _clip(self, points: FloatArray) -> tuple[NDArray[np.intp], NDArray[np.intp], FloatArray]:
        h, w = self.shape
        x = np.clip(points[:, 0], 0, w - 1)
        y = np.clip(points[:, 1], 0, h - 1)
        outside = np.hypot(points[:, 0] - x, points[:, 1] - y)
        return np.rint(x).astype(np.intp), np.rint(y).astype(np.intp), outside

    def distance(self, points: FloatArray) -> FloatArray:
        """Distance of each point to the nearest contour pixel (off-grid: plus the way in)."""
        xi, yi, outside = self._clip(points)
        # rint() moves a point by up to 0.71 px; bound the error by measuring to the found pixel.
        nearest = self.contour[self.table[self.labels[yi, xi]]]
        exact = np.hypot(points[:, 0] - nearest[:, 0], points[:, 1] - nearest[:, 1])
        return np.asarray(np.minimum(exact, self.dist[yi, xi] + 0.71 + outside), dtype=np.float64)

    def nearest(self, points: FloatArray) -> NDArray[np.intp]:
        """Index of the contour pixel nearest to each point."""
        xi, yi, _ = self._clip(points)
        return np.asarray(self.table[self.labels[yi, xi]], dtype=np.intp)


def transfer_flags(
    contour: NDArray[np.floating] | NDArray[np.integer],
    points: NDArray[np.floating],
    flags: ArrayLikeBool,
    *,
    _field: _Field | None = None,
) -> BoolArray:
    """Carry flags given on a resampling of a closed contour over to the contour's own points.

    Each resampled point is projected to its nearest contour point; each contour point then takes
    the flag of the projected point nearest to it along the contour (so a flagged resampled point
    covers half the way to each neighbour).

    Parameters
    ----------
    contour : ndarray of shape (N, 2)
        The contour (pixel centres).
    points : ndarray of shape (M, 2)
        Points on or next to the contour, e.g. ``det.target_points``.
    flags : array_like of shape (M,), bool
        E.g. ``det.target_occluded``.

    Returns
    -------
    ndarray of shape (N,), bool
    """
    c = np.asarray(contour, dtype=np.float64)
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    f = np.asarray(flags, dtype=np.bool_).reshape(-1)
    if len(p) != len(f):
        raise ValueError(f"{len(p)} points but {len(f)} flags")
    if len(p) == 0 or not f.any() or f.all():
        return carry_flags(c, np.zeros(len(p), np.intp), f)
    idx = _field.nearest(p) if _field is not None else nearest_points(c, p)
    return carry_flags(c, idx, f)


def contour_distance(
    a: NDArray[np.floating], b: NDArray[np.floating], *, samples: int = _SAMPLES
) -> float:
    """Symmetric mean contour distance of two closed contours.

    The mean, over ``samples`` points equally spaced along each contour, of the distance to the
    other contour's polygon, averaged over both directions.

    Returns
    -------
    float
        NaN if either contour has fewer than 3 points, is not finite or has no length.
    """
    from recontour._api import resample
    from recontour._core import ContourError

    pa, pb = np.asarray(a, np.float64).reshape(-1, 2), np.asarray(b, np.float64).reshape(-1, 2)
    if len(pa) < 3 or len(pb) < 3 or not (np.isfinite(pa).all() and np.isfinite(pb).all()):
        return math.nan
    try:
        ra, rb = resample(pa, samples), resample(pb, samples)
    except ContourError:  # degenerate: no length, or a single point repeated
        return math.nan
    return 0.5 * float(distances_to_polygon(ra, pb).mean() + distances_to_polygon(rb, pa).mean())


def _distance_via_field(other: FloatArray, field_: _Field, own: FloatArray) -> float:
    """Symmetric mean contour distance of ``other`` to the pixel contour ``own`` (whose grid
    field is ``field_``): each side's distances averaged over its own points weighted by the
    length each stands for (``arc_weights``), ``other``'s through the field, ``own``'s to
    ``other``'s polygon. The same number for the same contour whatever its start, orientation
    or spacing of points along a straight stretch, so an occluded contour and a recovered one
    are measured alike (NaN for fewer than 3 or non-finite points)."""
    if len(other) < 3 or not np.isfinite(other).all():
        return math.nan
    there = float(np.average(field_.distance(other), weights=arc_weights(other)))
    back = float(np.average(distances_to_polygon(own, other), weights=arc_weights(own)))
    return 0.5 * (there + back)


# --------------------------------------------------------------------------------------------
# Cases
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CaseResult:
    """One row of ``cases.csv``: one case, one method.

    Unoccluded cases have ``kind == mode == "none"`` and ``level == 0``; their ``success`` is
    "judged unoccluded". Fractions are of contour length; errors are over sqrt(original area).
    ``shallow_missed`` is the fraction of the target contour that is truly occluded, lies
    within :data:`SHALLOW_PX` of the original contour and is not detected (NaN when the case
    failed). ``templates_succeeding``, for a method with several templates, is the share of
    its templates whose own detection passes (succeeds by the paper's rule, or judges an
    unoccluded member unoccluded): above 0, a perfect choice among them would have passed
    (NaN with one template).
    """

    class_name: str
    member: int
    kind: str
    mode: str
    level: int
    achieved: float
    method: str
    success: bool
    precision: float
    recall: float
    true_fraction: float
    detected_fraction: float
    occluded: bool
    recovery_error: float
    occluded_error: float
    seconds: float
    error: str = ""
    shallow_missed: float = math.nan
    templates_succeeding: float = math.nan


_CSV_NAMES: Final[dict[str, str]] = {"class_name": "class"}

#: What became of an occluded case, by the paper's rule (see :func:`outcome`).
OUTCOMES: Final[tuple[str, ...]] = (
    "success",
    "missed",
    "shallow",
    "short",
    "long",
    "misplaced",
    "failed",
)

#: :func:`outcome`'s "shallow" cases: the true part's points at most this many pixels off the
#: original contour. The ground truth counts a point occluded from 1.5 px off
#: (:data:`recontour.occlusion.TOLERANCE_PX`); an occluder's outline that runs 1.5-4 px off
#: the object (one that crosses the whole object and barely shows past its far side, or one
#: that leaves it at a shallow angle) lies no farther from it than another member of the
#: class, aligned on the visible part, lies from the visible part itself in many places: on
#: the six paper classes (5 members, 30-40 % occluded) a tenth of each case's visible points
#: lie over 1.9 px from the chosen template's aligned model (the median case).
SHALLOW_PX: Final[float] = 4.0


def outcome(row: CaseResult) -> str:
    """What became of an occluded case: which half of the paper's rule it failed, if any.

    ``"success"``; ``"missed"``: nothing detected; ``"shallow"``: less than 90 % of the true part
    found, but enough counting its undetected points within :data:`SHALLOW_PX` of the original
    contour as found (``row.shallow_missed``), and the detected part within 110 % of it with
    them too: short only by what barely shows; ``"short"``: less than 90 % found otherwise, the
    detected part within 110 % of it; ``"long"``: at least 90 % found, but more than 110 %
    detected; ``"misplaced"``: both at once (detected mostly elsewhere); ``"failed"``: no
    usable detection (an error; see ``row.error``). Unoccluded rows (``mode == "none"``) raise.

    Parameters
    ----------
    row : CaseResult
        One occluded case of one method.

    Returns
    -------
    str
        One of :data:`OUTCOMES`.
    """
    if row.mode == "none":
        raise ValueError("outcome() is for occluded cases; an unoccluded one has row.success")
    if row.success:
        return "success"
    if math.isnan(row.detected_fraction):
        return "failed"
    if not row.occluded or row.detected_fraction <= 0.0:
        return "missed"
    found, bounded = _rule_halves(
        row.recall * row.true_fraction, row.detected_fraction, row.true_fraction
    )
    short, long = not found, not bounded  # a NaN recall compares False: short
    if short and long:
        return "misplaced"
    if long:
        return "long"
    shallow = row.shallow_missed
    if shallow > 0.0 and all(
        _rule_halves(
            row.recall * row.true_fraction + shallow,
            row.detected_fraction + shallow,
            row.true_fraction,
        )
    ):
        return "shallow"
    return "short"


def _outcome_shares(rows: Sequence[CaseResult]) -> dict[str, float]:
    """The share of ``rows`` (occluded cases) in each of :data:`OUTCOMES`."""
    if not rows:
        return {k: math.nan for k in OUTCOMES}
    counts = {k: 0 for k in OUTCOMES}
    for r in rows:
        counts[outcome(r)] += 1
    return {k: v / len(rows) for k, v in counts.items()}


@dataclass(frozen=True)
class _Task:
    class_name: str
    member: int
    path: str
    template: str
    mode: str  # "add", "cut" or "none" (unoccluded)
    kinds: tuple[str, ...]
    levels: tuple[int, ...]
    methods: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...]
    seed: int
    detector: Detector | None
    members: tuple[str, ...] = ()  # every member of the class, by number (extra templates)


@dataclass
class _TaskResult:
    rows: list[CaseResult]
    skipped: list[tuple[str, int, str, str, int]]
    generation_seconds: float


@functools.lru_cache(maxsize=64)
def _template(path: str) -> FloatArray:
    return read_shape(path)


@functools.lru_cache(maxsize=32)
def _prepared(path: str) -> tuple[Shape, _Field]:
    shape = occ_mod.prepare(read_mask(path))
    grid = (int(shape.mask.shape[0]), int(shape.mask.shape[1]))
    return shape, _Field(shape.contour, grid)


@functools.lru_cache(maxsize=128)
def occlusion_case(
    path: str, class_name: str, member: int, kind: str, level: int, mode: str, seed: int
) -> Occlusion | None:
    """The occlusion of one case, generated once per process and kept (bounded LRU).

    Parameters
    ----------
    path : str
        The member's image.
    class_name, member, kind, level, mode, seed
        The case; ``level`` in percent. The generator is seeded by
        :func:`recontour.occlusion.case_seed`.

    Returns
    -------
    Occlusion or None
        ``None`` when the level cannot be reached for this case (a skip).
    """
    shape, _ = _prepared(path)
    return occ_mod.occlude(
        shape,
        kind=kind,
        level=level / 100.0,
        mode=mode,
        seed=occ_mod.case_seed(seed, class_name, member, kind, level, mode),
    )


def _resolve_detector(detector: Detector | None) -> Detector:
    if detector is not None:
        return detector
    import recontour

    found: Detector = recontour.detect
    return found


def _matching(options: Mapping[str, Any]) -> dict[str, Any]:
    """The ``recontour.Params`` among a method's options, for matching (shortlist, ranking);
    a custom detector's own options reach only the detector."""
    from recontour._api import PARAM_NAMES

    return {k: v for k, v in options.items() if k in PARAM_NAMES}


def _templates(
    task: _Task, count: int, target: FloatArray, options: Mapping[str, Any]
) -> list[str]:
    """Member ``template`` and the ``count - 1`` other members, never the target, least
    dissimilar to ``target`` by LAII matching (``recontour.shortlist``, the paper's model
    selection); ``options`` are the method's parameters, for the matching."""
    from recontour._api import _least, _shortlist_count

    others = [p for p in task.members if p not in (task.template, task.path)]
    if count <= 1 or not others:
        return [task.template]
    keep = _shortlist_count(count - 1)
    pool, at = _pool(task.members, options)
    target = np.ascontiguousarray(target, dtype=np.float64)
    d = pool.dissimilarities(target, [at[p] for p in others])
    return [task.template, *(others[i] for i in _least(d, keep))]


#: :func:`_pool`'s model sets, by the members' contours and the matching parameters.
_POOLS: dict[tuple[Any, ...], tuple[Any, dict[str, int]]] = {}


def _pool(members: Sequence[str], options: Mapping[str, Any]) -> tuple[Any, dict[str, int]]:
    """The ``_core.ModelSet`` of a class's members (``options`` picked by :func:`_matching`)
    and each member's index in it, built once per process: the shortlist and the ranking
    compare with the same members case after case, and describing them is a good part of a
    comparison's cost."""
    from recontour import _core
    from recontour._api import _params

    params = _params(None, _matching(options))
    shapes = [np.ascontiguousarray(_template(p), dtype=np.float64) for p in members]
    key = (
        tuple((p, s.tobytes()) for p, s in zip(members, shapes, strict=True)),
        tuple(sorted((k, repr(v)) for k, v in params.items())),
    )
    found = _POOLS.get(key)
    if found is None:
        if len(_POOLS) >= 16:
            _POOLS.clear()
        found = _POOLS[key] = (
            _core.ModelSet(shapes, params),
            {p: i for i, p in enumerate(members)},
        )
    return found


def _evaluate_best(
    detector: Detector,
    templates: Sequence[str],
    target: FloatArray,
    overrides: Mapping[str, Any],
    *,
    members: Sequence[str] = (),
    bounds: tuple[float, float] | None = None,
) -> tuple[DetectionLike | None, float, str, list[DetectionLike | None]]:
    """The detection ``recontour.detect_best`` would keep over several templates (least
    misfit, the recovered contour deciding between near-equals); a failed detection never
    wins. The ranking's time counts in the case's seconds. When ``members`` (the class's)
    holds every template, the ranking compares with their :func:`_pool`, the same numbers.
    Also every template's detection, in order (None where it failed). ``bounds``: the
    target's ``size_range``."""
    from recontour._api import _best, _params, _pool_compare

    models = [_template(path) for path in templates]
    dets: list[DetectionLike] = []
    own: list[int] = []
    seconds, error = 0.0, ""
    pooled = _pooled_detections(detector, templates, target, overrides, members, bounds)
    if pooled is not None:
        dets, seconds = pooled
        own = list(range(len(dets)))
    else:
        for i, model in enumerate(models):
            det, s, why = _evaluate_one(detector, model, target, overrides, bounds)
            seconds += s
            if det is None:
                error = error or why
            else:
                dets.append(det)
                own.append(i)
    every: list[DetectionLike | None] = [None] * len(templates)
    for i, det in zip(own, dets, strict=True):
        every[i] = det
    if not dets:
        return None, seconds, error, every
    params = _params(None, _matching(overrides))
    t0 = time.perf_counter()
    compare: Compare | None = None
    if templates and set(templates) <= set(members):
        pool, index = _pool(members, overrides)
        compare = _pool_compare(pool, [index[p] for p in templates])

    try:
        at, _, _ = _best(dets, models, own, params, compare=compare)  # type: ignore[arg-type]
    except Exception:  # detection-likes without what the ranking reads: keep the first
        return dets[0], seconds, "", every
    return dets[at], seconds + time.perf_counter() - t0, "", every


def _pooled_detections(
    detector: Detector,
    templates: Sequence[str],
    target: FloatArray,
    overrides: Mapping[str, Any],
    members: Sequence[str],
    bounds: tuple[float, float] | None = None,
) -> tuple[list[DetectionLike], float] | None:
    """Every template's detection of ``target`` and their time, through the class's
    :func:`_pool` (the target described once, the templates not again; the same detections as
    ``recontour.detect`` gives one by one), when the detector is ``recontour.detect``, every
    option is a parameter and ``members`` holds every template; None otherwise, and when a
    detection fails (the caller then detects one by one, which reports the failure)."""
    from recontour._api import PARAM_NAMES, _detection, detect

    if detector is not detect or not templates or not set(templates) <= set(members):
        return None
    if not set(overrides) <= set(PARAM_NAMES):
        return None
    pool, index = _pool(members, overrides)
    t0 = time.perf_counter()
    try:
        found = pool.detect(
            np.ascontiguousarray(target, dtype=np.float64), [index[p] for p in templates], bounds
        )
    except Exception:  # a malformed target or a failed detection: one by one, reported
        return None
    return [_detection(d) for d in found], time.perf_counter() - t0


def _evaluate_one(
    detector: Detector,
    model: FloatArray,
    target: FloatArray,
    overrides: Mapping[str, Any],
    bounds: tuple[float, float] | None = None,
) -> tuple[DetectionLike | None, float, str]:
    """One detection, its seconds and an error message if it failed; ``bounds``: the target's
    ``size_range``."""
    if bounds is not None:
        overrides = {**overrides, "size_range": bounds}
    t0 = time.perf_counter()
    try:
        det = detector(model, target, **overrides)
    except Exception as exc:  # a detector failure is a failed case, reported, not a crash
        return None, time.perf_counter() - t0, f"{type(exc).__name__}: {exc}"
    return det, time.perf_counter() - t0, ""


def _refines_ends(overrides: Mapping[str, Any]) -> bool:
    """Whether a method's detections have their run ends decided on the target's own points
    (``recontour.occluded_points``): recontour's detector does; the paper's and the crude
    method, as written, carry their flags over as they are."""
    return str(overrides.get("method", "ours")) == "ours"


def _nearest_via(field_: _Field | None) -> Nearest:
    """Each resampled point's nearest target point, through the target's grid field when there
    is one (faster than the search), asked once per case: the flags and the recovered contour
    both need it (``recontour._api._asked_once``)."""
    from recontour._api import _asked_once

    def nearest(contour: FloatArray, points: FloatArray) -> NDArray[np.intp]:
        return field_.nearest(points) if field_ is not None else nearest_points(contour, points)

    return _asked_once(nearest)


def _detected_on(
    target: FloatArray, det: DetectionLike, nearest: Nearest, *, refine_ends: bool
) -> BoolArray:
    """The detection's flags on the target's own points, as ``recontour.occluded_points`` gives
    them (``refine_ends``) or only carried over (``nearest``: :func:`_nearest_via`)."""
    from recontour._api import END_TOLERANCE, _occluded_points

    tolerance = END_TOLERANCE if refine_ends else None
    c = np.asarray(target, np.float64)
    return _occluded_points(det, c, nearest, tolerance)  # type: ignore[arg-type]


def _recovered_on(
    target: FloatArray, det: DetectionLike, detected: BoolArray, nearest: Nearest
) -> FloatArray:
    """The recovered contour at the target's own resolution (``recontour.recovered_contour``)
    from the flags the case is scored on (``nearest``: the same as for :func:`_detected_on`)."""
    from recontour._api import _recovered_contour

    return _recovered_contour(det, target, detected, nearest)  # type: ignore[arg-type]


class _CaseKey(Protocol):
    """What a row of ``cases.csv`` is keyed by besides its kind and level (a :class:`_Task`,
    or a held-out person's case in :mod:`recontour.people`)."""

    @property
    def class_name(self) -> str: ...
    @property
    def member(self) -> int: ...
    @property
    def mode(self) -> str: ...


def _failed_row(
    class_name: str,
    member: int,
    kind: str,
    mode: str,
    level: int,
    method: str,
    why: str,
    *,
    achieved: float = math.nan,
    true_fraction: float = math.nan,
    occluded_error: float = math.nan,
    seconds: float = 0.0,
) -> CaseResult:
    """A case's row without a usable detection (it failed, or its worker crashed: ``why``):
    not a success, no scores."""
    nan = math.nan
    return CaseResult(
        class_name, member, kind, mode, level, achieved, method, False, nan, nan, true_fraction,
        nan, False, nan, occluded_error, seconds, why,
    )  # fmt: skip


def _score_case(
    *,
    task: _CaseKey,
    kind: str,
    level: int,
    method: str,
    det: DetectionLike | None,
    seconds: float,
    error: str,
    case: _Inputs,
    refine_ends: bool,
    alternatives: Sequence[DetectionLike | None] = (),
) -> CaseResult:
    """One row of ``cases.csv``; ``alternatives`` are every template's detection (None where
    one failed) of a multi-template method, for ``templates_succeeding``."""
    target, truth, target_field = case.target, case.truth, case.target_field
    original, original_field, area = case.original, case.original_field, case.area
    achieved, occluded_error = case.achieved, case.occluded_error
    weights = arc_weights(target)
    total = float(weights.sum())
    tf = float(weights[truth].sum() / total) if total > 0 else math.nan

    def passes(d: DetectionLike | None) -> bool:
        if d is None:
            return False
        if task.mode == "none":
            return not bool(d.occluded)
        try:
            flags = _detected_on(target, d, _nearest_via(target_field), refine_ends=refine_ends)
        except Exception:  # a malformed detection passes nothing
            return False
        return score_flags(truth, flags, weights).success

    def failed(why: str) -> CaseResult:
        return _failed_row(
            task.class_name, task.member, kind, task.mode, level, method, why,
            achieved=achieved, true_fraction=tf, occluded_error=occluded_error, seconds=seconds,
        )  # fmt: skip

    if det is None:
        return failed(error)
    try:
        nearest = _nearest_via(target_field)
        detected = _detected_on(target, det, nearest, refine_ends=refine_ends)
        score = score_flags(truth, detected, weights)
        near_original = original_field.distance(np.asarray(target, np.float64)) <= SHALLOW_PX
        missed = float(weights[truth & near_original & ~detected].sum())
        shallow = missed / total if total > 0 else math.nan
        recovered = _recovered_on(target, det, detected, nearest)
        rec = _distance_via_field(recovered, original_field, original) / math.sqrt(area)
    except Exception as exc:  # a malformed detection is a failed case too
        return failed(f"{type(exc).__name__}: {exc}")
    success = (not bool(det.occluded)) if task.mode == "none" else score.success
    passing = [success if d is det else passes(d) for d in alternatives]  # det: scored above
    return CaseResult(
        class_name=task.class_name,
        member=task.member,
        kind=kind,
        mode=task.mode,
        level=level,
        achieved=achieved,
        method=method,
        success=success,
        precision=score.precision,
        recall=score.recall,
        true_fraction=tf,
        detected_fraction=score.detected_length / total if total > 0 else math.nan,
        occluded=bool(det.occluded),
        recovery_error=rec,
        occluded_error=occluded_error,
        seconds=seconds,
        error=error,
        shallow_missed=shallow,
        templates_succeeding=float(np.mean(passing)) if passing else math.nan,
    )


@dataclass(frozen=True)
class _Inputs:
    """What a case is scored on (:func:`_score_case`): the target contour, its true flags, the
    achieved level, the target's grid field and the occluded contour's error (its distance to
    the ``original`` contour over sqrt(``area``)), and the original with its field."""

    target: FloatArray
    truth: BoolArray
    achieved: float
    target_field: _Field | None
    occluded_error: float
    original: FloatArray
    original_field: _Field
    area: float


def _case_inputs(
    occ: Occlusion | None, shape: Shape, original: FloatArray, original_field: _Field
) -> _Inputs:
    """A case's :class:`_Inputs` from its occlusion of ``shape`` (whose contour is
    ``original``); for ``occ`` None, the unoccluded original itself (nothing true, error 0)."""
    if occ is None:
        return _Inputs(
            original, np.zeros(len(original), np.bool_), 0.0, original_field, 0.0,
            original, original_field, shape.area,
        )  # fmt: skip
    target = occ.truth.target
    grid = (int(shape.mask.shape[0]), int(shape.mask.shape[1]))
    error = _distance_via_field(target, original_field, original) / math.sqrt(shape.area)
    return _Inputs(
        target, occ.truth.target_occluded, occ.achieved, _Field(target.astype(np.intp), grid),
        error, original, original_field, shape.area,
    )  # fmt: skip


def _run_task(task: _Task) -> _TaskResult:
    """Generate and evaluate the cases of one (class, member, mode) with every method."""
    from recontour._api import size_range

    detector = _resolve_detector(task.detector)
    model = _template(task.template)
    shape, original_field = _prepared(task.path)
    original = shape.contour.astype(np.float64)
    size = contour_size(original)  # a method's ``known_size``
    rows: list[CaseResult] = []
    skipped: list[tuple[str, int, str, str, int]] = []
    gen = 0.0
    if task.mode == "none":
        cases: Iterable[tuple[str, int]] = [("none", 0)]
    else:
        cases = [(k, lv) for k in task.kinds for lv in task.levels]
    for kind, level in cases:
        occ = None
        if kind != "none":
            t0 = time.perf_counter()
            occ = occlusion_case(
                task.path, task.class_name, task.member, kind, level, task.mode, task.seed
            )
            if occ is None:
                gen += time.perf_counter() - t0
                skipped.append((task.class_name, task.member, kind, task.mode, level))
                continue
        case = _case_inputs(occ, shape, original, original_field)
        target = case.target
        if occ is not None:
            gen += time.perf_counter() - t0
        for name, overrides in task.methods:
            options = dict(overrides)
            count = int(options.pop("templates", 1))
            bounds = size_range(size) if options.pop("known_size", False) else None
            alternatives: list[DetectionLike | None] = []
            if count > 1:
                templates = _templates(task, count, target, options)
                det, seconds, error, alternatives = _evaluate_best(
                    detector, templates, target, options, members=task.members, bounds=bounds
                )
            else:
                det, seconds, error = _evaluate_one(detector, model, target, options, bounds)
            rows.append(
                _score_case(
                    task=task,
                    kind=kind,
                    level=level,
                    method=name,
                    det=det,
                    seconds=seconds,
                    error=error,
                    case=case,
                    refine_ends=_refines_ends(options),
                    alternatives=alternatives,
                )
            )
    return _TaskResult(rows, skipped, gen)


def _init_worker() -> None:
    # Each worker is one of N processes on the machine: keep the core's thread pool to one
    # thread unless the user chose otherwise (rayon reads this before its first parallel call).
    os.environ.setdefault("RAYON_NUM_THREADS", "1")


_T = TypeVar("_T")
_R = TypeVar("_R")


def _probe() -> int:
    """Nothing, in a fresh worker: whether worker processes start at all."""
    return os.getpid()


#: Why a run stops when its worker processes cannot even start.
_STARTUP_FAILED = (
    "the evaluation's worker processes died before running anything (their errors are printed "
    "above). With workers > 1 every worker imports the calling script again: run it from a "
    'file whose entry point is guarded by `if __name__ == "__main__":`, or pass workers=1'
)


def _crashed(task: _Task, why: str) -> _TaskResult:
    """Rows for a task whose worker process died: every case failed, with the reason."""
    kinds = (
        [("none", 0)]
        if task.mode == "none"
        else [(k, lv) for k in task.kinds for lv in task.levels]
    )
    rows = [
        _failed_row(task.class_name, task.member, kind, task.mode, level, name, why)
        for kind, level in kinds
        for name, _ in task.methods
    ]
    return _TaskResult(rows, [], 0.0)


def _run_pool(
    tasks: Sequence[_T],
    workers: int,
    done: Callable[[_T], None],
    *,
    run: Callable[[_T], _R],
    crashed: Callable[[_T, str], _R],
) -> list[_R]:
    """``[run(t) for t in tasks]`` over worker processes, surviving a worker that dies (e.g. a
    crash in the core); ``done(t)`` is called as each task finishes, in any order.

    After a crash the unfinished tasks run again in a fresh pool; after two crashes they run one
    at a time, so a task that kills its worker again is identified and its result is
    ``crashed(task, "worker process crashed")`` (every case failed, with the reason), called
    here. ``run`` must be picklable (a module-level function); results come in task order. A
    first pool whose workers die before running a no-op is not a task's fault: that raises
    RuntimeError (the usual cause: a script without a ``__main__`` guard, which every spawned
    worker runs again).
    """
    ctx = multiprocessing.get_context("spawn")  # fork is unsafe once threads exist
    results: dict[int, _R] = {}
    pending = list(range(len(tasks)))
    crashes = 0
    while pending:
        isolate = crashes >= 2
        batch = pending[:1] if isolate else pending
        with ProcessPoolExecutor(
            1 if isolate else workers, mp_context=ctx, initializer=_init_worker
        ) as pool:
            if not results and crashes == 0:
                try:
                    pool.submit(_probe).result()
                except BrokenProcessPool as exc:
                    raise RuntimeError(_STARTUP_FAILED) from exc
            futures: dict[Future[_R], int] = {pool.submit(run, tasks[i]): i for i in batch}
            try:
                for fut in as_completed(futures):
                    results[futures[fut]] = fut.result()
                    done(tasks[futures[fut]])
            except BrokenProcessPool:
                crashes += 1
                for fut, i in futures.items():  # keep what finished before the crash
                    if (
                        i not in results
                        and fut.done()
                        and not fut.cancelled()
                        and fut.exception() is None
                    ):
                        results[i] = fut.result()
                        done(tasks[i])
                if isolate:
                    results[batch[0]] = crashed(tasks[batch[0]], "worker process crashed")
                    done(tasks[batch[0]])
        pending = [i for i in pending if i not in results]
    return [results[i] for i in range(len(tasks))]


# --------------------------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------------------------

_FILE = re.compile(r"^(?P<cls>.+)-(?P<num>\d+)\.gif$", re.IGNORECASE)


def find_members(data: str | Path) -> dict[str, dict[int, Path]]:
    """The images of a CE-Shape-1 (MPEG-7) folder, by class (lower case) and member number.

    File names are ``<class>-<number>.gif``; case and zero-padding vary (``Bone-1.gif``,
    ``car-01.gif``) and do not matter.

    Raises
    ------
    FileNotFoundError
        If ``data`` is not a folder.
    """
    root = Path(data)
    if not root.is_dir():
        raise FileNotFoundError(f"no such data folder: {root}")
    found: dict[str, dict[int, Path]] = {}
    for p in sorted(root.iterdir()):
        m = _FILE.match(p.name)
        if m:
            found.setdefault(m["cls"].lower(), {})[int(m["num"])] = p
    return found


# --------------------------------------------------------------------------------------------
# Summary
# --------------------------------------------------------------------------------------------


def _mean(values: Iterable[float]) -> float:
    v = [x for x in values if not math.isnan(x)]
    return float(np.mean(v)) if v else math.nan


def _rate(rows: Sequence[CaseResult]) -> float:
    return float(np.mean([r.success for r in rows])) if rows else math.nan


def _interval(rows: Sequence[CaseResult]) -> list[float]:
    """The 95 % interval of :func:`_rate`, resampling members (each member's cases together:
    :func:`recontour._stats.cluster_interval`; NaN for no rows)."""
    keys = [(r.class_name, r.member) for r in rows]
    return list(cluster_interval(keys, [float(r.success) for r in rows]))


def _clean(x: Any) -> Any:
    """JSON-safe: NaN becomes None, numpy scalars become Python."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _summarize(
    rows: Sequence[CaseResult],
    *,
    classes: Sequence[str],
    modes: Sequence[str],
    levels: Sequence[int],
    kinds: Sequence[str],
    methods: Sequence[str],
    specs: Mapping[str, Mapping[str, Any]] = METHODS,
    goals: bool = True,
) -> dict[str, Any]:
    """Every method's rates, intervals, outcomes and recovery (``summary.json``'s ``methods``),
    with its options from ``specs``; with ``goals``, also whether issue 3's goals
    (:data:`GOALS`) are met."""
    by: dict[str, Any] = {}
    for name in methods:
        mine = [r for r in rows if r.method == name]
        occluded = [r for r in mine if r.mode != "none"]
        clear = [r for r in mine if r.mode == "none"]
        success: dict[str, Any] = {}
        recovery: dict[str, Any] = {}
        quality: dict[str, Any] = {}
        outcomes: dict[str, Any] = {}
        for mode in modes:
            rm = [r for r in occluded if r.mode == mode]
            outcomes[mode] = {
                "overall": _outcome_shares(rm),
                "by_level": {
                    lv: _outcome_shares([r for r in rm if r.level == lv]) for lv in levels
                },
            }
            success[mode] = {
                "overall": _rate(rm),
                "ci95": _interval(rm),
                "by_level": {lv: _rate([r for r in rm if r.level == lv]) for lv in levels},
                "ci95_by_level": {lv: _interval([r for r in rm if r.level == lv]) for lv in levels},
                "by_kind": {k: _rate([r for r in rm if r.kind == k]) for k in kinds},
                "by_class": {
                    c: {
                        lv: _rate([r for r in rm if r.class_name == c and r.level == lv])
                        for lv in levels
                    }
                    for c in classes
                },
                "cases": len(rm),
            }
            quality[mode] = {
                "precision": _mean(r.precision for r in rm),
                "recall": _mean(r.recall for r in rm),
                "detected_fraction": _mean(r.detected_fraction for r in rm),
                "true_fraction": _mean(r.true_fraction for r in rm),
                "judged_occluded": float(np.mean([r.occluded for r in rm])) if rm else math.nan,
            }
            per_level: dict[int, Any] = {}
            for lv in levels:
                rl = [r for r in rm if r.level == lv and not math.isnan(r.recovery_error)]
                rec = _mean(r.recovery_error for r in rl)
                occ = _mean(r.occluded_error for r in rl)
                ratios = [r.recovery_error / r.occluded_error for r in rl if r.occluded_error > 0]
                per_level[lv] = {
                    "recovered": rec,
                    "occluded": occ,
                    "ratio": rec / occ if occ and occ > 0 else math.nan,
                    "median_ratio": float(np.median(ratios)) if ratios else math.nan,
                    "cases": len(rl),
                }
            recovery[mode] = per_level
        unocc = {c: _rate([r for r in clear if r.class_name == c]) for c in classes}
        by[name] = {
            "overrides": dict(specs.get(name, {})),
            "success": success,
            "quality": quality,
            "outcomes": outcomes,
            "choice_ceiling": _choice_ceiling(occluded, clear, modes, levels),
            "unoccluded_correct": {
                "overall": _rate(clear),
                "ci95": _interval(clear),
                "by_class": unocc,
            },
            "recovery": recovery,
            "seconds_per_case": _mean(r.seconds for r in mine),
            "errors": sum(1 for r in mine if r.error),
        }
        if goals:
            by[name]["goals"] = _goals(success, unocc, recovery, modes, levels)
    return by


def _choice_ceiling(
    occluded: Sequence[CaseResult],
    clear: Sequence[CaseResult],
    modes: Sequence[str],
    levels: Sequence[int],
) -> dict[str, Any] | None:
    """What a perfect choice among a multi-template method's templates would pass
    (``templates_succeeding`` above 0): success per mode and level, unoccluded members judged
    unoccluded; None for a method with one template."""
    rows = [r for r in (*occluded, *clear) if not math.isnan(r.templates_succeeding)]
    if not rows:
        return None

    def rate(rs: Sequence[CaseResult]) -> float:
        ok = [r.templates_succeeding > 0 for r in rs if not math.isnan(r.templates_succeeding)]
        return float(np.mean(ok)) if ok else math.nan

    return {
        "success": {
            mode: {
                "overall": rate([r for r in occluded if r.mode == mode]),
                "by_level": {
                    lv: rate([r for r in occluded if r.mode == mode and r.level == lv])
                    for lv in levels
                },
            }
            for mode in modes
        },
        "unoccluded_correct": rate(clear),
    }


def _goals(
    success: Mapping[str, Any],
    unocc: Mapping[str, float],
    recovery: Mapping[str, Any],
    modes: Sequence[str],
    levels: Sequence[int],
) -> dict[str, bool | None]:
    def check(values: list[float], bound: float, *, at_most: bool = False) -> bool | None:
        v = [x for x in values if not math.isnan(x)]
        if not v:
            return None
        return all(x <= bound for x in v) if at_most else all(x >= bound for x in v)

    mid = [lv for lv in levels if 30 <= lv <= 70]
    return {
        "success_30_70": check(
            [success[m]["by_level"][lv] for m in modes for lv in mid], GOALS["success_30_70"]
        ),
        "success_20": check(
            [success[m]["by_level"][lv] for m in modes for lv in levels if lv == 20],
            GOALS["success_20"],
        ),
        "unoccluded_per_class": check(list(unocc.values()), GOALS["unoccluded_per_class"]),
        "recovery_ratio_20_60": check(
            [recovery[m][lv]["ratio"] for m in modes for lv in levels if 20 <= lv <= 60],
            GOALS["recovery_ratio_20_60"],
            at_most=True,
        ),
    }


@dataclass(frozen=True)
class Summary:
    """The result of :func:`evaluate_mpeg7` (or of :func:`recontour.people.evaluate_people`,
    whose groups of people stand where the classes do).

    Attributes
    ----------
    out : Path
        The output folder.
    report : dict
        The content of ``summary.json``.
    rows : list of CaseResult
        Every case and method (``cases.csv``).
    files : list of Path
        Every file written.
    """

    out: Path
    report: dict[str, Any]
    rows: list[CaseResult] = field(repr=False)
    files: list[Path] = field(default_factory=list)

    def success(self, method: str, mode: str, level: int | None = None) -> float:
        """Success rate of a method in a mode, overall or at one level (percent)."""
        s = self.report["methods"][method]["success"][mode]
        value = s["overall"] if level is None else s["by_level"][str(level)]
        return math.nan if value is None else float(value)

    def unoccluded(self, method: str, class_name: str | None = None) -> float:
        """Share of unoccluded members judged unoccluded, overall or for one class."""
        u = self.report["methods"][method]["unoccluded_correct"]
        value = u["overall"] if class_name is None else u["by_class"][class_name]
        return math.nan if value is None else float(value)

    def table(self) -> str:
        """The headline table in Markdown: success per level and mode, unoccluded, recovery."""
        rep = self.report
        levels = [int(x) for x in rep["config"]["levels"]]
        modes = rep["config"]["modes"]
        head = [
            "method",
            "mode",
            *[f"{lv}%" for lv in levels],
            "all",
            "P",
            "R",
            "unocc. (min)",
            "rec/occ 20-60%",
        ]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

        def f(x: Any, digits: int = 2) -> str:
            return "-" if x is None else f"{x:.{digits}f}"

        for name, m in rep["methods"].items():
            for mode in modes:
                s = m["success"][mode]
                q = m["quality"][mode]
                u = m["unoccluded_correct"]
                ratios = [
                    v["ratio"]
                    for lv, v in m["recovery"][mode].items()
                    if 20 <= int(lv) <= 60 and v["ratio"] is not None
                ]
                by_class = [v for v in u["by_class"].values() if v is not None]
                unocc = f"{f(u['overall'])} ({f(min(by_class))})" if by_class else "-"
                cells = [
                    name,
                    mode,
                    *[f(s["by_level"][str(lv)]) for lv in levels],
                    f(s["overall"]),
                    f(q["precision"]),
                    f(q["recall"]),
                    unocc,
                    f(float(np.mean(ratios))) if ratios else "-",
                ]
                lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def interval_table(self) -> str:
        """The 95 % intervals of :meth:`table`'s success cells and unoccluded share, in Markdown:
        a percentile bootstrap that resamples members, each with all its cases
        (:func:`recontour._stats.cluster_interval`)."""
        rep = self.report
        levels = [int(x) for x in rep["config"]["levels"]]
        head = ["method", "mode", *[f"{lv}%" for lv in levels], "all", "unocc."]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

        def f(x: Any) -> str:
            if x is None or x[0] is None:
                return "-"
            return f"{x[0]:.2f}-{x[1]:.2f}"

        for name, m in rep["methods"].items():
            for mode in rep["config"]["modes"]:
                s = m["success"][mode]
                cells = [f(s["ci95_by_level"][str(lv)]) for lv in levels]
                unocc = f(m["unoccluded_correct"]["ci95"])
                lines.append("| " + " | ".join([name, mode, *cells, f(s["ci95"]), unocc]) + " |")
        return "\n".join(lines)

    def choice_table(self) -> str:
        """The multi-template methods' success if each case's best template had been chosen
        (``CaseResult.templates_succeeding``), in Markdown; empty when no method has several
        templates."""
        rep = self.report
        levels = [int(x) for x in rep["config"]["levels"]]
        head = ["method", "mode", *[f"{lv}%" for lv in levels], "all", "unocc."]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

        def f(x: Any) -> str:
            return "-" if x is None else f"{x:.2f}"

        for name, m in rep["methods"].items():
            ceiling = m.get("choice_ceiling")
            if not ceiling:
                continue
            for mode, s in ceiling["success"].items():
                cells = [f(s["by_level"][str(lv)]) for lv in levels]
                unocc = f(ceiling["unoccluded_correct"])
                lines.append("| " + " | ".join([name, mode, *cells, f(s["overall"]), unocc]) + " |")
        return "\n".join(lines) if len(lines) > 2 else ""

    def outcome_table(self) -> str:
        """Where the occluded cases end up (:func:`outcome`), per method and mode, all levels, in
        Markdown."""
        head = ["method", "mode", *OUTCOMES]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for name, m in self.report["methods"].items():
            for mode, shares in m["outcomes"].items():
                overall = shares["overall"]
                cells = ["-" if overall[k] is None else f"{overall[k]:.2f}" for k in OUTCOMES]
                lines.append("| " + " | ".join([name, mode, *cells]) + " |")
        return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Plots
# --------------------------------------------------------------------------------------------


def _figure(rows: int, cols: int, size: tuple[float, float]) -> tuple[Any, Any]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = np.atleast_2d(np.asarray(fig.subplots(rows, cols, squeeze=False), dtype=object))
    return fig, axes


def _plot_figure10(report: Mapping[str, Any], out: Path, mode: str) -> Path:
    methods = list(report["methods"])
    levels = [int(x) for x in report["config"]["levels"]]
    classes = report["config"]["classes"]
    cols = min(3, len(methods))
    nrows = math.ceil(len(methods) / cols)
    fig, axes = _figure(nrows, cols, (4.2 * cols, 3.3 * nrows))
    for i, name in enumerate(methods):
        ax: Axes = axes[i // cols, i % cols]
        s = report["methods"][name]["success"][mode]
        for c in classes:
            y = [s["by_class"][c][str(lv)] for lv in levels]
            ax.plot(
                levels, [np.nan if v is None else v for v in y], marker="o", ms=3, lw=1, label=c
            )
        y = [s["by_level"][str(lv)] for lv in levels]
        ax.plot(levels, [np.nan if v is None else v for v in y], color="k", lw=2.5, label="mean")
        ax.set_title(f"{name} ({mode})")
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("occluded part of the contour (%)")
        ax.set_ylabel("successful detections")
        ax.grid(alpha=0.3)
    for j in range(len(methods), nrows * cols):
        axes[j // cols, j % cols].set_visible(False)
    axes[0, 0].legend(fontsize=7, loc="lower right")
    path = out / f"figure10_{mode}.png"
    fig.savefig(path, dpi=110)
    return path


def _plot_success(report: Mapping[str, Any], out: Path) -> Path:
    modes = report["config"]["modes"]
    levels = [int(x) for x in report["config"]["levels"]]
    fig, axes = _figure(1, len(modes), (5.0 * len(modes), 3.8))
    for j, mode in enumerate(modes):
        ax: Axes = axes[0, j]
        for name, m in report["methods"].items():
            y = [m["success"][mode]["by_level"][str(lv)] for lv in levels]
            (line,) = ax.plot(
                levels, [np.nan if v is None else v for v in y], marker="o", label=name
            )
            bands = m["success"][mode].get("ci95_by_level")
            if bands:  # the 95 % interval over members, as a band
                lo, hi = (
                    [np.nan if bands[str(lv)][k] is None else bands[str(lv)][k] for lv in levels]
                    for k in (0, 1)
                )
                ax.fill_between(levels, lo, hi, color=line.get_color(), alpha=0.15, lw=0)
        ax.set_title(
            f"success vs occlusion ({mode}, all cases)\nbands: 95 % intervals, resampling members",
            fontsize=10,
        )
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("occluded part of the contour (%)")
        ax.set_ylabel("successful detections")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    path = out / "success_vs_level.png"
    fig.savefig(path, dpi=110)
    return path


def _plot_figure11(report: Mapping[str, Any], out: Path) -> Path:
    methods = list(report["methods"])
    classes = report["config"]["classes"]
    fig, axes = _figure(1, 1, (max(6.0, 0.9 * len(classes) * max(1, len(methods)) / 2.5), 4.0))
    ax: Axes = axes[0, 0]
    width = 0.8 / max(len(methods), 1)
    x = np.arange(len(classes))
    for i, name in enumerate(methods):
        by = report["methods"][name]["unoccluded_correct"]["by_class"]
        y = [np.nan if by[c] is None else by[c] for c in classes]
        ax.bar(x + (i - (len(methods) - 1) / 2) * width, y, width, label=name)
    ax.set_xticks(
        x,
        classes,
        rotation=45 if len(classes) > 8 else 0,
        ha="right" if len(classes) > 8 else "center",
    )
    ax.set_ylim(0, 1.05)
    ax.axhline(GOALS["unoccluded_per_class"], color="k", ls=":", lw=1)
    ax.set_ylabel("unoccluded members judged unoccluded")
    ax.legend(fontsize=8, ncols=min(len(methods), 5), loc="lower left")
    path = out / "figure11.png"
    fig.savefig(path, dpi=110)
    return path


def _plot_recovery(report: Mapping[str, Any], out: Path) -> Path:
    modes = report["config"]["modes"]
    levels = [int(x) for x in report["config"]["levels"]]
    fig, axes = _figure(1, len(modes), (5.0 * len(modes), 3.8))
    for j, mode in enumerate(modes):
        ax: Axes = axes[0, j]
        occ_line: list[float] = []
        for name, m in report["methods"].items():
            rec = m["recovery"][mode]
            y = [rec[str(lv)]["recovered"] for lv in levels]
            ax.plot(levels, [np.nan if v is None else v for v in y], marker="o", label=name)
            if not occ_line:
                occ_line = [
                    np.nan if rec[str(lv)]["occluded"] is None else rec[str(lv)]["occluded"]
                    for lv in levels
                ]
        ax.plot(levels, occ_line, "k--", lw=2, label="occluded contour")
        ax.set_title(f"recovery error ({mode})")
        ax.set_xlabel("occluded part of the contour (%)")
        ax.set_ylabel("mean contour distance / sqrt(area)")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    path = out / "recovery_error.png"
    fig.savefig(path, dpi=110)
    return path


def _gallery_cases(
    rows: Sequence[CaseResult], classes: Sequence[str], kinds: Sequence[str], modes: Sequence[str]
) -> list[tuple[str, int, str, str, int]]:
    """A deterministic spread of generated cases: every kind, both modes, several levels."""
    have = {(r.class_name, r.member, r.kind, r.mode, r.level) for r in rows if r.mode != "none"}
    order = sorted(have, key=lambda c: (classes.index(c[0]), c[1], c[2], c[3], c[4]))
    picked: list[tuple[str, int, str, str, int]] = []
    for i in range(_GALLERY_ROWS - 1):
        kind = kinds[i % len(kinds)]
        mode = modes[i % len(modes)]
        cls = classes[i % len(classes)]
        options = [c for c in order if c[0] == cls and c[2] == kind and c[3] == mode]
        options = options or [c for c in order if c[2] == kind and c[3] == mode] or order
        if options:
            picked.append(options[(3 * i + 2) % len(options)])
    clear = sorted({(r.class_name, r.member) for r in rows if r.mode == "none"})
    if clear:
        picked.append((clear[0][0], clear[0][1], "none", "none", 0))
    return picked


def _plot_gallery(
    cases: Sequence[tuple[str, int, str, str, int]],
    *,
    members: Mapping[str, Mapping[int, Path]],
    template: int,
    method: str,
    detector: Detector,
    seed: int,
    out: Path,
) -> Path:
    fig, axes = _figure(len(cases), 5, (17.0, 3.1 * len(cases)))
    for i, (cls, member, kind, mode, level) in enumerate(cases):
        image = str(members[cls][member])
        model = _template(str(members[cls][template]))
        shape, original_field = _prepared(image)
        original = shape.contour.astype(np.float64)
        if kind == "none":
            target, truth = original, np.zeros(len(original), np.bool_)
            mask = shape.mask
            title = f"{cls}-{member} unoccluded"
        else:
            occ = occlusion_case(image, cls, member, kind, level, mode, seed)
            if occ is None:
                continue
            target, truth, mask = occ.truth.target, occ.truth.target_occluded, occ.mask
            title = f"{cls}-{member} {kind} {mode} {level}% (got {100 * occ.achieved:.1f}%)"
        det, _, error = _evaluate_one(detector, model, target, METHODS.get(method, {}))
        a: list[Axes] = list(axes[i])
        for ax in a:
            ax.set_xticks([])
            ax.set_yticks([])
        a[0].plot(*np.vstack([model, model[:1]]).T, "k-", lw=1)
        a[0].set_aspect("equal")
        a[0].invert_yaxis()
        a[0].set_title(f"template {cls}-{template}", fontsize=9)
        a[1].imshow(mask, cmap="Greys", alpha=0.35, interpolation="nearest")
        a[1].plot(*original.T, ",", color="0.5")
        a[1].scatter(target[truth, 0], target[truth, 1], s=1, c="orange")
        a[1].set_title(f"target: {title}", fontsize=8)
        if det is None:
            a[2].set_title(f"detector failed: {error[:50]}", fontsize=8)
            continue
        nearest = _nearest_via(None)
        detected = _detected_on(
            target, det, nearest, refine_ends=_refines_ends(METHODS.get(method, {}))
        )
        score = score_flags(truth, detected, arc_weights(target))
        a[2].scatter(target[:, 0], target[:, 1], s=0.5, c="green")
        a[2].scatter(target[detected, 0], target[detected, 1], s=2, c="red")
        a[2].set_aspect("equal")
        a[2].invert_yaxis()
        verdict = (
            ("unoccluded, correct" if not det.occluded else "occluded, wrong")
            if kind == "none"
            else (
                f"{'success' if score.success else 'failure'}  "
                f"P={score.precision:.2f} R={score.recall:.2f}"
            )
        )
        a[2].set_title(f"{method}: detected (red): {verdict}", fontsize=8)
        recovered = _recovered_on(target, det, detected, nearest)
        a[3].plot(*np.vstack([original, original[:1]]).T, ":", color="0.6", lw=1)
        a[3].plot(*np.vstack([target, target[:1]]).T, "g-", lw=1.2)
        if len(recovered) >= 2:
            a[3].plot(*np.vstack([recovered, recovered[:1]]).T, "b-", lw=1)
        a[3].set_aspect("equal")
        a[3].invert_yaxis()
        err = _distance_via_field(recovered, original_field, original) / math.sqrt(shape.area)
        a[3].set_title(f"recovered (blue), error {err:.3f}", fontsize=8)
        v = np.asarray(det.evidence, np.float64).reshape(-1)
        flagged = np.asarray(det.model_occluded, np.bool_).reshape(-1)
        idx = np.arange(len(v))
        a[4].plot(idx, v, "k-", lw=1)
        if len(flagged) == len(v) and flagged.any():
            a[4].scatter(idx[flagged], v[flagged], s=6, c="red")
        if len(v):
            a[4].axhline(2 * float(v.mean()), color="r", ls=":", lw=1)
        a[4].set_xticks([0, len(v) // 2, len(v)])
        a[4].set_yticks(sorted({0.0, float(v.max()) if len(v) else 0.0}))
        a[4].set_title("evidence v_i (red: occluded; dotted: 2 mean v)", fontsize=8)
    path = out / f"gallery_{method}.png"
    fig.savefig(path, dpi=90)
    return path


# --------------------------------------------------------------------------------------------
# The run
# --------------------------------------------------------------------------------------------


def _check_levels(levels: Sequence[int]) -> tuple[int, ...]:
    """Occlusion levels in percent, each once in the order given; ValueError unless each is in
    1..99 and there is at least one."""
    level_t = tuple(dict.fromkeys(int(lv) for lv in levels))
    if not level_t or any(not 0 < lv < 100 for lv in level_t):
        raise ValueError(f"levels are percents in 1..99, got {list(levels)}")
    return level_t


def _pick(values: Sequence[str] | str | None, allowed: Sequence[str], what: str) -> tuple[str, ...]:
    if values is None:
        return tuple(allowed)
    items = [v.strip() for v in values.split(",")] if isinstance(values, str) else list(values)
    items = [v for v in items if v]
    unknown = [v for v in items if v not in allowed]
    if unknown or not items:
        raise ValueError(
            f"unknown {what} {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(allowed)}"
        )
    return tuple(dict.fromkeys(items))


@dataclass(frozen=True)
class _Plan:
    members: dict[str, dict[int, Path]]
    classes: tuple[str, ...]
    modes: tuple[str, ...]
    kinds: tuple[str, ...]
    methods: tuple[str, ...]
    levels: tuple[int, ...]


def _plan(
    data: str | Path,
    *,
    classes: Sequence[str] | str,
    modes: Sequence[str] | str,
    levels: Sequence[int],
    kinds: Sequence[str] | str,
    members: int | None,
    methods: Sequence[str] | str | None,
    workers: int,
    template: int,
) -> _Plan:
    """Check a run's options (ValueError / FileNotFoundError naming the mistake)."""
    all_members = find_members(data)
    if not all_members:
        raise ValueError(f"no <class>-<n>.gif images in {data}")
    known = sorted(all_members)
    if isinstance(classes, str) and classes.strip().lower() == "all":
        chosen: tuple[str, ...] = tuple(known)
    else:
        wanted = [
            c.lower() for c in ([*classes.split(",")] if isinstance(classes, str) else classes)
        ]
        chosen = _pick([c.strip() for c in wanted], known, "class")
    mode_t = _pick(modes, MODES, "mode")
    kind_t = _pick(kinds, KINDS, "kind")
    method_t = DEFAULT_METHODS if methods is None else _pick(methods, list(METHODS), "method")
    level_t = _check_levels(levels)
    if members is not None and members < 1:
        raise ValueError(f"members must be at least 1, got {members}")
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    for cls in chosen:
        if template not in all_members[cls]:
            raise ValueError(f"class {cls} has no member {template} to use as template")
    return _Plan(all_members, chosen, mode_t, kind_t, method_t, level_t)


def evaluate_mpeg7(
    data: str | Path,
    out: str | Path,
    *,
    classes: Sequence[str] | str = DEFAULT_CLASSES,
    modes: Sequence[str] | str = MODES,
    levels: Sequence[int] = LEVELS,
    kinds: Sequence[str] | str = KINDS,
    members: int | None = None,
    methods: Sequence[str] | str | None = None,
    workers: int = 2,
    seed: int = 0,
    template: int = 1,
    quiet: bool = False,
    plots: bool = True,
    detector: Detector | None = None,
) -> Summary:
    """Run the occluded MPEG-7 benchmark and write its table and plots.

    Parameters
    ----------
    data : str or Path
        The CE-Shape-1 folder (``<class>-<n>.gif``).
    out : str or Path
        Output folder (created).
    classes : sequence of str or "all", optional
        Class names, case-insensitive (default: the paper's six).
    modes, kinds : sequence of str, optional
        Subsets of :data:`recontour.occlusion.MODES` and :data:`~recontour.occlusion.KINDS`.
    levels : sequence of int, optional
        Occlusion levels in percent (default 20, 30, ..., 80).
    members : int, optional
        Use the first ``members`` non-template members of each class (default: all 19).
    methods : sequence of str, optional
        Names in :data:`METHODS` (default: :data:`DEFAULT_METHODS`, all but ``ours-13-sized``).
    workers : int, optional
        Processes (default 2); 1 runs in this process.
    seed : int, optional
        Global seed of the occlusion generator.
    template : int, optional
        The member used as the class's template (default 1).
    quiet : bool, optional
        No progress bar.
    plots : bool, optional
        Write the PNG plots (default True).
    detector : callable, optional
        ``detector(model, target, **overrides)``; default ``recontour.detect``. With
        ``workers > 1`` it must be picklable (a module-level function).

    Returns
    -------
    Summary

    Raises
    ------
    FileNotFoundError
        If ``data`` is missing.
    ValueError
        On an unknown class, mode, kind or method, or a bad level, ``members`` or ``workers``.
    """
    t_start = time.perf_counter()
    plan = _plan(
        data,
        classes=classes,
        modes=modes,
        levels=levels,
        kinds=kinds,
        members=members,
        methods=methods,
        workers=workers,
        template=template,
    )
    all_members, chosen, mode_t, kind_t, method_t, level_t = (
        plan.members, plan.classes, plan.modes, plan.kinds, plan.methods, plan.levels
    )  # fmt: skip
    det_fn = _resolve_detector(detector)  # fail early, in this process, if the core is missing

    tasks: list[_Task] = []
    method_items = tuple((m, tuple(sorted(METHODS[m].items()))) for m in method_t)
    for cls in chosen:
        files = all_members[cls]
        others = sorted(n for n in files if n != template)[: members or None]
        for n in others:
            for mode in (*mode_t, "none"):
                tasks.append(
                    _Task(
                        cls,
                        n,
                        str(files[n]),
                        str(files[template]),
                        mode,
                        kind_t,
                        level_t,
                        method_items,
                        seed,
                        detector,
                        tuple(str(files[k]) for k in sorted(files)),
                    )
                )
    per_task = {
        id(t): len(method_t) * (1 if t.mode == "none" else len(kind_t) * len(level_t))
        for t in tasks
    }
    results: list[_TaskResult] = []
    from tqdm.auto import tqdm

    bar = tqdm(
        total=sum(per_task.values()),
        disable=quiet,
        unit="case",
        desc="evaluate mpeg7",
        dynamic_ncols=True,
    )
    try:
        if workers == 1:
            for t in tasks:
                results.append(_run_task(t))
                bar.update(per_task[id(t)])
        else:
            results = _run_pool(
                tasks,
                workers,
                lambda t: bar.update(per_task[id(t)]),
                run=_run_task,
                crashed=_crashed,
            )
    finally:
        bar.close()
    t_cases = time.perf_counter() - t_start

    kind_rank = {k: i for i, k in enumerate((*KINDS, "none"))}
    mode_rank = {m: i for i, m in enumerate((*MODES, "none"))}
    method_rank = {m: i for i, m in enumerate(method_t)}
    rows = sorted(
        (r for res in results for r in res.rows),
        key=lambda r: (
            chosen.index(r.class_name),
            r.member,
            mode_rank[r.mode],
            kind_rank[r.kind],
            r.level,
            method_rank[r.method],
        ),
    )
    skipped = sorted(s for res in results for s in res.skipped)
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    files_written = [_write_csv(rows, out_dir / "cases.csv")]

    skip_counts = Counter(f"{mode}/{kind}/{level}" for _, _, kind, mode, level in skipped)
    n_members = {
        c: len(sorted(n for n in all_members[c] if n != template)[: members or None])
        for c in chosen
    }
    report: dict[str, Any] = {
        "benchmark": "occluded MPEG-7 (CE-Shape-1), after Zhang et al. 2012 §4",
        "config": {
            "data": str(Path(data).resolve()),
            "classes": list(chosen),
            "members_per_class": n_members,
            "template_member": template,
            "modes": list(mode_t),
            "kinds": list(kind_t),
            "levels": list(level_t),
            "methods": {m: METHODS[m] for m in method_t},
            "seed": seed,
            "workers": workers,
            "level_tolerance": occ_mod.LEVEL_TOLERANCE,
            "on_contour_tolerance_px": occ_mod.TOLERANCE_PX,
        },
        "cases": {
            "occluded": len(
                {
                    (r.class_name, r.member, r.kind, r.mode, r.level)
                    for r in rows
                    if r.mode != "none"
                }
            ),
            "unoccluded": len({(r.class_name, r.member) for r in rows if r.mode == "none"}),
            "skipped": len(skipped),
            "skipped_by": dict(sorted(skip_counts.items())),
            "detector_errors": sum(1 for r in rows if r.error),
            "max_level_error": max(
                (abs(r.achieved - r.level / 100) for r in rows if r.mode != "none"), default=0.0
            ),
        },
        "seconds": {
            "cases": t_cases,
            "generation_cpu": sum(res.generation_seconds for res in results),
            "detection_cpu": sum(r.seconds for r in rows),
        },
        "goals": GOALS,
        "methods": _summarize(
            rows, classes=chosen, modes=mode_t, levels=level_t, kinds=kind_t, methods=method_t
        ),
    }
    report = _clean(report)
    summary = Summary(out_dir, report, rows, files_written)
    if plots:
        files_written.extend(
            [
                *(_plot_figure10(report, out_dir, mode) for mode in mode_t),
                _plot_success(report, out_dir),
                _plot_figure11(report, out_dir),
                _plot_recovery(report, out_dir),
            ]
        )
        cases = _gallery_cases(rows, chosen, kind_t, mode_t)
        for m in method_t:
            files_written.append(
                _plot_gallery(
                    cases,
                    members=all_members,
                    template=template,
                    method=m,
                    detector=det_fn,
                    seed=seed,
                    out=out_dir,
                )
            )
    report["seconds"]["total"] = time.perf_counter() - t_start
    (out_dir / "summary.json").write_text(json.dumps(report, indent=1) + "\n")
    (out_dir / "summary.md").write_text(_markdown(summary))
    files_written.extend([out_dir / "summary.json", out_dir / "summary.md"])
    return summary


def _write_csv(rows: Sequence[CaseResult], path: Path) -> Path:
    names = [f.name for f in fields(CaseResult)]
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow([_CSV_NAMES.get(n, n) for n in names])
        for r in rows:
            d = asdict(r)
            writer.writerow(
                [
                    ("" if math.isnan(v) else f"{v:.6g}")
                    if isinstance(v, float)
                    else (int(v) if isinstance(v, bool) else v)
                    for v in (d[n] for n in names)
                ]
            )
    return path


def _markdown(summary: Summary, *, title: str = "Occluded MPEG-7", groups: str = "Classes") -> str:
    """``summary.md``: the tables of a run (``groups`` names what ``classes`` holds)."""
    rep = summary.report
    c = rep["cases"]
    s = rep["seconds"]
    lines = [
        f"# {title}",
        "",
        f"{groups}: {', '.join(rep['config']['classes'])}; {c['occluded']} occluded cases "
        f"({c['skipped']} skipped: level unreachable), {c['unoccluded']} unoccluded; "
        f"{s['total']:.0f} s with {rep['config']['workers']} workers.",
        "",
        "Success (paper's rule) per occlusion level; P/R: per-point precision/recall; unocc.: "
        "unoccluded members judged unoccluded (overall, worst class); rec/occ: recovered "
        "contour's error over the occluded contour's, mean of 20-60 %.",
        "",
        summary.table(),
        "",
        "95 % intervals of the success cells and of the unoccluded share (bootstrap over "
        "members: each draw resamples the members, each with all its cases, since one member's "
        "cases fail or pass together more often than independent ones would):",
        "",
        summary.interval_table(),
        "",
        "Where the occluded cases end up (share of each method's cases in a mode, all levels): "
        "missed: nothing detected; shallow: under 90 % of the true part found, but enough "
        f"counting its points within {SHALLOW_PX:g} px of the original contour; short: under "
        "90 % found otherwise; long: over 110 % detected; misplaced: both; failed: an error.",
        "",
        summary.outcome_table(),
        "",
        *(
            [
                "With a perfect choice among its templates (each case's best template's own "
                "detection), a multi-template method would reach:",
                "",
                choice,
                "",
            ]
            if (choice := summary.choice_table())
            else []
        ),
        *(
            [
                "Goals (issue 3): "
                + "; ".join(
                    f"{name}: "
                    + ", ".join(
                        f"{k}={'yes' if v else ('n/a' if v is None else 'no')}"
                        for k, v in m["goals"].items()
                    )
                    for name, m in rep["methods"].items()
                    if "goals" in m
                ),
                "",
            ]
            if any("goals" in m for m in rep["methods"].values())
            else []
        ),
    ]
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------------------------


def _data_roots() -> tuple[Path, ...]:
    """Where the data folder is looked for without ``--data`` or ``$RECONTOUR_DATA``."""
    return (Path("../shared/data"), Path(__file__).resolve().parents[3] / "shared" / "data")


def _default_data() -> Path | None:
    env = os.environ.get("RECONTOUR_DATA")  # the data root, as for the tests: mpeg7/ inside
    if env:
        return Path(env) / "mpeg7" if (Path(env) / "mpeg7").is_dir() else Path(env)
    for candidate in (root / "mpeg7" for root in _data_roots()):
        if candidate.is_dir():
            return candidate
    return None


def _csv_list(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def register(subparsers: Any) -> None:
    """Add the ``evaluate`` subcommand to the ``recontour`` command's subparsers."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "evaluate",
        help="run a benchmark (occluded MPEG-7, held-out pedestrians, or the tracker on held-out "
        "walkers): tables, CSV and plots",
        description=(
            "mpeg7: occlude every non-template member of each class (rectangle, ellipse, blob, "
            "two and three shapes; 20-80% of the contour; add and cut modes), detect with every "
            "method. people: the same occlusions of the real people held out of the pedestrian "
            "models' build (recontour.people), detected as the tracker does and otherwise. real: "
            "Penn-Fudan's people really hidden by people in front of them, and those alone, "
            "detected the same ways from the outline alone. All three "
            "write cases.csv, summary.json, summary.md and PNG plots to --out. tracking: the "
            "held-out walking sequences in generated scenes with poles and each other "
            "(recontour.tracking), tracked with each configuration and scored against the exact "
            "truth; writes summary.json and summary.md."
        ),
    )
    p.add_argument(
        "benchmark", choices=["mpeg7", "people", "real", "tracking"], help="the benchmark to run"
    )
    p.add_argument(
        "--data",
        type=Path,
        default=None,
        help="mpeg7: the CE-Shape-1 folder (default: $RECONTOUR_DATA/mpeg7, else "
        "../shared/data/mpeg7); people, tracking: the data folder with pennfudan/ and gait/ "
        "(default: $RECONTOUR_DATA, else ../shared/data)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output folder (default: out/evaluate-mpeg7, -people or -tracking)",
    )
    p.add_argument(
        "--classes",
        default=None,
        help="mpeg7: comma-separated class names, or 'all' (default: the paper's six)",
    )
    p.add_argument("--modes", default=",".join(MODES), help="add,cut (default: both)")
    p.add_argument(
        "--levels",
        default=None,
        help="occlusion levels in percent (default: mpeg7 20,30,...,80; people 20,30,...,60)",
    )
    p.add_argument(
        "--kinds",
        default=None,
        help=f"occluders (default: {','.join(KINDS)}; people also person)",
    )
    p.add_argument(
        "--members",
        type=int,
        default=None,
        metavar="K",
        help="mpeg7: first K non-template members per class (default: all); people: first K "
        "people of each group",
    )
    from recontour.people import METHODS as PEOPLE_METHODS
    from recontour.tracking import CONFIGS as TRACKING_CONFIGS

    p.add_argument(
        "--methods",
        default=None,
        help=f"configurations (mpeg7: {','.join(METHODS)}, default all but ours-13-sized; "
        f"people: {','.join(PEOPLE_METHODS)}, default all; tracking: "
        f"{','.join(TRACKING_CONFIGS)}, default all)",
    )
    from recontour.tracking import LAYOUTS as TRACKING_LAYOUTS

    p.add_argument(
        "--layouts",
        default=None,
        help=f"tracking: the scenes' layouts ({','.join(TRACKING_LAYOUTS)}, default all)",
    )
    p.add_argument(
        "--template", type=int, default=None, metavar="N", help="mpeg7: template member (default 1)"
    )
    p.add_argument(
        "--every",
        type=int,
        default=None,
        metavar="N",
        help="people: every N-th frame of a sequence (default 3)",
    )
    p.add_argument("--workers", type=int, default=2, metavar="N", help="processes (default 2)")
    p.add_argument("--seed", type=int, default=0, help="occlusion generator seed (default 0)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _levels(args: argparse.Namespace, default: Sequence[int]) -> list[int]:
    from recontour.cli import UserError

    if args.levels is None:
        return list(default)
    try:
        return [int(v) for v in _csv_list(args.levels)]
    except ValueError:
        raise UserError(f"--levels takes comma-separated integers, got {args.levels!r}") from None


def _check_core() -> None:
    from recontour.cli import UserError

    try:
        import recontour

        recontour.detect  # noqa: B018  (the compiled core must be importable)
    except (ImportError, AttributeError) as exc:
        raise UserError(
            f"recontour's compiled core is not available ({exc}); build it with "
            "`maturin develop --release` or `pip install -e .`"
        ) from None


def run(args: argparse.Namespace) -> int:
    """Run ``recontour evaluate``; returns the exit code."""
    from recontour.cli import UserError

    if args.layouts is not None and args.benchmark != "tracking":
        raise UserError("--layouts is for the tracking benchmark (its scenes)")
    if args.benchmark == "people":
        return _run_people(args)
    if args.benchmark == "real":
        return _run_real(args)
    if args.benchmark == "tracking":
        return _run_tracking(args)
    if args.every is not None:
        raise UserError("--every is for the people benchmark (sequences' frames)")
    data = args.data if args.data is not None else _default_data()
    if data is None:
        raise UserError("no data folder: pass --data PATH (or set RECONTOUR_DATA)")
    if not Path(data).is_dir():
        raise UserError(f"no such data folder: {data}")
    options: dict[str, Any] = dict(
        classes=args.classes if args.classes is not None else ",".join(DEFAULT_CLASSES),
        modes=_csv_list(args.modes),
        levels=_levels(args, LEVELS),
        kinds=_csv_list(args.kinds) if args.kinds is not None else list(KINDS),
        members=args.members,
        methods=_csv_list(args.methods) if args.methods is not None else list(DEFAULT_METHODS),
        workers=args.workers,
        template=args.template if args.template is not None else 1,
    )
    try:
        _plan(data, **options)
    except (ValueError, FileNotFoundError) as exc:
        raise UserError(str(exc)) from None
    _check_core()
    out = args.out if args.out is not None else Path("out/evaluate-mpeg7")
    summary = evaluate_mpeg7(
        data, out, seed=args.seed, quiet=args.quiet, plots=not args.no_plots, **options
    )
    print(_markdown(summary))
    print(f"wrote {len(summary.files)} files to {summary.out}")
    return 0


def _data_folder(args: argparse.Namespace) -> Path:
    """The data folder of the people and tracking benchmarks (``pennfudan/`` and ``gait/``
    inside): ``--data``, else ``$RECONTOUR_DATA``, else ``../shared/data``."""
    from recontour.cli import UserError

    if args.data is not None:
        data: Path | None = args.data
    elif os.environ.get("RECONTOUR_DATA"):
        data = Path(os.environ["RECONTOUR_DATA"])
    else:
        data = next((c for c in _data_roots() if c.is_dir()), None)
    if data is None:
        raise UserError("no data folder: pass --data PATH (or set RECONTOUR_DATA)")
    if not Path(data).is_dir():
        raise UserError(f"no such data folder: {data}")
    return Path(data)


def _refuse_case_options(args: argparse.Namespace, benchmark: str) -> None:
    """UserError for any of the generated cases' options given to ``benchmark``, whose cases
    are not generated from classes, levels and kinds."""
    from recontour.cli import UserError

    for flag in ("--classes", "--template", "--levels", "--kinds", "--members", "--every"):
        if getattr(args, flag[2:]) is not None:
            raise UserError(f"{flag} is not an option of {benchmark}")


def _run_tracking(args: argparse.Namespace) -> int:
    """``recontour evaluate tracking``."""
    from recontour import tracking
    from recontour.cli import UserError

    _refuse_case_options(args, "the tracking benchmark (whole scenes)")
    data = _data_folder(args)
    configs = _csv_list(args.methods) if args.methods is not None else None
    layouts = _csv_list(args.layouts) if args.layouts is not None else None
    try:
        _pick(configs, list(tracking.CONFIGS), "configuration")
        _pick(layouts, list(tracking.LAYOUTS), "layout")
        tracking.held_out_sequences(data)
    except (ValueError, FileNotFoundError) as exc:
        raise UserError(str(exc)) from None
    _check_core()
    out = args.out if args.out is not None else Path("out/evaluate-tracking")
    report = tracking.evaluate_tracking(
        data, out, configs=configs, layouts=layouts, progress=not args.quiet
    )
    print(tracking.markdown(report))
    print(f"wrote summary.json and summary.md to {out}")
    return 0


def _run_people(args: argparse.Namespace) -> int:
    """``recontour evaluate people``."""
    from recontour import people
    from recontour.cli import UserError

    for flag, value in (("--classes", args.classes), ("--template", args.template)):
        if value is not None:
            raise UserError(f"{flag} is for the mpeg7 benchmark; people come in groups")
    data = _data_folder(args)
    options: dict[str, Any] = dict(
        modes=_csv_list(args.modes),
        levels=_levels(args, people.LEVELS),
        kinds=_csv_list(args.kinds) if args.kinds is not None else list(people.KINDS),
        methods=_csv_list(args.methods) if args.methods is not None else None,
        every=args.every if args.every is not None else 3,
        people=args.members,
        workers=args.workers,
    )
    try:
        _pick(options["modes"], MODES, "mode")
        _pick(options["kinds"], people.KINDS, "kind")
        _pick(options["methods"], list(people.METHODS), "method")
        if options["every"] < 1:
            raise ValueError(f"--every must be at least 1, got {options['every']}")
        if options["people"] is not None and options["people"] < 1:
            raise ValueError(f"--members must be at least 1, got {options['people']}")
        if args.workers < 1:
            raise ValueError(f"--workers must be at least 1, got {args.workers}")
        if not people._everyone(str(Path(data).resolve()), options["every"]):
            raise ValueError(f"no held-out person in {data} that the sorting rule accepts")
    except (ValueError, FileNotFoundError) as exc:
        raise UserError(str(exc)) from None
    _check_core()
    out = args.out if args.out is not None else Path("out/evaluate-people")
    summary = people.evaluate_people(
        data, out, seed=args.seed, quiet=args.quiet, plots=not args.no_plots, **options
    )
    print(people.markdown(summary))
    print(f"wrote {len(summary.files)} files to {summary.out}")
    return 0


def _run_real(args: argparse.Namespace) -> int:
    """``recontour evaluate real``."""
    from recontour import people
    from recontour.cli import UserError

    _refuse_case_options(args, "the real benchmark (the photos' people)")
    data = _data_folder(args)
    methods = _csv_list(args.methods) if args.methods is not None else None
    try:
        _pick(methods, list(people.REAL_METHODS), "method")
        if args.workers < 1:
            raise ValueError(f"--workers must be at least 1, got {args.workers}")
        if not (Path(data) / "pennfudan" / "PedMasks").is_dir():
            raise FileNotFoundError(f"no pennfudan/PedMasks in {data}")
    except (ValueError, FileNotFoundError) as exc:
        raise UserError(str(exc)) from None
    _check_core()
    out = args.out if args.out is not None else Path("out/evaluate-real")
    summary = people.evaluate_real(
        data, out, methods=methods, workers=args.workers, quiet=args.quiet, plots=not args.no_plots
    )
    print(people.real_markdown(summary))
    print(f"wrote {len(summary.files)} files to {summary.out}")
    return 0
