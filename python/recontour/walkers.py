"""Procedural walking people: a synthetic scene with exact truth, for the demo and the tests.

Each person is an articulated figure (head, neck, torso, two arms of two segments, two legs of
thigh, shin and foot) driven by a simple gait cycle: thighs swing sinusoidally, knees flex in
the swing phase, arms swing against the legs, the body bobs twice per cycle. Seen from the side
(facing left or right, walking across) or from the front (walking towards the camera, growing
as it comes). Or a person is a real silhouette sequence (:class:`SilhouetteWalker`: gait masks,
one a frame, walking the same paths; :mod:`recontour.tracking` scores the tracker on held-out
ones). People are drawn in depth order over a static background with poles in front of
everything, so that they cross each other (their foreground regions merge) and pass behind a
pole (their region is cut).

The generator knows, for every person in every frame, the whole silhouette (as if nothing were
in front), the visible part, and what hides the rest: the truth against which the pipeline's
occlusion detections and recovered contours are scored (:func:`score`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from recontour._geometry import distances_to_polygon
from recontour.io import contour_from_mask

__all__ = [
    "Figure",
    "PersonTruth",
    "Scene",
    "SceneScore",
    "SilhouetteWalker",
    "Walker",
    "default_walkers",
    "figure_parts",
    "make_scene",
    "score",
]

FloatArray = NDArray[np.float64]
Mask = NDArray[np.bool_]

# body proportions, as fractions of the standing height (after Drillis & Contini's segment tables,
# rounded): head radius, shoulder and hip heights from the top, segment lengths, widths
_HEAD_R = 0.062
_NECK = 0.125
_SHOULDER = 0.18
_HIP = 0.50
_THIGH = 0.245
_SHIN = 0.235
_FOOT = 0.075
_UPPER_ARM = 0.17
_FOREARM = 0.16


@dataclass(frozen=True)
class Walker:
    """One person of a scene.

    Attributes
    ----------
    view : str
        ``"right"`` (walking towards +x, seen from the side), ``"left"``, or ``"front"`` (walking
        towards the camera: down the image, growing).
    start : (float, float)
        Where the feet are (x, ground y) at frame 0, in pixels.
    height : float
        Standing height at frame 0, in pixels.
    speed : float
        Pixels per frame along the walk (across for side views, down for front views).
    period : float
        Frames per gait cycle (two steps).
    phase : float
        Gait phase at frame 0, in cycles.
    stride : float
        Swing amplitude, 1 for a normal walk, 0 for standing still.
    shirt, trousers : (int, int, int)
        BGR colours.
    growth : float
        Front views: height gained per pixel walked down (perspective).
    """

    view: str
    start: tuple[float, float]
    height: float
    speed: float
    period: float = 16.0
    phase: float = 0.0
    stride: float = 1.0
    shirt: tuple[int, int, int] = (40, 40, 170)
    trousers: tuple[int, int, int] = (90, 50, 30)
    growth: float = 0.0

    def __post_init__(self) -> None:
        if self.view not in ("left", "right", "front"):
            raise ValueError(f"view must be 'left', 'right' or 'front', not {self.view!r}")
        if self.height <= 0 or self.period <= 0:
            raise ValueError("height and period must be positive")

    def at(self, frame: int) -> tuple[float, float, float, float]:
        """Feet x, ground y, height and gait phase (radians) at a frame."""
        x, y, h = _walked(self.view, self.start, self.height, self.speed, self.growth, frame)
        phase = 2 * math.pi * (self.phase + frame / self.period)
        return x, y, h, phase

    def paint(
        self,
        canvas: NDArray[np.uint8],
        frame: int,
        *,
        offset: tuple[float, float] = (0.0, 0.0),
        mono: int | None = None,
    ) -> None:
        """Draw the figure at a frame on ``canvas`` in its colours, or all in grey level
        ``mono`` (its mask), moved by ``offset`` pixels."""
        x, y, h, phase = self.at(frame)
        parts = figure_parts(self.view, h, phase, stride=self.stride)
        colours = {"trousers": self.trousers, "shirt": self.shirt, "skin": _SKIN}
        if mono is not None:
            colours = {key: (mono, mono, mono) for key in colours}
        _draw(canvas, parts, (x + offset[0], y + offset[1]), colours)


def _walked(
    view: str,
    start: tuple[float, float],
    height: float,
    speed: float,
    growth: float,
    frame: int,
) -> tuple[float, float, float]:
    """Feet x, ground y and height of a person walking ``speed`` px a frame: across for side
    views (towards +x facing right), down and growing by ``growth`` per px for front views."""
    travelled = speed * frame
    x, y = start
    if view == "front":
        return x, y + travelled, height + growth * travelled
    return x + (travelled if view == "right" else -travelled), y, height


#: Skin colour (BGR) of every figure's head and hands.
_SKIN = (120, 150, 200)
#: Shares of a silhouette walker's height, from the top, painted as skin (the head) and as
#: shirt (down to the hips); the rest is trousers.
_HEAD_SHARE = 0.13
_SHIRT_SHARE = 0.5


@dataclass(frozen=True, eq=False)
class SilhouetteWalker:
    """A person of a scene drawn from a real silhouette sequence (gait masks, say), walking.

    Each frame of the scene shows the sequence's next silhouette (``step`` of them a frame,
    cycling), scaled to the walker's height with its feet on the ground and its upper body
    centred on the walker's x, painted in flat colours: a head, a shirt down to the hips,
    trousers below. The masks are cropped to their pixels, so any framing will do; a sequence
    facing the other way is ``mirror``-ed.

    Attributes
    ----------
    masks : tuple of ndarray of shape (h, w), bool
        The silhouettes, upright, in walking order.
    view : str
        ``"right"``, ``"left"`` or ``"front"``: which way it walks (as :class:`Walker`).
    start : (float, float)
        Where the feet are (x, ground y) at frame 0, in pixels.
    height : float
        Height at frame 0, in pixels.
    speed : float
        Pixels per frame along the walk.
    step : float
        Silhouettes per frame (the sequence's frame rate over the scene's).
    first : int
        The silhouette shown at frame 0.
    mirror : bool
        Flip the silhouettes left to right.
    shirt, trousers : (int, int, int)
        BGR colours.
    growth : float
        Front views: height gained per pixel walked down.
    """

    masks: tuple[Mask, ...]
    view: str
    start: tuple[float, float]
    height: float
    speed: float
    step: float = 1.0
    first: int = 0
    mirror: bool = False
    shirt: tuple[int, int, int] = (40, 40, 170)
    trousers: tuple[int, int, int] = (90, 50, 30)
    growth: float = 0.0
    _crops: tuple[tuple[NDArray[np.uint8], float], ...] = field(init=False, repr=False, default=())

    def __post_init__(self) -> None:
        if self.view not in ("left", "right", "front"):
            raise ValueError(f"view must be 'left', 'right' or 'front', not {self.view!r}")
        if self.height <= 0 or self.step <= 0:
            raise ValueError("height and step must be positive")
        if not len(self.masks):
            raise ValueError("masks is empty: give at least one silhouette")
        crops = []
        for i, given in enumerate(self.masks):
            m = np.asarray(given, bool)
            if m.ndim != 2 or not m.any():
                raise ValueError(f"masks[{i}] is not a 2-D mask with a silhouette in it")
            ys, xs = np.nonzero(m)
            crop = m[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]
            if self.mirror:
                crop = crop[:, ::-1]
            upper = np.nonzero(crop[: max(1, crop.shape[0] // 2)])[1]
            image = np.ascontiguousarray(crop, np.uint8) * np.uint8(255)
            crops.append((image, float(upper.mean()) + 0.5))
        object.__setattr__(self, "_crops", tuple(crops))

    def at(self, frame: int) -> tuple[float, float, float, float]:
        """Feet x, ground y, height and the silhouette's index (a float) at a frame."""
        x, y, h = _walked(self.view, self.start, self.height, self.speed, self.growth, frame)
        return x, y, h, float(self.first + self.step * frame)

    def paint(
        self,
        canvas: NDArray[np.uint8],
        frame: int,
        *,
        offset: tuple[float, float] = (0.0, 0.0),
        mono: int | None = None,
    ) -> None:
        """Draw the walker at a frame on ``canvas`` (as :meth:`Walker.paint`)."""
        x, y, h, index = self.at(frame)
        crop, centre = self._crops[math.floor(index) % len(self._crops)]
        s = h / crop.shape[0]
        left, top = x + offset[0] - s * centre, y + offset[1] - h
        rows, cols = canvas.shape[:2]
        warp = np.array([[s, 0.0, left], [0.0, s, top]])
        inside = cv2.warpAffine(crop, warp, (cols, rows), flags=cv2.INTER_LINEAR) >= 128
        if mono is not None:
            canvas[inside] = mono
            return
        share = (np.arange(rows, dtype=float)[:, None] - top) / h
        for colour, part in (
            (self.trousers, share >= _SHIRT_SHARE),
            (self.shirt, (share >= _HEAD_SHARE) & (share < _SHIRT_SHARE)),
            (_SKIN, share < _HEAD_SHARE),
        ):
            canvas[inside & part] = colour


#: A person of a scene: a procedural figure or a real silhouette sequence.
Figure = Walker | SilhouetteWalker

_Segment = tuple[tuple[float, float], tuple[float, float], float]


def figure_parts(
    view: str, height: float, phase: float, *, stride: float = 1.0
) -> dict[str, list[_Segment]]:
    """The figure's limbs as thick segments, feet on the ground at (0, 0), y down.

    Parameters
    ----------
    view : str
        ``"right"``, ``"left"`` or ``"front"``.
    height : float
        Standing height in pixels.
    phase : float
        Gait phase in radians.
    stride : float, optional
        Swing amplitude (0: standing).

    Returns
    -------
    dict of str to list of ((x0, y0), (x1, y1), thickness)
        Keys ``"skin"`` (head, neck, hands), ``"shirt"`` (torso, arms) and ``"trousers"`` (legs),
        drawn in that order reversed (legs first). The head is a zero-length segment whose
        thickness is its diameter.
    """
    H = height
    s = stride
    parts: dict[str, list[_Segment]] = {"trousers": [], "shirt": [], "skin": []}
    if view == "front":
        return _front_parts(H, phase, s)
    sign = 1.0 if view == "right" else -1.0
    legs = []
    for k in (0.0, math.pi):
        p = phase + k
        thigh = math.radians(24.0) * s * math.sin(p)  # forward positive
        swing = max(0.0, math.cos(p))  # leg moving forward
        knee = math.radians(4.0 + 50.0 * s * swing**1.5)
        legs.append((thigh, thigh - knee, p))
    # hip height: the lower foot touches the ground
    drops = [_THIGH * math.cos(t) + _SHIN * math.cos(sh) for t, sh, _ in legs]
    hip_y = -(max(drops) + 0.02) * H
    hip = (0.0, hip_y)
    torso_lean = math.radians(3.0) * s
    shoulder = (
        sign * (_HIP - _SHOULDER) * H * math.sin(torso_lean),
        hip_y - (_HIP - _SHOULDER) * H,
    )
    neck_top = (shoulder[0] + sign * 0.01 * H, hip_y - (_HIP - _NECK) * H)
    head = (shoulder[0] + sign * 0.018 * H, hip_y - (_HIP - _HEAD_R) * H)
    for thigh, shin, p in legs:
        knee_pt = (
            hip[0] + sign * _THIGH * H * math.sin(thigh),
            hip[1] + _THIGH * H * math.cos(thigh),
        )
        ankle = (
            knee_pt[0] + sign * _SHIN * H * math.sin(shin),
            knee_pt[1] + _SHIN * H * math.cos(shin),
        )
        lift = math.radians(25.0) * s * max(0.0, math.cos(p + 0.6))
        toe = (
            ankle[0] + sign * _FOOT * H * math.cos(lift),
            ankle[1] + _FOOT * H * math.sin(lift) * 0.3,
        )
        parts["trousers"] += [(hip, knee_pt, 0.085 * H), (knee_pt, ankle, 0.065 * H)]
        parts["skin"].append((ankle, toe, 0.04 * H))
    parts["shirt"].append(((hip[0], hip[1] - 0.02 * H), shoulder, 0.17 * H))
    parts["shirt"].append(
        ((shoulder[0], shoulder[1] + 0.05 * H), (hip[0], hip[1] - 0.06 * H), 0.19 * H)
    )
    for k in (math.pi, 0.0):  # each arm against its leg
        p = phase + k
        upper = -math.radians(22.0) * s * math.sin(p)
        fore = upper + math.radians(10.0 + 20.0 * s * max(0.0, -math.sin(p)))
        top = (shoulder[0], shoulder[1] + 0.02 * H)
        elbow = (
            top[0] + sign * _UPPER_ARM * H * math.sin(upper),
            top[1] + _UPPER_ARM * H * math.cos(upper),
        )
        wrist = (
            elbow[0] + sign * _FOREARM * H * math.sin(fore),
            elbow[1] + _FOREARM * H * math.cos(fore),
        )
        parts["shirt"] += [(top, elbow, 0.055 * H), (elbow, wrist, 0.045 * H)]
        parts["skin"].append((wrist, wrist, 0.05 * H))
    parts["skin"] += [(neck_top, (shoulder[0], shoulder[1] - 0.01 * H), 0.06 * H)]
    parts["skin"].append((head, head, 2 * _HEAD_R * H))
    return parts


def _front_parts(H: float, phase: float, s: float) -> dict[str, list[_Segment]]:
    parts: dict[str, list[_Segment]] = {"trousers": [], "shirt": [], "skin": []}
    # seen from the front, a step shortens the swinging leg (knee bent towards the camera) and
    # lifts its foot; the arms swing in depth, which shows as a slight shortening
    lifts = [0.05 * s * max(0.0, math.sin(phase + k)) for k in (0.0, math.pi)]
    hip_y = -(_HIP + 0.02 - 0.5 * 0.008 * s * abs(math.sin(2 * phase))) * H
    half_hip = 0.055 * H
    for side, lift in zip((-1.0, 1.0), lifts, strict=True):
        hip = (side * half_hip, hip_y)
        ankle = (side * 0.06 * H, -(0.035 + lift) * H)
        knee = (side * 0.058 * H, (hip[1] + ankle[1]) / 2)
        parts["trousers"] += [(hip, knee, 0.095 * H), (knee, ankle, 0.07 * H)]
        parts["skin"].append(
            ((ankle[0], ankle[1]), (ankle[0] + side * 0.01 * H, ankle[1] + 0.02 * H), 0.05 * H)
        )
    shoulder_y = hip_y - (_HIP - _SHOULDER) * H
    parts["shirt"].append(((0.0, hip_y - 0.02 * H), (0.0, shoulder_y + 0.07 * H), 0.22 * H))
    parts["shirt"].append(
        ((-0.09 * H, shoulder_y + 0.04 * H), (0.09 * H, shoulder_y + 0.04 * H), 0.09 * H)
    )
    for side, k in ((-1.0, 0.0), (1.0, math.pi)):
        swing = 1.0 - 0.06 * s * abs(math.sin(phase + k))
        top = (side * 0.125 * H, shoulder_y + 0.035 * H)
        elbow = (side * 0.15 * H, top[1] + _UPPER_ARM * H * swing)
        wrist = (side * 0.155 * H, elbow[1] + _FOREARM * H * swing)
        parts["shirt"] += [(top, elbow, 0.055 * H), (elbow, wrist, 0.045 * H)]
        parts["skin"].append((wrist, wrist, 0.05 * H))
    parts["skin"].append(((0.0, shoulder_y - 0.05 * H), (0.0, shoulder_y + 0.01 * H), 0.06 * H))
    head = (0.0, hip_y - (_HIP - _HEAD_R) * H)
    parts["skin"].append((head, head, 2 * _HEAD_R * H))
    return parts


@dataclass(frozen=True, eq=False)
class PersonTruth:
    """What the generator knows about one person in one frame.

    Attributes
    ----------
    id : int
        The person (index into :attr:`Scene.walkers`).
    view : str
        ``"front"``, ``"left"`` or ``"right"``.
    mask : ndarray of shape (H, W), bool
        The whole silhouette, as if nothing were in front of it.
    visible : ndarray of shape (H, W), bool
        The part of it not hidden by a pole or by a person nearer the camera.
    occluders : tuple of str
        What hides part of it: ``"border"`` (partly outside the frame), ``"pole"``,
        ``"person:<id>"``.
    pole_hidden : float
        Share of the silhouette's area behind a pole.
    off_frame : float
        Share of the whole figure outside the frame (``mask`` holds only the part inside).
    """

    id: int
    view: str
    mask: Mask
    visible: Mask
    occluders: tuple[str, ...] = ()
    pole_hidden: float = 0.0
    off_frame: float = 0.0

    @property
    def bbox(self) -> tuple[int, int, int, int]:
        """(x, y, w, h) of the whole silhouette."""
        ys, xs = np.nonzero(self.mask)
        return int(xs.min()), int(ys.min()), int(np.ptp(xs)) + 1, int(np.ptp(ys)) + 1

    @property
    def area(self) -> int:
        """Pixels of the whole silhouette."""
        return int(self.mask.sum())

    @property
    def hidden_fraction(self) -> float:
        """Share of the silhouette's area that is hidden."""
        return 1.0 - float(self.visible.sum()) / max(self.area, 1)

    def contour(self) -> FloatArray:
        """The whole silhouette's outer contour (x, y) in the frame; empty, of shape (0, 2),
        for a sliver too thin to have one."""
        c = contour_from_mask(self.mask)
        return np.empty((0, 2)) if c is None else c


@dataclass(eq=False)
class Scene:
    """A rendered scene and its truth.

    Attributes
    ----------
    frames : list of ndarray of shape (H, W, 3), uint8
        The BGR frames.
    background : ndarray of shape (H, W, 3), uint8
        The empty scene (poles included).
    truth : list of list of PersonTruth
        Per frame, the people at least partly in the picture.
    poles : list of (int, int, int, int)
        Occluders in front of everybody, (x, y, w, h).
    walkers : list of Walker
    fps : float
    """

    frames: list[NDArray[np.uint8]]
    background: NDArray[np.uint8]
    truth: list[list[PersonTruth]]
    poles: list[tuple[int, int, int, int]]
    walkers: list[Figure] = field(default_factory=list)
    fps: float = 10.0

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of the frames."""
        h, w = self.background.shape[:2]
        return w, h

    def foreground(self, frame: int) -> Mask:
        """The exact foreground mask of a frame (every visible person)."""
        out = np.zeros(self.background.shape[:2], bool)
        for p in self.truth[frame]:
            out |= p.visible
        return out

    def instances(self, frame: int) -> NDArray[np.uint16]:
        """The exact instance masks of a frame: each person's visible pixels labelled with
        their id plus 1 (0: the background), as an instance-segmenting tracker would give
        them (``recontour track --instances``)."""
        out = np.zeros(self.background.shape[:2], np.uint16)
        for p in self.truth[frame]:
            out[p.visible] = p.id + 1
        return out

    def pole_mask(self) -> Mask:
        """Where the poles are."""
        out = np.zeros(self.background.shape[:2], bool)
        for x, y, w, h in self.poles:
            out[y : y + h, x : x + w] = True
        return out

    def write_video(self, path: str | Path) -> Path:
        """Write the frames as an mp4 (``mp4v``) video; returns its path."""
        path = Path(path)
        w, h = self.size
        writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"mp4v"), self.fps, (w, h))
        if not writer.isOpened():
            raise OSError(f"cannot write a video to {path}")
        for f in self.frames:
            writer.write(f)
        writer.release()
        return path

    def write_masks(self, folder: str | Path) -> Path:
        """Write the exact foreground masks as ``frame_00000.png``, ...; returns the folder."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for i in range(len(self.frames)):
            cv2.imwrite(
                str(folder / f"frame_{i:05d}.png"), self.foreground(i).astype(np.uint8) * 255
            )
        return folder

    def write_instances(self, folder: str | Path) -> Path:
        """Write the exact instance masks (:meth:`instances`) as 16-bit ``frame_00000.png``,
        ...; returns the folder."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for i in range(len(self.frames)):
            cv2.imwrite(str(folder / f"frame_{i:05d}.png"), self.instances(i))
        return folder

    def write_truth(self, path: str | Path) -> Path:
        """Write the truth as JSON lines, one per frame: for each person its id, view, bbox,
        hidden fraction, occluders and whole contour ``[[x, y], ...]``."""
        path = Path(path)
        with path.open("w", encoding="utf-8") as out:
            for i, people in enumerate(self.truth):
                row = {
                    "frame": i,
                    "people": [
                        {
                            "id": p.id,
                            "view": p.view,
                            "bbox": list(p.bbox),
                            "hidden": round(p.hidden_fraction, 4),
                            "occluders": list(p.occluders),
                            "contour": p.contour().astype(int).tolist(),
                        }
                        for p in people
                    ],
                }
                out.write(json.dumps(row, separators=(",", ":")) + "\n")
        return path


def _draw(
    canvas: NDArray[np.uint8],
    parts: dict[str, list[_Segment]],
    origin: tuple[float, float],
    colours: dict[str, tuple[int, int, int]],
) -> None:
    ox, oy = origin
    shift = 4  # sub-pixel drawing
    scale = 1 << shift
    for key in ("trousers", "shirt", "skin"):
        colour = colours[key]
        for (x0, y0), (x1, y1), thick in parts[key]:
            p0 = (round((ox + x0) * scale), round((oy + y0) * scale))
            p1 = (round((ox + x1) * scale), round((oy + y1) * scale))
            if p0 == p1:
                cv2.circle(canvas, p0, round(thick / 2 * scale), colour, -1, cv2.LINE_8, shift)
            else:
                # a thick line with round caps: cv2.line's thickness is integral, so draw a
                # filled polygon (the capsule) instead
                _capsule(canvas, p0, p1, thick / 2 * scale, colour, shift)


def _capsule(
    canvas: NDArray[np.uint8],
    p0: tuple[int, int],
    p1: tuple[int, int],
    r: float,
    colour: tuple[int, int, int],
    shift: int,
) -> None:
    dx, dy = p1[0] - p0[0], p1[1] - p0[1]
    length = math.hypot(dx, dy)
    nx, ny = -dy / length * r, dx / length * r
    quad = (
        np.array(
            [
                [p0[0] + nx, p0[1] + ny],
                [p1[0] + nx, p1[1] + ny],
                [p1[0] - nx, p1[1] - ny],
                [p0[0] - nx, p0[1] - ny],
            ]
        )
        .round()
        .astype(np.int32)
    )
    cv2.fillConvexPoly(canvas, quad, colour, cv2.LINE_8, shift)
    cv2.circle(canvas, p0, round(r), colour, -1, cv2.LINE_8, shift)
    cv2.circle(canvas, p1, round(r), colour, -1, cv2.LINE_8, shift)


def _background(width: int, height: int, rng: np.random.Generator) -> NDArray[np.uint8]:
    ys = np.linspace(0.0, 1.0, height)[:, None]
    base = np.zeros((height, width, 3), np.float64)
    horizon = int(0.45 * height)
    # a wall above, a paved path below
    base[:horizon] = np.array([150.0, 160.0, 170.0])
    base[horizon:] = np.array([120.0, 125.0, 125.0])
    base += 25.0 * ys[..., None]
    texture = cv2.GaussianBlur(rng.normal(0.0, 12.0, (height, width)), (0, 0), 2.0)
    base += texture[..., None]
    for x in range(0, width, 40):  # paving joints
        cv2.line(base, (x, horizon), (x - 30, height), (105.0, 110.0, 110.0), 1)
    return np.clip(base, 0, 255).astype(np.uint8)


def default_walkers() -> list[Walker]:
    """The demo's three people: two side views crossing each other and passing behind the pole,
    one front view walking towards the camera."""
    return [
        Walker(
            "right",
            (-22.0, 206.0),
            112.0,
            3.0,
            period=14.0,
            shirt=(40, 40, 190),
            trousers=(80, 40, 20),
        ),
        Walker(
            "left",
            (345.0, 184.0),
            98.0,
            3.2,
            period=14.0,
            phase=0.3,
            shirt=(30, 150, 40),
            trousers=(120, 50, 40),
        ),
        Walker(
            "front",
            (262.0, 138.0),
            78.0,
            0.9,
            period=16.0,
            phase=0.5,
            shirt=(160, 60, 150),
            trousers=(30, 30, 110),
            growth=0.45,
        ),
    ]


def make_scene(
    *,
    frames: int = 96,
    size: tuple[int, int] = (320, 240),
    walkers: Sequence[Figure] | None = None,
    poles: Sequence[tuple[int, int, int, int]] = ((104, 0, 14, 240),),
    noise: float = 2.0,
    warmup: int = 6,
    fps: float = 10.0,
    seed: int = 0,
) -> Scene:
    """Render a scene of walking people.

    Parameters
    ----------
    frames : int, optional
        Number of frames.
    size : (int, int), optional
        (width, height) in pixels.
    walkers : sequence of Walker, optional
        The people (default :func:`default_walkers`, made for the default size: two people
        crossing near frame 60, each passing behind the pole, one walking towards the camera).
    poles : sequence of (x, y, w, h), optional
        Static occluders in front of everyone (part of the background).
    noise : float, optional
        Standard deviation of the per-frame pixel noise (grey levels).
    warmup : int, optional
        Frames of the empty scene first (a background subtractor learns from them); the walkers
        start at the frame after (their positions count from there).
    fps : float, optional
        Frame rate written into videos.
    seed : int, optional
        Seeds the background texture and the noise.

    Returns
    -------
    Scene
    """
    if frames < 1:
        raise ValueError("frames must be at least 1")
    width, height = size
    rng = np.random.default_rng(seed)
    people = list(default_walkers() if walkers is None else walkers)
    background = _background(width, height, rng)
    pole_mask = np.zeros((height, width), bool)
    for px, py, pw, ph in poles:
        cv2.rectangle(background, (px, py), (px + pw - 1, py + ph - 1), (60, 65, 75), -1)
        cv2.line(background, (px + 3, py), (px + 3, py + ph - 1), (85, 90, 100), 2)
        pole_mask[py : py + ph, px : px + pw] = True
    rendered: list[NDArray[np.uint8]] = []
    truth: list[list[PersonTruth]] = []
    for i in range(frames):
        canvas = background.copy()
        states: list[tuple[int, Figure, tuple[float, float, float, float]]] = (
            [(k, w, w.at(i - warmup)) for k, w in enumerate(people)] if i >= warmup else []
        )
        # far (small ground y) first
        states.sort(key=lambda s: s[2][1])
        masks: list[tuple[int, Figure, Mask, float]] = []
        for k, w, (_, _, h, _) in states:
            # drawn on a padded layer, to know how much the frame's border cuts off
            pad = int(h)
            layer = np.zeros((height + 2 * pad, width + 2 * pad), np.uint8)
            w.paint(layer, i - warmup, offset=(pad, pad), mono=255)
            whole = int(np.count_nonzero(layer))
            mask = layer[pad : pad + height, pad : pad + width] > 0
            if not mask.any():
                continue
            w.paint(canvas, i - warmup)
            masks.append((k, w, mask, 1.0 - float(mask.sum()) / max(whole, 1)))
        canvas[pole_mask] = background[pole_mask]
        frame = canvas.astype(np.int16) + rng.normal(0.0, noise, canvas.shape).round().astype(
            np.int16
        )
        rendered.append(np.clip(frame, 0, 255).astype(np.uint8))
        people_truth: list[PersonTruth] = []
        for j, (k, w, mask, off_frame) in enumerate(masks):
            visible = mask & ~pole_mask
            occluders: list[str] = []
            if off_frame > 0.0:
                occluders.append("border")
            if (mask & pole_mask).any():
                occluders.append("pole")
            for k2, _, nearer, _ in masks[j + 1 :]:
                if (visible & nearer).any():
                    occluders.append(f"person:{k2}")
                visible = visible & ~nearer
            if not visible.any():
                continue
            pole_hidden = float((mask & pole_mask).sum()) / float(mask.sum())
            people_truth.append(
                PersonTruth(k, w.view, mask, visible, tuple(occluders), pole_hidden, off_frame)
            )
        people_truth.sort(key=lambda t: t.id)
        truth.append(people_truth)
    return Scene(rendered, background, truth, list(poles), people, fps)


# --------------------------------------------------------------------------------------------
# Scoring the pipeline against the truth


@dataclass
class SceneScore:
    """How well the pipeline's results agree with a scene's truth (see :func:`score`).

    Attributes
    ----------
    people : int
        People in the scene (seen in at least one frame).
    people_found : int
        People covered by a person detection in at least half the frames they are in.
    id_switches : int
        Times the track of a person's detection changed from one frame to the next. A region
        of several people is reported once, under one track, with the others in its
        ``merged_ids``: a person whose track is among the region's keeps it (no switch).
    fragments : int
        Detections beyond the first of one person in one frame (a person split into pieces,
        by a pole say, that were not joined); a person is scored on their largest one.
    pole_frames : int
        Person-frames in which a pole hides at least ``min_hidden`` of the person, nothing else
        hides any of it, and the person is detected.
    pole_found : int
        Of those, the ones detected as occluded.
    pole_located : float
        Of the occluded points found in those, the share within ``tolerance`` px of the pole.
    crossing_frames : int
        Person-frames in which other people hide at least ``min_hidden`` of the person, nothing
        else hides any of it, and one detection's region holds most of what is visible of it.
    crossing_found : int
        Of those, the ones whose region is detected as occluded.
    clear_frames : int
        Detected person-frames with nothing hidden at all, not cut by the frame's border, and no
        other person in the region.
    false_alarms : int
        Of those, the ones detected as occluded.
    recovery_error : float
        Over the pole frames found, the mean distance (px) from the hidden part of the true
        contour to the recovered contour.
    visible_error : float
        The same distance to the observed contour (what recovery should beat).
    crossing_recovered : int
        Crossing frames found whose region holds that person alone (as instance masks give
        them; a merged region holds the others too, and its contour is not the person's).
    crossing_recovery_error, crossing_visible_error : float
        Over those, the mean distance (px) from the part of the true contour that people hide
        to the recovered contour, and to the observed one.
    """

    people: int = 0
    people_found: int = 0
    id_switches: int = 0
    fragments: int = 0
    pole_frames: int = 0
    pole_found: int = 0
    pole_located: float = 0.0
    crossing_frames: int = 0
    crossing_found: int = 0
    clear_frames: int = 0
    false_alarms: int = 0
    recovery_error: float = 0.0
    visible_error: float = 0.0
    crossing_recovered: int = 0
    crossing_recovery_error: float = 0.0
    crossing_visible_error: float = 0.0

    def as_json(self) -> dict[str, Any]:
        """The score as a JSON-serialisable dict."""
        return {k: (round(v, 3) if isinstance(v, float) else v) for k, v in vars(self).items()}


def _hidden_errors(truth: FloatArray, hidden: Mask, target: Any) -> tuple[float, float] | None:
    """The mean distances (px) from the points of a person's true contour that lie where
    ``hidden`` (a mask of the frame) holds to a detection's recovered contour and to its
    observed one; None when no point does."""
    h, w = hidden.shape
    at = np.clip(truth.astype(int), 0, [w - 1, h - 1])
    part = truth[hidden[at[:, 1], at[:, 0]]]
    if not len(part):
        return None
    return (
        float(distances_to_polygon(part, target.recovered).mean()),
        float(distances_to_polygon(part, target.contour).mean()),
    )


def score(
    scene: Scene,
    results: Iterable[Any],
    *,
    min_hidden: float = 0.1,
    tolerance: float = 3.0,
) -> SceneScore:
    """Score pipeline results (:class:`recontour.pipeline.FrameResult`) against the truth.

    Each detection is given to the person whose visible pixels fill most of its contour; of a
    person's several detections in one frame the largest is scored, the rest count as fragments.

    Parameters
    ----------
    scene : Scene
    results : iterable of FrameResult
        In frame order, one per frame of the scene.
    min_hidden : float, optional
        Least hidden share of a person for a frame to count as occluded by the pole.
    tolerance : float, optional
        Pixels from the pole within which an occluded point counts as at the pole.

    Returns
    -------
    SceneScore
    """
    out = SceneScore()
    h, w = scene.background.shape[:2]
    pole = scene.pole_mask()
    pole_dist = cv2.distanceTransform((~pole).astype(np.uint8), cv2.DIST_L2, 3)
    present: dict[int, int] = {}
    covered: dict[int, int] = {}
    last_id: dict[int, int] = {}
    located: list[float] = []
    rec_err: list[float] = []
    vis_err: list[float] = []
    cross_rec: list[float] = []
    cross_vis: list[float] = []
    for result in results:
        people = scene.truth[result.frame]
        for p in people:
            present[p.id] = present.get(p.id, 0) + 1
        # each detection goes to the person most of whose visible pixels it holds; a person
        # with several (split into pieces that were not joined) is scored on the largest
        mine: dict[int, list[tuple[int, Any, list[tuple[int, PersonTruth]]]]] = {}
        for target in result.targets:
            region = np.zeros((h, w), np.uint8)
            cv2.fillPoly(region, [np.round(target.contour).astype(np.int32)], 1)
            inside = region.astype(bool)
            overlaps = [(int((p.visible & inside).sum()), p) for p in people]
            overlaps = [o for o in overlaps if o[0] > 0]
            if overlaps:
                overlaps.sort(key=lambda o: -o[0])
                mine.setdefault(overlaps[0][1].id, []).append((overlaps[0][0], target, overlaps))
        crossing: dict[int, bool] = {}
        for pieces in mine.values():
            pieces.sort(key=lambda piece: -piece[0])
            out.fragments += len(pieces) - 1
            _, target, overlaps = pieces[0]
            person = overlaps[0][1]
            covered[person.id] = covered.get(person.id, 0) + 1
            # a merged region is reported under one track, the others in its merged_ids: a
            # person whose track is among the region's keeps it
            kept = last_id.get(person.id)
            if kept not in (target.id, *target.merged_ids):
                out.id_switches += int(kept is not None)
                last_id[person.id] = target.id
            alone = len([o for o in overlaps if o[0] > 0.05 * person.visible.sum()]) == 1
            for n, p in overlaps:
                hidden_by_people = all(o.startswith("person:") for o in p.occluders)
                if (
                    p.occluders
                    and hidden_by_people
                    and p.hidden_fraction >= min_hidden
                    and n > 0.5 * p.visible.sum()
                ):
                    crossing[p.id] = bool(target.occluded)
                    if target.occluded and alone and p is person:
                        errors = _hidden_errors(p.contour(), ~p.visible, target)
                        if errors is not None:
                            out.crossing_recovered += 1
                            cross_rec.append(errors[0])
                            cross_vis.append(errors[1])
            if not person.occluders and alone:
                out.clear_frames += 1
                out.false_alarms += int(target.occluded)
            only_pole = person.occluders == ("pole",)
            if only_pole and person.pole_hidden >= min_hidden and alone:
                out.pole_frames += 1
                if target.occluded:
                    out.pole_found += 1
                    pts = np.asarray(target.contour)[np.asarray(target.occluded_points)]
                    xy = np.clip(np.round(pts).astype(int), 0, [w - 1, h - 1])
                    near = pole_dist[xy[:, 1], xy[:, 0]] <= tolerance
                    located.append(float(near.mean()) if len(near) else 0.0)
                    errors = _hidden_errors(person.contour(), pole, target)
                    if errors is not None:
                        rec_err.append(errors[0])
                        vis_err.append(errors[1])
        out.crossing_frames += len(crossing)
        out.crossing_found += sum(crossing.values())
    out.people = len(present)
    out.people_found = sum(1 for k, n in present.items() if covered.get(k, 0) >= 0.5 * n)
    out.pole_located = float(np.mean(located)) if located else 0.0
    out.recovery_error = float(np.mean(rec_err)) if rec_err else 0.0
    out.visible_error = float(np.mean(vis_err)) if vis_err else 0.0
    out.crossing_recovery_error = float(np.mean(cross_rec)) if cross_rec else 0.0
    out.crossing_visible_error = float(np.mean(cross_vis)) if cross_vis else 0.0
    return out
