"""The occlusion generator and its geometric ground truth (recontour.occlusion)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _data import MPEG7 as DATA
from _data import needs_mpeg7 as needs_data
from recontour import occlusion as occ
from recontour.io import contour_from_mask, read_mask


def _square(lo: int, hi: int, size: int = 100) -> np.ndarray:
    """Pixels lo..hi (inclusive) on both axes."""
    m = np.zeros((size, size), np.uint8)
    m[lo : hi + 1, lo : hi + 1] = 1
    return m


def _brute_near(points: np.ndarray, contour: np.ndarray, tol: float) -> np.ndarray:
    d = np.sqrt(((points[:, None, :] - contour[None, :, :]) ** 2).sum(-1)).min(1)
    return d <= tol


# ------------------------------------------------------------------------------------------
# Hand-made ground truth
# ------------------------------------------------------------------------------------------


def test_square_with_rectangle_added_over_its_side() -> None:
    # Square 30..69; a rectangle of the same height added over its right side, out to x = 90.
    original = _square(30, 69)
    occluded = original.copy()
    occluded[30:70, 50:91] = 1
    gt = occ.ground_truth(original, occluded)
    assert gt is not None
    x, y = gt.target[:, 0], gt.target[:, 1]
    # The added boundary is exactly the true part: everything right of the old side, except the
    # one pixel of tolerance (1.5 px) next to the old corners.
    np.testing.assert_array_equal(gt.target_occluded, x >= 71)
    ox, oy = gt.original[:, 0], gt.original[:, 1]
    # Hidden: the old right side, except within tolerance of the new top and bottom edges.
    np.testing.assert_array_equal(gt.original_hidden, (ox == 69) & (oy >= 32) & (oy <= 67))
    assert gt.hidden_fraction == pytest.approx(36 / (4 * 39), abs=1e-9)  # 36 points, 1 px each
    assert gt.target_fraction == pytest.approx((2 * 20 + 39) / (2 * 60 + 2 * 39), abs=0.02)
    assert gt.main_share == pytest.approx(1.0)
    assert np.all((y >= 30) & (y <= 69))


def test_square_with_overlapping_rectangle_matches_brute_force() -> None:
    original = _square(30, 69)
    occluded = original.copy()
    occluded[20:81, 60:86] = 1  # overlaps the right part and sticks out on three sides
    gt = occ.ground_truth(original, occluded)
    assert gt is not None
    expected_true = ~_brute_near(gt.target, gt.original, occ.TOLERANCE_PX)
    np.testing.assert_array_equal(gt.target_occluded, expected_true)
    expected_hidden = ~_brute_near(gt.original, gt.target, occ.TOLERANCE_PX)
    np.testing.assert_array_equal(gt.original_hidden, expected_hidden)
    # Every pseudo-contour point lies on the rectangle's outline.
    t = gt.target[gt.target_occluded]
    on_outline = (t[:, 0] == 60) | (t[:, 0] == 85) | (t[:, 1] == 20) | (t[:, 1] == 80)
    assert on_outline.all()
    # Hidden: the part of the square's outline at x >= 60, give or take the tolerance.
    h = gt.original[gt.original_hidden]
    assert h[:, 0].min() >= 60
    assert gt.hidden_fraction == pytest.approx((39 + 2 * 9) / (4 * 39), abs=3 / 156)


def test_cut_square() -> None:
    original = _square(20, 79)
    occluded = original.copy()
    occluded[:, 60:] = 0  # a pole hides the right third
    gt = occ.ground_truth(original, occluded)
    assert gt is not None
    x, y = gt.target[:, 0], gt.target[:, 1]
    # The cut edge x = 59 is pseudo-contour, but for the pixel next to each old corner.
    np.testing.assert_array_equal(gt.target_occluded, (x == 59) & (y >= 22) & (y <= 77))
    np.testing.assert_array_equal(gt.original_hidden, gt.original[:, 0] >= 61)
    assert gt.hidden_fraction == pytest.approx((2 * 19 + 58) / (4 * 59), abs=1e-9)


def test_cut_in_two_keeps_the_largest_piece_and_hides_the_rest() -> None:
    original = _square(20, 79)
    occluded = original.copy()
    occluded[:, 45:51] = 0  # left piece 20..44 (25 wide), right piece 51..79 (29 wide)
    gt = occ.ground_truth(original, occluded)
    assert gt is not None
    assert gt.target[:, 0].min() == 51
    assert gt.original_hidden[gt.original[:, 0] <= 49].all()
    assert 0.5 < gt.main_share < 0.6


def test_near_matches_brute_force() -> None:
    rng = np.random.default_rng(7)
    contour = contour_from_mask(_square(10, 40, 60))
    assert contour is not None
    points = rng.integers(0, 60, size=(500, 2)).astype(np.float64)
    for tol in (1.0, 1.5, 2.5):
        np.testing.assert_array_equal(
            occ.near(points, contour, tolerance=tol), _brute_near(points, contour, tol)
        )


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.floats(0.5, 3.5),
    st.tuples(st.integers(-500, 500), st.integers(-500, 500)),
)
def test_near_matches_brute_force_anywhere(seed: int, tol: float, shift: tuple[int, int]) -> None:
    # any pixels (not only a traced outline), anywhere on the plane, any tolerance: every
    # offset within it and none beyond (diagonals included), whichever set spans more
    rng = np.random.default_rng(seed)
    contour = rng.integers(0, 12, size=(rng.integers(1, 30), 2)) + np.array(shift)
    points = rng.integers(-4, 16, size=(200, 2)) + np.array(shift) + rng.integers(-3, 4, 2)
    got = occ.near(points.astype(np.float64), contour, tolerance=tol)
    np.testing.assert_array_equal(got, _brute_near(points, contour, tol))
    assert occ.near(np.empty((0, 2)), contour).shape == (0,)
    assert not occ.near(points, np.empty((0, 2))).any()


def test_main_share_is_the_largest_piece_s_share_of_the_occluded_pixels() -> None:
    original = _square(20, 29)  # 10 x 10 px
    occluded = original.copy()
    occluded[60:65, 60:65] = 1  # and a 5 x 5 piece apart
    truth = occ.ground_truth(original, occluded)
    assert truth is not None
    assert truth.main_share == pytest.approx(100 / 125, abs=0.01)
    assert truth.target.min(0).tolist() == [20, 20] and truth.target.max(0).tolist() == [29, 29]
    assert not truth.target_occluded.any() and truth.hidden_fraction == 0.0


def test_arc_weights_sum_to_the_perimeter() -> None:
    contour = contour_from_mask(_square(10, 40, 60))
    assert contour is not None
    assert occ.arc_weights(contour).sum() == pytest.approx(4 * 30)
    diamond = np.array([[0, 5], [5, 0], [10, 5], [5, 10]], float)
    assert occ.arc_weights(diamond) == pytest.approx(np.full(4, 50**0.5))


# ------------------------------------------------------------------------------------------
# The generator
# ------------------------------------------------------------------------------------------


def _blob_mask() -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    r = 60 * (1 + 0.25 * np.cos(3 * t) + 0.1 * np.sin(5 * t))
    pts = np.stack([150 + r * np.cos(t), 150 + 0.7 * r * np.sin(t)], 1)
    import cv2

    m = np.zeros((300, 300), np.uint8)
    cv2.fillPoly(m, [np.rint(pts).astype(np.int32)], 255)
    return m


def test_case_seed_is_stable_across_processes() -> None:
    # A literal: Python's salted hash() would change it between runs.
    assert occ.case_seed(0, "Bell", 2, "rectangle", 30, "add") == occ.case_seed(
        0, "bell", 2, "rectangle", 30, "add"
    )
    assert occ.case_seed(0, "bell", 2, "rectangle", 30, "add") == 3758152624362644022
    assert occ.case_seed(1, "bell", 2, "rectangle", 30, "add") != occ.case_seed(
        0, "bell", 2, "rectangle", 30, "add"
    )


def test_deterministic() -> None:
    shape = occ.prepare(_blob_mask())
    for kind in occ.KINDS:
        a = occ.occlude(shape, kind=kind, level=0.4, mode="add", seed=123)
        b = occ.occlude(_blob_mask(), kind=kind, level=0.4, mode="add", seed=123)
        c = occ.occlude(shape, kind=kind, level=0.4, mode="add", seed=124)
        assert a is not None and b is not None and c is not None
        np.testing.assert_array_equal(a.mask, b.mask)
        np.testing.assert_array_equal(a.truth.target, b.truth.target)
        assert a.achieved == b.achieved
        assert not np.array_equal(a.mask, c.mask)


@pytest.mark.parametrize("mode", occ.MODES)
def test_levels_are_reached_and_truth_is_consistent(mode: str) -> None:
    shape = occ.prepare(_blob_mask())
    skipped = 0
    for kind in occ.KINDS:
        for level in occ.LEVELS:
            o = occ.occlude(shape, kind=kind, level=level / 100, mode=mode, seed=level)
            if o is None:
                skipped += 1
                continue
            assert abs(o.achieved - level / 100) <= occ.LEVEL_TOLERANCE
            # The public ground truth, recomputed from the two masks, agrees.
            gt = occ.ground_truth(shape.mask, o.mask)
            assert gt is not None
            assert gt.hidden_fraction == pytest.approx(o.achieved)
            np.testing.assert_array_equal(gt.target_occluded, o.truth.target_occluded)
            if mode == "add":
                # One piece: the occluders touch the object; the target contains the object.
                assert o.truth.main_share == pytest.approx(1.0)
                assert (o.mask[shape.mask > 0] > 0).all()
            else:
                assert o.truth.main_share >= occ.MIN_MAIN_SHARE
                assert (o.mask <= shape.mask).all()
            assert o.truth.target_occluded.any()
    assert skipped <= 3


def test_occluders_are_drawn_where_claimed() -> None:
    shape = occ.prepare(_blob_mask())
    o = occ.occlude(shape, kind="three", level=0.5, mode="add", seed=5)
    assert o is not None
    assert len(o.occluders) == 3
    added = (o.mask > 0) & (shape.mask == 0)
    assert added.sum() > 0


def test_bad_arguments() -> None:
    m = _blob_mask()
    with pytest.raises(ValueError, match="kind"):
        occ.occlude(m, kind="hexagon", level=0.3, mode="add", seed=0)
    with pytest.raises(ValueError, match="mode"):
        occ.occlude(m, kind="blob", level=0.3, mode="paint", seed=0)
    with pytest.raises(ValueError, match="level"):
        occ.occlude(m, kind="blob", level=30, mode="add", seed=0)
    with pytest.raises(ValueError, match="no foreground"):
        occ.prepare(np.zeros((10, 10), np.uint8))


def _figure(height: int = 80, width: int = 30) -> np.ndarray:
    """A person-like silhouette: a tall box with a head on top."""
    m = np.zeros((height + 20, width + 20), np.uint8)
    m[25 : height + 10, 10 : width + 10] = 1
    m[10:25, 10 + width // 3 : 10 + 2 * width // 3] = 1
    return m


@pytest.mark.parametrize(("mode", "levels"), [("add", (0.2, 0.3, 0.4)), ("cut", (0.45, 0.5))])
def test_another_silhouette_slid_in_reaches_the_level_and_stays_beside(
    mode: str, levels: tuple[float, ...]
) -> None:
    # (A cut from the side of a box hides the whole side at once: a third of this outline.)
    shape = occ.prepare(_figure())
    other = _figure(70, 24)
    for level in levels:
        o = occ.occlude_by(shape, other, level=level, mode=mode, seed=int(level * 10))
        assert o is not None and o.kind == "silhouette" and o.mode == mode
        assert abs(o.achieved - level) <= occ.LEVEL_TOLERANCE
        gt = occ.ground_truth(shape.mask, o.mask)  # the truth from the masks alone agrees
        assert gt is not None
        np.testing.assert_array_equal(gt.target_occluded, o.truth.target_occluded)
        # The other silhouette (its outline, as placed) stands on the object's bottom row within
        # a tenth of its height, is scaled to its height (0.85-1.15, and clipping), and was slid
        # in from one side: its box overlaps the object's, its centre no farther than the
        # object's centre.
        oys, oxs = np.nonzero(shape.mask)
        height = oys.max() - oys.min() + 1
        px, py = o.occluders[0][:, 0], o.occluders[0][:, 1]
        assert abs(py.max() - oys.max()) <= 0.1 * height + 1
        assert 0.85 * 0.98 <= (py.max() - py.min() + 1) / height <= 1.15 * 1.02
        assert px.min() <= oxs.max() and px.max() >= oxs.min()
        left, right = px.min() < oxs.min(), px.max() > oxs.max()
        assert not (left and right)  # from one side (or wholly within)
        if mode == "add":
            assert (o.mask[shape.mask > 0] > 0).all()
        else:
            assert (o.mask <= shape.mask).all()
    a = occ.occlude_by(shape, other, level=0.3, seed=7)
    b = occ.occlude_by(_figure(), other, level=0.3, seed=7)
    assert a is not None and b is not None
    np.testing.assert_array_equal(a.mask, b.mask)  # seeded: the same case anywhere


def test_occlude_by_bad_arguments() -> None:
    m = _figure()
    with pytest.raises(ValueError, match="mode"):
        occ.occlude_by(m, m, level=0.3, mode="paint", seed=0)
    with pytest.raises(ValueError, match="level"):
        occ.occlude_by(m, m, level=1.5, seed=0)
    with pytest.raises(ValueError, match="no foreground"):
        occ.occlude_by(m, np.zeros((5, 5), np.uint8), level=0.3, seed=0)
    # Out of reach (a tiny other silhouette cannot hide half of a big one): None, a skip.
    assert occ.occlude_by(_figure(200, 80), _figure(8, 3), level=0.6, seed=0) is None


@needs_data
@pytest.mark.parametrize("name", ["hammer-2.gif", "children-3.gif", "car-04.gif"])
def test_real_shapes_reach_their_levels(name: str) -> None:
    assert DATA is not None
    shape = occ.prepare(read_mask(DATA / name))
    total = skipped = 0
    for mode in occ.MODES:
        for kind in occ.KINDS:
            for level in (20, 50, 80):
                total += 1
                seed = occ.case_seed(0, name, 0, kind, level, mode)
                o = occ.occlude(shape, kind=kind, level=level / 100, mode=mode, seed=seed)
                if o is None:
                    skipped += 1
                    continue
                assert abs(o.achieved - level / 100) <= occ.LEVEL_TOLERANCE
                assert len(o.truth.target) >= 3
    assert skipped <= total // 5
