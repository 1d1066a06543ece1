"""Pedestrian models: six statistical contour models of a person, built from real silhouettes.

After Zhang et al. 2012, §2: a person is seen from the front (the back looks the same), from the
right or from the left (a mirrored right), standing or walking, so six models: ``front-standing``,
``front-walking``, ``left-standing``, ``left-walking``, ``right-standing``, ``right-walking``.
*Right* means facing (walking towards) the image's +x side.

Building a model (:func:`build_models`, ``recontour build-models DIRS... --out models.json``):

1. Every silhouette found in the folders (binary masks, instance masks whose pixel values 1..N
   label people, animated GIFs of silhouette sequences) is cut out (:func:`load_silhouettes`).
2. It is measured (:func:`silhouette_features`) and sorted into a class, or rejected, by the
   rule of :func:`classify` (documented there; the thresholds were read off the feature
   distributions of Penn-Fudan and the gait sets and checked by eye on montages of each class).
   Side views are then given a facing direction: hand-checked seeds (``facing``) build a first
   right-facing model, and every other side view faces the way of the model or of its mirror
   image it matches better (:func:`decide_facing`).
3. Per class, the contours are put in correspondence with a reference by LAII matching
   (:func:`recontour.match`), aligned by a generalised Procrustes analysis (similarity transforms,
   no reflection), re-matched against the mean, averaged, smoothed with a small Gaussian along
   the contour, and resampled to ``n`` equally spaced points.

The shipped models (``recontour/data/pedestrian_models.json``, loaded by
:func:`pedestrian_models`) are this module's own output on Penn-Fudan and the gait sets.

File format
-----------
A UTF-8 JSON object (no pickle anywhere)::

    {
      "format": "recontour-pedestrian-models",
      "version": 1,
      "n": 100,
      "frame": "image axes (x right, y down); centroid at 0; height 1",
      "not_a_person": 0.35,            # optional: the threshold measured for these models
      "models": [
        {"name": "front-standing", "count": 57, "points": [[x, y], ...]},  # n points
        ...
      ],
      "build": {...}                    # optional: how they were built (counts, rejects)
    }

``points`` is the closed contour without a repeated closing point, traversed so that its
shoelace area in image axes is positive (the orientation :func:`orient` gives), starting at the
top of the head. Only ``format``, ``version`` and ``models`` (with ``name`` and ``points``) are
required when reading.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from recontour._geometry import signed_area
from recontour.cli import UserError
from recontour.io import contour_from_mask

__all__ = [
    "HELD_OUT",
    "MODEL_NAMES",
    "NOT_A_PERSON",
    "POSE_CLUSTERS",
    "POSE_MIN_MEMBERS",
    "SHAPE_WEIGHT",
    "BuildResult",
    "PedestrianModel",
    "Silhouette",
    "SilhouetteFeatures",
    "build_models",
    "build_pose_models",
    "classify",
    "decide_facing",
    "load_models",
    "load_silhouettes",
    "orient",
    "pedestrian_models",
    "plot_models",
    "pose_models",
    "rank_models",
    "register",
    "save_models",
    "select_model",
    "shipped_not_a_person",
    "silhouette_features",
]

FloatArray = NDArray[np.float64]

#: The six model names, in the order :func:`pedestrian_models` returns them.
MODEL_NAMES: tuple[str, ...] = (
    "front-standing",
    "front-walking",
    "left-standing",
    "left-walking",
    "right-standing",
    "right-walking",
)

#: Silhouettes left out of the shipped models' build (paths relative to the data folder,
#: ``../shared/data``; a silhouette is held out when its source starts with one): a whole front
#: sequence, a whole side sequence facing left, and every 10th Penn-Fudan image. They measure
#: :data:`NOT_A_PERSON` and the model selection (``scripts/build_models.py``) and are the people
#: of the held-out pedestrian benchmark (:mod:`recontour.people`).
HELD_OUT: tuple[str, ...] = (
    "gait/side-coat.gif",
    "gait/opengait-demo/probe3/",
    *(f"pennfudan/PedMasks/FudanPed{i:05d}_mask.png" for i in range(5, 75, 10)),
    *(f"pennfudan/PedMasks/PennPed{i:05d}_mask.png" for i in range(5, 97, 10)),
)

#: Dissimilarity (of :func:`recontour.match`, default parameters) above which a foreground blob's
#: best model match says it is not a person. Measured by ``scripts/build_models.py``: the best
#: dissimilarity of held-out real people (Penn-Fudan and gait silhouettes not used to build the
#: models) against that of the 1400 MPEG-7 CE-Shape-1 shapes; the value keeps 99 % of the people.
#: The shipped JSON carries the value it was measured for; this constant is the fallback.
NOT_A_PERSON: float = 0.0659

_FORMAT = "recontour-pedestrian-models"
_IMAGE_SUFFIXES = frozenset({".png", ".gif", ".bmp", ".jpg", ".jpeg", ".tif", ".tiff", ".pgm"})


# --------------------------------------------------------------------------------------------
# Models and their file


@dataclass(frozen=True, eq=False)
class PedestrianModel:
    """One pedestrian model: a named closed contour.

    Attributes
    ----------
    name : str
        ``"front-standing"``, ..., ``"right-walking"`` (see :data:`MODEL_NAMES`), or any name for
        a user's own model.
    points : ndarray of shape (n, 2), float64
        The contour (x, y) in image axes, without a repeated closing point, in the orientation of
        :func:`orient`. Read-only.
    count : int
        How many training contours were averaged into it (0 if unknown).
    """

    name: str
    points: FloatArray
    count: int = 0

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 3:
            raise ValueError(f"model {self.name!r}: points must have shape (n, 2), n >= 3")
        if not np.all(np.isfinite(pts)):
            raise ValueError(f"model {self.name!r}: points must be finite")
        pts.flags.writeable = False
        object.__setattr__(self, "points", pts)

    @property
    def view(self) -> str:
        """``"front"``, ``"left"`` or ``"right"`` (the part of the name before the dash)."""
        return self.name.split("-", 1)[0]

    @property
    def posture(self) -> str:
        """``"standing"`` or ``"walking"`` (the part of the name after the dash)."""
        return self.name.split("-", 1)[-1]

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> FloatArray:
        """The points, so that a model can be passed wherever an (n, 2) array is expected."""
        return np.array(self.points, dtype=dtype or np.float64)

    def __repr__(self) -> str:
        return f"PedestrianModel(name={self.name!r}, n={len(self.points)}, count={self.count})"


def save_models(
    models: Sequence[PedestrianModel],
    path: str | Path,
    *,
    not_a_person: float | None = None,
    build: dict[str, Any] | None = None,
    decimals: int = 3,
) -> None:
    """Write models to a JSON file in the format documented in this module.

    Parameters
    ----------
    models : sequence of PedestrianModel
        All with the same number of points.
    path : str or Path
        The file to write.
    not_a_person : float, optional
        The not-a-person threshold to store with them.
    build : dict, optional
        Notes on how they were built (JSON-serialisable).
    decimals : int, optional
        Coordinates are rounded to this many decimals (the contours have unit height).
    """
    doc: dict[str, Any] = {
        "format": _FORMAT,
        "version": 1,
        "n": len(models[0].points) if models else 0,
        "frame": "image axes (x right, y down); centroid at 0; height 1",
    }
    if not_a_person is not None:
        doc["not_a_person"] = round(float(not_a_person), 4)
    doc["models"] = [
        {
            "name": m.name,
            "count": int(m.count),
            "points": [[round(float(x), decimals), round(float(y), decimals)] for x, y in m.points],
        }
        for m in models
    ]
    if build is not None:
        doc["build"] = build
    text = json.dumps(doc, separators=(",", ":"))
    # one model per line keeps the file diff-able
    text = text.replace(',{"name"', ',\n{"name"')
    Path(path).write_text(text + "\n", encoding="utf-8")


def _read_model_file(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"no model file {path}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path} is not a readable JSON model file: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") != _FORMAT:
        raise ValueError(f"{path} is not a recontour pedestrian-model file")
    if doc.get("version") != 1:
        raise ValueError(f"{path}: unsupported model file version {doc.get('version')!r}")
    if not isinstance(doc.get("models"), list) or not doc["models"]:
        raise ValueError(f"{path} holds no models")
    return doc


def load_models(path: str | Path) -> tuple[PedestrianModel, ...]:
    """Read models written by :func:`save_models` (or ``recontour build-models``).

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If it is not a model file of a supported version.
    """
    doc = _read_model_file(path)
    try:
        return tuple(
            PedestrianModel(str(m["name"]), np.asarray(m["points"], float), int(m.get("count", 0)))
            for m in doc["models"]
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{path}: malformed model entry: {exc}") from None


def _shipped_path() -> Path:
    return Path(__file__).resolve().parent / "data" / "pedestrian_models.json"


_SHIPPED: tuple[PedestrianModel, ...] | None = None


def pedestrian_models() -> tuple[PedestrianModel, ...]:
    """The six pedestrian models shipped with the package.

    Returns
    -------
    tuple of PedestrianModel
        ``front-standing``, ``front-walking``, ``left-standing``, ``left-walking``,
        ``right-standing``, ``right-walking``: 100 points each, unit height, centroid at 0.

    Examples
    --------
    >>> from recontour.models import pedestrian_models
    >>> [m.name for m in pedestrian_models()][:2]
    ['front-standing', 'front-walking']
    """
    global _SHIPPED
    if _SHIPPED is None:
        _SHIPPED = load_models(_shipped_path())
    return _SHIPPED


def shipped_not_a_person() -> float:
    """The not-a-person threshold stored with the shipped models (:data:`NOT_A_PERSON` if none)."""
    doc = _read_model_file(_shipped_path())
    value = doc.get("not_a_person")
    return float(value) if isinstance(value, int | float) else NOT_A_PERSON


# --------------------------------------------------------------------------------------------
# Contour helpers


def orient(points: ArrayLike) -> FloatArray:
    """The contour traversed so that its shoelace area, in the coordinates given, is positive.

    In image axes (y down) that is clockwise on screen. Models and targets are compared in this
    one orientation, so that matching without mirroring can tell a left view from a right one.
    """
    pts = np.asarray(points, dtype=np.float64)
    return pts if signed_area(pts) >= 0 else pts[::-1].copy()


def _resample_closed(points: FloatArray, n: int) -> FloatArray:
    closed = np.vstack([points, points[:1]])
    seg = np.hypot(*np.diff(closed, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return np.repeat(points[:1], n, axis=0)
    t = np.linspace(0.0, s[-1], n, endpoint=False)
    return np.column_stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])])


def _smooth_closed(points: FloatArray, sigma: float) -> FloatArray:
    if sigma <= 0:
        return points.copy()
    half = max(1, math.ceil(3 * sigma))
    k = np.exp(-0.5 * (np.arange(-half, half + 1) / sigma) ** 2)
    k /= k.sum()
    out = np.zeros_like(points)
    for j, w in zip(range(-half, half + 1), k, strict=True):
        out += w * np.roll(points, -j, axis=0)
    return out


def _normalise(points: FloatArray) -> FloatArray:
    """Unit height, centroid at 0, first point at the top (smallest y)."""
    pts = points - points.mean(axis=0)
    height = float(np.ptp(pts[:, 1]))
    if height > 0:
        pts = pts / height
    top = int(np.argmin(pts[:, 1] + 1e-9 * np.abs(pts[:, 0])))
    return np.roll(pts, -top, axis=0)


def _mirror(points: FloatArray) -> FloatArray:
    """Reflect x -> -x and keep the orientation and the top start point."""
    pts = points * np.array([-1.0, 1.0])
    return _normalise(pts[::-1].copy())


def _procrustes(x: FloatArray, y: FloatArray) -> FloatArray:
    """``x`` moved onto ``y`` by the least-squares similarity transform (no reflection)."""
    mx, my = x.mean(axis=0), y.mean(axis=0)
    xc, yc = x - mx, y - my
    u, s, vt = np.linalg.svd(xc.T @ yc)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    corr = np.diag([1.0, d])
    rot = u @ corr @ vt
    norm = float(np.sum(xc**2))
    scale = float(np.sum(s * np.diag(corr))) / norm if norm > 0 else 1.0
    result: FloatArray = scale * (xc @ rot) + my
    return result


# --------------------------------------------------------------------------------------------
# Silhouettes: loading, measuring, sorting


@dataclass(frozen=True, eq=False)
class Silhouette:
    """One person's silhouette cut from a training image.

    Attributes
    ----------
    source : str
        ``path`` (binary mask), ``path#label`` (instance mask) or ``path@frame`` (GIF sequence).
    mask : ndarray of shape (h, w), uint8
        The cut-out, tight around the largest component (1 on the person, 0 elsewhere).
    fraction : float
        The largest component's share of the person's pixels (below 1: fragmented).
    touches_side : bool
        Whether the person touches the left or right image border (cut off).
    """

    source: str
    mask: NDArray[np.uint8]
    fraction: float = 1.0
    touches_side: bool = False


def _image_files(dirs: Iterable[str | Path]) -> list[Path]:
    files: list[Path] = []
    for d in dirs:
        d = Path(d)
        if d.is_file():
            files.append(d)
        elif d.is_dir():
            files.extend(sorted(p for p in d.rglob("*") if p.suffix.lower() in _IMAGE_SUFFIXES))
        else:
            raise FileNotFoundError(f"no such file or folder: {d}")
    return files


def _cut(source: str, person: NDArray[np.bool_]) -> Silhouette | None:
    binary = person.astype(np.uint8)
    total = int(binary.sum())
    if total == 0:
        return None
    _count, labels, stats, _ = cv2.connectedComponentsWithStats(binary, connectivity=8)
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    x, y, w, h, area = (int(v) for v in stats[best])
    mask = (labels[y : y + h, x : x + w] == best).astype(np.uint8)
    touches = x == 0 or x + w == person.shape[1]
    return Silhouette(source, mask, area / total, touches)


def load_silhouettes(dirs: Iterable[str | Path], *, min_share: float = 0.2) -> Iterator[Silhouette]:
    """Every person silhouette in the image files under the given folders (recursively).

    Parameters
    ----------
    dirs : iterable of str or Path
        Folders (searched recursively) or single files.
    min_share : float, optional
        In a binary mask, every connected component of at least this share of the largest one is
        a person of its own.

    Yields
    ------
    Silhouette
        An image whose largest pixel value is below 128 and which has more than one grey level
        besides 0 is an *instance mask* (Penn-Fudan): each value 1..N is a person. Otherwise the
        image is thresholded at 128 and each large component is a person. Every frame of an
        animated GIF is an image.

    Raises
    ------
    FileNotFoundError
        If a folder does not exist.
    """
    for path in _image_files(dirs):
        frames: list[NDArray[Any]] = []
        if path.suffix.lower() == ".gif":
            capture = cv2.VideoCapture(str(path))
            while True:
                ok, frame = capture.read()
                if not ok or frame is None:
                    break
                frames.append(cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY))
            capture.release()
        else:
            image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
            if image is not None:
                if image.ndim == 3:
                    image = cv2.cvtColor(image[..., :3], cv2.COLOR_BGR2GRAY)
                frames.append(image)
        for k, image in enumerate(frames):
            tag = f"{path}@{k}" if len(frames) > 1 else str(path)
            labels = np.unique(image)
            labels = labels[labels != 0]
            if labels.size and labels.max() < 128 and np.issubdtype(image.dtype, np.integer):
                for lab in labels:
                    sil = _cut(f"{tag}#{int(lab)}", image == lab)
                    if sil is not None:
                        yield sil
                continue
            binary = (image >= 128).astype(np.uint8)
            count, comp, stats, _ = cv2.connectedComponentsWithStats(binary, connectivity=8)
            if count < 2:
                continue
            areas = stats[1:, cv2.CC_STAT_AREA]
            for i in np.nonzero(areas >= min_share * areas.max())[0]:
                sil = _cut(tag, comp == i + 1)
                if sil is not None:
                    yield sil


@dataclass(frozen=True)
class SilhouetteFeatures:
    """Shape measures of a silhouette that sort it into a model class (all relative to height).

    Attributes
    ----------
    height : int
        In pixels.
    aspect : float
        Height over width.
    shoulders : float
        Median row width over rows 18-32 % from the top, over height: a front view shows both
        shoulders (about 0.3), a side view one (about 0.2).
    symmetry : float
        IoU of the silhouette with its mirror image about its centroid column: front views are
        nearly symmetric (about 0.8), side views not (about 0.55).
    stride : float
        Widest row over the bottom 12 %, over height: the feet apart of a side-view step.
    foot_drop : float
        Difference of the lowest foreground row left and right of the centroid, over height: a
        front-view step lifts one foot.
    solidity : float
        Area over convex-hull area.
    """

    height: int
    aspect: float
    shoulders: float
    symmetry: float
    stride: float
    foot_drop: float
    solidity: float


def _row_widths(mask: NDArray[np.uint8], lo: float, hi: float) -> NDArray[np.float64]:
    h = mask.shape[0]
    r0 = int(lo * h)
    rows = mask[r0 : max(int(hi * h), r0 + 1)]
    widths = []
    for row in rows:
        nz = np.flatnonzero(row)
        widths.append(float(nz[-1] - nz[0] + 1) if nz.size else 0.0)
    return np.asarray(widths)


def silhouette_features(mask: NDArray[Any]) -> SilhouetteFeatures:
    """Measure a silhouette (a tight cut-out: non-zero on the person).

    Parameters
    ----------
    mask : ndarray of shape (h, w)
        See :class:`Silhouette`.

    Returns
    -------
    SilhouetteFeatures
    """
    m = (np.asarray(mask) != 0).astype(np.uint8)
    ys, xs = np.nonzero(m)
    if ys.size == 0:
        raise ValueError("empty silhouette")
    m = m[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]
    ys, xs = ys - ys.min(), xs - xs.min()
    h, w = m.shape
    cx = float(xs.mean())
    shoulders = float(np.median(_row_widths(m, 0.18, 0.32))) / h
    stride = float(np.max(_row_widths(m, 0.88, 1.0))) / h
    # mirror about the centroid column on a canvas wide enough for both
    canvas = np.zeros((h, 3 * w), np.uint8)
    canvas[:, w : 2 * w] = m
    src = np.round(2 * (w + cx) - np.arange(3 * w)).astype(int)
    ok = (src >= 0) & (src < 3 * w)
    flipped = np.zeros_like(canvas)
    flipped[:, ok] = canvas[:, src[ok]]
    union = int((canvas | flipped).sum())
    symmetry = float((canvas & flipped).sum()) / max(union, 1)
    low = m[int(0.6 * h) :]
    split = round(cx)

    def lowest(part: NDArray[np.uint8]) -> int:
        rows = np.flatnonzero(part.any(axis=1))
        return int(rows[-1]) if rows.size else 0

    foot_drop = abs(lowest(low[:, :split]) - lowest(low[:, split:])) / h
    hull = cv2.convexHull(np.column_stack([xs, ys]).astype(np.int32))
    solidity = float(ys.size) / max(float(cv2.contourArea(hull)), 1.0)
    return SilhouetteFeatures(h, h / w, shoulders, symmetry, stride, foot_drop, solidity)


#: Thresholds of :func:`classify` (names are the features of :class:`SilhouetteFeatures`).
RULE: dict[str, float] = {
    "min_height": 60.0,  # px: smaller cut-outs are too coarse
    "min_fraction": 0.9,  # a person in pieces is occluded
    "min_aspect": 1.5,  # wider: merged with another or lying
    "max_aspect": 6.0,
    "min_solidity": 0.45,  # ragged: a segmentation failure
    "front_min_shoulders": 0.26,  # front: both shoulders ...
    "front_min_symmetry": 0.6,  # ... and nearly mirror-symmetric
    "side_max_shoulders": 0.23,  # side: one shoulder; in between: undecided
    "side_standing_max_stride": 0.18,
    "side_walking_min_stride": 0.28,
    "front_walking_min_drop": 0.03,  # one foot lifted
    "front_standing_max_drop": 0.012,  # both feet down ...
    "front_standing_max_stride": 0.2,  # ... and together
}


def classify(
    features: SilhouetteFeatures, *, fraction: float = 1.0, touches_side: bool = False
) -> tuple[str | None, str]:
    """Sort a silhouette into ``front``/``side`` x ``standing``/``walking``, or reject it.

    The rule (thresholds in :data:`RULE`), in order:

    - reject: fewer than 60 px tall; in pieces (largest part < 90 % of the person); touching the
      left or right image border; aspect (height / width) outside [1.5, 6]; solidity < 0.45;
    - view: *front* if shoulders >= 0.26 and symmetry >= 0.6; *side* if shoulders <= 0.23;
      otherwise undecided (rejected);
    - side posture: *standing* if stride <= 0.18, *walking* if stride >= 0.28, else undecided;
    - front posture: *walking* if foot drop >= 0.03 (one foot lifted), *standing* if foot drop
      <= 0.012 and stride <= 0.2, else undecided.

    The facing direction of side views is decided afterwards (:func:`decide_facing`).

    Returns
    -------
    (str or None, str)
        ``("front-standing" | "front-walking" | "side-standing" | "side-walking", "")``, or
        ``(None, reason)`` for a reject.
    """
    f, r = features, RULE
    if f.height < r["min_height"]:
        return None, "too small"
    if fraction < r["min_fraction"]:
        return None, "in pieces"
    if touches_side:
        return None, "cut off by the image border"
    if not r["min_aspect"] <= f.aspect <= r["max_aspect"]:
        return None, "aspect"
    if f.solidity < r["min_solidity"]:
        return None, "ragged"
    if f.shoulders >= r["front_min_shoulders"] and f.symmetry >= r["front_min_symmetry"]:
        if f.foot_drop >= r["front_walking_min_drop"]:
            return "front-walking", ""
        if (
            f.foot_drop <= r["front_standing_max_drop"]
            and f.stride <= r["front_standing_max_stride"]
        ):
            return "front-standing", ""
        return None, "front posture undecided"
    if f.shoulders <= r["side_max_shoulders"]:
        if f.stride <= r["side_standing_max_stride"]:
            return "side-standing", ""
        if f.stride >= r["side_walking_min_stride"]:
            return "side-walking", ""
        return None, "side posture undecided"
    return None, "view undecided"


def decide_facing(
    contours: Sequence[FloatArray],
    right_model: FloatArray,
    *,
    params: Any = None,
) -> list[tuple[bool, float]]:
    """Which side-view contours face right (+x), by matching against a right-facing model.

    Each contour is matched (LAII, mirroring off, both in the orientation of :func:`orient`) to
    the right-facing model and to its mirror image; it faces the way of the less dissimilar one.

    Returns
    -------
    list of (bool, float)
        Per contour: faces right, and the margin (dissimilarity to the mirrored model minus that
        to the model; negative when facing left).
    """
    import recontour

    right = orient(right_model)
    left = _mirror(_normalise(right))
    out = []
    for c in contours:
        pts = orient(c)
        d_right = float(
            recontour.match(right, pts, params=params, allow_mirror=False).dissimilarity
        )
        d_left = float(recontour.match(left, pts, params=params, allow_mirror=False).dissimilarity)
        out.append((d_right <= d_left, d_left - d_right))
    return out


# --------------------------------------------------------------------------------------------
# Building


@dataclass
class BuildResult:
    """What :func:`build_models` made.

    Attributes
    ----------
    models : tuple of PedestrianModel
        The six models (classes without training contours are missing).
    training : dict of str to ndarray of shape (k, n, 2)
        Per model, its training contours in correspondence and aligned onto the model.
    counts : dict of str to int
        Silhouettes sorted into each class (before ``max_per_class``).
    rejects : dict of str to int
        Rejected silhouettes per reason.
    sources : dict of str to list of str
        Per model, the silhouettes (their ``source``) averaged into it.
    facing : dict of str to int
        How the side views' facing was decided (seeded, matched left, matched right).
    """

    models: tuple[PedestrianModel, ...]
    training: dict[str, FloatArray] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    rejects: dict[str, int] = field(default_factory=dict)
    sources: dict[str, list[str]] = field(default_factory=dict)
    facing: dict[str, int] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """Counts and rejects as a JSON-serialisable dict."""
        return {
            "sorted": dict(self.counts),
            "used": {m.name: m.count for m in self.models},
            "rejected": dict(self.rejects),
            "facing": dict(self.facing),
        }


def _correspond(reference: FloatArray, contour: FloatArray, params: Any) -> FloatArray:
    """The target points corresponding to each reference point (LAII matching, no mirroring)."""
    import recontour

    m = recontour.match(reference, contour, params=params, allow_mirror=False)
    pts = np.asarray(m.target_points, dtype=np.float64)
    idx = np.asarray(m.correspondence, dtype=np.int64)
    return pts[idx]


def _average_class(
    contours: Sequence[FloatArray], *, n: int, rounds: int, smooth_sigma: float, params: Any
) -> tuple[FloatArray, FloatArray]:
    """Match, generalised-Procrustes-align and average one class; returns (mean, aligned)."""
    shapes = [_normalise(_resample_closed(orient(c), n)) for c in contours]
    # reference: the member closest (after Procrustes on arc-length correspondence) to the rest
    sample = shapes[:: max(1, len(shapes) // 25)]
    costs = [sum(float(np.sum((_procrustes(s, t) - t) ** 2)) for t in sample) for s in sample]
    mean = sample[int(np.argmin(costs))]
    aligned = np.stack(shapes)
    for _ in range(rounds):
        corresponded = [_correspond(mean, c, params) for c in contours]
        for _gpa in range(10):
            aligned = np.stack([_procrustes(c, mean) for c in corresponded])
            new_mean = _procrustes(aligned.mean(axis=0), mean)
            new_mean = new_mean - new_mean.mean(axis=0)
            new_mean /= float(np.ptp(new_mean[:, 1])) or 1.0
            change = float(np.abs(new_mean - mean).max())
            mean = new_mean
            if change < 1e-6:
                break
        mean = _normalise(_resample_closed(_smooth_closed(mean, smooth_sigma), n))
    aligned = np.stack(
        [_procrustes(c, mean) for c in (_correspond(mean, c, params) for c in contours)]
    )
    return mean, aligned


def build_models(
    dirs: Iterable[str | Path] | None = None,
    *,
    silhouettes: Iterable[Silhouette] | None = None,
    n: int = 100,
    max_per_class: int = 120,
    rounds: int = 2,
    smooth_sigma: float = 1.0,
    params: Any = None,
    exclude: Iterable[str] = (),
    facing: Mapping[str, str] | None = None,
    reference: Sequence[PedestrianModel] | None = None,
    progress: bool = False,
) -> BuildResult:
    """Build the six pedestrian models from silhouettes.

    Parameters
    ----------
    dirs : iterable of str or Path, optional
        Folders of silhouettes (see :func:`load_silhouettes`).
    silhouettes : iterable of Silhouette, optional
        Silhouettes already loaded (used as well as ``dirs``).
    n : int, optional
        Points per model (paper: 100).
    max_per_class : int, optional
        At most this many silhouettes (evenly spread over the sorted list) are averaged per
        class; bounds the build time.
    rounds : int, optional
        Match-then-align rounds: each re-matches every contour against the current mean.
    smooth_sigma : float, optional
        Standard deviation (in points) of the Gaussian smoothing the mean along the contour.
    params : recontour.Params, optional
        Matching parameters.
    exclude : iterable of str, optional
        Sources to leave out (:attr:`Silhouette.source`, or a folder, file or frame it comes
        from: ``"pennfudan/PedMasks/x_mask.png#1"`` leaves out that one person, not ``#12``):
        a hand-checked reject list, held-out test silhouettes, people not known to be
        unoccluded.
    facing : mapping of str to str, optional
        Hand-checked facing of side views: source (or a prefix of it, e.g. a sequence's file)
        to ``"left"`` or ``"right"``. The seeds build a first right-facing model per posture;
        every other side view faces the way of the model (or its mirror) it matches better
        (:func:`decide_facing`).
    reference : sequence of PedestrianModel, optional
        Right-facing models to decide the facing with when a posture has no seeds (default: the
        shipped :func:`pedestrian_models`).
    progress : bool, optional
        Show a progress bar.

    Returns
    -------
    BuildResult

    Raises
    ------
    ValueError
        If no silhouette could be sorted into any class.
    """
    from tqdm import tqdm

    import recontour

    # the match resamples the model (the current mean) to params.n points: keep it at n
    params = (params or recontour.Params()).replace(n=n)
    pool: list[Silhouette] = list(silhouettes or [])
    if dirs is not None:
        pool.extend(load_silhouettes(dirs))
    excluded = tuple(exclude)
    sorted_: dict[str, list[Silhouette]] = {}
    rejects: dict[str, int] = {}
    for sil in pool:
        if _comes_from(sil.source, excluded):
            rejects["excluded"] = rejects.get("excluded", 0) + 1
            continue
        cls, reason = classify(
            silhouette_features(sil.mask), fraction=sil.fraction, touches_side=sil.touches_side
        )
        if cls is None:
            rejects[reason] = rejects.get(reason, 0) + 1
        else:
            sorted_.setdefault(cls, []).append(sil)
    if not sorted_:
        raise ValueError("no silhouette could be sorted into a model class")
    groups: dict[str, list[Silhouette]] = {}
    facing_report: dict[str, int] = {}
    for cls, sils in sorted_.items():
        if not cls.startswith("side"):
            groups[cls] = sils
            continue
        posture = cls.split("-", 1)[1]
        name = f"right-{posture}"
        seeded: list[Silhouette] = []
        unseeded: list[Silhouette] = []
        for sil in sils:
            side = _lookup(facing or {}, sil.source)
            if side is None:
                unseeded.append(sil)
            else:
                # a left view is a mirrored right one: the right model learns from both
                seeded.append(sil if side == "right" else _flip(sil))
        right_model = _seed_model(
            name,
            seeded,
            reference,
            n=n,
            params=params,
            max_per_class=max_per_class,
            smooth_sigma=smooth_sigma,
        )
        if right_model is None:
            raise ValueError(
                f"cannot tell which way the {len(unseeded)} {cls} views face: give facing seeds "
                "or reference models"
            )
        found = [contour_from_mask(s.mask) for s in unseeded]
        keep = [(s, c) for s, c in zip(unseeded, found, strict=True) if c is not None]
        decided = decide_facing([c for _, c in keep], right_model, params=params)
        group = list(seeded)
        for (sil, _), (right, _margin) in zip(keep, decided, strict=True):
            group.append(sil if right else _flip(sil))
            key = f"{cls} facing {'right' if right else 'left'}"
            facing_report[key] = facing_report.get(key, 0) + 1
        facing_report[f"{cls} seeded"] = len(seeded)
        groups[name] = group
    counts = {k: len(v) for k, v in sorted(groups.items())}
    models: dict[str, PedestrianModel] = {}
    training: dict[str, FloatArray] = {}
    sources: dict[str, list[str]] = {}
    names = [k for k in MODEL_NAMES if k in groups]
    for name in tqdm(names, desc="models", disable=not progress):
        sils = groups[name]
        step = max(1.0, len(sils) / max_per_class)
        chosen = [sils[int(i * step)] for i in range(min(len(sils), max_per_class))]
        contours: list[FloatArray] = []
        used = []
        for s in chosen:
            c = contour_from_mask(s.mask)
            if c is not None and len(c) >= 20:
                contours.append(c)
                used.append(s.source)
        if len(contours) < 2:
            continue
        mean, aligned = _average_class(
            contours, n=n, rounds=rounds, smooth_sigma=smooth_sigma, params=params
        )
        models[name] = PedestrianModel(name, mean, len(contours))
        training[name] = aligned
        sources[name] = used
        if name.startswith("right"):
            left = "left-" + name.split("-", 1)[1]
            models[left] = PedestrianModel(left, _mirror(mean), len(contours))
            training[left] = np.stack([_mirror_aligned(a) for a in aligned])
            sources[left] = used
    ordered = tuple(models[k] for k in MODEL_NAMES if k in models)
    return BuildResult(ordered, training, counts, rejects, sources, facing_report)


def _comes_from(source: str, prefixes: Iterable[str]) -> bool:
    """Whether a silhouette's source is one of ``prefixes`` or comes from one: a folder, a file
    (its frames ``@k``, its people ``#id``, its mirror ``(mirrored)``), a frame (its people).
    ``.../mask.png#1`` is not where ``.../mask.png#12`` comes from, nor ``a.gif`` ``a.gif2``."""
    for prefix in prefixes:
        if source.startswith(prefix) and (
            len(source) == len(prefix) or prefix.endswith("/") or source[len(prefix)] in "/@#("
        ):
            return True
    return False


def _lookup(table: Mapping[str, str], source: str) -> str | None:
    best: str | None = None
    best_len = -1
    for prefix, side in table.items():
        if len(prefix) > best_len and _comes_from(source, (prefix,)):
            if side not in ("left", "right"):
                raise ValueError(f"facing of {prefix!r} must be 'left' or 'right', not {side!r}")
            best, best_len = side, len(prefix)
    return best


def _seed_model(
    name: str,
    seeded: Sequence[Silhouette],
    reference: Sequence[PedestrianModel] | None,
    *,
    n: int,
    params: Any,
    max_per_class: int,
    smooth_sigma: float,
) -> FloatArray | None:
    contours = [c for c in (contour_from_mask(s.mask) for s in seeded) if c is not None]
    if len(contours) >= 3:
        step = max(1.0, len(contours) / max_per_class)
        chosen = [contours[int(i * step)] for i in range(min(len(contours), max_per_class))]
        mean, _ = _average_class(chosen, n=n, rounds=1, smooth_sigma=smooth_sigma, params=params)
        return mean
    if reference is None:
        try:
            reference = pedestrian_models()
        except (FileNotFoundError, ValueError):
            return None
    for m in reference:
        if m.name == name:
            return np.asarray(m.points, dtype=np.float64)
    return None


def _flip(sil: Silhouette) -> Silhouette:
    return Silhouette(
        sil.source + "(mirrored)", sil.mask[:, ::-1].copy(), sil.fraction, sil.touches_side
    )


def _mirror_aligned(points: FloatArray) -> FloatArray:
    out: FloatArray = (points * np.array([-1.0, 1.0]))[::-1].copy()
    return out


# --------------------------------------------------------------------------------------------
# Pose models

#: Clusters :func:`build_pose_models` sorts the training outlines into.
POSE_CLUSTERS = 48
#: A cluster of fewer outlines than this gives no pose model (too few to average into a shape
#: of the project's own rather than one person's).
POSE_MIN_MEMBERS = 5


def _pose_outline(contour: ArrayLike, n: int) -> FloatArray:
    """An outline as :func:`build_pose_models` compares them: in :func:`orient`'s orientation,
    ``n`` points evenly spaced from its topmost point (the head), centred on their mean, unit
    height."""
    pts = _resample_closed(orient(np.asarray(contour, dtype=np.float64)), n)
    top = int(np.argmin(pts[:, 1] + 1e-9 * pts[:, 0]))
    pts = np.roll(pts, -top, axis=0)
    pts = pts - pts.mean(axis=0)
    height = float(np.ptp(pts[:, 1]))
    out: FloatArray = pts / (height if height > 0 else 1.0)
    return out


def _kmeans(x: FloatArray, k: int, seed: int, iterations: int) -> NDArray[np.intp]:
    """Lloyd's k-means of the rows of ``x`` from a k-means++ start seeded by ``seed``: each
    row's cluster (an empty cluster takes the row farthest from its centre)."""
    rng = np.random.default_rng(seed)
    centres = [x[int(rng.integers(len(x)))]]
    d2 = ((x - centres[0]) ** 2).sum(axis=1)
    for _ in range(1, k):
        pick = (
            int(rng.choice(len(x), p=d2 / d2.sum())) if d2.sum() > 0 else int(rng.integers(len(x)))
        )
        centres.append(x[pick])
        d2 = np.minimum(d2, ((x - x[pick]) ** 2).sum(axis=1))
    c = np.array(centres)
    labels = np.zeros(len(x), np.intp)
    for it in range(iterations):
        dist = ((x[:, None, :] - c[None, :, :]) ** 2).sum(axis=2)
        new = np.argmin(dist, axis=1).astype(np.intp)
        if it and np.array_equal(new, labels):
            break
        labels = new
        for j in range(k):
            members = x[labels == j]
            if len(members):
                c[j] = members.mean(axis=0)
            else:
                far = int(np.argmax(dist[np.arange(len(x)), labels]))
                c[j], labels[far] = x[far], j
    return labels


def build_pose_models(
    contours: Sequence[ArrayLike],
    *,
    clusters: int = POSE_CLUSTERS,
    min_members: int = POSE_MIN_MEMBERS,
    n: int = 100,
    seed: int = 0,
    iterations: int = 100,
) -> tuple[PedestrianModel, ...]:
    """Pose models: the average outlines of the training silhouettes' pose clusters.

    The six pedestrian models average whole views and postures; a person mid-stride, arms out,
    matches none of them, and what it does not explain reads as occlusion. These are finer: every
    outline, oriented, resampled from its topmost point and normalised to unit height
    (:func:`_pose_outline`), is sorted by k-means into ``clusters`` groups, and each group of at
    least ``min_members`` outlines gives its point-wise mean (centred and scaled to unit height
    again), named ``pose-01``, ``pose-02``, ... from the largest group down. Used as templates
    of :func:`recontour.detect_best` (the held-out pedestrian benchmark's ``poses-13``).

    Parameters
    ----------
    contours : sequence of array-like of shape (N, 2)
        The training outlines (x, y), any orientation and size.
    clusters : int, keyword-only
        k of the k-means.
    min_members : int, keyword-only
        Smaller clusters give no model.
    n : int, keyword-only
        Points per outline and model.
    seed : int, keyword-only
        Seeds the k-means++ start: the same contours give the same models.
    iterations : int, keyword-only
        At most this many Lloyd iterations.

    Returns
    -------
    tuple of PedestrianModel
        Unit height, centred on the mean of their points; ``count`` is the cluster's size.

    Raises
    ------
    ValueError
        With fewer contours than ``clusters``, or ``clusters``, ``min_members`` or ``n`` out of
        range.
    """
    if clusters < 1 or min_members < 1 or n < 3:
        raise ValueError(
            f"clusters and min_members must be at least 1 and n at least 3; got {clusters}, "
            f"{min_members}, {n}"
        )
    if len(contours) < clusters:
        raise ValueError(f"{len(contours)} contours cannot make {clusters} clusters")
    outlines = np.array([_pose_outline(c, n) for c in contours])
    labels = _kmeans(outlines.reshape(len(outlines), -1), clusters, seed, iterations)
    sizes = np.bincount(labels, minlength=clusters)
    order = sorted((j for j in range(clusters) if sizes[j] >= min_members), key=lambda j: -sizes[j])
    means = [outlines[labels == j].mean(axis=0) for j in order]
    return tuple(
        PedestrianModel(f"pose-{i + 1:02d}", (m - m.mean(axis=0)) / np.ptp(m[:, 1]), int(sizes[j]))
        for i, (j, m) in enumerate(zip(order, means, strict=True))
    )


def _poses_path() -> Path:
    return Path(__file__).resolve().parent / "data" / "pose_models.json"


_POSES: tuple[PedestrianModel, ...] | None = None


def pose_models() -> tuple[PedestrianModel, ...]:
    """The pose models shipped with the package (:func:`build_pose_models` of the training
    silhouettes, ``scripts/build_pose_models.py``).

    Returns
    -------
    tuple of PedestrianModel
        ``pose-01``, ``pose-02``, ...: 100 points each, unit height, centroid at 0.

    Examples
    --------
    >>> from recontour.models import pose_models
    >>> pose_models()[0].name
    'pose-01'
    """
    global _POSES
    if _POSES is None:
        _POSES = load_models(_poses_path())
    return _POSES


# --------------------------------------------------------------------------------------------
# Selection


#: Weight of the upright shape residual in the person dissimilarity (see :func:`rank_models`).
SHAPE_WEIGHT: float = 0.2


def _shape_residuals(matches: Sequence[Mapping[str, Any]]) -> FloatArray:
    """Per match (``ModelSet.match_all``'s dicts, one model's each), the RMS distance, in model
    heights, between the model's points and their LAII correspondents on the target after the
    best translation and scale (no rotation, no reflection). One array operation over matches
    of the same size (a model set's are: its models and the target are resampled alike)."""
    if not matches:
        return np.zeros(0)
    sizes = {np.shape(m["model_points"]) for m in matches}
    if len(sizes) > 1:
        return np.concatenate([_shape_residuals([m]) for m in matches])
    model = np.stack([np.asarray(m["model_points"], dtype=np.float64) for m in matches])
    target = np.stack(
        [
            np.asarray(m["target_points"], dtype=np.float64)[np.asarray(m["correspondence"])]
            for m in matches
        ]
    )
    mc = model - model.mean(axis=1, keepdims=True)
    tc = target - target.mean(axis=1, keepdims=True)
    denom = np.sum(tc * tc, axis=(1, 2))
    scale = np.divide(
        np.sum(tc * mc, axis=(1, 2)), denom, out=np.zeros_like(denom), where=denom > 0
    )
    height = np.ptp(model[:, :, 1], axis=1)
    height[height == 0] = 1.0
    rms = np.sqrt(np.mean(np.sum((scale[:, None, None] * tc - mc) ** 2, axis=2), axis=1))
    return np.asarray(rms / height, dtype=np.float64)


def rank_models(
    target: ArrayLike,
    models: Sequence[PedestrianModel] | None = None,
    *,
    params: Any = None,
    shape_weight: float = SHAPE_WEIGHT,
) -> list[tuple[PedestrianModel, float]]:
    """Every model with its dissimilarity to the target, least dissimilar first.

    The dissimilarity is the LAII matching dissimilarity of :func:`recontour.match` (the paper's,
    Manay et al. 2006) plus ``shape_weight`` times the *upright shape residual*: the RMS distance,
    in model heights, between the model's points and the target points LAII matching paired them
    with, after the best translation and scale (no rotation: people in a video stand upright).
    LAII alone picks the view well but tells a person from a compact blob poorly (a disc, a
    bottle or a heart match a person model better than most people do: on the held-out people and
    the MPEG-7 shapes, a threshold keeping 99 % of the people rejects only 40 % of the shapes);
    with the residual (weight 0.2) the same rule rejects 84 % of them and the view is picked as
    often. ``shape_weight=0`` gives the paper's dissimilarity.

    Parameters
    ----------
    target : array-like of shape (m, 2)
        A closed contour (x, y) in image axes (either orientation).
    models : sequence of PedestrianModel, optional
        Default: :func:`pedestrian_models`.
    params : recontour.Params, optional
        Matching parameters (mirroring is always off: the models' orientation is fixed, so a
        left view is told from a right one).
    shape_weight : float, optional
        Weight of the upright shape residual.

    Returns
    -------
    list of (PedestrianModel, float)
    """
    import recontour

    pts = orient(np.asarray(target, dtype=np.float64))
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
        raise ValueError("target must have shape (m, 2) with m >= 3")
    chosen = pedestrian_models() if models is None else models
    if not chosen:
        raise ValueError("no models to select from")
    matches = _model_set(chosen, params).match_all(recontour.as_contour(pts, name="target"))
    scores = np.array([float(found["dissimilarity"]) for found in matches])
    if shape_weight:
        scores += shape_weight * _shape_residuals(matches)
    scored = [(m, float(score)) for m, score in zip(chosen, scores, strict=True)]
    return sorted(scored, key=lambda md: md[1])


#: Compiled model sets by (models, parameters): each model is described once, not once per call.
_MODEL_SETS: dict[tuple[Any, ...], Any] = {}


def _model_set(models: Sequence[PedestrianModel], params: Any) -> Any:
    """The :class:`recontour._core.ModelSet` of ``models`` (mirroring off), cached."""
    from recontour import _core
    from recontour._api import _params

    settings = _params(params, {"allow_mirror": False})
    key = (
        tuple((m.name, np.asarray(m.points, dtype=np.float64).tobytes()) for m in models),
        tuple(sorted((k, repr(v)) for k, v in settings.items())),
    )
    found = _MODEL_SETS.get(key)
    if found is None:
        if len(_MODEL_SETS) >= 8:
            _MODEL_SETS.clear()
        arrays = [np.ascontiguousarray(m.points, dtype=np.float64) for m in models]
        found = _MODEL_SETS[key] = _core.ModelSet(arrays, settings)
    return found


def select_model(
    target: ArrayLike,
    models: Sequence[PedestrianModel] | None = None,
    *,
    params: Any = None,
    shape_weight: float = SHAPE_WEIGHT,
) -> tuple[PedestrianModel, float]:
    """The least dissimilar model for a target contour (Zhang et al. 2012, §2).

    The dissimilarity is that of :func:`rank_models`. Above :data:`NOT_A_PERSON` (for the
    shipped models, :func:`shipped_not_a_person`) the blob is not a person.

    Parameters
    ----------
    target : array-like of shape (m, 2)
        A closed contour (x, y) in image axes.
    models : sequence of PedestrianModel, optional
        Default: the shipped :func:`pedestrian_models`.
    params : recontour.Params, optional
        Matching parameters.
    shape_weight : float, optional
        See :func:`rank_models`.

    Returns
    -------
    (PedestrianModel, float)
        The model and its dissimilarity.

    Examples
    --------
    >>> from recontour.models import pedestrian_models, select_model
    >>> model, d = select_model(pedestrian_models()[4].points * 200)
    >>> model.name
    'right-standing'
    """
    return rank_models(target, models, params=params, shape_weight=shape_weight)[0]


# --------------------------------------------------------------------------------------------
# Plot


def plot_models(
    models: Sequence[PedestrianModel],
    path: str | Path,
    *,
    training: dict[str, FloatArray] | None = None,
    max_training: int = 40,
) -> None:
    """Draw the models side by side (Zhang et al. 2012, Figure 2, second row) and save it.

    Parameters
    ----------
    models : sequence of PedestrianModel
    path : str or Path
        Image file to write (PNG, SVG, PDF: any suffix matplotlib knows).
    training : dict of str to ndarray of shape (k, n, 2), optional
        Per model name, its aligned training contours (:attr:`BuildResult.training`), drawn thin
        and grey behind the model.
    max_training : int, optional
        Draw at most this many training contours per model.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(models), figsize=(2.0 * len(models), 3.6), squeeze=False)
    for ax, model in zip(axes[0], models, strict=True):
        behind = (training or {}).get(model.name)
        if behind is not None:
            step = max(1, len(behind) // max_training)
            for c in behind[::step]:
                closed = np.vstack([c, c[:1]])
                ax.plot(closed[:, 0], closed[:, 1], color="0.75", lw=0.5)
        closed = np.vstack([model.points, model.points[:1]])
        ax.plot(closed[:, 0], closed[:, 1], color="k", lw=1.6)
        ax.set_title(f"{model.name}\n({model.count} contours)", fontsize=8)
        ax.set_aspect("equal")
        ax.invert_yaxis()
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(str(path), dpi=150)
    plt.close(fig)


# --------------------------------------------------------------------------------------------
# Command line


def register(subparsers: Any) -> None:
    """Add the ``build-models`` subcommand."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "build-models",
        help="build the six pedestrian models from silhouette folders",
        description=(
            "Sort the silhouettes found in DIRS (binary masks, instance masks, GIF sequences) "
            "into front/left/right x standing/walking, and average each class into a model "
            "(LAII matching, generalised Procrustes, smoothing). Writes the models as JSON and a "
            "plot of them next to it."
        ),
    )
    p.add_argument("dirs", nargs="+", metavar="DIR", help="folders of silhouettes")
    p.add_argument("--out", "-o", required=True, type=Path, help="the models file to write")
    p.add_argument("--n", type=int, default=100, help="points per model (default 100)")
    p.add_argument("--max-per-class", type=int, default=120, help="cap per class (default 120)")
    p.add_argument(
        "--exclude", type=Path, default=None, help="file of silhouette sources to leave out"
    )
    p.add_argument("--plot", type=Path, default=None, help="plot file (default: OUT with .png)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    if args.n < 8:
        raise UserError("--n must be at least 8")
    exclude: list[str] = []
    if args.exclude is not None:
        try:
            exclude = [
                ln.strip()
                for ln in args.exclude.read_text(encoding="utf-8").splitlines()
                if ln.strip() and not ln.startswith("#")
            ]
        except OSError as exc:
            raise UserError(f"cannot read {args.exclude}: {exc.strerror}") from None
    for d in args.dirs:
        if not Path(d).exists():
            raise UserError(f"no such file or folder: {d}")
    if not args.out.parent.exists() or not args.out.parent.is_dir():
        raise UserError(f"cannot write {args.out}: no folder {args.out.parent}")
    try:
        result = build_models(
            args.dirs,
            n=args.n,
            max_per_class=args.max_per_class,
            exclude=exclude,
            progress=not args.quiet,
        )
    except ValueError as exc:
        raise UserError(str(exc)) from None
    try:
        save_models(result.models, args.out, build=result.summary())
        plot = args.plot or args.out.with_suffix(".png")
        plot_models(result.models, plot, training=result.training)
    except OSError as exc:
        raise UserError(f"cannot write {args.out}: {exc.strerror}") from None
    used = ", ".join(f"{m.name} {m.count}" for m in result.models)
    rejected = sum(result.rejects.values())
    print(f"wrote {len(result.models)} models to {args.out} ({used}); {rejected} rejected")
    print(f"plot: {plot}")
    return 0
