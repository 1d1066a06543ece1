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


def _reference_distances(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """The brute-force formula the compiled function replaced (every point against every edge)."""
    ab = np.roll(polygon, -1, axis=0) - polygon
    length2 = np.maximum((ab**2).sum(axis=1), np.finfo(float).tiny)
    ap = points[:, None, :] - polygon[None, :, :]
    u = np.clip((ap * ab[None]).sum(axis=-1) / length2[None], 0.0, 1.0)
    return np.asarray(np.sqrt(((ap - u[..., None] * ab[None]) ** 2).sum(axis=-1)).min(axis=1))


@pytest.mark.parametrize("size", [3, 20, 100, 1500])
def test_distances_to_polygon_agree_with_the_brute_force_formula(size: int) -> None:
    rng = np.random.default_rng(size)
    t = np.sort(rng.uniform(0, 2 * np.pi, size))
    r = 50 * (1 + 0.4 * np.cos(5 * t)) + rng.uniform(-2, 2, size)
    polygon = np.c_[r * np.cos(t), r * np.sin(t)] + [300.0, -20.0]
    points = np.vstack(
        [
            polygon + rng.normal(0, 1.5, polygon.shape),  # near it
            rng.uniform(-100, 700, (300, 2)),  # anywhere, far outside too
            polygon[:3],  # on its vertices
        ]
    )
    got = distances_to_polygon(points, polygon)
    np.testing.assert_allclose(got, _reference_distances(points, polygon), rtol=1e-9, atol=1e-9)
    assert got.shape == (len(points),) and got.dtype == np.float64
    assert got[-3:].max() < 1e-9


def test_distances_to_polygon_edge_cases() -> None:
    sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    d = distances_to_polygon([[np.nan, 1.0], [1.0, np.inf], [1.0, 1.0]], sq)
    assert np.isnan(d[:2]).all() and d[2] == 1.0
    assert distances_to_polygon(np.zeros((0, 2)), sq).shape == (0,)
    np.testing.assert_allclose(distances_to_polygon([[3.0, 4.0]], [[0.0, 0.0]]), [5.0])
    with pytest.raises(ValueError, match="polygon: need at least one point, all finite"):
        distances_to_polygon([[0.0, 0.0]], np.zeros((0, 2)))
    with pytest.raises(ValueError, match="all finite"):
        distances_to_polygon([[0.0, 0.0]], [[0.0, 0.0], [np.nan, 1.0], [1.0, 1.0]])
