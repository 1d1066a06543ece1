"""The public API: names, shapes, dtypes, parameters, analytic values."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import recontour
from recontour import _core
from recontour._geometry import distances_to_polygon, signed_area
from recontour.evaluation import transfer_flags
from recontour.shapes import demo_pair, fourier_shape


def square(side: float = 10.0) -> np.ndarray:
    return np.array([[0, 0], [side, 0], [side, side], [0, side]], dtype=float)


def test_params_defaults_are_the_cores() -> None:
    """The Python dataclass and the crate's Params::default() must not drift apart."""
    py = recontour.Params().as_dict()
    core = _core.default_params()
    assert py.keys() == core.keys()
    for key, value in core.items():
        assert py[key] == pytest.approx(value) if isinstance(value, float) else py[key] == value, (
            key
        )


def test_params_are_the_papers() -> None:
    p = recontour.Params()
    assert (p.n, p.alpha, p.t, p.beta) == (100, 1.0, 1.1, 0.1)
    assert (p.ts_sigmas, p.tv_factor, p.tn_fraction) == (2.0, 2.0, 0.1)


def test_params_replace_and_unknown_names() -> None:
    p = recontour.Params().replace(n=64)
    assert p.n == 64
    with pytest.raises(TypeError):
        recontour.Params().replace(bogus=1)
    with pytest.raises(TypeError, match="unknown parameter"):
        recontour.detect(square(), square(), bogus=1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.n = 3  # type: ignore[misc]


def test_laii_of_a_straight_edge_is_one_half() -> None:
    big = square(1000.0)
    mid = np.array([[500.0, 0.0]])
    poly = np.vstack([big[:1], mid, big[1:]])
    v = recontour.laii(poly, [1.0, 10.0, 100.0], relative=False)
    np.testing.assert_allclose(v[1], 0.5, atol=1e-12)
    # Square corners: a quarter of the disk.
    np.testing.assert_allclose(v[0], 0.25, atol=1e-12)


def test_laii_rows_follow_the_input_order_and_are_scale_invariant() -> None:
    c = fourier_shape(200)
    v = recontour.laii(c, [0.1, 0.2])
    assert v.shape == (200, 2) and v.dtype == np.float64
    assert np.all((v >= 0) & (v <= 1))
    np.testing.assert_allclose(recontour.laii(3.0 * c[::-1] + 7.0, [0.1, 0.2]), v[::-1], atol=1e-9)


def test_laii_radii_are_relative_to_the_square_root_of_the_area_unless_absolute() -> None:
    c = fourier_shape(200)
    unit = np.sqrt(abs(signed_area(c)))
    relative = recontour.laii(c, [0.1, 0.3])
    np.testing.assert_allclose(
        relative, recontour.laii(c, [0.1 * unit, 0.3 * unit], relative=False)
    )
    absolute = recontour.laii(c, [0.1, 0.3], relative=False)  # discs far smaller than the shape
    np.testing.assert_allclose(absolute, 0.5, atol=0.05)
    assert np.abs(relative - 0.5).max() > 0.1


def test_resample_keeps_closure_and_spacing() -> None:
    r = recontour.resample(square(4.0), 8)
    assert r.shape == (8, 2)
    steps = np.linalg.norm(np.diff(np.vstack([r, r[:1]]), axis=0), axis=1)
    np.testing.assert_allclose(steps, 2.0)


def test_opencv_contours_are_accepted_as_they_are() -> None:
    import cv2

    mask = np.zeros((100, 100), np.uint8)
    cv2.circle(mask, (50, 50), 30, 255, -1)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    c = contours[0]
    assert c.dtype == np.int32 and c.shape[1:] == (1, 2)
    det = recontour.detect(c, c)
    assert not det.occluded
    assert recontour.resample(c, 50).shape == (50, 2)


@pytest.mark.parametrize("method", ["ours", "paper", "crude"])
def test_detection_fields(method: str) -> None:
    pair = demo_pair()
    det = recontour.detect(pair.model, pair.target, method=method, n=80)
    n, m = 80, 80
    assert det.model_points.shape == (n, 2) and det.model_points.dtype == np.float64
    assert det.target_points.shape == (m, 2)
    assert det.aligned_model.shape == (n, 2)
    assert det.evidence.shape == (n,) and det.evidence.dtype == np.float64
    assert det.model_occluded.shape == (n,) and det.model_occluded.dtype == np.bool_
    assert det.target_occluded.shape == (m,) and det.target_occluded.dtype == np.bool_
    assert det.correspondence.shape == (n,) and det.correspondence.dtype == np.int64
    assert det.recovered.ndim == 2 and det.recovered.shape[1] == 2
    assert det.intermediate.ndim == 3 and det.intermediate.shape[1:] == (n, 2)
    assert isinstance(det.regions, list)
    assert det.occluded == bool(det.regions)
    for start, stop in det.regions:
        assert 0 <= start < n and 0 <= stop <= n
    # model_occluded is exactly the union of the regions
    inside = np.zeros(n, bool)
    for start, stop in det.regions:
        idx = np.arange(start, stop if stop > start else stop + n) % n
        inside[idx] = True
    np.testing.assert_array_equal(inside, det.model_occluded)
    assert 0.0 <= det.dissimilarity <= 1.0


def test_paper_method_morphs() -> None:
    pair = demo_pair()
    det = recontour.detect(pair.model, pair.target, method="paper")
    h = det.intermediate.shape[0]
    assert h > 5
    # The morph ends closer to its targets than it starts.
    goal = det.target_points[det.correspondence]
    start = np.linalg.norm(det.aligned_model - goal, axis=1).mean()
    end = np.linalg.norm(det.intermediate[-1] - goal, axis=1).mean()
    assert end < 0.7 * start
    assert (
        recontour.detect(pair.model, pair.target, method="paper", morph=False).intermediate.shape[0]
        == 0
    )


def test_match_finds_mirror_and_correspondence() -> None:
    c = fourier_shape(300)
    m = recontour.match(c, c * [-1.0, 1.0] + 500.0)
    assert m.mirrored
    assert m.dissimilarity < 0.01
    same = recontour.match(c, c)
    assert not same.mirrored and same.dissimilarity < 1e-9
    np.testing.assert_array_equal(same.correspondence, np.arange(100))


def test_detect_many_matches_detect_in_order() -> None:
    pair = demo_pair()
    targets = [pair.target, pair.model, demo_pair(mode="cut").target]
    many = recontour.detect_many(pair.model, targets, threads=2)
    assert [d.regions for d in many] == [recontour.detect(pair.model, t).regions for t in targets]
    per_pair = recontour.detect_many([pair.model] * 3, targets, threads=1)
    assert [d.regions for d in per_pair] == [d.regions for d in many]
    assert recontour.detect_many(pair.model, []) == []


def test_match_and_detect_many_take_params_and_overrides() -> None:
    pair = demo_pair()
    for options in ({"n": 64}, {"params": recontour.Params(n=64)}):
        m = recontour.match(pair.model, pair.target, **options)  # type: ignore[arg-type]
        assert m.correspondence.shape == (64,)
        np.testing.assert_allclose(m.model_points, recontour.resample(pair.model, 64))
        assert m.target_points.shape == (64, 2)
        (d,) = recontour.detect_many(pair.model, [pair.target], **options)  # type: ignore[arg-type]
        assert d.model_points.shape == (64, 2)
        assert recontour.shortlist([pair.model], pair.target, 1, **options) == [0]  # type: ignore[arg-type]
    calls = [
        (recontour.match, (pair.model, pair.target)),
        (recontour.detect_many, (pair.model, [pair.target])),
        (recontour.shortlist, ([pair.model], pair.target, 1)),
    ]
    for call, args in calls:
        with pytest.raises(recontour.ContourError, match="`n`"):
            call(*args, n=2)  # type: ignore[operator]
        with pytest.raises(recontour.ContourError, match="`n`"):
            call(*args, params=recontour.Params(n=2))  # type: ignore[operator]


def test_detect_many_takes_one_pedestrian_model_for_every_target() -> None:
    model = recontour.pedestrian_models()[0]
    pair = demo_pair()
    targets = [pair.target, model.points]
    many = recontour.detect_many(model, targets)
    assert [d.regions for d in many] == [recontour.detect(model, t).regions for t in targets]


def test_a_model_set_detects_as_detect_does_and_names_what_is_wrong() -> None:
    from recontour import _core
    from recontour._api import _params

    pair, cut = demo_pair(), demo_pair(mode="cut")
    models = [pair.model, cut.model, pair.target]
    pool = _core.ModelSet([np.asarray(m, np.float64) for m in models], _params(None, {}))
    each = pool.detect(np.asarray(pair.target, np.float64), [0, 1, 2], None, 2)
    alone = [recontour.detect(m, pair.target) for m in models]
    assert len(each) == 3 and alone[0].occluded
    for d, one in zip(each, alone, strict=True):
        for key, value in d.items():
            np.testing.assert_array_equal(np.asarray(value), np.asarray(getattr(one, key)), key)
    with pytest.raises(recontour.ContourError, match=r"^target: "):
        pool.detect(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), [0], None, 1)
    with pytest.raises(recontour.ContourError, match=r"^models\[1\]: "):
        _core.ModelSet([np.asarray(pair.model, np.float64), np.zeros((3, 2))], {})
    with pytest.raises(recontour.ContourError, match=r"^models\[1\]: "):
        recontour.detect_best([pair.model, np.zeros((3, 2))], pair.target)
    with pytest.raises(recontour.ContourError, match="threads must be a positive int"):
        recontour.detect_best(models, pair.target, threads=0)


def _circle(n: int = 200, r: float = 50.0, c: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[c[0] + r * np.cos(t), c[1] + r * np.sin(t)]


def test_misfit_is_zero_on_the_model_and_one_when_all_is_occluded() -> None:
    circle = _circle()
    det = recontour.detect(circle, circle)
    assert recontour.misfit(det) == pytest.approx(0.0, abs=1e-6)
    everything = dataclasses.replace(
        det, regions=[(0, 1)], target_occluded=np.ones(len(det.target_points), bool)
    )
    assert recontour.misfit(everything) == 1.0


def test_misfit_grows_with_the_distance_then_saturates() -> None:
    # The aligned model moved by d along x: points at the far sides are about d off.
    det = recontour.detect(_circle(), _circle())
    size = np.sqrt(np.pi) * 50.0
    costs = []
    for d in (0.01, 0.02, 0.04, 5.0):
        shift = np.array([d * size, 0.0])
        moved = dataclasses.replace(det, aligned_model=det.aligned_model + shift)
        costs.append(recontour.misfit(moved, tolerance=0.05))
    assert costs == sorted(costs)
    assert costs[0] < 0.05 < costs[2] < 1.0
    assert costs[3] == pytest.approx(1.0)


def _occluded_square(height: float) -> recontour.Detection:
    """A 100-px square model aligned onto the 100 x ``height`` rectangle over the same base: an
    added box on top (height > 100) or a cut top (height < 100), flagged where they differ."""
    model = recontour.resample(square(100.0), 100)
    target = recontour.resample(np.array([[0, 0], [100, 0], [100, height], [0, height]]), 120)
    line = min(height, 100.0)
    det = recontour.detect(model, model)
    return dataclasses.replace(
        det,
        aligned_model=model,
        target_points=target,
        model_occluded=model[:, 1] > line - 1e-9,
        target_occluded=target[:, 1] > line - 1e-9,
        regions=[(0, 1)],
        intermediate=model[None],
    )


def test_misfit_sides_measure_each_contour_against_the_other() -> None:
    added = _occluded_square(130.0)
    on_target, on_model = (recontour.misfit(added, side=s) for s in ("target", "model"))
    # Target side: the flagged box (its top and the sides' upper 30 px) costs 1, the rest 0.
    flagged = np.mean(added.target_points[:, 1] > 100.0 - 1e-9)
    assert on_target == pytest.approx(flagged, abs=0.01)
    # Model side: the flagged top edge costs 1, the rest lies on the target.
    assert on_model == pytest.approx(np.mean(added.model_occluded), abs=0.01)
    assert on_target != pytest.approx(on_model, abs=0.05)


@pytest.mark.parametrize(("height", "added"), [(130.0, True), (70.0, False)])
def test_occluder_added_tells_an_added_box_from_a_cut(height: float, added: bool) -> None:
    # Added box: the flagged target points lie outside the model; a cut edge lies inside it.
    det = _occluded_square(height)
    assert recontour.occluder_added(det) is added
    unoccluded = dataclasses.replace(det, regions=[])
    assert recontour.occluder_added(unoccluded) is False


def test_misfits_measure_every_detection_on_the_side_most_occlusions_leave_clean() -> None:
    added, cut = _occluded_square(130.0), _occluded_square(70.0)
    clean = recontour.detect(square(100.0), square(100.0))

    def each(dets: list[recontour.Detection], side: str) -> list[float]:
        return [recontour.misfit(d, side=side) for d in dets]  # type: ignore[arg-type]

    # Two of the three occluded detections read their occlusion as added: the model's side
    # (hidden points at full cost, to compare sides alone).
    dets = [added, cut, added, clean]
    np.testing.assert_array_equal(recontour.misfits(dets, hidden_cost=1.0), each(dets, "model"))
    # One of two: not a majority, the target's side.
    dets = [added, cut, clean]
    np.testing.assert_array_equal(recontour.misfits(dets), each(dets, "target"))
    # Forced sides, and nothing occluded at all.
    np.testing.assert_array_equal(recontour.misfits(dets, side="model"), each(dets, "model"))
    np.testing.assert_array_equal(recontour.misfits([clean]), each([clean], "target"))
    assert recontour.misfits([]).shape == (0,)


def test_hidden_model_points_inside_the_target_cost_hidden_cost_on_the_model_side() -> None:
    added, cut = _occluded_square(130.0), _occluded_square(70.0)
    full = recontour.misfit(added, side="model")
    # The added box hides the model's top edge inside the target: each of those points costs
    # hidden_cost instead of 1 (the two corners lie on the target's edges and fall either way).
    top = np.mean(added.model_occluded)
    assert full == pytest.approx(top, abs=0.01)
    assert recontour.misfit(added, side="model", hidden_cost=0.5) == pytest.approx(
        0.5 * top, abs=0.02
    )
    assert recontour.misfit(added, side="model", hidden_cost=0.0) < 0.02
    # A cut's hidden part lies outside the target: it stays unexplained.
    on_cut = recontour.misfit(cut, side="model")
    assert recontour.misfit(cut, side="model", hidden_cost=0.0) == on_cut > 0.1
    # On the target's side the flagged points are the occluder's outline: always 1.
    on_target = recontour.misfit(added, side="target")
    assert recontour.misfit(added, side="target", hidden_cost=0.0) == on_target > 0.1


def test_misfits_discount_hidden_points_only_when_most_detections_find_an_occlusion() -> None:
    added = _occluded_square(130.0)
    clean = recontour.detect(square(100.0), square(100.0))

    def each(dets: list[recontour.Detection], cost: float) -> list[float]:
        return [recontour.misfit(d, side="model", hidden_cost=cost) for d in dets]

    quorum = [added, added, added, clean]  # three quarters find an occlusion
    np.testing.assert_array_equal(recontour.misfits(quorum), each(quorum, recontour.HIDDEN_COST))
    assert recontour.misfits(quorum)[0] < recontour.misfits(quorum, hidden_cost=1.0)[0]
    short = [added, added, clean, clean]  # half: every hidden point costs 1
    np.testing.assert_array_equal(recontour.misfits(short), each(short, 1.0))
    assert recontour.HIDDEN_QUORUM == 0.75 and 0.0 < recontour.HIDDEN_COST < 1.0


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan"), True, "0.5", None])
def test_hidden_cost_must_be_a_number_in_the_unit_interval(bad: object) -> None:
    det = _occluded_square(130.0)
    for call in (
        lambda: recontour.misfit(det, side="model", hidden_cost=bad),  # type: ignore[arg-type]
        lambda: recontour.misfits([det], hidden_cost=bad),  # type: ignore[arg-type]
        lambda: recontour.detect_best([square(100.0)], square(90.0), hidden_cost=bad),  # type: ignore[arg-type]
    ):
        with pytest.raises(recontour.ContourError, match="hidden_cost must be a number in"):
            call()


def _dense(corners: list[list[float]], step: float = 1.0) -> np.ndarray:
    """A closed polygon's outline with a point every ``step`` (a traced contour's density)."""
    poly = np.asarray(corners, float)
    out = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        k = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
        out += [a + (b - a) * i / k for i in range(k)]
    return np.array(out)


@pytest.mark.parametrize("x0", [20.0, 24.0, 26.0, 28.0, 31.0, 33.0, 35.0])
def test_occluded_points_end_an_added_box_at_its_junctions(x0: float) -> None:
    # A 40 x 40 box on top of a 100-px square, traced at 1 px: the detector resamples the
    # 480-point outline to 100 points, so carried over, a run ends anywhere within half a
    # spacing (2.4 px) of a junction; decided on the contour's own points, at the junction.
    model = _dense([[0, 0], [100, 0], [100, 100], [0, 100]])
    target = _dense(
        [[0, 0], [100, 0], [100, 100], [x0 + 40, 100], [x0 + 40, 140], [x0, 140], [x0, 100],
         [0, 100]]
    )  # fmt: skip
    det = recontour.detect(model, target)
    assert det.occluded and recontour.occluder_added(det)
    truth = target[:, 1] > 100.5  # the box's sides and top, not the junction corners
    refined = recontour.occluded_points(det, target)
    carried = recontour.occluded_points(det, target, end_tolerance=None)
    assert refined.shape == (len(target),) and refined.dtype == np.bool_
    assert np.count_nonzero(refined != truth) <= 2  # at most the two corners, either way
    np.testing.assert_array_equal(
        carried, transfer_flags(target, det.target_points, det.target_occluded)
    )
    far = np.abs(target[:, 1] - 100.0) > 5.0  # away from the junctions nothing changes
    np.testing.assert_array_equal(refined[far], carried[far])
    # The contour's own order does not matter: reversed or restarted, the same points.
    np.testing.assert_array_equal(recontour.occluded_points(det, target[::-1])[::-1], refined)
    restarted = recontour.occluded_points(det, np.roll(target, 37, axis=0))
    np.testing.assert_array_equal(np.roll(restarted, -37), refined)


@pytest.mark.parametrize("x0", [20.0, 23.0, 26.0, 28.0, 31.0, 34.0])
def test_occluded_points_end_a_cut_at_its_junctions(x0: float) -> None:
    # A 40 x 40 notch cut into the top of a 100-px square, traced at 1 px: carried over from
    # the 100 resampled points, the cut's edge runs on past a junction by up to half a spacing
    # (2.4 px) along the square's side; decided on the contour's own points, it stops where the
    # edge leaves the side's line by more than CUT_END_STEPS steps (1.3 px here).
    model = _dense([[0, 0], [100, 0], [100, 100], [0, 100]])
    target = _dense(
        [[0, 0], [100, 0], [100, 100], [x0 + 40, 100], [x0 + 40, 60], [x0, 60], [x0, 100],
         [0, 100]]
    )  # fmt: skip
    det = recontour.detect(model, target)
    assert det.occluded and not recontour.occluder_added(det)
    x, y = target[:, 0], target[:, 1]
    truth = (x > x0 - 0.5) & (x < x0 + 40.5) & (y > 59.5) & (y < 100.0 - recontour.CUT_END_STEPS)
    refined = recontour.occluded_points(det, target)
    carried = recontour.occluded_points(det, target, end_tolerance=None)
    np.testing.assert_array_equal(refined, truth)
    far = np.abs(y - 100.0) > 5.0  # away from the junctions nothing changes
    np.testing.assert_array_equal(refined[far], carried[far])
    np.testing.assert_array_equal(recontour.occluded_points(det, target[::-1])[::-1], refined)
    restarted = recontour.occluded_points(det, np.roll(target, 37, axis=0))
    np.testing.assert_array_equal(np.roll(restarted, -37), refined)
    clean = recontour.detect(model, model)
    assert not recontour.occluded_points(clean, model).any()


@settings(max_examples=30, deadline=None)
@given(
    width=st.integers(40, 50),
    left=st.integers(12, 38),
    depth=st.integers(20, 45),
    shift=st.integers(0, 479),
    reverse=st.booleans(),
)
def test_a_cut_notch_ends_at_its_junctions_wherever_it_lies(
    width: int, left: int, depth: int, shift: int, reverse: bool
) -> None:
    # Any notch 40-50 px wide cut into the square's top, the outline started anywhere and walked
    # either way: exactly the notch's points off the top's line by more than CUT_END_STEPS.
    x0, x1, y0 = float(left), float(min(left + width, 88)), 100.0 - depth
    model = _dense([[0, 0], [100, 0], [100, 100], [0, 100]])
    target = _dense(
        [[0, 0], [100, 0], [100, 100], [x1, 100], [x1, y0], [x0, y0], [x0, 100], [0, 100]]
    )  # fmt: skip
    target = np.roll(target, shift, axis=0)
    target = target[::-1] if reverse else target
    det = recontour.detect(model, target)
    assert det.occluded and not recontour.occluder_added(det)
    x, y = target[:, 0], target[:, 1]
    truth = (x > x0 - 0.5) & (x < x1 + 0.5) & (y > y0 - 0.5) & (y < 100.0 - recontour.CUT_END_STEPS)
    np.testing.assert_array_equal(recontour.occluded_points(det, target), truth)


def test_occluded_points_end_a_slanted_cut_at_its_junctions() -> None:
    # A cut across a corner meets both sides at 45 degrees: its edge leaves each side's line
    # more slowly than a notch's, and is occluded from 1.3 px off it.
    model = _dense([[0, 0], [100, 0], [100, 100], [0, 100]])
    target = _dense([[0, 0], [100, 0], [100, 60], [60, 100], [0, 100]])
    det = recontour.detect(model, target)
    assert det.occluded and not recontour.occluder_added(det)
    refined = recontour.occluded_points(det, target)
    x, y = target[:, 0], target[:, 1]
    diagonal = (x + y > 159.5) & (x + y < 160.5)
    edge = diagonal & (np.minimum(100.0 - x, 100.0 - y) > recontour.CUT_END_STEPS)
    np.testing.assert_array_equal(refined, edge)


def test_occluded_points_bad_inputs() -> None:
    model = _dense([[0, 0], [100, 0], [100, 100], [0, 100]])
    det = recontour.detect(model, model)
    for bad in (0.0, -1.0, float("nan"), "0.01", True):
        with pytest.raises(recontour.ContourError, match="end_tolerance must be a positive"):
            recontour.occluded_points(det, model, end_tolerance=bad)  # type: ignore[arg-type]
    broken = dataclasses.replace(det, target_occluded=np.ones(3, bool), regions=[(0, 1)])
    with pytest.raises(recontour.ContourError, match="100 target points but 3 target flags"):
        recontour.occluded_points(broken, model)
    with pytest.raises(TypeError, match="contour must have shape"):
        recontour.occluded_points(det, np.zeros((5, 3)))


def test_recovered_contour_keeps_the_visible_pixels_and_the_spliced_model() -> None:
    # The cut square of the test above, traced at 1 px: its visible outline is kept point for
    # point, the notch's edge replaced by what det.recovered put there (the model's side), and
    # the whole is closer to the uncut square than det.recovered on 100 resampled points.
    model = _dense([[0, 0], [100, 0], [100, 100], [0, 100]])
    target = _dense([[0, 0], [100, 0], [100, 100], [70, 100], [70, 60], [30, 60], [30, 100],
                     [0, 100]])  # fmt: skip
    det = recontour.detect(model, target)
    flags = recontour.occluded_points(det, target)
    out = recontour.recovered_contour(det, target)
    assert out.ndim == 2 and out.shape[1] == 2 and signed_area(out) > 0
    kept = {tuple(p) for p in target[~flags]}
    own = [tuple(p) in kept for p in out]
    assert sum(own) == len(kept)  # every visible pixel, once
    spliced = out[~np.asarray(own)]
    assert len(spliced) > 0
    assert distances_to_polygon(spliced, det.recovered).max() < 1e-9  # from det.recovered
    assert np.abs(spliced[:, 1] - 100).max() < 3  # the model's top side, where the notch was

    def error(c: np.ndarray) -> float:
        return 0.5 * float(distances_to_polygon(c, model).mean()) + 0.5 * float(
            distances_to_polygon(model, c).mean()
        )

    assert error(out) < 0.8 * error(np.asarray(det.recovered))  # measured: 0.0171 vs 0.0245
    # Restarted, the same points; reversed, the same but where occluded_points' carrying
    # breaks a tie the other way (one pixel at a run's end, here).
    again = recontour.recovered_contour(det, np.roll(target, 37, axis=0))
    assert {tuple(p) for p in again} == {tuple(p) for p in out}
    back = recontour.recovered_contour(det, target[::-1])
    assert signed_area(back) > 0
    assert len({tuple(p) for p in back} ^ {tuple(p) for p in out}) <= 2
    # Unoccluded: the contour itself, walked the positive way.
    clean = recontour.detect(model, model)
    np.testing.assert_array_equal(recontour.recovered_contour(clean, model), model)
    np.testing.assert_array_equal(recontour.recovered_contour(clean, model[::-1]), model)
    # Flags given: occluded_points' own give the same; none, the contour; the notch's floor
    # alone (its sides kept), the splice over the floor's run only
    np.testing.assert_array_equal(recontour.recovered_contour(det, target, flags=flags), out)
    none = np.zeros(len(target), bool)
    np.testing.assert_array_equal(recontour.recovered_contour(det, target, flags=none), target)
    floor = flags & (np.abs(target[:, 1] - 60) < 0.5)
    part = recontour.recovered_contour(det, target, flags=floor)
    assert {tuple(p) for p in target[~floor]} <= {tuple(p) for p in part}
    assert 0 < len(part) - int((~floor).sum()) < len(out) - int((~flags).sum()) + 5


def test_recovered_contour_bad_inputs() -> None:
    model = _dense([[0, 0], [100, 0], [100, 100], [0, 100]])
    det = recontour.detect(model, model)
    with pytest.raises(recontour.ContourError, match="end_tolerance must be a positive"):
        recontour.recovered_contour(det, model, end_tolerance=-1.0)
    with pytest.raises(TypeError, match="contour must have shape"):
        recontour.recovered_contour(det, np.zeros((5, 3)))
    broken = dataclasses.replace(det, target_occluded=np.ones(3, bool), regions=[(0, 1)])
    with pytest.raises(recontour.ContourError, match="100 target points but 3 target flags"):
        recontour.recovered_contour(broken, model)
    for flags in (np.ones(3, bool), np.ones(len(model), int), [[True]] * len(model)):
        with pytest.raises(recontour.ContourError, match=f"flags must be {len(model)} booleans"):
            recontour.recovered_contour(det, model, flags=flags)


def test_detect_best_keeps_the_model_that_explains_the_target() -> None:
    ellipse = _circle() * [1.0, 0.6]
    circle = _circle()
    target = ellipse * 1.7 + [300.0, 40.0]
    best = recontour.detect_best([circle, ellipse, square(80.0)], target)
    assert isinstance(best, recontour.BestDetection)
    assert best.index == 1
    assert best.misfits.shape == (3,)
    assert best.misfits[1] == best.misfits.min() < 0.05
    assert not best.detection.occluded


def test_shortlist_ranks_models_by_their_laii_dissimilarity_to_the_target() -> None:
    circle = _circle()
    models = [square(80.0), circle, circle * [1.0, 0.6], circle * [1.0, 0.85]]
    turn = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    target = np.roll(circle * [1.0, 0.8], 37, axis=0) @ turn.T * 2.5 + [100.0, -40.0]
    order = recontour.shortlist(models, target, 4)
    d = [recontour.match(m, target).dissimilarity for m in models]
    np.testing.assert_array_equal(order, np.argsort(d, kind="stable"))
    assert order[0] == 3 and order.dtype == np.intp
    np.testing.assert_array_equal(recontour.shortlist(models, target, 2), order[:2])
    np.testing.assert_array_equal(recontour.shortlist(models, target, 10), order)
    # Where the target starts, how it is turned, scaled and placed does not change the order.
    np.testing.assert_array_equal(recontour.shortlist(models, circle * [1.0, 0.8], 4), order)


def test_detect_best_with_a_shortlist_detects_only_the_models_most_like_the_target() -> None:
    circle = _circle()
    ellipse = circle * [1.0, 0.6]
    models = [square(80.0), circle, ellipse, ellipse * [1.0, 1.2]]
    target = ellipse * 1.7 + [300.0, 40.0]
    best = recontour.detect_best(models, target, shortlist=2)
    kept = recontour.shortlist(models, target, 2)
    assert set(kept) == {2, 3}
    assert best.index == 2
    assert np.isnan(best.misfits[[0, 1]]).all()
    full = recontour.detect_best(models, target)
    np.testing.assert_array_equal(best.misfits[kept], full.misfits[kept])
    assert best.detection.regions == full.detection.regions


def test_recovered_dissimilarity_is_the_least_match_dissimilarity_of_the_recovered_contour() -> (
    None
):
    pair = demo_pair()
    det = recontour.detect(pair.model, pair.target)
    assert det.occluded
    models = [pair.model * [1.0, 0.9], _circle(), square(80.0)]
    each = [recontour.match(m, det.recovered).dissimilarity for m in models]
    assert recontour.recovered_dissimilarity(det, models) == pytest.approx(min(each), abs=1e-12)
    # The recovered contour is the model's shape again, far more than the occluded target is.
    assert recontour.recovered_dissimilarity(det, [pair.model]) < 0.3 * min(
        recontour.match(pair.model, pair.target).dissimilarity, 1.0
    )
    # LAII matching: how the models are turned, scaled and placed does not matter.
    turn = np.array([[np.cos(1.1), -np.sin(1.1)], [np.sin(1.1), np.cos(1.1)]])
    moved = [np.roll(m, 17, axis=0) @ turn.T * 0.4 + [9.0, -3.0] for m in models]
    assert recontour.recovered_dissimilarity(det, moved) == pytest.approx(min(each), abs=1e-3)
    unoccluded = recontour.detect(_circle(), _circle() * 2.0)
    assert recontour.recovered_dissimilarity(unoccluded, [_circle() * 0.5]) < 1e-9
    assert recontour.recovered_dissimilarity(unoccluded, [square(80.0)]) > 0.01


def test_detections_that_recover_the_same_contour_are_compared_once_each_without_its_own() -> None:
    ellipse = _circle() * [1.0, 0.6]
    target = ellipse * 1.7 + [300.0, 40.0]
    models = [ellipse, ellipse * [1.0, 1.1], ellipse * [1.1, 1.0], square(80.0)]
    dets = [recontour.detect(m, target) for m in models]
    clear = [j for j, d in enumerate(dets) if not d.occluded]
    assert clear[:3] == [0, 1, 2]  # the ellipses see nothing, and give the same contour back
    assert all(np.array_equal(dets[j].recovered, dets[0].recovered) for j in clear)
    best = recontour.detect_best(models, target, recovery_margin=1.0)
    expected = [
        recontour.recovered_dissimilarity(d, models[:j] + models[j + 1 :])
        for j, d in enumerate(dets)
    ]
    np.testing.assert_array_equal(best.recovered_dissimilarities, expected)
    # each without its own model: the ellipse itself would match its own contour exactly
    assert recontour.recovered_dissimilarity(dets[0], [ellipse]) < 0.01 * expected[0]


def test_detect_best_ranks_near_equal_misfits_by_the_recovered_contour() -> None:
    pair = demo_pair()
    # The target itself as a model explains it perfectly (misfit 0) and recovers nothing; the
    # shape's variants find the occlusion and recover contours like each other.
    models = [pair.target, pair.model * [1.0, 0.9], pair.model * [0.9, 1.0], pair.model]
    dets = [recontour.detect(m, pair.target) for m in models]
    default = recontour.detect_best(models, pair.target)
    assert default.index == 0 and not default.detection.occluded
    np.testing.assert_array_equal(default.misfits, recontour.misfits(dets))
    # Only the least misfit is within the default margin: nothing else to rank.
    assert np.isnan(default.recovered_dissimilarities).all()
    # Weighted enough, the recovered contours outweigh the perfect fit of the occluded outline.
    wide = recontour.detect_best(models, pair.target, recovery_margin=1.0, recovery_weight=30.0)
    expected = [
        recontour.recovered_dissimilarity(d, models[:j] + models[j + 1 :])
        for j, d in enumerate(dets)
    ]
    np.testing.assert_allclose(wide.recovered_dissimilarities, expected, atol=1e-12)
    score = wide.misfits + 30.0 * wide.recovered_dissimilarities
    assert wide.index == int(np.argmin(score)) == 3
    assert wide.detection.occluded
    flat = recontour.detect_best(models, pair.target, recovery_margin=1.0, recovery_weight=0.0)
    assert flat.index == 0 and np.isnan(flat.recovered_dissimilarities).all()
    # With a shortlist, only the shortlisted models are compared with.
    short = recontour.detect_best(models, pair.target, recovery_margin=1.0, shortlist=2)
    kept = recontour.shortlist(models, pair.target, 2)
    assert np.isnan(np.delete(short.recovered_dissimilarities, kept)).all()
    for j in kept:
        other = [models[k] for k in kept if k != j]
        assert short.recovered_dissimilarities[j] == pytest.approx(
            recontour.recovered_dissimilarity(dets[j], other), abs=1e-12
        )


def _reading(*flagged: int, points: int = 20) -> SimpleNamespace:
    """A detection-like with these target points flagged (occluded when any is)."""
    flags = np.zeros(points, bool)
    flags[list(flagged)] = True
    return SimpleNamespace(occluded=bool(flagged), target_occluded=flags)


def test_an_occluded_winner_no_other_template_agrees_with_gives_way_to_an_unoccluded_fit() -> None:
    from recontour._api import _agreed

    scores = np.array([0.20, 0.23, 0.40, 0.41])
    alone = [_reading(1, 2, 3, 4), _reading(), _reading(10, 11, 12), _reading()]
    # IoU 0 with the other occluded reading, an unoccluded fit within the margin: it wins.
    assert _agreed(alone, scores, 0, 0.3, 0.05) == 1
    # ... not when that fit is farther off than the margin, nor with the check off.
    assert _agreed(alone, scores, 0, 0.3, 0.02) == 0
    assert _agreed(alone, scores, 0, 0.0, 0.05) == 0
    # Another template hides the same points: the occlusion stands.
    shared = [_reading(1, 2, 3, 4), _reading(), _reading(2, 3, 4, 5), _reading()]
    assert _agreed(shared, scores, 0, 0.3, 0.05) == 0  # IoU 3/5
    # The only occluded reading agrees with nobody; the best unoccluded fit is the least misfit.
    only = [_reading(1, 2, 3), _reading(), _reading(), _reading()]
    assert _agreed(only, np.array([0.2, 0.3, 0.22, 0.5]), 0, 0.3, 0.05) == 2
    # An unoccluded winner, or no unoccluded reading at all, is kept.
    assert _agreed(alone, scores, 1, 0.3, 0.05) == 1
    occluded = [_reading(1, 2), _reading(8, 9), _reading(14, 15), _reading(17)]
    assert _agreed(occluded, scores, 0, 0.3, 0.05) == 0
    # Readings of differently resampled targets cannot be compared: kept.
    mixed = [_reading(1, 2, 3), _reading(), _reading(1, 2, 3, points=30), _reading()]
    assert _agreed(mixed, scores, 0, 0.3, 0.05) == 0


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan"), True, "0.3", None])
def test_agreement_must_be_in_the_unit_interval_and_its_margin_not_negative(bad: object) -> None:
    circle = _circle()
    with pytest.raises(recontour.ContourError, match="agreement must be a number in"):
        recontour.detect_best([circle], circle, agreement=bad)  # type: ignore[arg-type]
    if bad != 1.5:
        with pytest.raises(recontour.ContourError, match="agreement_margin must be"):
            recontour.detect_best([circle], circle, agreement_margin=bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf"), True, "1"])
def test_recovery_weight_and_margin_must_be_finite_and_not_negative(bad: object) -> None:
    circle = _circle()
    with pytest.raises(recontour.ContourError, match="recovery_weight must be"):
        recontour.detect_best([circle], circle, recovery_weight=bad)  # type: ignore[arg-type]
    with pytest.raises(recontour.ContourError, match="recovery_margin must be"):
        recontour.detect_best([circle], circle, recovery_margin=bad)  # type: ignore[arg-type]


def test_recovered_dissimilarity_bad_inputs() -> None:
    det = recontour.detect(_circle(), _circle())
    with pytest.raises(recontour.ContourError, match="at least one model"):
        recontour.recovered_dissimilarity(det, [])
    with pytest.raises(recontour.ContourError, match="sequence of contours"):
        recontour.recovered_dissimilarity(det, _circle())
    with pytest.raises(recontour.ContourError, match=r"models\[1\]"):
        recontour.recovered_dissimilarity(det, [_circle(), [[0, 0], [1, 1]]])
    with pytest.raises(TypeError, match="unknown parameter"):
        recontour.recovered_dissimilarity(det, [_circle()], radius=3)


def test_detect_best_bad_inputs() -> None:
    circle = _circle()
    with pytest.raises(recontour.ContourError, match="at least one model"):
        recontour.detect_best([], circle)
    with pytest.raises(recontour.ContourError, match="sequence of contours"):
        recontour.detect_best(circle, circle)
    with pytest.raises(recontour.ContourError, match="tolerance"):
        recontour.detect_best([circle], circle, tolerance=0.0)
    with pytest.raises(recontour.ContourError, match=r"models\[1\]: .*at least 3"):
        recontour.detect_best([circle, [[0, 0], [1, 1]]], circle)
    with pytest.raises(recontour.ContourError, match="tolerance"):
        recontour.misfit(recontour.detect(circle, circle), tolerance=float("nan"))
    with pytest.raises(recontour.ContourError, match="side must be one of"):
        recontour.misfit(recontour.detect(circle, circle), side="auto")  # type: ignore[arg-type]
    with pytest.raises(recontour.ContourError, match="side must be one of"):
        recontour.misfits([recontour.detect(circle, circle)], side="both")  # type: ignore[arg-type]
    with pytest.raises(recontour.ContourError, match="side must be one of"):
        recontour.detect_best([circle], circle, side="left")  # type: ignore[arg-type]
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(recontour.ContourError, match="shortlist count must be a positive int"):
            recontour.detect_best([circle], circle, shortlist=bad)  # type: ignore[arg-type]
        with pytest.raises(recontour.ContourError, match="shortlist count must be a positive int"):
            recontour.shortlist([circle], circle, bad)  # type: ignore[arg-type]
    with pytest.raises(recontour.ContourError, match="models is empty"):
        recontour.shortlist([], circle, 1)
    with pytest.raises(recontour.ContourError, match=r"models\[1\]"):
        recontour.shortlist([circle, [[0, 0], [1, 1]]], circle, 1)


def test_agreement_is_the_mean_iou_with_the_other_occluded_readings_only() -> None:
    from recontour._api import _agreement

    # The winner {1, 2} against {2, 3} (IoU 1/3); the unoccluded reading and the winner itself
    # do not count.
    readings = [_reading(1, 2), _reading(), _reading(2, 3)]
    assert _agreement(readings, 0) == pytest.approx(1 / 3)
    # One point each, the same one: IoU 1 (a union of one point is one, not rounded up).
    assert _agreement([_reading(4), _reading(4), _reading()], 0) == 1.0
    assert _agreement([_reading(4), _reading()], 0) == 0.0  # no other occluded reading


def test_the_agreement_check_at_its_margins() -> None:
    from recontour._api import _agreed

    scores = np.array([0.25, 0.375, 0.5])  # exact in binary
    readings = [_reading(1, 2, 3), _reading(), _reading(2, 3, 4)]  # IoU 2/4 = 0.5
    # An agreement exactly at the bar holds; just above it, the unoccluded fit wins.
    assert _agreed(readings, scores, 0, 0.5, 0.125) == 0
    assert _agreed(readings, scores, 0, 0.5 + 1e-9, 0.125) == 1
    # The unoccluded fit exactly at the margin still wins; just beyond it, it does not.
    assert _agreed(readings, scores, 0, 0.6, 0.125) == 1
    assert _agreed(readings, scores, 0, 0.6, 0.125 - 1e-9) == 0
    # At agreement 1 every occlusion short of a perfect overlap gives way.
    assert _agreed(readings, scores, 0, 1.0, 0.125) == 1


def test_the_consensus_keeps_the_best_ranked_reading_closest_to_the_weighted_majority() -> None:
    from recontour._api import CONSENSUS_SCALE, _consensus

    # Equal misfits: points 2-5 are flagged by three of four readings, 9 by one.
    scores = np.full(4, 0.3)
    readings = [_reading(2, 3, 9), _reading(2, 3, 4, 5), _reading(2, 3, 4, 5), _reading(4, 5)]
    assert _consensus(readings, scores, [0, 1]) == 1  # IoU 1 against 2/5
    assert _consensus(readings, scores, [0]) == 0  # only the candidates count
    assert _consensus(readings, scores, [3, 0]) == 3  # IoU 2/4 against 2/5
    # Equals: the best ranked (the first of the order) is kept.
    assert _consensus(readings, scores, [2, 1]) == 2
    # Weights: a reading one scale worse in misfit votes exp(-1) as much. The first alone now
    # outweighs the other three on point 9 (1 > 3 exp(-5)), and the others' 2-5 lose their
    # majority where the first does not flag them (4, 5: 2 exp(-5) + ... < half).
    far = np.array([0.3, *(0.3 + 5 * CONSENSUS_SCALE for _ in range(3))])
    assert _consensus(readings, far, [1, 0]) == 0
    # Nothing flagged by a majority: the reading that flags nothing agrees best (IoU 1).
    quiet = [_reading(), _reading(1), _reading(7), _reading(12)]
    assert _consensus(quiet, scores, [1, 0]) == 0
    # Readings of differently resampled targets cannot be compared: the best ranked is kept.
    mixed = [_reading(1, 2), _reading(1, 2, points=30), _reading(1, 2)]
    assert _consensus(mixed, scores[:3], [2, 0, 1]) == 2


def test_the_ranking_arguments_are_detect_best_s_and_name_the_ranking_s_own() -> None:
    import inspect

    from recontour._api import RANKING_ARGUMENTS, _best

    best = inspect.signature(recontour.detect_best).parameters
    own = inspect.signature(_best).parameters
    not_ranking = {"models", "target", "params", "threads", "shortlist", "overrides"}
    assert set(RANKING_ARGUMENTS) == set(best) - not_ranking
    for name, arg in RANKING_ARGUMENTS.items():
        assert best[name].default == own[arg].default, name


@pytest.mark.parametrize("bad", [-1, 1.5, True, "2", None])
def test_consensus_must_be_a_count(bad: object) -> None:
    circle = _circle()
    with pytest.raises(recontour.ContourError, match="consensus must be an int >= 0"):
        recontour.detect_best([circle], circle, consensus=bad)  # type: ignore[arg-type]


def test_detect_best_passes_its_consensus_to_the_ranking(monkeypatch: pytest.MonkeyPatch) -> None:
    from recontour import _api

    seen: list[int] = []
    real = _api._best

    def spy(*args: Any, **kwargs: Any) -> Any:
        seen.append(kwargs["consensus"])
        return real(*args, **kwargs)

    monkeypatch.setattr(_api, "_best", spy)
    circle, box = _circle(), square(50.0)
    for k in (0, 3):
        assert recontour.detect_best([box, circle], circle, consensus=k).index == 1
    assert seen == [0, 3]


def test_misfit_of_a_collapsed_model_is_one_and_of_a_small_one_is_measured() -> None:
    circle = _circle(r=0.4)  # sqrt(area) about 0.7: below 1, still a model
    det = recontour.detect(circle, circle)
    assert recontour.misfit(det) == pytest.approx(0.0, abs=1e-6)
    # Collapsed onto a target point (a distance of 0 over a size of 0 is no number at all).
    point = np.broadcast_to(det.target_points[0], det.aligned_model.shape).copy()
    collapsed = dataclasses.replace(det, aligned_model=point)
    assert recontour.misfit(collapsed) == 1.0
    assert recontour.misfit(collapsed, side="model") == 1.0


def test_misfits_and_the_ranking_pass_their_tolerance_on() -> None:
    from recontour._api import _best

    circle = _circle()
    models = [circle, _circle(r=46.0), _circle(r=40.0)]
    dets = [recontour.detect(m, circle) for m in models]
    for tolerance in (0.01, 0.3):
        want = [recontour.misfit(d, tolerance=tolerance) for d in dets]
        got = recontour.misfits(dets, tolerance=tolerance)
        assert got.tolist() == pytest.approx(want)
        _, scores, _ = _best(dets, models, [0, 1, 2], {}, tolerance=tolerance)
        assert scores.tolist() == pytest.approx(want)
    # The tolerance matters here: the smaller circles fit within 0.3 but not within 0.01.
    assert recontour.misfits(dets, tolerance=0.01)[1] > recontour.misfits(dets, tolerance=0.3)[1]


def _flagged_reading(
    target: np.ndarray, flags: np.ndarray, aligned: np.ndarray, registered: np.ndarray | None
) -> SimpleNamespace:
    path = np.empty((0, 0, 2)) if registered is None else registered[None]
    return SimpleNamespace(
        occluded=True,
        target_points=target,
        target_occluded=flags,
        aligned_model=aligned,
        intermediate=path,
    )


def test_an_occlusion_reads_added_when_more_than_half_its_points_lie_outside_the_model() -> None:
    # Four flagged points, two inside the unit square's model and two outside: exactly half
    # is not more than half. A third outside tips it; the registered model, when there is one,
    # is the judge rather than the aligned one.
    target = np.array([[0.5, 0.5], [0.4, 0.6], [3.0, 3.0], [4.0, 4.0], [5.0, 5.0]])
    unit, big = square(1.0), square(10.0)
    half = np.array([True, True, True, True, False])
    assert not recontour.occluder_added(_flagged_reading(target, half, unit, None))
    more = np.array([True, True, True, True, True])
    assert recontour.occluder_added(_flagged_reading(target, more, unit, None))
    assert not recontour.occluder_added(_flagged_reading(target, more, big, None))
    assert recontour.occluder_added(_flagged_reading(target, more, big, unit))
    # Occluded with no target point flagged (the model's side only): not added.
    none = np.zeros(5, bool)
    assert not recontour.occluder_added(_flagged_reading(target, none, unit, None))


def _spans(
    pts: list[tuple[int, int]], *spans: tuple[tuple[int, int], tuple[int, int]]
) -> np.ndarray:
    """Flags on the traced points ``pts``: each span from its first point to its last."""
    flags = np.zeros(len(pts), bool)
    for a, b in spans:
        flags[pts.index(a) : pts.index(b) + 1] = True
    return flags


def _notched_box() -> list[tuple[int, int]]:
    """A 60 x 40 box traced at unit steps from (0, 0) along the bottom, with a V cut up into it
    between x = 20 and 40 (slopes of 2: every V point but its two corners is at least 2 from the
    bottom line), as a cut leaves an outline."""
    v = [(20 + k, 2 * k) for k in range(10)] + [(30 + k, 20 - 2 * k) for k in range(10)]
    bottom = [(x, 0) for x in range(20)] + v + [(x, 0) for x in range(40, 60)]
    rest = [(60, y) for y in range(40)] + [(x, 40) for x in range(60, 0, -1)]
    return bottom + rest + [(0, y) for y in range(40, 0, -1)]


def test_a_cut_s_ends_are_decided_against_the_outline_beyond_them() -> None:
    from recontour._api import _cut_ends

    pts = _notched_box()
    contour = np.array(pts, float)

    def run(*spans: tuple[tuple[int, int], tuple[int, int]]) -> np.ndarray:
        return _spans(pts, *spans)

    truth = run(((21, 2), (39, 2)))  # the V but its corners, which lie on the bottom line
    # Ends up to three points short inside the V (a whole window: three points either side) or
    # one point past it onto the line: each is moved to the V's first and last point off the
    # line.
    cases = [((23, 6), (41, 0)), ((19, 0), (37, 6)), ((24, 8), (36, 8)), ((21, 2), (39, 2))]
    for start, stop in cases:
        np.testing.assert_array_equal(_cut_ends(contour, run((start, stop)), 3), truth)
    # Two past the corner: the window's innermost point is the corner, on the line: that end
    # is left as carried (too gentle to tell), the other is decided, whichever comes first.
    np.testing.assert_array_equal(
        _cut_ends(contour, run(((18, 0), (37, 6))), 3), run(((18, 0), (39, 2)))
    )
    np.testing.assert_array_equal(
        _cut_ends(contour, run(((23, 6), (42, 0))), 3), run(((21, 2), (42, 0)))
    )
    # A run shorter than three windows (8 points) is left as it is, and a short run before a
    # long one leaves the long one decided.
    short = run(((23, 6), (30, 20)))
    np.testing.assert_array_equal(_cut_ends(contour, short, 3), short)
    np.testing.assert_array_equal(
        _cut_ends(contour, run(((5, 0), (7, 0)), ((23, 6), (41, 0))), 3),
        run(((5, 0), (7, 0)), ((21, 2), (39, 2))),
    )
    # Another run within the points that would draw the line beyond an end: that end is left.
    two = run(((23, 6), (37, 6)), ((42, 0), (44, 0)))
    np.testing.assert_array_equal(
        _cut_ends(contour, two, 3), run(((21, 2), (37, 6)), ((42, 0), (44, 0)))
    )


def _boxed_square() -> list[tuple[int, int]]:
    """A 40 x 40 square with a 10 x 10 box added on its top between x = 10 and 20, traced at
    unit steps from (0, 0), as an added occluder leaves an outline; and a 3 x 5 tab on its
    right side, which the detection below does not flag (a part it explains as deformation)."""
    right = [(40, y) for y in range(10)] + [(x, 10) for x in range(40, 43)]
    right += [(43, y) for y in range(10, 15)] + [(x, 15) for x in range(43, 40, -1)]
    pts = [(x, 0) for x in range(40)] + right + [(40, y) for y in range(15, 40)]
    pts += [(x, 40) for x in range(40, 20, -1)] + [(20, y) for y in range(40, 50)]
    pts += [(x, 50) for x in range(20, 10, -1)] + [(10, y) for y in range(50, 40, -1)]
    return pts + [(x, 40) for x in range(10, 0, -1)] + [(0, y) for y in range(40, 0, -1)]


def test_an_added_run_s_ends_are_decided_against_the_registered_model() -> None:
    from recontour._api import _cut_ends, _refined_ends

    pts = _boxed_square()
    contour = np.array(pts, float)

    def run(a: tuple[int, int], b: tuple[int, int]) -> np.ndarray:
        return _spans(pts, (a, b))

    # The detection: every fourth point resampled (one spacing: 4 contour points), the box's
    # points flagged, the registered model the square.
    square_model = square(40.0)

    def reading(model: np.ndarray, flags: np.ndarray, path: bool = True) -> SimpleNamespace:
        return SimpleNamespace(
            occluded=True,
            target_points=contour[::4],
            target_occluded=flags[::4],
            aligned_model=model,
            intermediate=model[None] if path else np.empty((0, 0, 2)),
        )

    det = reading(square_model, run((20, 41), (10, 41)))
    truth = run((20, 41), (10, 41))  # off the square: the box but its two corners
    # Ends up to three points short, or two or three past the corners onto the square, are
    # moved to the box's first and last point off the model (farther than END_TOLERANCE x
    # sqrt(area), 0.41 px here); only the ends: the tab, off the model too, stays unflagged.
    for a, b in [((20, 43), (10, 44)), ((22, 40), (7, 40)), ((20, 41), (10, 41))]:
        refined = _refined_ends(det, contour, run(a, b), recontour.END_TOLERANCE)
        np.testing.assert_array_equal(refined, truth)
    # Without a registered model the flags stay as carried; with nothing, or everything,
    # flagged too; and a reading whose flags lie inside its model is a cut's (_cut_ends).
    carried = run((20, 43), (10, 44))
    bare = reading(square_model, carried, path=False)
    np.testing.assert_array_equal(_refined_ends(bare, contour, carried, 0.01), carried)
    for flags in (np.zeros(len(pts), bool), np.ones(len(pts), bool)):
        np.testing.assert_array_equal(_refined_ends(det, contour, flags, 0.01), flags)
    big = square(60.0) - 10.0  # holds the box: the flagged points lie inside it
    cut = reading(big, carried)
    np.testing.assert_array_equal(
        _refined_ends(cut, contour, carried, 0.01), _cut_ends(contour, carried, 4)
    )


# ------------------------------------------------------------------------------------------
# A known size (Params.size_range, size_range, detect_many's size_ranges)
# ------------------------------------------------------------------------------------------


def _size(points: np.ndarray) -> float:
    return float(np.sqrt(abs(signed_area(points))))


def test_size_range_is_the_size_divided_and_multiplied_by_the_tolerance() -> None:
    assert recontour.size_range(100.0) == (80.0, 125.0)
    assert recontour.SIZE_TOLERANCE == 1.25
    lo, hi = recontour.size_range(50, tolerance=2)
    assert (lo, hi) == (25.0, 100.0)
    assert recontour.size_range(7.0, tolerance=1) == (7.0, 7.0)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(recontour.ContourError, match="size must be a positive"):
            recontour.size_range(bad)
    with pytest.raises(recontour.ContourError, match="tolerance must be"):
        recontour.size_range(10.0, tolerance=0.9)


def test_a_known_size_bounds_the_aligned_model() -> None:
    """Told the object is twice the size it shows, the detector aligns the model at that size;
    without it, at the size it shows."""
    pair = demo_pair()
    shown = _size(recontour.resample(pair.model, 100))
    free = recontour.detect(pair.model, pair.model)
    assert _size(free.aligned_model) == pytest.approx(shown, rel=0.02)
    assert not free.occluded
    lo, hi = recontour.size_range(2 * shown, tolerance=1.1)
    sized = recontour.detect(pair.model, pair.model, size_range=(lo, hi))
    assert lo * (1 - 1e-9) <= _size(sized.aligned_model) <= hi * (1 + 1e-9)


def test_detect_many_takes_a_size_range_per_target() -> None:
    pair = demo_pair()
    targets = [pair.target, pair.model]
    shown = _size(recontour.resample(pair.model, 100))
    ranges = [None, recontour.size_range(2 * shown, tolerance=1.1)]
    many = recontour.detect_many(pair.model, targets, size_ranges=ranges)
    assert many[0].regions == recontour.detect(pair.model, pair.target).regions
    want = recontour.detect(pair.model, pair.model, size_range=ranges[1])
    np.testing.assert_array_equal(many[1].aligned_model, want.aligned_model)
    # The params' range is every target's but where a target has its own.
    lo, hi = recontour.size_range(shown / 2, tolerance=1.1)
    both = recontour.detect_many(pair.model, targets, size_ranges=ranges, size_range=(lo, hi))
    assert lo * (1 - 1e-9) <= _size(both[0].aligned_model) <= hi * (1 + 1e-9)
    np.testing.assert_array_equal(both[1].aligned_model, want.aligned_model)


def test_bad_size_ranges_say_what_is_wrong() -> None:
    pair = demo_pair()
    with pytest.raises(recontour.ContourError, match="size_range"):
        recontour.detect(pair.model, pair.target, size_range=(2.0, 1.0))
    with pytest.raises(recontour.ContourError, match="size_range"):
        recontour.detect(pair.model, pair.target, size_range=(0.0, 1.0))
    with pytest.raises(TypeError, match="size_range must be None or a pair"):
        recontour.detect(pair.model, pair.target, size_range="big")
    targets = [pair.target, pair.model]
    with pytest.raises(ValueError, match=r"one size range .* per target: 1 for 2"):
        recontour.detect_many(pair.model, targets, size_ranges=[None])
    with pytest.raises(recontour.ContourError, match=r"size_ranges\[1\]: .*size_range"):
        recontour.detect_many(pair.model, targets, size_ranges=[None, (3.0, 1.0)])
    with pytest.raises(TypeError, match=r"size_ranges\[0\] must be None or a pair"):
        recontour.detect_many(pair.model, targets, size_ranges=[5.0, None])


def test_a_model_set_detects_with_a_target_s_own_size_range() -> None:
    from recontour._api import _params

    pair = demo_pair()
    shown = _size(recontour.resample(pair.model, 100))
    bounds = recontour.size_range(2 * shown, tolerance=1.1)
    pool = _core.ModelSet([recontour.as_contour(pair.model)], _params(None, {}))
    target = recontour.as_contour(pair.model)
    (sized,) = pool.detect(target, [0], bounds)
    want = recontour.detect(pair.model, pair.model, size_range=bounds)
    np.testing.assert_array_equal(sized["aligned_model"], want.aligned_model)
    (free,) = pool.detect(target, [0])
    assert _size(free["aligned_model"]) == pytest.approx(shown, rel=0.02)
    with pytest.raises(recontour.ContourError, match="size_range"):
        pool.detect(target, [0], (2.0, 1.0))


def test_a_model_set_detects_on_threads_with_the_same_results() -> None:
    # ModelSet.detect(threads=k): the same detections, in the same order, as one thread; and
    # the model set's best (_best_in_set) is detect_best's, through the compiled set.
    from recontour._api import _best_in_set, _params

    pair = demo_pair()
    models = [recontour.as_contour(pair.model), recontour.as_contour(pair.target)]
    models += [np.ascontiguousarray(m * [1.0, 1.1]) for m in models]
    params = _params(None, {})
    pool = _core.ModelSet(models, params)
    target = recontour.as_contour(pair.target)
    one = pool.detect(target, [3, 0, 2, 1])
    two = pool.detect(target, [3, 0, 2, 1], None, 2)
    for a, b in zip(one, two, strict=True):
        for key in ("regions", "target_occluded", "recovered", "aligned_model"):
            np.testing.assert_array_equal(a[key], b[key])
    with pytest.raises(ValueError, match="threads must be at least 1"):
        pool.detect(target, [0], None, 0)
    best, dets = _best_in_set(pool, models, target, 3, params, threads=2)
    want = recontour.detect_best(models, target, shortlist=3)
    np.testing.assert_array_equal(best.target_occluded, want.detection.target_occluded)
    np.testing.assert_array_equal(best.recovered, want.detection.recovered)
    assert len(dets) == 3


# ------------------------------------------------------------------------------------------
# with_hidden: the recovery with the hidden part known
# ------------------------------------------------------------------------------------------


def _lobed() -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    r = 100 * (1 + 0.3 * np.cos(3 * t))
    return np.c_[r * np.cos(t), r * np.sin(t)]


def test_with_hidden_recovers_a_known_cut_from_the_visible_outline() -> None:
    # The three-lobed blob with its right lobe cut off along x = 90 (a pole): the cut edge is
    # known. The detector's own reading is kept for its alignment; registered onto the rest,
    # the model comes back over the cut and the lobe is recovered.
    model = _lobed()
    cut = np.minimum(model, [90.0, 1e9])
    hidden = np.isclose(cut[:, 0], 90.0)
    det = recontour.detect(model, cut)
    known = recontour.with_hidden(det, cut, hidden)
    assert known.aligned_model is det.aligned_model  # the alignment is the detection's
    assert known.target_occluded.sum() > 5 and known.occluded
    on_cut = np.isclose(np.asarray(det.target_points)[:, 0], 90.0, atol=0.5)
    assert not (known.target_occluded & ~on_cut).any()  # the hidden points are the cut's
    full = recontour.recovered_contour(known, cut, flags=hidden)
    assert full[:, 0].max() > 120  # the lobe reaches 130
    kept = {tuple(p) for p in cut[~hidden]}
    assert kept <= {tuple(p) for p in full}  # the visible outline as given

    def error(c: np.ndarray) -> float:
        return float(distances_to_polygon(c, model).mean() + distances_to_polygon(model, c).mean())

    assert error(full) < 0.5 * error(cut)
    # Nothing hidden: the detection itself.
    assert recontour.with_hidden(det, cut, np.zeros(len(cut), bool)) is det


def test_with_hidden_moves_with_the_shapes() -> None:
    model = _lobed()
    cut = np.minimum(model, [90.0, 1e9])
    hidden = np.isclose(cut[:, 0], 90.0)
    a = recontour.with_hidden(recontour.detect(model, cut), cut, hidden)
    theta = 0.7
    rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    moved = cut @ rot.T * 2.5 + [300.0, -40.0]
    b = recontour.with_hidden(recontour.detect(model, moved), moved, hidden)
    back = (np.asarray(b.recovered) - [300.0, -40.0]) / 2.5 @ rot
    assert distances_to_polygon(back, np.asarray(a.recovered)).max() < 3.0


def test_with_hidden_bad_inputs() -> None:
    model = _lobed()
    cut = np.minimum(model, [90.0, 1e9])
    det = recontour.detect(model, cut)
    for bad in (np.ones(3, bool), np.ones(len(cut), int), [[True]] * len(cut)):
        with pytest.raises(recontour.ContourError, match=f"hidden must be {len(cut)} booleans"):
            recontour.with_hidden(det, cut, bad)
    with pytest.raises(recontour.ContourError, match="at least 3 are needed"):
        recontour.with_hidden(det, cut, np.ones(len(cut), bool))
