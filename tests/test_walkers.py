"""The procedural walking-people scene and its truth."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from recontour.pipeline import FrameResult, Target
from recontour.walkers import (
    PersonTruth,
    Scene,
    SilhouetteWalker,
    Walker,
    figure_parts,
    make_scene,
    score,
)


@pytest.fixture(scope="module")
def scene():  # type: ignore[no-untyped-def]
    return make_scene(frames=70, seed=3)


def test_deterministic() -> None:
    a = make_scene(frames=12, seed=5)
    b = make_scene(frames=12, seed=5)
    for fa, fb in zip(a.frames, b.frames, strict=True):
        np.testing.assert_array_equal(fa, fb)
    c = make_scene(frames=12, seed=6)
    assert not np.array_equal(a.frames[-1], c.frames[-1])


def test_warmup_frames_are_empty(scene) -> None:  # type: ignore[no-untyped-def]
    assert scene.truth[0] == []
    assert np.abs(scene.frames[0].astype(int) - scene.background.astype(int)).mean() < 3
    assert len(scene.truth[20]) == 3


def test_truth_is_consistent(scene) -> None:  # type: ignore[no-untyped-def]
    pole = scene.pole_mask()
    for people in scene.truth:
        for p in people:
            assert not (p.visible & ~p.mask).any()  # visible part of the whole
            assert not (p.visible & pole).any()  # nothing seen through the pole
            if p.pole_hidden > 0:
                assert "pole" in p.occluders
            _, _, w, h = p.bbox
            assert w > 0 and h > 0
    # the right walker is behind the pole around frame 48, hidden by a good share
    behind = next(p for p in scene.truth[48] if p.id == 0)
    assert behind.occluders == ("pole",) and 0.2 < behind.pole_hidden < 0.6
    # and the two side walkers cross: one hides part of the other
    crossing = [p for f in range(55, 70) for p in scene.truth[f] if "person:0" in p.occluders]
    assert crossing


def test_foreground_matches_the_rendered_frames(scene) -> None:  # type: ignore[no-untyped-def]
    i = 30
    fg = scene.foreground(i)
    diff = np.abs(scene.frames[i].astype(int) - scene.background.astype(int)).max(axis=2)
    assert (diff[fg] > 20).mean() > 0.7  # people differ from the background ...
    assert (diff[~fg] > 20).mean() < 0.01  # ... and nothing else does


def test_figure_views() -> None:
    for view in ("left", "right", "front"):
        parts = figure_parts(view, 100.0, 0.7)
        ys = [y for segs in parts.values() for (_, y0), (_, y1), _ in segs for y in (y0, y1)]
        assert -100 <= min(ys) < -85 and max(ys) <= 0.5  # feet on the ground, about 100 tall
    right = figure_parts("right", 100.0, 0.7)
    left = figure_parts("left", 100.0, 0.7)
    rx = [x for (x, _), _, _ in right["skin"]]
    lx = [x for (x, _), _, _ in left["skin"]]
    np.testing.assert_allclose(rx, [-x for x in lx])
    with pytest.raises(ValueError):
        Walker("back", (0.0, 0.0), 100.0, 1.0)


def test_writers(tmp_path: Path) -> None:
    s = make_scene(frames=10, warmup=2)
    video = s.write_video(tmp_path / "scene.mp4")
    cap = cv2.VideoCapture(str(video))
    n = 0
    while cap.read()[0]:
        n += 1
    assert n == 10
    masks = s.write_masks(tmp_path / "masks")
    assert len(list(masks.glob("*.png"))) == 10
    truth = s.write_truth(tmp_path / "truth.jsonl")
    rows = [json.loads(line) for line in truth.read_text().splitlines()]
    assert [r["frame"] for r in rows] == list(range(10))
    assert {"id", "view", "bbox", "hidden", "occluders", "contour"} <= set(rows[5]["people"][0])


def _box(x: int, w: int) -> np.ndarray:
    m = np.zeros((40, 60), bool)
    m[10:30, x : x + w] = True
    return m


def _region(mask: np.ndarray, id_: int, merged: tuple[int, ...] = ()) -> Target:
    ys, xs = np.nonzero(mask)
    x0, x1, y0, y1 = xs.min(), xs.max() + 1, ys.min(), ys.max() + 1
    c = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)
    return Target(
        id_, (x0, y0, x1 - x0, y1 - y0), "m", 0.0, False, [], c, c, np.zeros(4, bool), merged
    )


@pytest.mark.parametrize(
    ("merged", "after", "switches"),
    [
        ((1,), (0, 1), 0),  # B hidden in A's region, listed in it: both keep their tracks
        ((), (0, 1), 2),  # not listed: B's detection is A's track, then B's again
        ((1,), (1, 0), 2),  # listed, but the tracks come out swapped: two real switches
    ],
)
def test_identity_switches_follow_merged_regions(merged, after, switches) -> None:  # type: ignore[no-untyped-def]
    # Two people side by side; in frame 1 one region holds both, reported under A's track (0),
    # B (the larger share of it) listed or not in its merged_ids; in frame 2 they part again.
    a, b = _box(5, 15), _box(30, 25)
    people = [PersonTruth(0, "left", a, a), PersonTruth(1, "right", b, b)]
    empty = np.zeros((40, 60, 3), np.uint8)
    scene = Scene([empty] * 3, empty, [people] * 3, [])
    frames = [
        [_region(a, 0), _region(b, 1)],
        [_region(a | b | _box(5, 50), 0, merged)],
        [_region(a, after[0]), _region(b, after[1])],
    ]
    results = [FrameResult(i, t, empty[..., 0], empty) for i, t in enumerate(frames)]
    s = score(scene, results)
    assert s.id_switches == switches
    assert s.people_found == 2


def test_a_split_person_is_scored_once_on_the_largest_piece() -> None:
    # A person cut by a pole into two pieces tracked apart (ids 0 and 1, the larger first, then
    # the other way round): one pole frame per frame, on the larger piece, the other a fragment;
    # the larger piece's track changing is an identity switch, the smaller one's is not counted.
    person = _box(5, 40)
    pole = np.zeros_like(person)
    pole[:, 30:34] = True
    people = [PersonTruth(0, "front", person, person & ~pole, ("pole",), 0.1)]
    left, right = person & ~pole, person & ~pole
    left[:, 30:] = False
    right[:, :34] = False
    empty = np.zeros((40, 60, 3), np.uint8)
    scene = Scene([empty] * 2, empty, [people] * 2, [(30, 0, 4, 40)])
    frames = [[_region(left, 0), _region(right, 1)], [_region(left, 1), _region(right, 0)]]
    results = [FrameResult(i, t, empty[..., 0], empty) for i, t in enumerate(frames)]
    s = score(scene, results)
    assert (s.pole_frames, s.fragments, s.id_switches, s.people_found) == (2, 2, 1, 1)


# Real silhouette sequences as walkers


def _person(width: int = 20, height: int = 60, leg: int = 0) -> np.ndarray:
    """A blocky person, 1 px of margin around: a body and, from half-height, one leg stepping
    ``leg`` px forward (+x)."""
    m = np.zeros((height + 2, width + 2 + abs(leg)), bool)
    m[1 : height + 1, 1 : width + 1] = True
    if leg:
        m[height // 2 + 1 : height + 1, width + 1 - 6 : width + 1 + leg] = True
    return m


def test_silhouette_walker_paints_at_its_height_and_place() -> None:
    w = SilhouetteWalker((_person(),), "right", (100.0, 150.0), 90.0, 2.0)
    canvas = np.zeros((200, 300), np.uint8)
    w.paint(canvas, 5, mono=255)
    ys, xs = np.nonzero(canvas)
    # 5 frames at 2 px: feet at x 110, on the ground at y 150, 90 px tall, 30 px wide (20:60)
    assert abs(ys.max() + 1 - 150) <= 1 and abs(ys.max() + 1 - ys.min() - 90) <= 1
    assert abs(xs.mean() + 0.5 - 110) <= 1 and abs(np.ptp(xs) + 1 - 30) <= 1
    # in colour: skin at the top, trousers at the bottom
    rgb = np.zeros((200, 300, 3), np.uint8)
    w.paint(rgb, 5)
    assert tuple(rgb[ys.min() + 2, int(xs.mean())]) == (120, 150, 200)
    assert tuple(rgb[ys.max() - 2, int(xs.mean())]) == w.trousers


def test_silhouette_walker_centres_the_upper_body_and_mirrors() -> None:
    # the stepping leg widens the lower half; the upper body stays on the walker's x
    right = SilhouetteWalker((_person(leg=12),), "right", (100.0, 150.0), 60.0, 0.0)
    left = SilhouetteWalker((_person(leg=12),), "left", (100.0, 150.0), 60.0, 0.0, mirror=True)
    for w, sign in ((right, 1), (left, -1)):
        canvas = np.zeros((200, 300), np.uint8)
        w.paint(canvas, 0, mono=255)
        ys, xs = np.nonzero(canvas)
        upper = xs[ys < 110]
        assert abs(upper.mean() + 0.5 - 100) <= 1
        lower = xs[ys > 130]
        assert sign * (lower.mean() - upper.mean()) > 3  # the leg points the way it walks


def test_silhouette_walker_steps_through_its_sequence() -> None:
    masks = (_person(20), _person(30), _person(40))
    w = SilhouetteWalker(masks, "front", (50.0, 100.0), 60.0, 1.0, step=0.5, first=1)
    # frame 0 shows masks[1], frame 2 masks[2], frame 4 masks[0] again (cycling)
    assert [int(w.at(f)[3]) % 3 for f in (0, 1, 2, 3, 4)] == [1, 1, 2, 2, 0]
    widths = []
    for f in (0, 2, 4):
        canvas = np.zeros((200, 200), np.uint8)
        w.paint(canvas, f, mono=255)
        widths.append(int(np.ptp(np.nonzero(canvas)[1])) + 1)
    # the front walker grows (no growth given: the same height), widths follow the masks
    assert widths[1] > widths[0] > widths[2]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"masks": ()}, "masks is empty"),
        ({"masks": (np.zeros((5, 5), bool),)}, "masks\\[0\\] is not a 2-D mask"),
        ({"view": "back"}, "view must be"),
        ({"height": 0.0}, "height and step"),
        ({"step": 0.0}, "height and step"),
    ],
)
def test_silhouette_walker_rejects_bad_input(kwargs: dict[str, object], match: str) -> None:
    options: dict[str, object] = {
        "masks": (_person(),),
        "view": "left",
        "start": (0.0, 0.0),
        "height": 50.0,
        "speed": 1.0,
        **kwargs,
    }
    with pytest.raises(ValueError, match=match):
        SilhouetteWalker(**options)  # type: ignore[arg-type]


def test_scene_of_silhouette_walkers_has_consistent_truth() -> None:
    walkers = [
        SilhouetteWalker((_person(), _person(leg=10)), "right", (40.0, 200.0), 100.0, 3.0),
        SilhouetteWalker((_person(),), "left", (280.0, 190.0), 90.0, 3.0, mirror=True),
    ]
    scene = make_scene(frames=60, walkers=walkers, seed=2)
    pole = scene.pole_mask()
    behind = [p for f in scene.truth for p in f if p.occluders == ("pole",)]
    crossing = [p for f in scene.truth for p in f if "person:0" in p.occluders]
    assert behind and crossing
    for people in scene.truth:
        for p in people:
            assert not (p.visible & ~p.mask).any() and not (p.visible & pole).any()
    # what the frames show is the truth's foreground
    fg = scene.foreground(30)
    diff = np.abs(scene.frames[30].astype(int) - scene.background.astype(int)).max(axis=2)
    assert (diff[fg] > 20).mean() > 0.9 and (diff[~fg] > 20).mean() < 0.01
