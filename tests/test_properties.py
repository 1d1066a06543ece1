"""Invariance of the detected occluded part: hypothesis properties.

The occluded part found on a target must stay the same (overlapping by at least 90 %, measured
along the original target's outline) when the target is rotated, scaled, translated, traversed the
other way or started elsewhere.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import recontour
from recontour._geometry import distances_to_polygon, signed_area
from recontour.shapes import demo_pair

#: Run ends are quantised to one resampled point, 1/n of the outline, at each end; at n = 100 that
#: alone can cost 10 % of a run covering a fifth of the outline. n = 200 keeps the quantisation
#: well inside the 90 % the property asks for, so a failure means the method moved, not the grid.
N = 200
PAIRS = {mode: demo_pair(mode=mode) for mode in ("add", "cut")}
BASE = {mode: recontour.detect(p.model, p.target, n=N) for mode, p in PAIRS.items()}


def occluded_along(target: np.ndarray, det: recontour.Detection, inverse: np.ndarray) -> np.ndarray:
    """For every point of the original dense target, whether the detection calls it occluded.

    ``inverse`` is the 3x3 homogeneous map from the detection's frame back to the original.
    """
    pts = np.c_[det.target_points, np.ones(len(det.target_points))] @ inverse.T
    d2 = ((target[:, None, :] - pts[None, :, :2]) ** 2).sum(-1)
    return det.target_occluded[d2.argmin(axis=1)]


def overlap(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max(a.sum(), b.sum(), 1))


def test_the_base_cases_are_occluded() -> None:
    """Otherwise the properties below would hold vacuously."""
    for mode, det in BASE.items():
        assert det.occluded, mode
        assert det.target_occluded.mean() > 0.15, mode


#: A similarity and a start point: rotation, scale, translation, and the shift of the start.
MOVES = dict(
    angle=st.floats(0.0, 2 * np.pi),
    scale=st.floats(0.3, 4.0),
    tx=st.floats(-1e3, 1e3),
    ty=st.floats(-1e3, 1e3),
    shift=st.integers(0, 10_000),
)


def moved_by(
    target: np.ndarray, angle: float, scale: float, tx: float, ty: float
) -> tuple[np.ndarray, np.ndarray]:
    """``target`` rotated, scaled and moved, and the 3x3 homogeneous map that did it."""
    c, s = np.cos(angle), np.sin(angle)
    forward = np.array([[scale * c, -scale * s, tx], [scale * s, scale * c, ty], [0, 0, 1]])
    return (np.c_[target, np.ones(len(target))] @ forward.T)[:, :2], forward


@pytest.mark.parametrize("mode", ["add", "cut"])
@settings(max_examples=60, deadline=None)
@given(reverse=st.booleans(), **MOVES)
def test_occluded_part_is_invariant(
    mode: str, angle: float, scale: float, tx: float, ty: float, reverse: bool, shift: int
) -> None:
    pair = PAIRS[mode]
    target = pair.target
    moved, forward = moved_by(target, angle, scale, tx, ty)
    if reverse:
        moved = moved[::-1]
    moved = np.roll(moved, shift % len(moved), axis=0)
    det = recontour.detect(pair.model, moved, n=N)
    base = occluded_along(target, BASE[mode], np.eye(3))
    now = occluded_along(target, det, np.linalg.inv(forward))
    assert overlap(base, now) >= 0.9, (overlap(base, now), det.regions)


#: The base cases told the object's size (the model's own: the target is a deformed copy).
SIZES = {mode: float(np.sqrt(abs(signed_area(p.model)))) for mode, p in PAIRS.items()}
BASE_SIZED = {
    mode: recontour.detect(p.model, p.target, n=N, size_range=recontour.size_range(SIZES[mode]))
    for mode, p in PAIRS.items()
}


@pytest.mark.parametrize("mode", ["add", "cut"])
@settings(max_examples=25, deadline=None)
@given(**MOVES)
def test_a_known_size_moves_with_the_target(
    mode: str, angle: float, scale: float, tx: float, ty: float, shift: int
) -> None:
    """``size_range`` is in the target's units: scaled with the target, it finds the same part,
    and the aligned model's size stays within it."""
    assert BASE_SIZED[mode].occluded
    pair = PAIRS[mode]
    moved, forward = moved_by(pair.target, angle, scale, tx, ty)
    moved = np.roll(moved, shift % len(moved), axis=0)
    lo, hi = recontour.size_range(scale * SIZES[mode])
    det = recontour.detect(pair.model, moved, n=N, size_range=(lo, hi))
    assert lo * (1 - 1e-9) <= np.sqrt(abs(signed_area(det.aligned_model))) <= hi * (1 + 1e-9)
    base = occluded_along(pair.target, BASE_SIZED[mode], np.eye(3))
    now = occluded_along(pair.target, det, np.linalg.inv(forward))
    assert overlap(base, now) >= 0.9, (overlap(base, now), det.regions)


def _lobed(points: int = 300) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, points, endpoint=False)
    r = 100 * (1 + 0.3 * np.cos(3 * t))
    return np.c_[r * np.cos(t), r * np.sin(t)]


#: A three-lobed blob with its right lobe cut off along x = 90, the cut edge known (as a pole's
#: bridge or another person's mask would say), and its recovery with the hidden part known.
LOBED = _lobed()
CUT = np.minimum(LOBED, [90.0, 1e9])
HIDDEN = np.isclose(CUT[:, 0], 90.0)
BASE_KNOWN = recontour.with_hidden(recontour.detect(LOBED, CUT), CUT, HIDDEN)


@settings(max_examples=25, deadline=None)
@given(reverse=st.booleans(), **MOVES)
def test_a_known_hidden_part_is_recovered_alike_wherever_the_shape_is(
    angle: float, scale: float, tx: float, ty: float, reverse: bool, shift: int
) -> None:
    """with_hidden's recovered contour moves with the target: mapped back, it lies within 2 %
    of the shape's size of the base case's, whatever the rotation, scale, translation,
    direction and start point."""
    assert BASE_KNOWN.recovered[:, 0].max() > 120  # the base case recovers the lobe (130)
    moved, forward = moved_by(CUT, angle, scale, tx, ty)
    hidden = HIDDEN.copy()
    if reverse:
        moved, hidden = moved[::-1], hidden[::-1]
    k = shift % len(moved)
    moved, hidden = np.roll(moved, k, axis=0), np.roll(hidden, k)
    known = recontour.with_hidden(recontour.detect(LOBED, moved), moved, hidden)
    back = (np.c_[known.recovered, np.ones(len(known.recovered))] @ np.linalg.inv(forward).T)[:, :2]
    size = float(np.sqrt(abs(signed_area(LOBED))))
    base = np.asarray(BASE_KNOWN.recovered)
    assert distances_to_polygon(back, base).max() < 0.02 * size
    assert distances_to_polygon(base, back).max() < 0.02 * size
