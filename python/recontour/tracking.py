"""The tracker on real people with exact truth: held-out silhouette sequences walking through
generated scenes; ``recontour evaluate tracking``.

The tracker is measured elsewhere on procedural figures (:mod:`recontour.walkers`, the demo),
which are not people, and on a real video (``vtest.mp4``) that has no truth. This benchmark puts
real walking silhouettes into scenes whose truth is exact: the held-out sequences of
:data:`recontour.models.HELD_OUT`, which the pedestrian models were built without (the side-view
walker in a coat, ``side-coat``, also mirrored to walk the other way, and the four people of the
automatic segmenter's front-view sequences, ``front-1`` ... ``front-4``), each shown one
silhouette a frame (:class:`recontour.walkers.SilhouetteWalker`), painted in flat colours over
the generated background, crossing each other, walking towards the camera, and passing behind
poles and a low wall. Every scene's layout (:data:`LAYOUTS`) is also rendered with the
procedural figures in the same places (group ``figures``), so the two kinds of walker are
compared on the same paths.

Each configuration (:data:`CONFIGS`: the tracker's defaults and one setting changed at a time)
tracks every scene and is scored by :func:`recontour.walkers.score`: the frames in which a pole
hides a person (and nothing else does) found occluded, the share of the flagged points at the
pole, the hidden contour's distance to the recovered contour against its distance to the
observed one, the frames in which another person hides part of one found occluded, the clear
frames (nothing hidden, alone) flagged anyway (false alarms), and identity switches.

Examples
--------
From the shell::

    recontour evaluate tracking --data ../shared/data --out out/evaluate-tracking
"""

from __future__ import annotations

import dataclasses
import functools
import json
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from recontour.walkers import (
    Figure,
    Scene,
    SceneScore,
    SilhouetteWalker,
    Walker,
    make_scene,
    score,
)

__all__ = [
    "CONFIGS",
    "GROUPS",
    "LAYOUTS",
    "SEQUENCES",
    "Slot",
    "evaluate_tracking",
    "held_out_sequences",
    "markdown",
    "noisy_instances",
    "scenes",
]

Mask = NDArray[np.bool_]

#: The held-out sequences (paths under the data folder, each in
#: :data:`recontour.models.HELD_OUT`) and how many of their silhouettes a scene's frame advances:
#: the side-view sequence holds about 32 frames a gait cycle, the front-view ones (every 4th
#: frame of theirs) about 8.
SEQUENCES: Final[dict[str, tuple[str, float]]] = {
    "side-coat": ("gait/side-coat.gif", 2.0),
    **{f"front-{k}": (f"gait/opengait-demo/probe3/{k:03d}", 1.0) for k in range(1, 5)},
}

#: Walkers' colours (shirt, trousers), BGR, by slot.
_COLOURS: Final[tuple[tuple[tuple[int, int, int], tuple[int, int, int]], ...]] = (
    ((40, 40, 190), (80, 40, 20)),
    ((30, 150, 40), (120, 50, 40)),
    ((160, 60, 150), (30, 30, 110)),
    ((40, 160, 200), (70, 70, 70)),
)


@dataclass(frozen=True)
class Slot:
    """One person of a layout: where and how they walk, and which sequence plays them.

    Attributes
    ----------
    sequence : str
        A key of :data:`SEQUENCES` (the ``real`` group's silhouettes).
    view : str
        ``"left"``, ``"right"`` or ``"front"``.
    start : (float, float)
        Feet (x, ground y) at the first frame after the warm-up.
    height : float
        Height then, px.
    speed : float
        Px a frame.
    growth : float
        Front views: height gained per px walked.
    first : int
        The sequence's first silhouette shown (so that two walkers of one sequence differ).
    """

    sequence: str
    view: str
    start: tuple[float, float]
    height: float
    speed: float
    growth: float = 0.0
    first: int = 0


#: The scenes (320 x 240 px, 96 frames, 10 fps): their people and poles (x, y, w, h).
#: ``crossing`` is the demo's layout with real people (two side walkers crossing and each
#: passing behind the pole, one walking towards the camera); ``front-pole``: a person walking
#: towards the camera behind a pole that hides a strip of them, another crossing in front;
#: ``pair``: two people walking towards the camera side by side, a pole at the edge of one, a
#: smaller person crossing behind both; ``two-poles``: two side walkers crossing between two
#: poles; ``low-wall``: two side walkers crossing behind a low wall (a bench, a parked car)
#: that hides their legs below the knee, and a person walking towards the camera until the
#: wall hides their legs too. Every static occluder counts as a pole in the scores.
LAYOUTS: Final[dict[str, tuple[tuple[Slot, ...], tuple[tuple[int, int, int, int], ...]]]] = {
    "crossing": (
        (
            Slot("side-coat", "right", (-22.0, 206.0), 112.0, 3.0, first=20),
            Slot("side-coat", "left", (345.0, 184.0), 98.0, 3.2),
            Slot("front-1", "front", (262.0, 138.0), 78.0, 0.9, growth=0.45),
        ),
        ((104, 0, 14, 240),),
    ),
    "front-pole": (
        (
            Slot("front-2", "front", (150.0, 118.0), 74.0, 0.9, growth=0.5),
            Slot("side-coat", "left", (360.0, 226.0), 110.0, 3.4, first=7),
        ),
        ((146, 0, 10, 240),),
    ),
    "pair": (
        (
            Slot("front-3", "front", (96.0, 130.0), 80.0, 0.8, growth=0.45),
            Slot("front-4", "front", (206.0, 126.0), 78.0, 0.8, growth=0.45),
            Slot("side-coat", "right", (-30.0, 110.0), 66.0, 2.8, first=40),
        ),
        ((212, 0, 12, 240),),
    ),
    "two-poles": (
        (
            Slot("side-coat", "right", (-20.0, 200.0), 120.0, 2.6, first=11),
            Slot("side-coat", "left", (340.0, 180.0), 104.0, 3.6, first=30),
        ),
        ((84, 0, 12, 240), (222, 0, 16, 240)),
    ),
    "low-wall": (
        (
            Slot("side-coat", "right", (-20.0, 208.0), 112.0, 3.0, first=5),
            Slot("side-coat", "left", (340.0, 196.0), 100.0, 3.3, first=25),
            Slot("front-2", "front", (160.0, 120.0), 70.0, 0.8, growth=0.5),
        ),
        ((70, 176, 180, 64),),
    ),
}

#: The two kinds of walker each layout is rendered with.
GROUPS: Final[tuple[str, ...]] = ("real", "figures")

#: Tracker configurations: :class:`recontour.pipeline.TrackConfig` fields changed from the
#: defaults (``models="poses"``: the pose models, :func:`recontour.models.pose_models`, in
#: place of the six pedestrian models; ``instances=True``: the scene's exact instance masks,
#: :meth:`recontour.walkers.Scene.instances`, tracked in place of its frames, as behind an
#: instance-segmenting tracker; ``mask_noise``: their outlines moved by :func:`noisy_instances`
#: first, as a segmenter's are). The scenes' background subtractor learns at a fixed rate
#: (:data:`recontour.demo.DEMO_SETTINGS`) in all the others.
CONFIGS: Final[dict[str, dict[str, Any]]] = {
    "default": {},
    "no-known-size": {"known_size": False},
    "own-recovery-0": {"own_recovery": 0},
    "own-veto": {"own_veto": True},
    "tie-margin-0": {"tie_margin": 0.0},
    "confirm-1": {"confirm_frames": 1, "confirm_window": 1},
    "join-gap-0": {"join_gap": 0.0},
    "opposite-sides": {"opposite_sides": True},
    "pose-models": {"models": "poses"},
    "instances": {"instances": True},
    "instances-no-ground-order": {"instances": True, "ground_order": False},
    "instances-noisy": {"instances": True, "mask_noise": 1.5},
}

_FRAMES: Final[int] = 96


@functools.lru_cache(maxsize=2)
def held_out_sequences(data: str | Path) -> dict[str, tuple[Mask, ...]]:
    """The silhouettes of :data:`SEQUENCES`, in walking order (read once per data folder: the
    command checks them before the run renders its scenes from them).

    Parameters
    ----------
    data : str or Path
        The data folder (``gait/`` inside).

    Returns
    -------
    dict of str to tuple of ndarray of shape (h, w), bool
        Each sequence's silhouettes, every frame's largest component cut tight
        (:func:`recontour.models.load_silhouettes`).

    Raises
    ------
    FileNotFoundError
        If a sequence is not in ``data``.
    """
    from recontour.models import load_silhouettes

    root = Path(data)
    out: dict[str, tuple[Mask, ...]] = {}
    for name, (rel, _) in SEQUENCES.items():
        masks = tuple(s.mask.astype(bool) for s in load_silhouettes([root / rel]))
        if not masks:
            raise FileNotFoundError(f"no silhouettes in {root / rel}")
        out[name] = masks
    return out


def _figure(
    slot: Slot,
    k: int,
    group: str,
    sequences: Mapping[str, tuple[Mask, ...]],
) -> Figure:
    shirt, trousers = _COLOURS[k % len(_COLOURS)]
    if group == "figures":
        period = 16.0 if slot.view == "front" else 14.0
        return Walker(
            slot.view,
            slot.start,
            slot.height,
            slot.speed,
            period=period,
            phase=slot.first / 32.0,
            shirt=shirt,
            trousers=trousers,
            growth=slot.growth,
        )
    _, step = SEQUENCES[slot.sequence]
    return SilhouetteWalker(
        sequences[slot.sequence],
        slot.view,
        slot.start,
        slot.height,
        slot.speed,
        step=step,
        first=slot.first,
        # the side sequence faces left
        mirror=slot.view == "right",
        shirt=shirt,
        trousers=trousers,
        growth=slot.growth,
    )


def scenes(
    data: str | Path | None,
    *,
    groups: Sequence[str] = GROUPS,
    layouts: Sequence[str] | None = None,
    frames: int = _FRAMES,
) -> dict[tuple[str, str], Scene]:
    """Render the benchmark's scenes.

    Parameters
    ----------
    data : str or Path or None
        The data folder (needed for the ``real`` group only).
    groups : sequence of str, keyword-only
        Of :data:`GROUPS`.
    layouts : sequence of str, keyword-only
        Of :data:`LAYOUTS` (default all).
    frames : int, keyword-only
        Frames a scene (the first 6 empty, for the background subtractor).

    Returns
    -------
    dict of (group, layout) to Scene
        Deterministic: layout ``i`` is seeded ``i``, the same in both groups.

    Raises
    ------
    ValueError
        If a group or layout is unknown, or ``real`` is asked for without ``data``.
    """
    from recontour.evaluation import _pick

    names = _pick(layouts, list(LAYOUTS), "layout")
    _pick(groups, GROUPS, "group")
    sequences: dict[str, tuple[Mask, ...]] = {}
    if "real" in groups:
        if data is None:
            raise ValueError("the real group needs the data folder (gait/ inside)")
        sequences = held_out_sequences(data)
    out: dict[tuple[str, str], Scene] = {}
    for group in groups:
        for name in names:
            slots, poles = LAYOUTS[name]
            walkers = [_figure(s, k, group, sequences) for k, s in enumerate(slots)]
            seed = list(LAYOUTS).index(name)
            out[(group, name)] = make_scene(frames=frames, walkers=walkers, poles=poles, seed=seed)
    return out


def noisy_instances(
    scene: Scene, frame: int, amplitude: float, rng: np.random.Generator
) -> NDArray[np.uint16]:
    """A frame's instance masks (:meth:`recontour.walkers.Scene.instances`) with every outline
    moved in and out by a smooth random field, as an instance segmenter's are: each person's
    visible mask is where its signed distance to its outline plus the field (standard deviation
    ``amplitude`` px, correlated over about 4 px) is positive; the people are painted far to
    near (by their lowest row), so a nearer one keeps what both claim.

    Parameters
    ----------
    scene : recontour.walkers.Scene
    frame : int
    amplitude : float
        Px; 0 gives the exact masks.
    rng : numpy.random.Generator
        Drawn from once per person shown.

    Returns
    -------
    ndarray of shape (H, W), uint16
        Ids as :meth:`recontour.walkers.Scene.instances` gives them.
    """
    import cv2

    out = np.zeros(scene.background.shape[:2], np.uint16)
    people = sorted(scene.truth[frame], key=lambda p: int(np.nonzero(p.mask.any(axis=1))[0][-1]))
    for p in people:
        visible = p.visible.astype(np.uint8)
        inside = cv2.distanceTransform(visible, cv2.DIST_L2, 3)
        outside = cv2.distanceTransform(1 - visible, cv2.DIST_L2, 3)
        white = rng.standard_normal(visible.shape).astype(np.float32)
        field = np.asarray(cv2.GaussianBlur(white, (0, 0), 4.0), np.float64)
        field *= amplitude / max(float(field.std()), 1e-6)
        out[(inside - outside + field) > 0] = p.id + 1
    return out


def _track_options(config: Mapping[str, Any]) -> dict[str, Any]:
    from recontour.demo import DEMO_SETTINGS

    options = {**DEMO_SETTINGS, **config}
    if options.get("models") == "poses":
        from recontour.models import pose_models

        options["models"] = pose_models()
    return options


def _total(rows: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """:class:`recontour.walkers.SceneScore`'s counts (and the frames) summed over scenes; its
    shares and distances, which :func:`recontour.walkers.score` averages over a scene's pole
    frames found (its crossing frames recovered), averaged over all of them."""
    rows = list(rows)
    total: dict[str, Any] = {"frames": int(sum(r["frames"] for r in rows))}
    for f in dataclasses.fields(SceneScore):
        if f.type == "int":
            total[f.name] = int(sum(r[f.name] for r in rows))
        else:  # over the frames each is a mean over
            by = "crossing_recovered" if f.name.startswith("crossing_") else "pole_found"
            found = sum(r[by] for r in rows)
            weighted = sum(r[f.name] * r[by] for r in rows)
            total[f.name] = round(weighted / found, 3) if found else 0.0
    total["seconds"] = round(sum(r["seconds"] for r in rows), 2)
    return total


def evaluate_tracking(
    data: str | Path | None,
    out: str | Path | None = None,
    *,
    configs: Sequence[str] | None = None,
    groups: Sequence[str] = GROUPS,
    layouts: Sequence[str] | None = None,
    frames: int = _FRAMES,
    progress: bool = True,
    on_result: Callable[[str, str, str, dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Track every scene with every configuration and score it against the truth.

    Parameters
    ----------
    data : str or Path or None
        The data folder (``gait/`` inside); None for the ``figures`` group alone.
    out : str or Path, optional
        Folder for ``summary.json`` and ``summary.md`` (nothing written when None).
    configs : sequence of str, keyword-only
        Of :data:`CONFIGS` (default all).
    groups, layouts, frames
        As :func:`scenes`.
    progress : bool, keyword-only
        Show a progress bar.
    on_result : callable, keyword-only
        Called with (config, group, layout, score) after each run.

    Returns
    -------
    dict
        ``{"configs": {config: {group: {"scenes": {layout: score}, "total": score}}}, ...}``,
        each score :meth:`recontour.walkers.SceneScore.as_json` plus ``frames`` and ``seconds``.

    Raises
    ------
    ValueError
        If a configuration, group or layout is unknown.
    """
    from tqdm.auto import tqdm

    from recontour.evaluation import _pick
    from recontour.pipeline import FrameResult, track

    names = _pick(configs, list(CONFIGS), "configuration")
    rendered = scenes(data, groups=groups, layouts=layouts, frames=frames)
    report: dict[str, Any] = {
        "benchmark": "tracking",
        "frames": frames,
        "layouts": sorted({k[1] for k in rendered}, key=list(LAYOUTS).index),
        "groups": list(groups),
        "configs": {},
    }
    bar = tqdm(total=len(names) * len(rendered), desc="tracking", disable=not progress)
    for name in names:
        options = _track_options(CONFIGS[name])
        noise = float(options.pop("mask_noise", 0.0))
        per: dict[str, Any] = {}
        for (group, layout), scene in rendered.items():
            start = time.perf_counter()
            source: Sequence[Any] = scene.frames
            if options.get("instances"):
                rng = np.random.default_rng(list(LAYOUTS).index(layout))
                source = [
                    noisy_instances(scene, i, noise, rng) if noise else scene.instances(i)
                    for i in range(len(scene.frames))
                ]
            results: list[FrameResult] = list(track(source, **options))
            row = score(scene, results).as_json()
            row["frames"] = len(results)
            row["seconds"] = round(time.perf_counter() - start, 2)
            per.setdefault(group, {"scenes": {}})["scenes"][layout] = row
            if on_result is not None:
                on_result(name, group, layout, row)
            bar.update()
        for entry in per.values():
            entry["total"] = _total(entry["scenes"].values())
        report["configs"][name] = per
    bar.close()
    if out is not None:
        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "summary.json").write_text(json.dumps(report, indent=2) + "\n", "utf-8")
        (folder / "summary.md").write_text(markdown(report), "utf-8")
    return report


def _ratio(found: int, of: int) -> str:
    return f"{found}/{of}" if of else "-"


def _pair(recovered: float, observed: float, over: int) -> str:
    return f"{recovered:.1f} / {observed:.1f}" if over else "-"


def markdown(report: Mapping[str, Any]) -> str:
    """The report of :func:`evaluate_tracking` as Markdown tables: one row per configuration
    and group (totals over the layouts), then one per layout of the default configuration."""
    head = (
        "| {first} | group | pole found | at the pole | recovered / observed px | crossing found "
        "| crossing recovered / observed px | false alarms | id switches | fragments | fps |\n"
        + "|---" * 11
        + "|"
    )

    def row(label: str, group: str, s: Mapping[str, Any]) -> str:
        fps = s["frames"] / s["seconds"] if s["seconds"] else 0.0
        behind = _pair(
            s["crossing_recovery_error"], s["crossing_visible_error"], s["crossing_recovered"]
        )
        return (
            f"| {label} | {group} | {_ratio(s['pole_found'], s['pole_frames'])} "
            f"| {s['pole_located']:.2f} | {s['recovery_error']:.1f} / {s['visible_error']:.1f} "
            f"| {_ratio(s['crossing_found'], s['crossing_frames'])} | {behind} "
            f"| {_ratio(s['false_alarms'], s['clear_frames'])} | {s['id_switches']} "
            f"| {s['fragments']} | {fps:.0f} |"
        )

    lines = [
        "# The tracker on real people (recontour evaluate tracking)",
        "",
        f"{len(report['layouts'])} layouts ({', '.join(report['layouts'])}), "
        f"{report['frames']} frames each; `real`: held-out silhouette sequences, `figures`: "
        "the procedural figures on the same paths.",
        "",
        head.format(first="configuration"),
    ]
    for name, per in report["configs"].items():
        for group, entry in per.items():
            lines.append(row(name, group, entry["total"]))
    first = next(iter(report["configs"]), None)
    if first is not None:
        lines += ["", f"Per layout ({first}):", "", head.format(first="layout")]
        for group, entry in report["configs"][first].items():
            for layout, s in entry["scenes"].items():
                lines.append(row(layout, group, s))
    return "\n".join(lines) + "\n"
