"""The Python layer's polygon helpers, against OpenCV's."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from recontour._geometry import distances_to_polygon, inside_polygon, signed_area


def _star(k: int = 37) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    r = 1.0 + 0.5 * np.sin(5 * t)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def test_inside_polygon_agrees_with_opencv_on_a_nonconvex_star() -> None:
    star = _star()
    points = np.random.default_rng(0).uniform(-1.6, 1.6, (2000, 2))
    poly = star.astype(np.float32).reshape(-1, 1, 2)
    expected = [cv2.pointPolygonTest(poly, (float(x), float(y)), False) > 0 for x, y in points]
    got = inside_polygon(points, star)
    assert got.dtype == np.bool_
    assert 0.2 < got.mean() < 0.5  # both answers occur
    np.testing.assert_array_equal(got, expected)
    # Either orientation: the even-odd rule does not care.
    np.testing.assert_array_equal(inside_polygon(points, star[::-1]), expected)


def test_signed_area_and_distances_on_a_square() -> None:
    sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    assert signed_area(sq) == pytest.approx(4.0)
    assert signed_area(sq[::-1]) == pytest.approx(-4.0)
    d = distances_to_polygon([[1, 1], [3, 1], [1, -0.5]], sq)
    np.testing.assert_allclose(d, [1.0, 1.0, 0.5])
