"""One shape's occlusion found and its contour recovered: :func:`recover_shape` and the
``recontour recover`` command.

This is the library's detector applied to a single binary image, the way a user checks one
silhouette: the outline of the image's largest foreground component
(:func:`recontour.io.read_shape`) is compared with

- one template: :func:`recontour.detect` against it;
- several templates (e.g. other members of the shape's class): :func:`recontour.detect_best`
  over the :data:`SHORTLIST` least dissimilar of them, with the settings of the occluded MPEG-7
  benchmark's ``ours-13`` (``cut_edges`` on, the target resampled to 150 points);
- no template: the shipped pose models (:func:`recontour.models.pose_models`, the average
  outlines of the training people's pose clusters) as several templates; on the real people
  held out of them (``recontour evaluate people``: ``poses-13`` against ``models-default``,
  which is what this did before) it finds more of the added and the cut occlusions at every
  level and judges more unoccluded people so (README, *Held-out pedestrians*);
- given pedestrian models (``models=``, ``--models FILE``): the one of them ``recontour track``
  would choose for the blob (:func:`recontour.models.select_model`).

The occluded points are decided on the traced contour's own points
(:func:`recontour.occluded_points`) and the recovered contour keeps every visible point as
traced (:func:`recontour.recovered_contour`). For each image ``NAME.png`` the command writes
``NAME.json`` (the traced contour, its occluded runs, the recovered contour, the chosen model),
``NAME.overlay.png`` (the image with the occluded part in red and the recovered contour in blue)
and ``NAME.detection.png`` (model, target and evidence, like the paper's Figure 7); a template
that is the image itself is left out for it, so a class's members can be checked against each
other with one command.

With ``--instances`` (:func:`recover_people`) the images are label images of instance masks,
an id per person, and every person of each is reported: where the ground puts another person
in front (:func:`recontour.pipeline.instance_people`), the part they touch is known to be
occluded and recovered by :func:`recontour.with_hidden`; ``NAME.json`` lists the people,
``NAME.overlay.png`` draws them.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from recontour._api import (
    END_TOLERANCE,
    SIZE_TOLERANCE,
    ContourError,
    Detection,
    _is_single_contour,
    as_contour,
    detect,
    detect_best,
    occluded_points,
    recovered_contour,
    resample,
    size_range,
)
from recontour._geometry import arc_weights, cyclic_runs
from recontour.cli import UserError, models_option

__all__ = [
    "MULTI_TEMPLATE",
    "PEOPLE_RANKING",
    "SHORTLIST",
    "PersonRecovery",
    "Recovery",
    "recover_people",
    "recover_shape",
    "register",
]

FloatArray = NDArray[np.float64]

#: With more templates than this, :func:`recover_shape` keeps this many, the least dissimilar
#: to the target by LAII (:func:`recontour.shortlist`): the benchmark's ``ours-13`` takes
#: thirteen.
SHORTLIST = 13

#: The detector options :func:`recover_shape` uses with several templates (the benchmark's
#: ``ours-13``; also for the pose models. One template, or a pedestrian model, takes the
#: defaults).
MULTI_TEMPLATE: dict[str, Any] = {"cut_edges": True, "target_n": 150}

#: :func:`recontour.detect_best`'s ranking options with templates of people: the pose models
#: (:func:`recover_shape` without templates; other templates take the defaults). The pose models
#: are averages of many people, so a real person strays further from the nearest of them than
#: an MPEG-7 member from its class's templates: a target point counts as explained within 0.08
#: of sqrt(area) (``tolerance``, default 0.05), the recovered contour's likeness to the other
#: templates weighs half as much (``recovery_weight`` 4, default 8), and of the three best so
#: ranked the one closest to the templates' weighted consensus wins (``consensus`` 3, default
#: off). Chosen offline from every pose template's detection of every case, on half the
#: held-out groups (pennfudan, probe3-001, probe3-003) and checked on the other half. Measured
#: on the held-out people (``recontour evaluate people``, 4721 occluded cases, 88 unoccluded)
#: against the defaults, ``poses-13``: unoccluded people judged so 0.80 -> 0.91; add .17 .20
#: .24 .26 .21 -> .22 .23 .28 .27 .19 (20-60 %: 60 % worse), cut .08 .14 .11 .13 .15 -> .10
#: .17 .14 .15 .17; a person walking past .13 -> .11 (worse); recovered over occluded error
#: add 0.92 -> 0.78, cut 0.98 -> 0.89. With the training silhouettes as templates
#: (``exemplars-13``, not used to choose it): unoccluded 0.80 -> 0.91, add .18 .22 .23 .23 .18
#: -> .20 .24 .24 .24 .16, cut .14 .15 .15 .15 .17 -> .17 .18 .17 .16 .14.
PEOPLE_RANKING: dict[str, Any] = {"tolerance": 0.08, "recovery_weight": 4.0, "consensus": 3}

Method = Literal["ours", "paper", "crude"]
_METHODS = ("ours", "paper", "crude")


@dataclass(frozen=True, slots=True)
class Recovery:
    """What :func:`recover_shape` finds.

    Attributes
    ----------
    contour : ndarray of shape (N, 2)
        The target's contour as traced (x, y), the points ``occluded`` refers to.
    occluded : ndarray of shape (N,), bool
        The contour points on the occluded part (an occluder's outline, or the edge a cut
        leaves).
    recovered : ndarray of shape (K, 2)
        The recovered closed contour: the visible points as traced, the model spliced in for
        each occluded run.
    model : str
        The chosen template (its file name, or ``"template i"`` for an array) or pedestrian
        model (its name).
    dissimilarity : float
        LAII dissimilarity of the chosen model and the target, in [0, 1].
    detection : Detection
        The detection against the chosen model.
    """

    contour: FloatArray
    occluded: NDArray[np.bool_]
    recovered: FloatArray
    model: str
    dissimilarity: float
    detection: Detection

    @property
    def is_occluded(self) -> bool:
        """Whether any part of the contour was found occluded."""
        return bool(self.occluded.any())

    @property
    def share(self) -> float:
        """The occluded part's share of the contour's length, in [0, 1]."""
        w = arc_weights(self.contour)
        total = float(w.sum())
        return float(w[self.occluded].sum() / total) if total > 0 else 0.0

    @property
    def runs(self) -> list[tuple[int, int]]:
        """The occluded runs on ``contour``, half-open and cyclic: ``(95, 5)`` wraps past the
        end, ``(0, N)`` is the whole contour."""
        return [(int(a), int(b)) for a, b in cyclic_runs(self.occluded)]

    def to_json(self) -> dict[str, Any]:
        """The result as plain JSON types (what ``recontour recover`` writes)."""
        return {
            "model": self.model,
            "dissimilarity": self.dissimilarity,
            "occluded": self.is_occluded,
            "occluded_share": self.share,
            "runs": [list(r) for r in self.runs],
            "contour": self.contour.tolist(),
            "occluded_points": np.flatnonzero(self.occluded).tolist(),
            "recovered": self.recovered.tolist(),
        }


def _shape(source: str | Path | ArrayLike, name: str) -> tuple[FloatArray, str]:
    """A contour and its label from an image path (its largest shape) or an array-like,
    validated here so that a shape no detector can take (a one-pixel line, a contour out of
    floating point's range) is a :class:`recontour.ContourError` naming the image or role."""
    if isinstance(source, str | Path):
        from recontour.io import read_shape

        contour, label = read_shape(source), Path(source).name
    else:
        contour, label = as_contour(source, name=name), name
    try:
        resample(contour, 8)
    except ContourError as exc:
        raise ContourError(f"{label}: {exc}") from None
    return contour, label


def _check_options(method: str, templates: Sequence[Any], models: Sequence[Any] | None) -> None:
    """:func:`recover_shape`'s and :func:`recover_people`'s checks of their options."""
    if method not in _METHODS:
        raise ContourError(f"method must be one of {', '.join(_METHODS)}; got {method!r}")
    if isinstance(templates, str | Path) or _is_single_contour(templates):
        raise ContourError(
            "templates must be a sequence of images or contours; for one, [template]"
        )
    if models is not None and len(templates):
        raise ContourError("give templates or models, not both (models are used without templates)")


def recover_shape(
    target: str | Path | ArrayLike,
    *,
    templates: Sequence[str | Path | ArrayLike] = (),
    models: Sequence[Any] | None = None,
    method: Method = "ours",
    size: float | None = None,
) -> Recovery:
    """Find where a shape is occluded and recover its contour.

    Parameters
    ----------
    target : str, Path or array-like of shape (N, 2)
        An image file (the outline of its largest foreground component is used) or a closed
        contour (x, y).
    templates : sequence of str, Path or array-like, keyword-only
        Unoccluded shapes to compare with, as images or contours. One: :func:`recontour.detect`
        against it; several: :func:`recontour.detect_best` over the :data:`SHORTLIST` least
        dissimilar, with :data:`MULTI_TEMPLATE`. None: the shipped pose models
        (:func:`recontour.models.pose_models`) as several templates, ranked with
        :data:`PEOPLE_RANKING`, unless ``models`` is given.
    models : sequence of recontour.models.PedestrianModel, keyword-only
        Pedestrian models: detect against the one :func:`recontour.models.select_model` picks
        (as the tracker does; ``recontour.pedestrian_models()`` for the six shipped ones).
    method : {"ours", "paper", "crude"}, keyword-only
        The detector (see :class:`recontour.Params`); the paper's and the crude method's flags
        are carried over to the traced contour as they are.
    size : float, keyword-only
        The object's unoccluded size, if known from elsewhere (another view of it, a track of
        it): the square root of its area, in the target's pixels. The aligned template is held
        within :func:`recontour.size_range` of it, so that the visible part of an object is not
        read as a smaller whole (a cut) nor the object and its occluder as a larger one. On the
        real people held out of the pose models it finds more of the added parts (``recontour
        evaluate people``: ``poses-13-sized`` against ``poses-13``).

    Returns
    -------
    Recovery

    Raises
    ------
    FileNotFoundError
        If an image cannot be read.
    ValueError
        If an image holds no shape, a contour is malformed, ``method`` is unknown, ``size`` is
        not a positive number, or both ``templates`` and ``models`` are given
        (:class:`recontour.ContourError`).

    Examples
    --------
    >>> import numpy as np
    >>> from recontour.recover import recover_shape
    >>> square = np.array([[0, 0], [100, 0], [100, 100], [0, 100]], float)
    >>> t = np.linspace(0, 1, 50, endpoint=False)
    >>> outline = np.concatenate([square[i] + (square[(i + 1) % 4] - square[i]) * t[:, None]
    ...                           for i in range(4)])
    >>> recover_shape(outline, templates=[square]).is_occluded
    False
    """
    _check_options(method, templates, models)
    bounds = None if size is None else size_range(size)
    contour, _ = _shape(target, "target")
    shapes = [_shape(t, f"template {i}") for i, t in enumerate(templates)]
    return _recover(contour, shapes, models, method, bounds=bounds)


def _recover(
    contour: FloatArray,
    shapes: Sequence[tuple[FloatArray, str]],
    models: Sequence[Any] | None,
    method: Method,
    ranking: Mapping[str, Any] | None = None,
    *,
    bounds: tuple[float, float] | None = None,
) -> Recovery:
    """:func:`recover_shape` on a traced contour and its templates as (contour, label) pairs;
    ``ranking``: :func:`recontour.detect_best`'s ranking options for several templates;
    ``bounds``: the aligned model's size bounds, :attr:`recontour.Params.size_range`."""
    options: dict[str, Any] = {"method": method, "size_range": bounds}
    if len(shapes) > 1:
        best = detect_best(
            [s for s, _ in shapes],
            contour,
            shortlist=min(SHORTLIST, len(shapes)),
            **options,
            **MULTI_TEMPLATE,
            **(ranking or {}),
        )
        det, label = best.detection, shapes[best.index][1]
    elif shapes:
        det, label = detect(shapes[0][0], contour, **options), shapes[0][1]
    elif models is None:
        from recontour.models import pose_models

        poses = [(m.points, m.name) for m in pose_models()]
        return _recover(contour, poses, None, method, PEOPLE_RANKING, bounds=bounds)
    else:
        from recontour.models import select_model

        chosen, _ = select_model(contour, models)
        det, label = detect(chosen.points, contour, **options), chosen.name
    tolerance = END_TOLERANCE if method == "ours" else None
    flags = occluded_points(det, contour, end_tolerance=tolerance)
    recovered = recovered_contour(det, contour, end_tolerance=tolerance)
    return Recovery(contour, flags, recovered, label, float(det.dissimilarity), det)


@dataclass(frozen=True, slots=True)
class PersonRecovery:
    """What :func:`recover_people` finds for one person of an image of instance masks.

    Attributes
    ----------
    id : int
        The person's id in the label image.
    in_front : tuple of int
        The ids of the people the ground puts in front of this one
        (:func:`recontour.pipeline.ground_order`).
    known : bool
        Whether the occluded part is known from the masks (a person in front touches this one
        along at least :data:`recontour.pipeline.CONTACT_SHARE` of the outline) rather than
        found by the detector.
    recovery : Recovery
        The outline, its occluded points and the recovered contour.
    """

    id: int
    in_front: tuple[int, ...]
    known: bool
    recovery: Recovery

    def to_json(self) -> dict[str, Any]:
        """The result as plain JSON types (one person of what ``recontour recover --instances``
        writes)."""
        return {
            "id": self.id,
            "in_front": list(self.in_front),
            "known": self.known,
            **self.recovery.to_json(),
        }


def recover_people(
    labels: str | Path | ArrayLike,
    *,
    templates: Sequence[str | Path | ArrayLike] = (),
    models: Sequence[Any] | None = None,
    method: Method = "ours",
    ground_order: bool = True,
) -> list[PersonRecovery]:
    """Every person of one image of instance masks: where each is occluded, and the recovered
    contour.

    The people are read as the tracker reads instance masks
    (:func:`recontour.pipeline.instance_people`): each id's region, and where two touch, the
    one whose lowest row is lower in the picture in front. A person whom one in front touches
    along at least :data:`recontour.pipeline.CONTACT_SHARE` of the outline is known to be
    occluded there: that part is reported, and the detection's model (aligned as
    :func:`recover_shape` aligns it) is registered onto the rest of the outline and spliced in
    over it (:func:`recontour.with_hidden`). Anyone else is detected as :func:`recover_shape`
    detects a single shape, but for the part of the outline where they stand in front of
    somebody, which is theirs. From the outline alone one photo seldom tells a person hidden by
    another (``recontour evaluate real``); the masks do.

    Parameters
    ----------
    labels : str, Path or array-like
        A label image (file or array; :func:`recontour.pipeline.instance_labels`): 0 the
        background, each other id (or colour) one person.
    templates, models, method
        As for :func:`recover_shape` (default: the shipped pose models).
    ground_order : bool, keyword-only
        Order the people in contact by the ground (default); False: nothing is known, every
        person is detected from the outline alone.

    Returns
    -------
    list of PersonRecovery
        By id; people smaller than the tracker's ``min_area`` are left out.

    Raises
    ------
    FileNotFoundError
        If the image cannot be read.
    TypeError, ValueError
        For a label image that is not ids (:func:`recontour.pipeline.instance_labels`), a bad
        template, or the options of :func:`recover_shape`.
    """
    from recontour._api import with_hidden
    from recontour.pipeline import instance_people, read_labels

    _check_options(method, templates, models)
    image = read_labels(labels) if isinstance(labels, str | Path) else labels
    shapes = [_shape(t, f"template {i}") for i, t in enumerate(templates)]
    out: list[PersonRecovery] = []
    for person in instance_people(image, ground_order=ground_order):
        contour = person.contour
        found = _recover(contour, shapes, models, method)
        known = bool(person.hidden.any())
        if known:
            det = with_hidden(found.detection, contour, person.hidden)
            flags = person.hidden
            recovered = recovered_contour(det, contour, flags=flags)
            found = Recovery(contour, flags, recovered, found.model, found.dissimilarity, det)
        elif person.covering.any() and found.is_occluded:
            flags = found.occluded & ~person.covering
            recovered = recovered_contour(found.detection, contour, flags=flags)
            found = Recovery(
                contour, flags, recovered, found.model, found.dissimilarity, found.detection
            )
        out.append(PersonRecovery(person.id, person.in_front, known, found))
    return out


def _overlay(image_path: Path, result: Recovery) -> Any:
    """The image in grey with the traced contour (white), its occluded part (red) and the
    recovered contour (blue), BGR, enlarged (:data:`_OVERLAY_SIDE`)."""
    import cv2

    from recontour.io import read_mask

    grey = cv2.cvtColor(read_mask(image_path) // 3, cv2.COLOR_GRAY2BGR)
    return _drawn(grey, [(result, True)], run_width=3)


def _drawn(base: Any, results: Sequence[tuple[Recovery, bool]], *, run_width: int) -> Any:
    """``base`` (BGR) padded (a recovered contour may leave the image) and enlarged by a whole
    factor (:data:`_OVERLAY_SIDE`), with each result's traced contour (white), its occluded
    runs (red, ``run_width`` px) and, where its flag says so, its recovered contour (blue)."""
    import cv2

    pad = 20
    padded = cv2.copyMakeBorder(base, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=0)
    scale: int = max(1, math.ceil(_OVERLAY_SIDE / (max(base.shape[:2]) + 2 * pad)))
    image = cv2.resize(padded, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)

    def poly(points: FloatArray) -> NDArray[np.int32]:
        pixels = np.round((points + pad + 0.5) * scale - 0.5).astype(np.int32)
        return pixels.reshape(-1, 1, 2)

    for result, recovered in results:
        cv2.polylines(image, [poly(result.contour)], True, (255, 255, 255), 1, cv2.LINE_AA)
        n = len(result.contour)
        for a, b in result.runs:
            idx = np.arange(a, b if b > a else b + n) % n
            run = poly(result.contour[idx])
            cv2.polylines(image, [run], False, (0, 0, 255), run_width, cv2.LINE_AA)
        if recovered:
            cv2.polylines(image, [poly(result.recovered)], True, (255, 128, 0), 2, cv2.LINE_AA)
    return image


#: The overlay is enlarged by a whole factor until its longer side has at least this many pixels
#: (MPEG-7 shapes are small).
_OVERLAY_SIDE = 480


def register(subparsers: Any) -> None:
    """Add the ``recover`` subcommand."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "recover",
        help="find where the shape in each of some images is occluded and recover its contour",
        description=(
            "Trace the largest shape in each binary image, detect where it is occluded against "
            "one template, several (the best kept), or by default the shipped pose models, and "
            "write NAME.json, NAME.overlay.png and NAME.detection.png to OUTDIR per image. A "
            "template that is the image itself is left out for that image."
        ),
    )
    p.add_argument(
        "images", type=Path, nargs="+", metavar="IMAGE", help="binary images (white on black)"
    )
    p.add_argument(
        "-t",
        "--template",
        type=Path,
        action="extend",
        nargs="+",
        default=[],
        metavar="IMAGE",
        help="unoccluded shapes to compare with (one or more, after the images; the option may "
        "repeat; default: the shipped pose models)",
    )
    p.add_argument(
        "--models",
        metavar="SET_OR_FILE",
        help="pedestrian models ('pedestrian', 'poses' or a models file): detect against the "
        "one of them the tracker would choose (default: the shipped pose models, as templates)",
    )
    p.add_argument(
        "--method", choices=_METHODS, default="ours", help="the detector (default: ours)"
    )
    p.add_argument(
        "-o",
        "--out",
        type=Path,
        required=True,
        metavar="OUTDIR",
        help="output folder (created if needed)",
    )
    p.add_argument(
        "--size",
        type=float,
        metavar="PX",
        help="the object's unoccluded size, if known: the square root of its area in pixels "
        f"(the aligned template is held within 1/{SIZE_TOLERANCE:g} to {SIZE_TOLERANCE:g} "
        "times it)",
    )
    p.add_argument(
        "--instances",
        action="store_true",
        help="the images are instance masks (label images, an id per person, as an instance "
        "segmenter writes them): every person of each, the one behind another known to be "
        "occluded where the one in front touches it (the lower lowest row is in front)",
    )
    p.add_argument(
        "--no-ground-order",
        action="store_true",
        help="with --instances: do not take the person whose lowest row is lower in the picture "
        "as the one in front where two touch (every person detected from the outline alone)",
    )
    p.add_argument("--no-plots", action="store_true", help="write NAME.json only")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    if args.models is not None and args.template:
        raise UserError("give --template or --models, not both")
    if args.instances and args.size is not None:
        raise UserError("--size is one shape's; with --instances each person has their own")
    if args.no_ground_order and not args.instances:
        raise UserError("--no-ground-order is for --instances (who stands in front of whom)")
    models = models_option(args.models)
    try:
        bounds = None if args.size is None else size_range(args.size)
    except ContourError as exc:
        raise UserError(f"--size: {exc}") from None
    for path in (*args.images, *args.template):
        if not path.is_file():
            raise UserError(f"no such file: {path}")
    stems = [p.stem for p in args.images]
    if len(set(stems)) < len(stems):
        raise UserError("two images share a name; their outputs would overwrite each other")
    if args.instances:
        return _run_people(args, models)
    read: dict[Path, tuple[FloatArray, str]] = {}  # each template read once, for every image
    shapes: list[tuple[Path, tuple[FloatArray, str]]] = []
    for path in args.template:
        at = path.resolve()
        if at not in read:
            try:
                read[at] = _shape(path, path.name)
            except (FileNotFoundError, ValueError) as exc:  # unreadable, or no shape in it
                raise UserError(str(exc)) from None
        shapes.append((at, read[at]))
    results = []
    for image in args.images:  # every image read and detected before anything is written
        own = image.resolve()
        templates = [shape for at, shape in shapes if at != own]
        if shapes and not templates:
            raise UserError(f"{image}: its only template is itself")
        try:
            contour = read[own][0] if own in read else _shape(image, image.name)[0]
            results.append(_recover(contour, templates, models, args.method, bounds=bounds))
        except (FileNotFoundError, ValueError) as exc:  # unreadable image, no shape in it
            raise UserError(f"{image}: {exc}") from None
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    for image, result in zip(args.images, results, strict=True):
        _write(image, result, out, args.method, plots=not args.no_plots)
    return 0


def _write(image: Path, result: Recovery, out: Path, method: str, *, plots: bool) -> None:
    """One image's outputs, and its lines on stdout."""
    record = {"image": str(image), "method": method, **result.to_json()}
    written = [out / f"{image.stem}.json"]
    written[0].write_text(json.dumps(record) + "\n", encoding="utf-8")
    if plots:
        import cv2

        from recontour.plotting import save_detection

        overlay = out / f"{image.stem}.overlay.png"
        cv2.imwrite(str(overlay), _overlay(image, result))
        title = f"{image.name} against {result.model}"
        detection = out / f"{image.stem}.detection.png"
        written += [overlay, save_detection(result.detection, detection, title=title)]
    if result.is_occluded:
        runs = len(result.runs)
        what = f"occluded: {100 * result.share:.0f} % of the contour in {runs} run"
        what += "s" if runs != 1 else ""
    else:
        what = "not occluded"
    print(f"{image.name}: {what} (model {result.model}, dissimilarity {result.dissimilarity:.3f})")
    for path in written:
        print(f"  {path}")


def _run_people(args: argparse.Namespace, models: Sequence[Any] | None) -> int:
    """``recontour recover --instances``: every person of each label image."""
    from recontour.pipeline import read_labels

    found = []
    for image in args.images:  # every image read and detected before anything is written
        try:
            labels = read_labels(image)
            templates = [t for t in args.template if t.resolve() != image.resolve()]
            people = recover_people(
                labels,
                templates=templates,
                models=models,
                method=args.method,
                ground_order=not args.no_ground_order,
            )
        except (FileNotFoundError, TypeError, ValueError) as exc:
            raise UserError(f"{image}: {exc}") from None
        found.append((labels, people))
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    for image, (labels, people) in zip(args.images, found, strict=True):
        record = {
            "image": str(image),
            "method": args.method,
            "people": [person.to_json() for person in people],
        }
        written = [out / f"{image.stem}.json"]
        written[0].write_text(json.dumps(record) + "\n", encoding="utf-8")
        if not args.no_plots:
            import cv2

            overlay = out / f"{image.stem}.overlay.png"
            cv2.imwrite(str(overlay), _people_overlay(labels, people))
            written.append(overlay)
        occluded = [p for p in people if p.recovery.is_occluded]
        what = ", ".join(
            f"{p.id} ({100 * p.recovery.share:.0f} %"
            + (f", behind {' and '.join(map(str, p.in_front))})" if p.known else ", found)")
            for p in occluded
        )
        print(
            f"{image.name}: {len(people)} people, {len(occluded)} occluded"
            + (f": {what}" if what else "")
        )
        for path in written:
            print(f"  {path}")
    return 0


def _people_overlay(labels: Any, people: Sequence[PersonRecovery]) -> Any:
    """The label image's people in muted colours with each outline (white), its occluded part
    (red) and, for the occluded, the recovered contour (blue), enlarged as :func:`_overlay`
    does."""
    from recontour.pipeline import _instance_image, instance_labels

    base = _instance_image(instance_labels(labels)) // 2
    return _drawn(base, [(p.recovery, p.recovery.is_occluded) for p in people], run_width=2)
