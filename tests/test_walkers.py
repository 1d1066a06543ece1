"""The procedural walking-people scene and its truth."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from recontour.pipeline import FrameResult, Target
from recontour.walkers import PersonTruth, Scene, Walker, figure_parts, make_scene, score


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
