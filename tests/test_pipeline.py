"""The tracking pipeline on a short generated scene with exact truth."""

from __future__ import annotations

import json
import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest

from recontour._geometry import cyclic_runs, signed_area
from recontour.cli import UserError
from recontour.models import PedestrianModel, pedestrian_models
from recontour.pipeline import (
    CONTACT_SHARE,
    JOIN_ASPECT,
    JOIN_STRAIGHT,
    JOIN_WIDTH,
    Pipeline,
    Region,
    SourceError,
    TrackConfig,
    Tracker,
    _ahead,
    _bridged,
    _bridges,
    _components,
    _confirmed,
    _depth_order,
    _fits,
    _gap,
    _inside,
    _instance_image,
    _instance_regions,
    _iou,
    _join,
    _on_bridge,
    _spanning,
    _straight,
    _union,
    clean_mask,
    foreground_regions,
    ground_order,
    instance_labels,
    join_fragments,
    read_source,
    run,
    track,
)
from recontour.walkers import Walker, make_scene, score

SETTINGS = {"learning_rate": 0.002}


@pytest.fixture(scope="module")
def scene():  # type: ignore[no-untyped-def]
    walkers = [
        Walker("right", (40.0, 206.0), 112.0, 3.0, period=14.0),
        Walker("left", (300.0, 190.0), 100.0, 2.0, period=14.0, shirt=(30, 150, 40)),
    ]
    return make_scene(frames=44, walkers=walkers, seed=1)


@pytest.fixture(scope="module")
def results(scene):  # type: ignore[no-untyped-def]
    return list(track(scene.frames, **SETTINGS))


def test_people_found_and_kept(scene, results) -> None:  # type: ignore[no-untyped-def]
    assert len(results) == len(scene.frames)
    s = score(scene, results)
    assert s.people == 2
    assert s.people_found == 2
    assert s.id_switches == 0  # through the pole and through their crossing (a merge)


def test_occlusion_found_when_and_where_the_pole_covers(scene, results) -> None:  # type: ignore[no-untyped-def]
    s = score(scene, results)
    assert s.pole_frames >= 5
    assert s.pole_found / s.pole_frames >= 0.6  # when
    assert s.pole_located > 0.1  # where: some of the occluded points found are at the pole
    # in most of the frames found, part of the occluded contour runs along the pole's edge
    x0, _, w, _ = scene.poles[0]
    at_pole = []
    for r in results:
        behind = [p for p in scene.truth[r.frame] if p.occluders == ("pole",)]
        for t in r.targets:
            if t.occluded and behind and t.bbox[0] <= x0 + w and t.bbox[0] + t.bbox[2] >= x0:
                xs = t.contour[t.occluded_points, 0]
                at_pole.append(bool(np.any((xs >= x0 - 3) & (xs <= x0 + w + 3))))
    assert at_pole and np.mean(at_pole) >= 0.6


def test_recovered_contours_keep_the_traced_outline(scene, results) -> None:  # type: ignore[no-untyped-def]
    # The recovered outline is the traced one (integer pixels, one step apart) wherever nothing
    # is occluded, and the whole of it when nothing is: not the 100 resampled points.
    clear = occluded = 0
    for r in results:
        for t in r.targets:
            rec = np.asarray(t.recovered)
            on_pixels = np.all(rec == np.round(rec), axis=1)
            if t.occluded:
                occluded += 1
                assert 0.0 < on_pixels.mean() < 1.0  # traced pixels and the spliced model
            else:
                clear += 1
                assert len(rec) > len(t.contour) and on_pixels.all()
                steps = np.abs(np.diff(np.vstack([rec, rec[:1]]), axis=0)).max(axis=1)
                assert steps.max() == 1
    assert clear and occluded


def test_an_occlusion_is_reported_once_the_track_confirms_it() -> None:
    tracker = Tracker(TrackConfig())
    mask = np.zeros((100, 200), np.uint8)
    mask[30:80, 10:30] = 255
    (region,) = foreground_regions(mask, min_area=10)
    track_ = tracker.new_track(region)
    found = [True, False, True, True, False, False, True]
    cfg = TrackConfig()  # 2 of the last 3 frames
    assert [_confirmed(track_, f, cfg) for f in found] == [
        False, False, True, True, False, False, False,
    ]  # fmt: skip
    raw = TrackConfig(confirm_frames=1, confirm_window=1)
    assert [_confirmed(tracker.new_track(region), f, raw) for f in found[:1]] == [True]
    for bad in ({"confirm_frames": 0}, {"confirm_frames": 4, "confirm_window": 3}):
        with pytest.raises(ValueError, match="confirm_frames must be at least 1"):
            TrackConfig(**bad)


def test_confirmation_removes_the_passing_false_alarms(scene, results) -> None:  # type: ignore[no-untyped-def]
    # Limbs that the average models do not explain come and go; the pole stays. Every frame's
    # detection as it is called 10 of the scene's 57 clear person-frames occluded.
    confirmed = score(scene, results)
    raw = score(scene, track(scene.frames, confirm_frames=1, confirm_window=1, **SETTINGS))
    assert confirmed.false_alarms <= 0.05 * confirmed.clear_frames
    assert raw.false_alarms > confirmed.false_alarms
    assert confirmed.pole_found >= raw.pole_found - 2


def _jittered(seed: int) -> list[PedestrianModel]:
    """The shipped models with every coordinate moved by up to 5e-4 of a model's height (what
    rounding the model file to three decimals does): a near tie between two models can flip."""
    rng = np.random.default_rng(seed)
    return [
        PedestrianModel(m.name, m.points + rng.uniform(-5e-4, 5e-4, m.points.shape), m.count)
        for m in pedestrian_models()
    ]


def test_near_tied_models_do_not_decide_an_occlusion(scene) -> None:  # type: ignore[no-untyped-def]
    # A left walker mid-stride matches right-standing and front-standing about equally (0.0447
    # and 0.0442); with the models jittered the front one wins, and its detection calls two
    # stretches of the clear walker's outline occluded, once a gait cycle (measured without the
    # tie rule: 6 and 5 false alarms of 57). With it, the detection of a near-tied model that
    # explains the region is taken.
    ties, single = [], []
    for seed in (2, 3):
        models = _jittered(seed)
        ties.append(score(scene, track(scene.frames, models=models, **SETTINGS)))
        single.append(score(scene, track(scene.frames, models=models, tie_margin=0.0, **SETTINGS)))
    for with_ties, without in zip(ties, single, strict=True):
        assert with_ties.false_alarms <= 0.05 * with_ties.clear_frames
        assert with_ties.pole_found >= without.pole_found - 1
        assert with_ties.pole_found / with_ties.pole_frames >= 0.6
    assert sum(s.false_alarms for s in single) > sum(s.false_alarms for s in ties)
    with pytest.raises(ValueError, match="tie_margin must be finite and at least 0"):
        TrackConfig(tie_margin=float("nan"))


def test_a_person_cut_by_the_pole_is_joined_across_it(scene, results) -> None:  # type: ignore[no-untyped-def]
    # A pole 14 px wide cuts a walker 35-40 px wide into pieces; with the pieces joined, the
    # tracked region spans the pole, and the hidden contour lies nearer the recovered one than
    # without (measured: 10.2 vs 17.2 px; the largest piece alone, 7 of 12 frames found).
    x0, _, w, _ = scene.poles[0]
    split = [t for r in results for t in r.targets if t.event == "split"]
    assert split
    assert all(t.contour[:, 0].min() < x0 and t.contour[:, 0].max() > x0 + w for t in split)
    joined = score(scene, results)
    alone = score(scene, track(scene.frames, join_gap=0.0, **SETTINGS))
    assert not [t for r in track(scene.frames, join_gap=0.0, **SETTINGS) for t in r.targets
                if t.event == "split"]  # fmt: skip
    assert joined.pole_found >= alone.pole_found
    assert joined.recovery_error < alone.recovery_error - 2.0
    with pytest.raises(ValueError, match="join_gap must be finite and at least 0"):
        TrackConfig(join_gap=-1.0)


def test_a_known_size_holds_the_models_to_the_person_s(scene, results) -> None:  # type: ignore[no-untyped-def]
    # Behind the pole a walker's region is a part of them (or their joined pieces); aligned at
    # the size the track saw them at alone, the models find the pole's cut in more frames and
    # the model's recovered contour lies nearer the hidden one, with no more false alarms
    # (measured: pole 9 -> 10 of 12, 10.2 -> 8.7 px, 0 of 57 either way).
    assert TrackConfig().known_size
    sized = score(scene, track(scene.frames, own_recovery=0, **SETTINGS))
    free_results = list(track(scene.frames, known_size=False, own_recovery=0, **SETTINGS))
    free = score(scene, free_results)
    assert all(t.size is None for r in free_results for t in r.targets)
    # Each target reports the size its models were aligned at, once its track had one: about
    # its outline's own size when it is alone, steady and not occluded (behind the pole the
    # outline is smaller: that is what the size is for).
    steady = [
        t
        for r in results
        for t in r.targets
        if t.size is not None and t.event is None and not t.occluded
    ]
    assert steady
    for t in steady:
        own = np.sqrt(abs(signed_area(t.contour)))
        assert 0.8 * own <= t.size <= 1.25 * own
        assert t.as_json()["size"] == round(t.size, 2)
    assert sized.pole_found >= free.pole_found
    assert sized.recovery_error < free.recovery_error - 1.0
    assert sized.false_alarms <= free.false_alarms


def test_own_outlines_recover_what_the_pole_hides(scene, results) -> None:  # type: ignore[no-untyped-def]
    # The walkers were seen whole before the pole: detected again against their own outlines,
    # the hidden contour lies nearer the recovered one than with the models (measured: 3.7
    # against 8.7 px) and nearer than the observed outline (7.8 px), and more of the flagged
    # points lie at the pole (0.73 against 0.32). Who is reported occluded is the same.
    assert TrackConfig().own_recovery > 0
    own = score(scene, results)
    model_results = list(track(scene.frames, own_recovery=0, **SETTINGS))
    model = score(scene, model_results)
    assert own.recovery_error < model.recovery_error - 2.0
    assert own.recovery_error < own.visible_error - 2.0
    assert own.pole_located > model.pole_located + 0.2
    changed = 0
    for a, b in zip(results, model_results, strict=True):
        for ta, tb in zip(a.targets, b.targets, strict=True):
            assert ta.occluded == tb.occluded
            np.testing.assert_array_equal(ta.contour, tb.contour)
            changed += int(not np.array_equal(ta.occluded_points, tb.occluded_points))
            assert ta.regions == cyclic_runs(ta.occluded_points)
    assert changed
    with pytest.raises(ValueError, match="own_recovery must be at least 0 and at most"):
        TrackConfig(own_recovery=30)


def test_the_own_veto_only_withdraws_reports(scene, results) -> None:  # type: ignore[no-untyped-def]
    # With own_veto a lone person's detection that their own outlines explain is not reported:
    # every target reported occluded with it is reported occluded without it, never the other
    # way (the confirmation counts the model's detections either way). This scene has no false
    # alarms to withdraw; the veto costs it pole frames (measured: 10 -> 7 of 12).
    assert not TrackConfig().own_veto
    vetoed = list(track(scene.frames, own_veto=True, **SETTINGS))
    withdrawn = 0
    for a, b in zip(results, vetoed, strict=True):
        for ta, tb in zip(a.targets, b.targets, strict=True):
            assert ta.id == tb.id
            assert ta.occluded or not tb.occluded
            if ta.occluded and not tb.occluded:
                withdrawn += 1
                assert not tb.merged_ids  # a merge is an occlusion
                assert not tb.occluded_points.any() and not tb.regions
    assert withdrawn
    assert score(scene, vetoed).false_alarms <= score(scene, results).false_alarms


def test_a_track_s_size_is_the_median_of_its_steady_frames() -> None:
    from recontour.pipeline import STEADY_SIZE_FRAMES, _kalman, _Track

    t = _Track(0, _kalman((0.0, 0.0)), (0, 0, 1, 1))
    for k, size in enumerate([10.0, 30.0, 11.0, 12.0]):
        assert t.steady_size(3) is None if k < STEADY_SIZE_FRAMES else t.steady_size(3) == 11.0
        t.steady_sizes.append(size)
    assert t.steady_size(3) == 12.0  # the last three: 30, 11, 12
    assert t.steady_size(4) == 11.5


def _cut_person(pole: slice) -> np.ndarray:
    person = np.zeros((140, 200), np.uint8)
    person[20:120, 40:80] = 255
    person[:, pole] = 0
    return person


def test_join_fragments_bridges_straight_parallel_gaps_only() -> None:
    box, size, area = (40.0, 20.0, 40.0, 100.0), (52.0, 130.0), 4000.0
    joined, bridges = join_fragments(
        _cut_person(slice(55, 67)), [box], [size], [area], [20], min_area=20
    )
    assert bridges.sum() == 100 * 12 and bridges[20:120, 55:67].all()
    assert (joined[20:120, 40:80] == 255).all() and (joined[:20] == 0).all()
    # a speck in the gap (too small to join) stays foreground, not bridge
    specked = _cut_person(slice(55, 67))
    specked[60:63, 60:63] = 255
    _, bridges = join_fragments(specked, [box], [size], [area], [20], min_area=20)
    assert bridges.sum() == 100 * 12 - 9 and not bridges[60:63, 60:63].any()
    # a slanted pole: straight, parallel edges still
    slanted = np.zeros((140, 200), np.uint8)
    slanted[20:120, 40:80] = 255
    for y in range(140):
        slanted[y, 52 + y // 10 : 62 + y // 10] = 0
    _, bridges = join_fragments(slanted, [box], [size], [area], [20], min_area=20)
    assert bridges.sum() == 100 * 10
    # two discs, one above the other: the gap between them is no occluder's
    discs = np.zeros((140, 200), np.uint8)
    yy, xx = np.mgrid[:140, :200]
    discs[(yy - 45) ** 2 + (xx - 60) ** 2 <= 15**2] = 255
    discs[(yy - 80) ** 2 + (xx - 60) ** 2 <= 15**2] = 255
    _, bridges = join_fragments(
        discs, [(45.0, 30.0, 30.0, 65.0)], [(40.0, 85.0)], [area], [20], min_area=20
    )
    assert not bridges.any()
    # the same with straight, parallel edges: joined
    bars = np.zeros((140, 200), np.uint8)
    bars[30:45, 45:75] = bars[56:95, 45:75] = 255
    _, bridges = join_fragments(
        bars, [(45.0, 30.0, 30.0, 65.0)], [(40.0, 85.0)], [area], [20], min_area=20
    )
    assert bridges.sum() == 11 * 30
    # two people side by side, as wide as tall: not one person standing upright
    wide = np.zeros((140, 200), np.uint8)
    wide[40:100, 40:100] = 255
    wide[:, 66:74] = 0
    _, bridges = join_fragments(
        wide, [(40.0, 40.0, 60.0, 60.0)], [(80.0, 80.0)], [area], [20], min_area=20
    )
    assert not bridges.any()


@pytest.mark.parametrize(
    "boxes, sizes, areas, gaps",
    [
        ([(40.0, 20.0, 40.0, 100.0)], [(52.0, 130.0)], [4000.0], [8]),  # gap wider than 8 px
        ([(40.0, 20.0, 40.0, 100.0)], [(30.0, 130.0)], [4000.0], [20]),  # wider than the person
        ([(40.0, 20.0, 40.0, 100.0)], [(52.0, 130.0)], [2000.0], [20]),  # more pixels than they had
        ([(40.0, 20.0, 15.0, 100.0), (67.0, 20.0, 13.0, 100.0)], [(52.0, 130.0)] * 2, [4000.0] * 2,
         [20] * 2),  # each piece is a person of its own
        ([(40.0, 20.0, 40.0, 100.0)] * 2, [(52.0, 130.0)] * 2, [4000.0] * 2, [20] * 2),  # a merge
        ([(40.0, 20.0, 40.0, 100.0)], [(52.0, 130.0)], [4000.0], [0]),  # joining off
    ],
)  # fmt: skip
def test_join_fragments_leaves_what_is_not_one_person_s_pieces(boxes, sizes, areas, gaps) -> None:  # type: ignore[no-untyped-def]
    mask = _cut_person(slice(55, 67))
    joined, bridges = join_fragments(mask, boxes, sizes, areas, gaps, min_area=20)
    assert not bridges.any() and (joined == mask).all()


def test_pieces_no_one_tracks_are_joined_in_pairs() -> None:
    cut = _cut_person(slice(55, 67))  # 15 and 13 columns, 100 rows, 12 px apart
    _, none = join_fragments(cut, [], [], [], [], min_area=20)
    joined, bridges = join_fragments(cut, [], [], [], [], min_area=20, pair_gap=0.5)
    assert not none.any() and bridges.sum() == 100 * 12 and bridges[20:120, 55:67].all()
    assert (joined[20:120, 40:80] == 255).all()
    # two tracks, one on each piece: joined, and _join says whose pieces they were
    halves = [(40.0, 20.0, 15.0, 100.0), (67.0, 20.0, 13.0, 100.0)]
    sizes, areas = [(20.0, 130.0)] * 2, [1500.0] * 2
    _, b, groups = _join(
        _components(cut), halves, sizes, areas, [6.0] * 2, min_area=20, pair_gap=0.5
    )
    assert b.sum() == 100 * 12 and groups == [((0, 1), 4000)]
    _, _, alone = _join(_components(cut), [], [], [], [], min_area=20, pair_gap=0.5)
    assert alone == []
    # too far apart for the pieces' pixels (0.2 x sqrt(2800) = 10.6 px < 12)
    _, far = join_fragments(cut, [], [], [], [], min_area=20, pair_gap=0.2)
    assert not far.any()
    # legs apart below the pole: the wider runs (background beside the pole) stay open
    legs = cut.copy()
    legs[80:120, 50:55] = legs[80:120, 67:72] = 0  # 22 px between the legs, 40 rows
    _, b = join_fragments(legs, [], [], [], [], min_area=20, pair_gap=0.5)
    assert b.sum() == 60 * 12 and b[20:80, 55:67].all() and not b[80:].any()
    # ... unless they are most of the shorter piece's height: not one occluder's edges
    _, b = join_fragments(_short_bridge(), [], [], [], [], min_area=20, pair_gap=0.5)
    assert not b.any()
    # a wavy gap is no occluder's; two people side by side are not upright together
    wavy = cut.copy()
    for y in range(20, 120):
        wavy[y, 55 - 6 + abs((y % 12) - 6) : 55] = 0
    _, b = join_fragments(wavy, [], [], [], [], min_area=20, pair_gap=0.5)
    assert not b.any()
    wide = np.zeros((140, 200), np.uint8)
    wide[40:100, 40:100] = 255
    wide[:, 66:74] = 0
    _, b = join_fragments(wide, [], [], [], [], min_area=20, pair_gap=0.5)
    assert not b.any()


def _short_bridge() -> np.ndarray:
    """Two pieces 100 rows tall side by side whose facing edges are 12 px apart on 40 rows
    and 20 px apart on the other 60."""
    mask = np.zeros((140, 200), np.uint8)
    mask[20:120, 40:55] = 255
    mask[20:120, 75:88] = 255
    mask[20:60, 67:75] = 255
    return mask


def test_bridges_that_span_a_region_are_known_occlusions() -> None:
    bridges = np.zeros((140, 200), bool)
    bridges[20:80, 55:67] = True  # 60 of the box's 100 rows
    assert _spanning((40, 20, 40, 100), bridges)
    assert not _spanning((40, 20, 40, 130), bridges)  # 60 of 130
    legs = np.zeros((140, 200), bool)
    legs[100:106, 45:75] = True  # between the legs: 30 of 40 columns, 6 of 100 rows
    assert not _spanning((40, 20, 40, 100), legs)
    assert not _spanning((100, 20, 40, 100), bridges)  # elsewhere
    points = np.array([[60.0, 50.0], [54.4, 50.0], [67.2, 30.0], [52.0, 50.0], [60.0, 81.6]])
    assert _on_bridge(points, bridges).tolist() == [True, True, True, False, False]
    corner = np.array([[-5.0, -5.0], [500.0, 500.0]])  # off the frame: clipped, not an error
    assert _on_bridge(corner, bridges).tolist() == [False, False]


def test_a_track_on_a_piece_of_a_person_is_absorbed() -> None:
    outline = np.array([[0.0, 0.0], [13.0, 0.0], [13.0, 100.0], [0.0, 100.0]])

    def tracker_with(confirmed: set[int]) -> tuple[Tracker, list[Any]]:
        t = Tracker(TrackConfig())
        regions = [
            Region(k, (40 + 27 * k, 20, 13, 100), 1300, (47.0 + 27 * k, 70.0), outline)
            for k in (0, 1)
        ]
        tracks = [t.new_track(r) for r in regions]
        for person, r in zip(tracks, regions, strict=True):
            for _ in range(4 if person.id == 0 else 2):
                t.update(person, r, merged=False)
                person.person_frames += 1
            person.steady_sizes.append(36.0)
        t.people = confirmed
        return t, tracks

    # the younger, unconfirmed track ends; the other's history (a piece's) starts again
    t, (old, young) = tracker_with({0})
    t.absorb([old, young], 2700)
    assert t.tracks == [old] and old.areas == [] and old.steady_sizes == []
    # not much larger than the track's piece: its history stays
    t, (old, young) = tracker_with({0})
    t.absorb([old, young], 1500)
    assert t.tracks == [old] and old.areas == [1300] * 4 and old.steady_sizes == [36.0]
    # neither confirmed yet: the longer tracked goes on
    t, (old, young) = tracker_with(set())
    t.absorb([young, old], 2700)
    assert t.tracks == [old]
    # two confirmed people in one region are a merge: both go on
    t, (old, young) = tracker_with({0, 1})
    t.absorb([old, young], 2700)
    assert t.tracks == [old, young] and old.areas == [1300] * 4


def test_exact_masks_give_the_same_people(scene) -> None:  # type: ignore[no-untyped-def]
    masks = [scene.foreground(i).astype(np.uint8) * 255 for i in range(len(scene.frames))]
    results = list(track(masks, open_size=0, close_size=0))
    assert score(scene, results).people_found == 2


def test_instance_labels_are_ids_colours_or_one_mask() -> None:
    grey = np.array([[0, 3], [1000 * 2 + 7, 0]], np.uint16)  # MOTS: class 2, instance 7
    assert instance_labels(grey).tolist() == [[0, 3], [2007, 0]]
    colour = np.zeros((1, 3, 3), np.uint8)
    colour[0, 1] = (1, 2, 3)  # BGR
    colour[0, 2] = (3, 2, 1)
    assert instance_labels(colour).tolist() == [[0, 3 * 65536 + 2 * 256 + 1, 65536 + 2 * 256 + 3]]
    rgba = np.concatenate([colour, np.full((1, 3, 1), 255, np.uint8)], axis=2)
    assert instance_labels(rgba).tolist() == instance_labels(colour).tolist()  # alpha ignored
    assert instance_labels(np.array([[True, False]])).tolist() == [[1, 0]]
    with pytest.raises(TypeError, match="integer ids"):
        instance_labels(np.zeros((4, 4), np.float32))
    with pytest.raises(ValueError, match="negative"):
        instance_labels(np.array([[0, -2]]))
    with pytest.raises(ValueError, match="shape"):
        instance_labels(np.zeros((2, 2, 2), np.uint8))


def test_instances_are_drawn_each_in_a_colour_of_its_own() -> None:
    labels = np.zeros((4, 6), np.int64)
    labels[:, 1] = 1
    labels[:, 2] = 2
    labels[:, 3:5] = 70000  # a colour-coded id
    image = _instance_image(labels)
    assert image.shape == (4, 6, 3) and image.dtype == np.uint8
    assert (image[labels == 0] == 0).all()
    colours = {k: tuple(image[labels == k][0]) for k in (1, 2, 70000)}
    assert len(set(colours.values())) == 3 and (0, 0, 0) not in colours.values()
    for k, c in colours.items():  # one colour an id
        assert (image[labels == k] == c).all()


def test_instance_regions_bridge_a_person_s_pieces_and_see_contacts() -> None:
    labels = np.zeros((160, 200), np.int64)
    labels[20:140, 10:50] = 3  # a person ...
    labels[:, 22:30] = 0  # ... cut in two by a pole 8 px wide
    labels[30:130, 80:110] = 5  # two people side by side, one pixel apart
    labels[30:130, 111:140] = 7
    labels[40:90, 170:190] = 9  # alone
    cfg = TrackConfig(min_area=50, join_min_area=50)
    found = _instance_regions(labels, cfg)
    regions, bridges = found.regions, found.bridges
    by_id = {r.label: r for r in regions}
    assert sorted(by_id) == [3, 5, 7, 9]
    assert [r.area for r in regions] == sorted((r.area for r in regions), reverse=True)
    assert by_id[3].bbox == (10, 20, 40, 120)  # one region across the pole
    assert by_id[3].area == 40 * 120
    assert bridges.sum() == 8 * 120 and bridges[20:140, 22:30].all()
    assert found.contacts == {5: {7}, 7: {5}}
    assert found.rows[3] == (20, 140) and found.rows[9] == (40, 90)
    for r in regions:  # every contour on its own instance, in frame coordinates
        xy = np.round(r.contour).astype(int)
        on = labels[xy[:, 1], xy[:, 0]]
        assert ((on == r.label) | bridges[xy[:, 1], xy[:, 0]]).all()
    # without joins the larger piece alone is the person
    found = _instance_regions(labels, replace(cfg, join_gap=0.0))
    regions, bridges = found.regions, found.bridges
    assert not bridges.any()
    assert {r.label: r.bbox for r in regions}[3] == (30, 20, 20, 120)
    # a wavy gap is not an occluder's: no bridge
    wavy = np.zeros((160, 200), np.int64)
    wavy[20:140, 10:50] = 4
    for y in range(20, 140):
        x = 26 + (y // 6) % 2 * 4
        wavy[y, x : x + 6] = 0
    found = _instance_regions(wavy, cfg)
    assert not found.bridges.any() and len(found.regions) == 1
    assert _instance_regions(np.zeros((10, 10), np.int64), cfg).regions == []


def test_instances_track_every_person_under_their_id(scene, results) -> None:  # type: ignore[no-untyped-def]
    frames = [scene.instances(i) for i in range(len(scene.frames))]
    found = list(track(frames, instances=True))
    s = score(scene, found)
    assert (s.people_found, s.id_switches, s.fragments) == (2, 0, 0)
    assert s.pole_frames >= 5 and s.pole_found / s.pole_frames >= 0.6
    assert s.false_alarms <= score(scene, results).false_alarms
    events = set()
    for result in found:
        visible = {p.id + 1: p.visible for p in scene.truth[result.frame]}
        for t in result.targets:
            assert t.id in visible and not t.merged_ids
            xy = np.clip(np.round(t.contour).astype(int), 0, [319, 239])
            assert visible[t.id][xy[:, 1], xy[:, 0]].mean() > 0.5  # the outline of its own
            events.add(t.event)
    assert "merge" not in events


def test_a_pipeline_fed_frame_by_frame_is_track(scene, results) -> None:  # type: ignore[no-untyped-def]
    def same(a: Any, b: Any) -> None:
        assert a.frame == b.frame and a.rejected == b.rejected
        assert len(a.targets) == len(b.targets)
        for s, t in zip(a.targets, b.targets, strict=True):
            assert (s.id, s.bbox, s.model, s.occluded, s.event) == (
                t.id,
                t.bbox,
                t.model,
                t.occluded,
                t.event,
            )
            assert np.array_equal(s.recovered, t.recovered)
            assert np.array_equal(s.occluded_points, t.occluded_points)

    pipeline = Pipeline(**SETTINGS)
    for frame, expected in zip(scene.frames, results, strict=True):
        same(pipeline.process(frame), expected)
    labels = [scene.instances(i) for i in range(len(scene.frames))]
    pipeline = Pipeline(instances=True)
    for frame, expected in zip(labels, track(labels, instances=True), strict=True):
        same(pipeline.process(frame), expected)
    with pytest.raises(TypeError, match="integer ids"):
        Pipeline(instances=True).process(np.zeros((8, 8)))


def test_mots_ids_keep_one_class(scene) -> None:  # type: ignore[no-untyped-def]
    plain = [scene.instances(i).astype(np.int64) for i in range(len(scene.frames))]
    mots = []
    for labels in plain:
        frame = np.where(labels > 0, 2000 + labels, 0)  # pedestrians: class 2
        car, ignored = np.zeros_like(frame, bool), np.zeros_like(frame, bool)
        car[200:230, 10:120] = True  # a car behind them, and a region to ignore
        ignored[0:20, 280:320] = True
        frame[car & (labels == 0)] = 1001
        frame[ignored & (labels == 0)] = 10000
        mots.append(frame)
    kept = list(track(mots, instances=True, instance_class=2))
    for a, b in zip(kept, track(plain, instances=True), strict=True):
        assert [t.id - 2000 for t in a.targets] == [t.id for t in b.targets]
        for s, t in zip(a.targets, b.targets, strict=True):
            assert s.occluded == t.occluded and np.array_equal(s.recovered, t.recovered)
    with pytest.raises(ValueError, match="instance_class"):
        TrackConfig(instance_class=-1)


def test_people_in_contact_are_ordered_by_their_lowest_rows() -> None:
    labels = np.zeros((200, 200), np.int64)
    labels[20:150, 20:60] = 1  # behind: its lowest row is higher in the picture
    labels[30:170, 60:100] = 2  # in front, touching it
    labels[40:150, 140:170] = 3  # beside 4, their lowest rows 1 px apart: no order
    labels[40:151, 170:190] = 4
    cfg = TrackConfig(min_area=50)
    pairs = ground_order(labels, config=cfg)
    assert pairs == [(1, 2)]
    order = _depth_order(_instance_regions(labels, cfg), pairs)
    assert sorted(order) == [1, 2]
    ring = np.ones((3, 3), np.uint8)
    in_front, behind = order[1]
    assert behind is None and in_front is not None
    assert np.array_equal(in_front, cv2.dilate((labels == 2).astype(np.uint8), ring) > 0)
    in_front, behind = order[2]
    assert in_front is None and behind is not None
    assert np.array_equal(behind, cv2.dilate((labels == 1).astype(np.uint8), ring) > 0)
    assert _depth_order(_instance_regions(labels, cfg), []) == {}
    labels[30:200, 60:100] = 2  # reaching the frame's bottom: its lowest row unknown
    assert ground_order(labels, config=cfg) == []


def test_instances_that_touch_are_contacts_not_merges() -> None:
    walkers = [
        Walker("right", (100.0, 206.0), 112.0, 4.0, period=14.0),
        Walker("left", (230.0, 196.0), 100.0, 4.0, period=14.0, shirt=(30, 150, 40)),
    ]
    crossing = make_scene(frames=30, walkers=walkers, seed=1, poles=[])
    crossing_frames = [crossing.instances(i) for i in range(30)]
    found = list(track(crossing_frames, instances=True))
    s = score(crossing, found)
    assert (s.people_found, s.id_switches, s.fragments) == (2, 0, 0)
    assert s.crossing_frames >= 3 and s.crossing_found / s.crossing_frames >= 0.6
    # the one behind is recovered nearer the outline the other hides than the observed one
    assert s.crossing_recovered >= 3
    assert s.crossing_recovery_error < 0.7 * s.crossing_visible_error
    for result in found:
        people = crossing.truth[result.frame]
        hidden = any("person" in o for p in people for o in p.occluders)
        apart = (
            len(people) == 2
            and not (
                cv2.dilate(people[0].visible.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(
                    bool
                )
                & people[1].visible
            ).any()
        )
        for t in result.targets:
            if hidden:  # the one behind is in contact; the one in front is alone (its own outline)
                assert t.event == ("contact" if t.id == 2 else None), result.frame
            if apart:
                assert t.event is None, result.frame
    # the one behind (nearer the horizon: walker 1) is found occluded where it meets the one
    # in front, and only there; without the ground's order, in fewer frames
    behind = [
        (r, t)
        for r in found
        for t in r.targets
        if t.id == 2
        and t.occluded
        and any("person" in o for p in crossing.truth[r.frame] for o in p.occluders)
    ]
    assert len(behind) >= 6
    shared = 0
    for r, t in behind:
        front = next(p for p in crossing.truth[r.frame] if p.id == 0).visible
        near = cv2.dilate(front.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        xy = np.round(t.contour).astype(int)
        at_front = near[xy[:, 1], xy[:, 0]]
        if at_front.mean() >= CONTACT_SHARE:  # an outline shared with the one in front
            shared += 1
            assert (t.occluded_points == at_front).all(), r.frame
    assert shared >= 5
    unordered = list(track(crossing_frames, instances=True, ground_order=False))
    assert sum(t.id == 2 and t.occluded for r in unordered for t in r.targets) < len(behind)


def test_clean_mask_drops_shadows_and_specks() -> None:
    mask = np.zeros((60, 60), np.uint8)
    mask[10:50, 20:35] = 255
    mask[40:50, 35:55] = 127  # a shadow
    mask[2, 2] = 255  # a speck
    mask[25, 27] = 0  # a hole
    cleaned = clean_mask(mask, TrackConfig())
    assert cleaned[45, 50] == 0 and cleaned[2, 2] == 0 and cleaned[25, 27] == 255
    regions = foreground_regions(cleaned, min_area=100)
    assert len(regions) == 1 and regions[0].bbox == (20, 10, 15, 40)
    assert foreground_regions(cleaned, min_area=10_000) == []


def test_tracker_keeps_identity_of_a_moving_blob() -> None:
    tracker = Tracker(TrackConfig())
    ids = []
    for k in range(8):
        mask = np.zeros((100, 200), np.uint8)
        mask[30:80, 10 + 8 * k : 30 + 8 * k] = 255
        (region,) = foreground_regions(mask, min_area=10)
        (group,) = tracker.associate([region])
        track_ = group[0] if group else tracker.new_track(region)
        tracker.update(track_, region, merged=False)
        tracker.end_frame({track_.id})
        ids.append(track_.id)
    assert ids == [0] * 8
    # the Kalman filter learnt the motion: 8 px per frame
    assert tracker.tracks[0].state[2] == pytest.approx(8.0, abs=1.5)


def test_jsonl_schema_and_summary(scene, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    summary = run(scene.frames[:30], tmp_path, progress=False, **SETTINGS)
    lines = (tmp_path / "tracks.jsonl").read_text(encoding="utf-8").splitlines()
    assert len(lines) == 30 == summary.frames
    keys = {"id", "bbox", "model", "dissimilarity", "occluded", "regions", "contour", "recovered"}
    seen = 0
    for i, line in enumerate(lines):
        row = json.loads(line)
        assert row["frame"] == i
        for t in row["targets"]:
            seen += 1
            assert keys <= set(t)
            assert isinstance(t["id"], int)
            assert len(t["bbox"]) == 4 and all(isinstance(v, int) for v in t["bbox"])
            assert t["model"] in {
                "front-standing",
                "front-walking",
                "left-standing",
                "left-walking",
                "right-standing",
                "right-walking",
            }
            assert isinstance(t["dissimilarity"], float)
            assert isinstance(t["occluded"], bool)
            assert all(len(p) == 2 for p in t["contour"]) and len(t["contour"]) >= 3
            assert all(len(p) == 2 for p in t["recovered"])
            for start, stop in t["regions"]:
                assert 0 <= start < len(t["contour"]) and 0 <= stop <= len(t["contour"])
            assert t["occluded"] == bool(t["regions"])
    assert seen > 20
    doc = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert {"frames", "people", "occluded_detections", "fps"} <= set(doc)
    assert doc["people"] >= 1 and doc["fps"] > 0
    assert (tmp_path / "annotated.mp4").stat().st_size > 0


def test_bad_sources(tmp_path: Path) -> None:
    with pytest.raises(SourceError, match="no such file"):
        next(read_source(tmp_path / "missing.mp4"))
    empty = tmp_path / "empty.mp4"
    empty.write_bytes(b"")
    with pytest.raises(SourceError):
        next(read_source(empty))
    (tmp_path / "nomasks").mkdir()
    with pytest.raises(SourceError, match="no mask images"):
        next(read_source(tmp_path / "nomasks"))
    with pytest.raises(SourceError, match="no instance masks"):
        next(read_source(tmp_path / "nomasks", instances=True))
    with pytest.raises(SourceError, match="--instances needs a folder"):
        next(read_source(empty, instances=True))
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(UserError, match="cannot"):
        run([np.zeros((20, 20), np.uint8)], blocker, progress=False)


def test_frames_ahead_keep_their_order_and_their_thread() -> None:
    threads: set[int] = set()

    def work(i: int) -> int:
        threads.add(threading.get_ident())
        return i * i

    assert list(_ahead(range(50), work, 2)) == [i * i for i in range(50)]
    assert len(threads) == 1 and threading.get_ident() not in threads
    assert list(_ahead([], work, 2)) == []


def test_frames_ahead_raise_where_the_source_fails_and_stop_when_closed() -> None:
    def source():  # type: ignore[no-untyped-def]
        yield 1
        yield 2
        raise SourceError("broken at the third frame")

    got = []
    with pytest.raises(SourceError, match="third frame"):
        for value in _ahead(source(), lambda i: i, 1):
            got.append(value)
    assert got == [1, 2]

    closed = threading.Event()

    def endless():  # type: ignore[no-untyped-def]
        try:
            i = 0
            while True:
                yield i
                i += 1
        finally:
            closed.set()

    workers: set[int] = set()

    def noted(i: int) -> int:
        workers.add(threading.get_ident())
        return i

    it = _ahead(endless(), noted, 2)
    assert [next(it) for _ in range(3)] == [0, 1, 2]
    time.sleep(0.3)  # the queue full, the worker waiting to put one more
    it.close()  # type: ignore[attr-defined]
    assert closed.wait(2.0)
    assert len(workers) == 1 and not workers & {t.ident for t in threading.enumerate()}


def test_frames_ahead_in_a_daemon_thread_or_none_and_never_short() -> None:
    def where(i: int) -> int:
        return threading.get_ident()

    here = threading.get_ident()
    assert set(_ahead(range(5), where, 0)) == {here}  # depth 0: no thread
    ahead = _ahead(range(5), where, 1)
    first = next(ahead)
    (worker,) = [t for t in threading.enumerate() if t.ident == first]
    assert first != here and worker.name == "recontour-frames" and worker.daemon
    assert set(ahead) == {first}
    # None is a result like any other, and a consumer slower than the worker misses nothing
    assert list(_ahead([None, None, 3], lambda v: v, 2)) == [None, None, 3]
    got = []
    for value in _ahead(range(4), lambda v: v, 1):
        time.sleep(0.25)
        got.append(value)
    assert got == [0, 1, 2, 3]


def test_a_bad_video_is_still_refused_before_the_first_frame(tmp_path: Path) -> None:
    bad = tmp_path / "bad.mp4"
    bad.write_bytes(b"not a video")
    with pytest.raises(SourceError, match=r"cannot open|no video frames"):
        next(track(bad))


def test_bridges_are_the_background_runs_between_two_pieces_up_to_the_gap() -> None:
    labels = np.array(
        [
            [2, 2, 0, 0, 0, 1, 1],  # a gap of 3 between 2 and 1: keyed (1, 2), from its first pixel
            [1, 0, 1, 0, 0, 0, 0],  # one piece on both sides: no bridge
            [1, 2, 0, 0, 0, 0, 3],  # touching pieces: nothing between them; 2 and 3 are 4 apart
            [0, 0, 3, 0, 4, 0, 0],  # a gap of one pixel
        ],
        np.int32,
    )
    assert _bridges(labels, 3) == {(1, 2): [(0, 2, 5)], (3, 4): [(3, 3, 4)]}
    assert _bridges(labels, 4) == {(1, 2): [(0, 2, 5)], (2, 3): [(2, 2, 6)], (3, 4): [(3, 3, 4)]}
    assert _bridges(labels, 2) == {(3, 4): [(3, 3, 4)]}
    assert _bridges(labels, 0) == {}


def test_straight_bridges_need_three_rows_even_lengths_and_straight_ends() -> None:
    pole = [(r, 10, 20) for r in range(5)]
    assert _straight(pole)
    assert _straight(pole[:3]) and not _straight(pole[:2])
    leaning = [(r, 10 + r, 20 + r) for r in range(5)]  # a slanted pole is straight too
    assert _straight(leaning)
    wider = [(r, 10, 20 + (r == 4) * (int(JOIN_WIDTH) + 1)) for r in range(5)]
    assert not _straight(wider)
    bent = int(JOIN_STRAIGHT * 4) + 2
    ragged = [(r, 10 + (r % 2) * bent, 20 + (r % 2) * bent) for r in range(6)]
    assert not _straight(ragged)


def test_box_overlaps_and_gaps() -> None:
    a = (0.0, 0.0, 10.0, 10.0)
    assert _iou(a, a) == 1.0
    assert _iou(a, (5.0, 0.0, 10.0, 10.0)) == pytest.approx(50 / 150)  # half along x
    assert _iou(a, (0.0, 5.0, 10.0, 10.0)) == pytest.approx(50 / 150)  # half along y
    assert _iou(a, (2.0, 2.0, 4.0, 6.0)) == pytest.approx(24 / 100)  # nested
    assert _iou((0.0, 0.0, 4.0, 2.0), (0.0, 0.0, 2.0, 4.0)) == pytest.approx(4 / 12)
    for apart in ((20.0, 0.0, 10.0, 10.0), (0.0, 20.0, 10.0, 10.0), (10.0, 0.0, 5.0, 5.0)):
        assert _iou(a, apart) == 0.0 and _inside(a, apart) == 0.0
    assert _iou((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)) == 0.0
    assert _inside((2.0, 2.0, 1.0, 1.0), a) == 1.0
    assert _inside(a, (5.0, 5.0, 10.0, 10.0)) == pytest.approx(0.25)
    assert _inside(a, (5.0, 0.0, 2.0, 10.0)) == pytest.approx(0.2)
    assert _inside((0.0, 0.0, 0.0, 5.0), a) == 0.0  # no area: nothing of it inside
    assert _inside((0.0, 0.0, 5.0, 0.0), a) == 0.0
    assert _iou((0.0, 0.0, 0.5, 0.5), (0.0, 0.0, 0.5, 0.5)) == 1.0  # sub-pixel boxes too
    # gaps: the larger of the two axes', 0 where the boxes overlap; boxes not square
    b = (0.0, 0.0, 4.0, 8.0)
    assert _gap(b, (10.0, 0.0, 2.0, 2.0)) == 6.0  # right of it
    assert _gap((10.0, 0.0, 2.0, 2.0), b) == 6.0  # left
    assert _gap(b, (0.0, 11.0, 2.0, 3.0)) == 3.0  # below
    assert _gap((0.0, 11.0, 2.0, 3.0), b) == 3.0  # above
    assert _gap(b, (7.0, 20.0, 1.0, 1.0)) == 12.0  # both ways: the larger
    assert _gap(b, (1.0, 1.0, 1.0, 1.0)) == 0.0
    assert _gap(b, (4.0, 3.0, 1.0, 1.0)) == 0.0  # touching
    assert _gap((2.0, 5.0, 4.0, 8.0), (10.0, 5.0, 2.0, 2.0)) == 4.0  # not at the origin
    assert _union((0.0, 2.0, 3.0, 10.0), (4.0, 0.0, 2.0, 5.0)) == (0.0, 0.0, 6.0, 12.0)
    assert _union((4.0, 0.0, 2.0, 5.0), (0.0, 2.0, 3.0, 10.0)) == (0.0, 0.0, 6.0, 12.0)


def test_joined_pieces_fit_a_person_upright_bounds_included() -> None:
    size = (30.0, 50.0)
    assert _fits((0, 0, 30.0, 50.0), size)
    assert _fits((0, 0, JOIN_ASPECT * 40.0, 40.0), size)
    assert not _fits((0, 0, 30.5, 50.0), size) and not _fits((0, 0, 20.0, 50.5), size)
    assert not _fits((0, 0, JOIN_ASPECT * 40.0 + 0.1, 40.0), size)


def test_a_region_is_bridged_only_by_a_bridge_inside_its_outline() -> None:
    # a triangle whose box's far corner lies outside it
    contour = np.array([[10.0, 10.0], [40.0, 10.0], [10.0, 40.0]])
    region = Region(1, (10, 10, 31, 31), 450, (20.0, 20.0), contour)
    bridges = np.zeros((60, 60), bool)
    assert not _bridged(region, bridges)
    bridges[36:39, 36:39] = True  # in the box, outside the triangle
    assert not _bridged(region, bridges)
    bridges[50:53, 50:53] = True  # outside the box
    assert not _bridged(region, bridges)
    bridges[14:16, 14:16] = True  # inside
    assert _bridged(region, bridges)
    inside_only = np.zeros((60, 60), bool)
    inside_only[30, 12] = True  # near the left edge, low in the box
    assert _bridged(region, inside_only)


def test_join_fragments_at_its_margins() -> None:
    box, size, area = (40.0, 20.0, 40.0, 100.0), (52.0, 130.0), 4000.0
    # one piece: nothing to join, the mask given back as 0/255
    single = np.zeros((140, 200), np.uint8)
    single[20:120, 40:80] = 1
    joined, bridges = join_fragments(single, [box], [size], [area], [20], min_area=20)
    assert not bridges.any() and ((joined == 255) == (single == 1)).all()
    assert set(np.unique(joined)) == {0, 255} and joined.dtype == np.uint8
    # the pieces' pixels may add up to exactly the person's area; the gap may be exactly the bound
    cut = _cut_person(slice(55, 67))  # two pieces of 15 and 13 columns, 12 px apart
    pixels = int((cut != 0).sum())
    joined, exact = join_fragments(cut, [box], [size], [float(pixels)], [12], min_area=20)
    assert exact.sum() == 100 * 12 and joined.dtype == np.uint8
    _, fewer = join_fragments(cut, [box], [size], [pixels - 1.0], [20], min_area=20)
    _, narrow = join_fragments(cut, [box], [size], [area], [11], min_area=20)
    assert not fewer.any() and not narrow.any()
    # a one-pixel pole is bridged with a gap of 1
    thin = _cut_person(slice(60, 61))
    _, one = join_fragments(thin, [box], [size], [area], [1], min_area=20)
    assert one.sum() == 100
    # a person whose box overlaps no piece, or whose piece has nothing near to join, is
    # skipped, not the end of the list
    alone = cut.copy()
    alone[125:135, 150:160] = 255
    for first in ((150.0, 0.0, 5.0, 5.0), (150.0, 125.0, 10.0, 10.0)):
        boxes = [first, box]
        _, later = join_fragments(alone, boxes, [size] * 2, [area] * 2, [20] * 2, min_area=20)
        assert later.sum() == 100 * 12
    # the main piece is the one with the most pixels inside the box, not the tallest or widest
    pieces = np.zeros((140, 200), np.uint8)
    pieces[20:120, 40:50] = 255  # 10 x 100 px
    pieces[20:50, 54:80] = 255  # 26 x 30 px
    pieces[60:64, 100:104] = 255  # apart: no one's
    around = (40.0, 20.0, 40.0, 100.0)
    _, b = join_fragments(pieces, [around], [size], [area], [6], min_area=10)
    assert b[20:50, 50:54].all() and b.sum() == 30 * 4


def test_join_fragments_joins_the_nearest_piece_first_and_counts_every_piece() -> None:
    size = (60.0, 130.0)
    # three pieces in a row, each 10 columns wide, 4 px apart: the area lets two join, not three
    three = np.zeros((140, 200), np.uint8)
    for x0 in (40, 54, 68):
        three[20:120, x0 : x0 + 10] = 255
    box = (40.0, 20.0, 10.0, 100.0)  # over the first
    _, two = join_fragments(three, [box], [size], [2000.0], [20], min_area=20)
    assert two[20:120, 50:54].all() and not two[:, 64:68].any()
    _, all3 = join_fragments(three, [box], [size], [3000.0], [20], min_area=20)
    assert all3[20:120, 50:54].all() and all3[20:120, 64:68].all()
    # from the middle piece: the one to its right is nearer (2 px) than the one to its left (4)
    uneven = np.zeros((140, 200), np.uint8)
    for x0 in (40, 54, 66):
        uneven[20:120, x0 : x0 + 10] = 255
    uneven[:, 64:66] = 0
    _, near = join_fragments(
        uneven, [(54.0, 20.0, 10.0, 100.0)], [size], [2000.0], [20], min_area=20
    )
    assert near[20:120, 64:66].all() and not near[:, 50:54].any()
    # two people, each cut by a pole, whose joined boxes overlap: both keep their bridges
    pair = np.zeros((140, 200), np.uint8)
    pair[20:100, 30:46] = pair[20:40, 52:70] = 255  # one: an L of two pieces
    pair[50:120, 56:66] = pair[50:120, 72:90] = 255  # the other, its box over the L's corner
    boxes = [(56.0, 50.0, 10.0, 70.0), (30.0, 20.0, 16.0, 80.0)]
    sizes = [(40.0, 130.0), (46.0, 130.0)]
    _, both = join_fragments(pair, boxes, sizes, [4000.0] * 2, [8] * 2, min_area=20)
    assert both[50:120, 66:72].all() and both[20:40, 46:52].all()
    assert both.sum() == 70 * 6 + 20 * 6


def test_a_region_at_the_frame_s_border_gives_no_size() -> None:
    from recontour.pipeline import _at_edge

    shape = (240, 320)  # h, w
    assert not _at_edge((10, 10, 30, 100), shape)
    for box in ((0, 10, 30, 100), (10, 0, 30, 100), (290, 10, 30, 100), (10, 140, 30, 100)):
        assert _at_edge(box, shape), box
