"""Occluded held-out pedestrians: the people detector measured on real silhouettes it was not
built from; ``recontour evaluate people``.

The occluded MPEG-7 benchmark (:mod:`recontour.evaluation`) measures the detector against
templates of the target's own class. The tracker does something else: it detects a person
against six averaged pedestrian models (:func:`recontour.pedestrian_models`). This benchmark
measures that, on the real people of :data:`recontour.models.HELD_OUT`, which the shipped models
were built without: the silhouettes there that the models' sorting rule accepts
(:func:`recontour.models.classify`): Penn-Fudan instance masks (``pennfudan``), a side-view gait
sequence in a coat (``side-coat``) and the four people of an automatic segmenter's front-view
sequences (``probe3-001`` ... ``probe3-004``). Of a sequence every ``every``-th accepted frame
is used (consecutive frames of one walk are near-duplicates). Each person is occluded by
:mod:`recontour.occlusion` exactly as an MPEG-7 member is (rectangle, ellipse, blob, two and
three shapes; **add**: another foreground object in front; **cut**: a background object in
front, as a pole would be) and, in add mode, by another held-out person walking past in front
(kind ``person``: a silhouette of another group slid in from the side,
:func:`recontour.occlusion.occlude_by`), tested unoccluded as well, and scored by the same
rules (:func:`recontour.evaluation.score_flags`, the paper's 90-110 % rule, per-point precision
and recall, the recovered contour's error against the occluded contour's).

Methods (:data:`METHODS`):

* ``models``: :func:`recontour.pipeline.detect_person`, the tracker's detector for one frame
  (the least dissimilar model and every model within ``TrackConfig.tie_margin`` of it, the
  tracker's settings, the detection that flags least kept), as for a person whose region
  changed (a merge, growth or shrinkage);
* ``models-steady``: the same as for a person alone and steady (thresholds
  ``TrackConfig.steady_factor`` times higher);
* ``models-sized``: ``models`` with the person's unoccluded size known, as the tracker knows it
  once it has seen them alone (``TrackConfig.known_size``; the size given exactly here);
* ``models-default``: the least dissimilar model with the library's default settings, as
  ``recover_shape(image, models=pedestrian_models())`` detects (``recontour recover IMAGE``
  did without templates until it took the pose models);
* ``paper``: the paper's detector against the least dissimilar model (its §4 use on video);
* ``poses-13``: the shipped pose models (:func:`recontour.models.pose_models`: the average
  outlines of 43 pose clusters of the training silhouettes) as templates, the 13 least
  LAII-dissimilar, :func:`recontour.detect_best` with the MPEG-7 benchmark's ``ours-13``
  settings and the ranking for people (:data:`recontour.recover.PEOPLE_RANKING`): what
  ``recontour recover IMAGE`` does;
* ``poses-13-sized``: the same with the person's unoccluded size known, as a track of the
  person knows it from the frames before (the aligned model held within
  :func:`recontour.size_range` of the square root of the person's own area, given exactly here:
  on the first four people of each group the gain holds when it is 10 % off);
  ``recontour recover IMAGE --size S``;
* ``exemplars-13``: the training silhouettes themselves as templates instead of the six
  averages (every :data:`EXEMPLAR_EVERY`-th accepted silhouette not held out, read from the data
  folder at run time, never shipped), the 13 least LAII-dissimilar, :func:`recontour.detect_best`
  with the MPEG-7 benchmark's ``ours-13`` settings and the ranking for people: what many
  templates would give.

Penn-Fudan's people who are not known to be unoccluded (:func:`occluded_sources`) are no
held-out person here: those on the dataset's list of "very small, highly occluded" people
(:data:`ADDED_LIST`) and those another person hides (11 of the 30 held-out Penn-Fudan people
the sorting rule accepts: all on the list, 5 of them behind another person). The shipped
models' training silhouettes still hold 35 of them (of 204 Penn-Fudan ones; built without them
the models did no better here, see ``scripts/build_models.py``).

**Real occlusions** (``recontour evaluate real``, :func:`evaluate_real`): the Penn-Fudan people
whom a person in front really hides (:func:`real_people`: the ground puts the other in front,
as the tracker's instance-mask path does, and the truth is where they touch), detected from
their outline alone by the methods above that need nothing the photo does not give
(:data:`REAL_METHODS`), with the people alone as the unoccluded cases.

A case's ``class`` in ``cases.csv`` is the person's group and ``member`` its number there, so
:mod:`recontour.compare` pairs two runs' cases as it does MPEG-7's. The 95 % intervals resample
people; frames of one walker are not independent, so those of the sequences are optimistic.

Examples
--------
From the shell::

    recontour evaluate people --data ../shared/data --out out/evaluate-people
    recontour evaluate real --data ../shared/data --out out/evaluate-real
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from recontour import occlusion as occ_mod
from recontour._geometry import contour_size, signed_area
from recontour.evaluation import (
    CaseResult,
    DetectionLike,
    Summary,
    _case_inputs,
    _check_levels,
    _clean,
    _failed_row,
    _Field,
    _markdown,
    _pick,
    _plot_figure10,
    _plot_figure11,
    _plot_recovery,
    _plot_success,
    _refines_ends,
    _run_pool,
    _score_case,
    _summarize,
    _write_csv,
)
from recontour.occlusion import KINDS as SHAPE_KINDS
from recontour.occlusion import MODES
from recontour.recover import MULTI_TEMPLATE, PEOPLE_RANKING

__all__ = [
    "ADDED_LIST",
    "EXEMPLAR_EVERY",
    "KINDS",
    "LEVELS",
    "METHODS",
    "REAL_LEVELS",
    "REAL_METHODS",
    "Person",
    "RealCase",
    "evaluate_people",
    "evaluate_real",
    "exemplars",
    "held_out_people",
    "occluded_sources",
    "real_people",
]

FloatArray = NDArray[np.float64]

#: Occluder kinds: :mod:`recontour.occlusion`'s shapes, and ``person``: another held-out person
#: (of another group) walking past in front (:func:`recontour.occlusion.occlude_by`; add mode
#: only, as a person in front is foreground).
KINDS: Final[tuple[str, ...]] = (*SHAPE_KINDS, "person")

#: Occlusion levels in percent (a person with more than 60 % of the outline hidden is seldom
#: recognisable as one).
LEVELS: Final[tuple[int, ...]] = (20, 30, 40, 50, 60)

#: The configurations, by name (see the module's docstring); ``detector`` says which detection
#: path runs, the rest are its options: :class:`recontour.Params` fields, and for ``person``
#: (:func:`recontour.pipeline.detect_person`) also :class:`recontour.pipeline.TrackConfig`
#: fields (those named in both set the config, which :func:`~recontour.pipeline.detector_params`
#: copies into the Params).
METHODS: dict[str, dict[str, Any]] = {
    "models": {"detector": "person"},
    "models-steady": {"detector": "person", "steady": True},
    "models-sized": {"detector": "person", "known_size": True},
    "models-default": {"detector": "model"},
    "paper": {"detector": "model", "method": "paper"},
    "poses-13": {"detector": "poses", "templates": 13, **MULTI_TEMPLATE, **PEOPLE_RANKING},
    "poses-13-sized": {
        "detector": "poses",
        "templates": 13,
        **MULTI_TEMPLATE,
        **PEOPLE_RANKING,
        "known_size": True,
    },
    "exemplars-13": {"detector": "exemplars", "templates": 13, **MULTI_TEMPLATE, **PEOPLE_RANKING},
}

#: Of the training silhouettes (accepted by the sorting rule, not held out), every this-many-th is
#: an exemplar of ``exemplars-13``.
EXEMPLAR_EVERY: Final[int] = 4

_SOURCES: Final[tuple[str, ...]] = ("pennfudan/PedMasks", "gait")


@dataclass(frozen=True)
class Person:
    """One held-out person's silhouette.

    Attributes
    ----------
    group : str
        ``pennfudan``, ``side-coat`` or ``probe3-<person>``.
    number : int
        The person's number in the group, from 1, in the order of the sources.
    source : str
        Where the silhouette is from (:attr:`recontour.models.Silhouette.source`).
    mask : ndarray of shape (h, w), uint8
        The silhouette (1 on the person), tight around it.
    """

    group: str
    number: int
    source: str
    mask: NDArray[np.uint8]


def _group(source: str, data: Path) -> tuple[str, str]:
    """A silhouette's group, and the sequence whose frames ``every`` thins (its own source for
    a still image)."""
    rel = Path(source.split("@")[0].split("#")[0]).resolve().relative_to(data).as_posix()
    if rel.startswith("pennfudan/"):
        return "pennfudan", source
    if "opengait-demo/" in rel:
        parts = rel.split("/")
        return f"{parts[-3]}-{parts[-2]}", "/".join(parts[:-1])
    return Path(rel).stem, rel


def _accepted(sil: Any) -> bool:
    from recontour.models import classify, silhouette_features

    cls, _ = classify(
        silhouette_features(sil.mask), fraction=sil.fraction, touches_side=sil.touches_side
    )
    return cls is not None


def _silhouettes(root: Path, *, held_out: bool, leave_out_occluded: bool) -> Iterator[Any]:
    """The silhouettes under ``root``'s sources that the sorting rule accepts, in order: the
    held-out ones (:data:`recontour.models.HELD_OUT`) or the training ones; with
    ``leave_out_occluded``, not the people not known to be unoccluded
    (:func:`occluded_sources`)."""
    from recontour.models import HELD_OUT, _comes_from, load_silhouettes

    held = tuple(str(root / k) for k in HELD_OUT)
    dirs = [root / s for s in _SOURCES if (root / s).exists()]
    occluded = occluded_sources(root) if leave_out_occluded else frozenset()
    for sil in load_silhouettes(dirs):
        if (
            _comes_from(sil.source, held) == held_out
            and sil.source not in occluded
            and _accepted(sil)
        ):
            yield sil


#: Penn-Fudan's list of the people its second release added (``image<TAB>index``, the index
#: the id in the image's mask): the "very small, highly occluded pedestrians" the first release
#: left out. Not known to be unoccluded, so never an unoccluded case here.
ADDED_LIST: Final[str] = "pennfudan/added-object-list.txt"


def _added(root: Path) -> set[tuple[str, int]]:
    """:data:`ADDED_LIST`'s people as (mask file name, id); empty without the file."""
    path = root / ADDED_LIST
    if not path.is_file():
        return set()
    out: set[tuple[str, int]] = set()
    for line in path.read_text().splitlines():
        parts = line.split()
        if len(parts) == 2 and not line.startswith("#") and parts[1].isdigit():
            out.add((parts[0].removesuffix(".png") + "_mask.png", int(parts[1])))
    return out


@functools.lru_cache(maxsize=256)
def _scene(path: str) -> tuple[tuple[Any, ...], tuple[int, int]]:
    """The people of one Penn-Fudan mask image as the tracker reads instance masks
    (:func:`recontour.pipeline.instance_people`, with the tracker's defaults), by id, and the
    image's height and width."""
    from recontour.pipeline import instance_people, read_labels

    image = read_labels(path)
    return tuple(instance_people(image)), (int(image.shape[0]), int(image.shape[1]))


@functools.lru_cache(maxsize=4)
def occluded_sources(data: str | Path) -> frozenset[str]:
    """The Penn-Fudan people not known to be unoccluded: those of :data:`ADDED_LIST` and those
    another person hides where the ground puts them behind
    (:attr:`recontour.pipeline.InstancePerson.hidden`, the cases of :func:`real_people`).

    No held-out person (:func:`held_out_people`): an outline with a part hidden is no
    unoccluded truth. The shipped models' training silhouettes hold 35 of them;
    :func:`exemplars` and the build scripts leave them out on request (``leave_out_occluded``,
    ``--leave-out-occluded``).

    Parameters
    ----------
    data : str or Path
        The data folder (``pennfudan/`` inside; without it, none).

    Returns
    -------
    frozenset of str
        Their :attr:`recontour.models.Silhouette.source` (``"<mask file>#<id>"``, the file
        resolved).
    """
    root = Path(data).resolve()
    folder = root / "pennfudan" / "PedMasks"
    added = _added(root)
    out = {f"{(folder / name).resolve()}#{k}" for name, k in added}
    for path in sorted(folder.glob("*.png")) if folder.is_dir() else []:
        for person in _scene(str(path))[0]:
            if person.hidden.any():
                out.add(f"{path.resolve()}#{person.id}")
    return frozenset(out)


def held_out_people(data: str | Path, *, every: int = 3) -> list[Person]:
    """The held-out people of :data:`recontour.models.HELD_OUT` that the sorting rule accepts,
    but for the Penn-Fudan people not known to be unoccluded (:func:`occluded_sources`): each is
    a case's unoccluded original.

    Parameters
    ----------
    data : str or Path
        The data folder (``pennfudan/PedMasks/`` and ``gait/`` inside).
    every : int, keyword-only
        Of a sequence's accepted frames, keep every ``every``-th (the first, then every
        ``every``-th after it); still images are all kept.

    Returns
    -------
    list of Person
        In the order of the sources, numbered within each group.

    Raises
    ------
    FileNotFoundError
        If neither source folder is in ``data``.
    ValueError
        If ``every`` is below 1.
    """
    if every < 1:
        raise ValueError(f"every must be at least 1, got {every}")
    root = Path(data).resolve()
    if not any((root / s).exists() for s in _SOURCES):
        raise FileNotFoundError(f"no {' or '.join(_SOURCES)} in {root}")
    seen: dict[str, int] = {}
    numbers: dict[str, int] = {}
    people: list[Person] = []
    for sil in _silhouettes(root, held_out=True, leave_out_occluded=True):
        group, sequence = _group(sil.source, root)
        k = seen.get(sequence, 0)
        seen[sequence] = k + 1
        if k % every:
            continue
        numbers[group] = numbers.get(group, 0) + 1
        people.append(Person(group, numbers[group], sil.source, sil.mask))
    return people


@functools.lru_cache(maxsize=2)
def exemplars(
    data: str | Path, *, every: int = EXEMPLAR_EVERY, leave_out_occluded: bool = False
) -> tuple[FloatArray, ...]:
    """Contours of the training silhouettes (those the sorting rule accepts, not held out), every
    ``every``-th: the templates of ``exemplars-13`` and (``every=1``) the outlines of the
    shipped pose models (``scripts/build_pose_models.py``).

    Parameters
    ----------
    data : str or Path
        The data folder.
    every : int, keyword-only
        Keep every ``every``-th accepted silhouette.
    leave_out_occluded : bool, keyword-only
        Leave out the Penn-Fudan people not known to be unoccluded (:func:`occluded_sources`;
        35 of the 832 accepted). The shipped models keep them (``scripts/build_models.py
        --leave-out-occluded`` builds without them).

    Returns
    -------
    tuple of ndarray of shape (N, 2)
        Outer contours, in the order of the sources.
    """
    from recontour.io import contour_from_mask

    out: list[FloatArray] = []
    root = Path(data).resolve()
    for k, sil in enumerate(
        _silhouettes(root, held_out=False, leave_out_occluded=leave_out_occluded)
    ):
        if k % every:
            continue
        c = contour_from_mask(sil.mask)
        if c is not None:
            out.append(np.asarray(c, dtype=np.float64))
    return tuple(out)


@functools.lru_cache(maxsize=4)
def _template_set(
    data: str | None, params: tuple[tuple[str, Any], ...]
) -> tuple[Any, list[FloatArray]]:
    """The templates of ``exemplars-13`` (``data``: the exemplars read from there) or of
    ``poses-13`` (None: the shipped pose models) as a compiled model set, each described once
    per process."""
    from recontour import _core
    from recontour._api import _params
    from recontour.models import pose_models

    found = exemplars(data) if data is not None else tuple(m.points for m in pose_models())
    shapes = [np.ascontiguousarray(c, dtype=np.float64) for c in found]
    return _core.ModelSet(shapes, _params(None, dict(params))), shapes


def _detect(
    spec: Mapping[str, Any], target: FloatArray, data: str, size: float | None = None
) -> tuple[DetectionLike | None, float, str, list[DetectionLike]]:
    """One method's detection of a target, its seconds, an error message if it failed, and for
    a method with several templates every template's detection (for the perfect choice's
    ceiling, :func:`recontour.evaluation._choice_ceiling`; empty otherwise). A spec with
    ``known_size`` holds the aligned model within :func:`recontour.size_range` of ``size``, the
    unoccluded person's (as a track of the person would know it)."""
    from recontour import Params, detect, size_range
    from recontour.models import select_model
    from recontour.pipeline import TrackConfig, detect_person

    skip = ("detector", "steady", "templates", "known_size")
    options = {k: v for k, v in spec.items() if k not in skip}
    if spec.get("known_size") and size is not None:
        options["size_range"] = size_range(size)
    alternatives: list[DetectionLike] = []
    t0 = time.perf_counter()
    try:
        kind = spec["detector"]
        if kind == "person":
            # The tracker's settings among the options set the config, the rest the Params.
            tracked = {f.name for f in dataclasses.fields(TrackConfig)}
            config = TrackConfig(**{k: v for k, v in options.items() if k in tracked})
            rest = {k: v for k, v in options.items() if k not in tracked}
            det: DetectionLike = detect_person(
                target,
                config=config,
                params=Params().replace(**rest),
                steady=bool(spec.get("steady")),
            )[0]
        elif kind == "model":
            model, _ = select_model(target)
            det = detect(model.points, target, **options)
        else:
            source = data if kind == "exemplars" else None
            det, alternatives = _detect_among(target, int(spec["templates"]), options, source)
    except Exception as exc:  # a detector failure is a failed case, reported, not a crash
        return None, time.perf_counter() - t0, f"{type(exc).__name__}: {exc}", []
    return det, time.perf_counter() - t0, "", alternatives


def _detect_among(
    target: FloatArray, count: int, options: Mapping[str, Any], data: str | None
) -> tuple[DetectionLike, list[DetectionLike]]:
    """:func:`recontour.detect_best` over the ``count`` templates of :func:`_template_set`
    least dissimilar to the target, through one compiled set (the same detections, the
    templates described once); also every template's detection."""
    from recontour._api import RANKING_ARGUMENTS, _best_in_set, _params

    ranking = {RANKING_ARGUMENTS[k]: v for k, v in options.items() if k in RANKING_ARGUMENTS}
    params = {k: v for k, v in options.items() if k not in RANKING_ARGUMENTS}
    bounds = params.pop("size_range", None)  # the target's own: not the set's
    pool, shapes = _template_set(data, tuple(sorted(params.items())))
    best, dets = _best_in_set(
        pool, shapes, target, count, _params(None, params), bounds=bounds, **ranking
    )
    every: list[DetectionLike] = list(dets)
    return best, every


@dataclass(frozen=True)
class _Case:
    """A row's key for :func:`recontour.evaluation._score_case`."""

    class_name: str
    member: int
    mode: str


@dataclass(frozen=True)
class _Task:
    person: Person
    modes: tuple[str, ...]
    kinds: tuple[str, ...]
    levels: tuple[int, ...]
    methods: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...]
    seed: int
    data: str
    every: int


@functools.lru_cache(maxsize=2)
def _everyone(data: str, every: int) -> tuple[Person, ...]:
    """:func:`held_out_people` of the resolved ``data``, read once per process: the people of a
    run, checked by the command before it, and the occluders of kind ``person`` in each worker."""
    return tuple(held_out_people(data, every=every))


def _occlusion(task: _Task, shape: Any, kind: str, level: int, mode: str) -> Any:
    """One case's occlusion, or None when its level cannot be reached (a skip)."""
    p = task.person
    seed = occ_mod.case_seed(task.seed, p.group, p.number, kind, level, mode)
    if kind != "person":
        return occ_mod.occlude(shape, kind=kind, level=level / 100.0, mode=mode, seed=seed)
    rng = np.random.default_rng(seed)
    others = [q for q in _everyone(task.data, task.every) if q.group != p.group]
    other = others[int(rng.integers(len(others)))]
    return occ_mod.occlude_by(shape, other.mask, level=level / 100.0, mode=mode, seed=rng)


def _cases(modes: Sequence[str], kinds: Sequence[str], levels: Sequence[int]) -> list[Any]:
    """A person's cases: unoccluded, then each mode, kind and level (``person`` in add mode
    only)."""
    return [("none", "none", 0)] + [
        (m, k, lv)
        for m in modes
        for k in kinds
        if not (k == "person" and m != "add")
        for lv in levels
    ]


def _run_person(task: _Task) -> tuple[list[CaseResult], int]:
    """Every case of one person with every method; also the cases skipped (level unreachable)."""
    p = task.person
    shape = occ_mod.prepare(p.mask)
    grid = (int(shape.mask.shape[0]), int(shape.mask.shape[1]))
    original_field = _Field(shape.contour, grid)
    original = shape.contour.astype(np.float64)
    size = contour_size(original)  # what a track of the person would know
    rows: list[CaseResult] = []
    skipped = 0
    for mode, kind, level in _cases(task.modes, task.kinds, task.levels):
        occ = None if mode == "none" else _occlusion(task, shape, kind, level, mode)
        if mode != "none" and occ is None:
            skipped += 1
            continue
        case = _case_inputs(occ, shape, original, original_field)
        for name, items in task.methods:
            spec = dict(items)
            det, seconds, error, alternatives = _detect(spec, case.target, task.data, size)
            rows.append(
                _score_case(
                    task=_Case(p.group, p.number, mode),
                    kind=kind,
                    level=level,
                    method=name,
                    det=det,
                    seconds=seconds,
                    error=error,
                    case=case,
                    refine_ends=_refines_ends(spec),
                    alternatives=alternatives,
                )
            )
    return rows, skipped


def _crashed(task: _Task, why: str) -> tuple[list[CaseResult], int]:
    """Rows for a person whose worker process died: every case failed, with the reason (the
    levels it could not have reached among them: they are not known without running it)."""
    p = task.person
    rows = [
        _failed_row(p.group, p.number, kind, mode, level, name, why)
        for mode, kind, level in _cases(task.modes, task.kinds, task.levels)
        for name, _ in task.methods
    ]
    return rows, 0


def evaluate_people(
    data: str | Path,
    out: str | Path,
    *,
    modes: Sequence[str] | str = MODES,
    levels: Sequence[int] = LEVELS,
    kinds: Sequence[str] | str = KINDS,
    methods: Sequence[str] | str | None = None,
    every: int = 3,
    people: int | None = None,
    workers: int = 2,
    seed: int = 0,
    quiet: bool = False,
    plots: bool = True,
) -> Summary:
    """Run the held-out pedestrian benchmark and write its table and plots.

    Parameters
    ----------
    data : str or Path
        The data folder (``pennfudan/PedMasks/`` and ``gait/`` inside).
    out : str or Path
        Output folder (created): ``cases.csv``, ``summary.json``, ``summary.md`` and, with
        ``plots``, ``success_vs_level.png``, ``figure10_<mode>.png`` (per group),
        ``figure11.png`` (unoccluded people judged so, per group), ``recovery_error.png``.
    modes, kinds : sequence of str, optional
        Subsets of :data:`recontour.occlusion.MODES` and :data:`KINDS`.
    levels : sequence of int, optional
        Occlusion levels in percent (default :data:`LEVELS`).
    methods : sequence of str, optional
        Names in :data:`METHODS` (default: all).
    every : int, optional
        Of a sequence's frames, every ``every``-th (see :func:`held_out_people`).
    people : int, optional
        Only the first ``people`` of each group (default: all).
    workers : int, optional
        Processes (default 2); 1 runs in this process.
    seed : int, optional
        Global seed of the occlusion generator.
    quiet : bool, optional
        No progress bar.
    plots : bool, optional
        Write the PNG plots (default True).

    Returns
    -------
    recontour.evaluation.Summary

    Raises
    ------
    FileNotFoundError
        If ``data`` holds neither source.
    ValueError
        On an unknown mode, kind or method, a bad level, or ``every``, ``people`` or
        ``workers`` below 1.
    """
    t_start = time.perf_counter()
    mode_t = _pick(modes, MODES, "mode")
    kind_t = _pick(kinds, KINDS, "kind")
    method_t = _pick(methods, list(METHODS), "method")
    level_t = _check_levels(levels)
    if people is not None and people < 1:
        raise ValueError(f"people must be at least 1, got {people}")
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    root = str(Path(data).resolve())
    found = _everyone(root, every)
    chosen = [p for p in found if people is None or p.number <= people]
    if not chosen:
        raise ValueError(f"no held-out person in {data} that the sorting rule accepts")
    groups = tuple(dict.fromkeys(p.group for p in chosen))
    items = tuple((m, tuple(sorted(METHODS[m].items()))) for m in method_t)
    tasks = [_Task(p, mode_t, kind_t, level_t, items, seed, root, every) for p in chosen]

    from tqdm.auto import tqdm

    per = len(method_t) * len(_cases(mode_t, kind_t, level_t))
    bar = tqdm(
        total=per * len(tasks),
        disable=quiet,
        unit="case",
        desc="evaluate people",
        dynamic_ncols=True,
    )
    results: list[tuple[list[CaseResult], int]] = []
    try:
        if workers == 1:
            for t in tasks:
                results.append(_run_person(t))
                bar.update(per)
        else:
            results = _run_pool(
                tasks, workers, lambda _: bar.update(per), run=_run_person, crashed=_crashed
            )
    finally:
        bar.close()
    t_cases = time.perf_counter() - t_start
    rows = [r for rs, _ in results for r in rs]
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [_write_csv(rows, out_dir / "cases.csv")]
    report: dict[str, Any] = {
        "benchmark": "occluded held-out pedestrians (recontour.models.HELD_OUT)",
        "config": {
            "data": root,
            "classes": list(groups),
            "people_per_group": {g: sum(p.group == g for p in chosen) for g in groups},
            "every": every,
            "modes": list(mode_t),
            "kinds": list(kind_t),
            "levels": list(level_t),
            "methods": {m: METHODS[m] for m in method_t},
            "seed": seed,
            "workers": workers,
            "exemplars": len(exemplars(root)) if "exemplars-13" in method_t else None,
        },
        "cases": {
            "occluded": len(
                {
                    (r.class_name, r.member, r.kind, r.mode, r.level)
                    for r in rows
                    if r.mode != "none"
                }
            ),
            "unoccluded": len(chosen),
            "skipped": sum(s for _, s in results),
            "detector_errors": sum(1 for r in rows if r.error),
        },
        "seconds": {"cases": t_cases, "detection_cpu": sum(r.seconds for r in rows)},
        "methods": _summarize(
            rows,
            classes=groups,
            modes=mode_t,
            levels=level_t,
            kinds=kind_t,
            methods=method_t,
            specs=METHODS,
            goals=False,
        ),
    }
    report = _clean(report)
    summary = Summary(out_dir, report, rows, files)
    if plots:
        files.extend(
            [
                *(_plot_figure10(report, out_dir, mode) for mode in mode_t),
                _plot_success(report, out_dir),
                _plot_figure11(report, out_dir),
                _plot_recovery(report, out_dir),
            ]
        )
    report["seconds"]["total"] = time.perf_counter() - t_start
    (out_dir / "summary.json").write_text(json.dumps(report, indent=1) + "\n")
    (out_dir / "summary.md").write_text(markdown(summary))
    files.extend([out_dir / "summary.json", out_dir / "summary.md"])
    return summary


def markdown(summary: Summary) -> str:
    """``summary.md`` of a run of :func:`evaluate_people`."""
    return _markdown(summary, title="Occluded held-out pedestrians", groups="Groups")


# --------------------------------------------------------------------------------------------
# Real occlusions: Penn-Fudan's people behind people
# --------------------------------------------------------------------------------------------

#: The methods of :func:`evaluate_real`: those of :data:`METHODS` that need neither the
#: person's unoccluded size (unknown for a person really occluded) nor the training
#: silhouettes as templates (most of the photos' people are among them, each its own exemplar).
REAL_METHODS: Final[tuple[str, ...]] = tuple(
    m for m in METHODS if not METHODS[m].get("known_size") and METHODS[m]["detector"] != "exemplars"
)

#: :func:`evaluate_real`'s levels: the share of a person's outline that people in front hide,
#: to the nearest tenth, from 10 % (:data:`recontour.pipeline.CONTACT_SHARE` is 5 %) to 30 %
#: (the most on Penn-Fudan is 34 %).
REAL_LEVELS: Final[tuple[int, ...]] = (10, 20, 30)


@dataclass(frozen=True)
class RealCase:
    """A Penn-Fudan person as the photo shows them: behind another person, or alone.

    Attributes
    ----------
    group : str
        ``held-out`` when the image is one of :data:`recontour.models.HELD_OUT` (the shipped
        models were built without it), ``training`` otherwise.
    number : int
        The case's number in its group, from 1.
    source : str
        ``"<mask image>#<id>"``.
    contour : ndarray of shape (N, 2)
        The outer outline of the person's region as the tracker traces it from instance masks
        (their largest piece, after bridging pieces across the background), in the image's
        pixels.
    hidden : ndarray of shape (N,), bool
        The outline's points next to a person the ground puts in front
        (:func:`recontour.pipeline.ground_order`): where that person hides them. All False for a
        person alone.
    shape : (int, int)
        The image's height and width.
    """

    group: str
    number: int
    source: str
    contour: FloatArray
    hidden: NDArray[np.bool_]
    shape: tuple[int, int]

    @property
    def occluded(self) -> bool:
        """Whether people in front hide part of the outline."""
        return bool(self.hidden.any())

    @property
    def level(self) -> int:
        """The hidden share of the outline in percent, to the nearest of :data:`REAL_LEVELS`."""
        share = float(self.hidden.mean()) * 100.0
        return min(REAL_LEVELS, key=lambda lv: abs(lv - share))

    @property
    def row_key(self) -> tuple[str, str, int]:
        """The case's mode, kind and level in ``cases.csv``: ``("cut", "person", level)``
        behind somebody, ``("none", "none", 0)`` alone."""
        return ("cut", "person", self.level) if self.occluded else ("none", "none", 0)


def real_people(data: str | Path) -> list[RealCase]:
    """Penn-Fudan's people as the photos show them: those behind other people, and those alone.

    A person is **behind** when another person touches them and the ground puts that one in
    front (:func:`recontour.pipeline.ground_order`: the lower lowest row in the picture is
    nearer), along at least :data:`recontour.pipeline.CONTACT_SHARE` of their outline: the
    outline's points there are hidden (the occluder cuts the person, as a pole does: their mask
    is what is visible). The rule is the tracker's for instance masks; by eye on all 170 images
    (``scripts/ground_sheet.py``) none of its pairs was the wrong way round. A person is
    **alone** when no other person touches them or all who do stand behind them, they are not
    in :data:`ADDED_LIST`, and their region does not touch the image's border (which may cut
    them). Others (side by side, a hand's touch, cut by the border) are left out: their truth
    is not known. An occluder that is not a person (a bag, a car, a hedge) has no mask, so an
    alone person may still be hidden in part, and a person behind hidden in more places than
    said.

    Parameters
    ----------
    data : str or Path
        The data folder (``pennfudan/PedMasks/`` inside).

    Returns
    -------
    list of RealCase
        The people behind, then those alone; each in the order of the images and ids.

    Raises
    ------
    FileNotFoundError
        If there is no ``pennfudan/PedMasks`` folder in ``data``.
    """
    from recontour.models import HELD_OUT

    root = Path(data).resolve()
    folder = root / "pennfudan" / "PedMasks"
    if not folder.is_dir():
        raise FileNotFoundError(f"no pennfudan/PedMasks in {root}")
    held = {(root / k).resolve() for k in HELD_OUT}
    added = _added(root)
    behind: list[tuple[str, str, FloatArray, NDArray[np.bool_], tuple[int, int]]] = []
    alone: list[tuple[str, str, FloatArray, NDArray[np.bool_], tuple[int, int]]] = []
    for path in sorted(folder.glob("*.png")):
        people, shape = _scene(str(path))
        group = "held-out" if path.resolve() in held else "training"
        by_id = {q.id: q for q in people}
        for q in people:
            source = f"{path.resolve()}#{q.id}"
            if q.hidden.any():
                behind.append((group, source, q.contour, q.hidden, shape))
                continue
            ahead = all(b in by_id and q.id in by_id[b].in_front for b in q.contacts)
            if ahead and (path.name, q.id) not in added and not q.at_border:
                alone.append((group, source, q.contour, q.hidden, shape))
    numbers: dict[str, int] = {}
    out: list[RealCase] = []
    for group, source, contour, hidden, shape in [*behind, *alone]:
        numbers[group] = numbers.get(group, 0) + 1
        out.append(RealCase(group, numbers[group], source, contour, hidden, shape))
    return out


@dataclass(frozen=True)
class _RealTask:
    case: RealCase
    methods: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...]
    data: str


def _real_inputs(case: RealCase) -> Any:
    """A real case's :class:`recontour.evaluation._Inputs`: the outline and its truth; its
    unoccluded original is not known (no recovery error)."""
    from recontour.evaluation import _Inputs

    field_ = _Field(np.round(case.contour).astype(np.intp), case.shape)
    area = abs(signed_area(case.contour))
    return _Inputs(
        case.contour, case.hidden, float(case.hidden.mean()), field_, math.nan,
        case.contour, field_, area,
    )  # fmt: skip


def _run_real(task: _RealTask) -> list[CaseResult]:
    """Every method's row of one real case (recovery and shallow misses not known: NaN)."""
    case = task.case
    inputs = _real_inputs(case)
    mode, kind, level = case.row_key
    rows: list[CaseResult] = []
    for name, items in task.methods:
        spec = dict(items)
        det, seconds, error, alternatives = _detect(spec, case.contour, task.data)
        row = _score_case(
            task=_Case(case.group, case.number, mode),
            kind=kind,
            level=level,
            method=name,
            det=det,
            seconds=seconds,
            error=error,
            case=inputs,
            refine_ends=_refines_ends(spec),
            alternatives=alternatives,
        )
        nan = math.nan
        rows.append(dataclasses.replace(row, recovery_error=nan, shallow_missed=nan))
    return rows


def _real_crashed(task: _RealTask, why: str) -> list[CaseResult]:
    case = task.case
    mode, kind, level = case.row_key
    return [
        _failed_row(case.group, case.number, kind, mode, level, name, why)
        for name, _ in task.methods
    ]


def evaluate_real(
    data: str | Path,
    out: str | Path,
    *,
    methods: Sequence[str] | str | None = None,
    workers: int = 2,
    quiet: bool = False,
    plots: bool = True,
) -> Summary:
    """Run the real-occlusion benchmark (:func:`real_people`) and write its table and plots.

    Every Penn-Fudan person behind another (mode ``cut``, kind ``person``, the level the
    hidden share of the outline: :data:`REAL_LEVELS`) and every one alone (unoccluded) is
    detected from the outline alone by each method and scored by the rules of the other
    benchmarks (the paper's 90-110 % rule, per-point precision and recall, alone people judged
    unoccluded); the unoccluded outline is not known, so there is no recovery error. Groups:
    ``held-out`` (images the shipped models were built without) and ``training``.

    Parameters
    ----------
    data : str or Path
        The data folder (``pennfudan/PedMasks/`` inside).
    out : str or Path
        Output folder (created): ``cases.csv``, ``summary.json``, ``summary.md`` and, with
        ``plots``, ``figure10_cut.png`` and ``figure11.png`` (per group).
    methods : sequence of str, optional
        Names in :data:`REAL_METHODS` (default: all).
    workers : int, optional
        Processes (default 2); 1 runs in this process.
    quiet : bool, optional
        No progress bar.
    plots : bool, optional
        Write the PNG plots (default True).

    Returns
    -------
    recontour.evaluation.Summary

    Raises
    ------
    FileNotFoundError
        If ``data`` has no ``pennfudan/PedMasks``.
    ValueError
        On an unknown method, or ``workers`` below 1.
    """
    t_start = time.perf_counter()
    method_t = _pick(methods, list(REAL_METHODS), "method")
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    root = str(Path(data).resolve())
    cases = real_people(root)
    groups = tuple(dict.fromkeys(c.group for c in cases))
    items = tuple((m, tuple(sorted(METHODS[m].items()))) for m in method_t)
    tasks = [_RealTask(c, items, root) for c in cases]

    from tqdm.auto import tqdm

    bar = tqdm(
        total=len(tasks) * len(method_t),
        disable=quiet,
        unit="case",
        desc="evaluate real",
        dynamic_ncols=True,
    )
    try:
        if workers == 1:
            results = []
            for t in tasks:
                results.append(_run_real(t))
                bar.update(len(method_t))
        else:
            results = _run_pool(
                tasks,
                workers,
                lambda _: bar.update(len(method_t)),
                run=_run_real,
                crashed=_real_crashed,
            )
    finally:
        bar.close()
    t_cases = time.perf_counter() - t_start
    rows = [r for rs in results for r in rs]
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [_write_csv(rows, out_dir / "cases.csv")]
    behind = [c for c in cases if c.occluded]
    report: dict[str, Any] = {
        "benchmark": "real occlusions: Penn-Fudan's people behind people (recontour.people)",
        "config": {
            "data": root,
            "classes": list(groups),
            "modes": ["cut"],
            "kinds": ["person"],
            "levels": list(REAL_LEVELS),
            "methods": {m: METHODS[m] for m in method_t},
            "workers": workers,
        },
        "cases": {
            "occluded": len(behind),
            "unoccluded": len(cases) - len(behind),
            "skipped": 0,
            "by_group": {
                g: {
                    "behind": sum(c.group == g for c in behind),
                    "alone": sum(c.group == g and not c.occluded for c in cases),
                }
                for g in groups
            },
            "detector_errors": sum(1 for r in rows if r.error),
        },
        "seconds": {"cases": t_cases, "detection_cpu": sum(r.seconds for r in rows)},
        "methods": _summarize(
            rows,
            classes=groups,
            modes=("cut",),
            levels=REAL_LEVELS,
            kinds=("person",),
            methods=method_t,
            specs=METHODS,
            goals=False,
        ),
    }
    report = _clean(report)
    summary = Summary(out_dir, report, rows, files)
    if plots:
        files.extend([_plot_figure10(report, out_dir, "cut"), _plot_figure11(report, out_dir)])
    report["seconds"]["total"] = time.perf_counter() - t_start
    (out_dir / "summary.json").write_text(json.dumps(report, indent=1) + "\n")
    (out_dir / "summary.md").write_text(real_markdown(summary))
    files.extend([out_dir / "summary.json", out_dir / "summary.md"])
    return summary


def real_markdown(summary: Summary) -> str:
    """``summary.md`` of a run of :func:`evaluate_real`: the tables of the other benchmarks,
    and how often each method judges a person behind, or alone, occluded at all."""
    lines = [
        "",
        "Judged occluded at all (the person behind / alone), and the per-point precision and "
        "recall of the flags on the people behind:",
        "",
        "| method | behind judged occluded | alone judged occluded | P | R |",
        "|---|---|---|---|---|",
    ]
    for name, m in summary.report["methods"].items():
        q = m["quality"]["cut"]
        alone = 1.0 - m["unoccluded_correct"]["overall"]
        lines.append(
            f"| {name} | {q['judged_occluded']:.2f} | {alone:.2f} | {q['precision']:.2f} "
            f"| {q['recall']:.2f} |"
        )
    title = "Real occlusions: people behind people"
    return _markdown(summary, title=title, groups="Groups") + "\n".join(lines) + "\n"
