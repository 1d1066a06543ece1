"""Every bad input gets a ContourError (a ValueError) or a TypeError that says what is wrong."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import recontour
from recontour import ContourError
from recontour.shapes import fourier_shape

GOOD = fourier_shape(200)


def test_contour_error_is_a_value_error() -> None:
    assert issubclass(ContourError, ValueError)


@pytest.mark.parametrize(
    ("contour", "message"),
    [
        ([[0, 0], [1, 1]], "at least 3 distinct points"),
        ([[0, 0], [1, 1], [0, 0], [1, 1]], "zero area"),
        ([[0, 0]] * 10, "at least 3 distinct points"),
        ([[0, 0], [1, 1], [2, 2], [3, 3]], "zero area"),
        ([[0, 0], [1, np.nan], [2, 0]], "non-finite"),
        ([[0, 0], [1, np.inf], [2, 0]], "non-finite"),
        ([[0, 0], [1e200, 0], [0, 1e200]], "spans 1e200 .* floating point cannot hold"),
        ([[0, 0], [1e-200, 0], [0, 1e-200]], "spans 1e-200 .* rescale it"),
        ([[1e20, 0], [1e20 + 1e5, 0], [1e20, 1e5]], r"spans 1e5 at up to 1\.0+1e20 .* translate"),
        (np.empty((0, 2)), "empty"),
        ([], "empty"),
    ],
)
@pytest.mark.parametrize("role", ["model", "target"])
def test_bad_contours(contour: Any, message: str, role: str) -> None:
    args = (contour, GOOD) if role == "model" else (GOOD, contour)
    with pytest.raises(ContourError, match=message):
        recontour.detect(*args)


@pytest.mark.parametrize(
    "contour",
    [
        np.zeros((10, 3)),
        np.zeros((10,)),
        np.zeros((2, 10, 2)),
        [["a", "b"], ["c", "d"], ["e", "f"]],
        np.ones((5, 2), dtype=complex),
        np.ones((5, 2), dtype=bool),
        [[0, 0], [1]],
        "not a contour",
    ],
)
def test_wrong_shapes_and_dtypes_are_type_errors(contour: Any) -> None:
    with pytest.raises(TypeError):
        recontour.detect(contour, GOOD)
    with pytest.raises(TypeError):
        recontour.laii(contour, [0.1])


@pytest.mark.parametrize(
    ("override", "field"),
    [
        ({"n": 2}, "n"),
        ({"beta": float("nan")}, "beta"),
        ({"beta": -1.0}, "beta"),
        ({"t": 0.5}, "t"),
        ({"radii": ()}, "radii"),
        ({"radii": (0.3, 0.1)}, "radii"),
        ({"tn_fraction": 0.0}, "tn_fraction"),
        ({"dt": 50.0}, "dt"),
        ({"method": "magic"}, "method"),
        ({"stiffness": "springy"}, "stiffness"),
    ],
)
def test_bad_parameters_name_the_field(override: dict[str, Any], field: str) -> None:
    with pytest.raises(ContourError, match=field):
        recontour.detect(GOOD, GOOD, **{"method": "paper", **override})


def test_wrong_parameter_types() -> None:
    with pytest.raises(TypeError, match="n"):
        recontour.detect(GOOD, GOOD, n="100")
    with pytest.raises(TypeError, match="Params"):
        recontour.detect(GOOD, GOOD, params={"n": 100})  # type: ignore[arg-type]


def test_bad_resample_and_laii_arguments() -> None:
    with pytest.raises(ContourError):
        recontour.resample(GOOD, 2)
    with pytest.raises(TypeError):
        recontour.resample(GOOD, 10.5)  # type: ignore[arg-type]
    with pytest.raises(ContourError, match="radii"):
        recontour.laii(GOOD, [0.0])
    with pytest.raises(ContourError, match="radii"):
        recontour.laii(GOOD, [])
    with pytest.raises(ContourError, match="threads"):
        recontour.detect_many(GOOD, [GOOD], threads=0)


WRONG = np.zeros((10, 3))


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: recontour.detect(WRONG, GOOD), "model"),
        (lambda: recontour.detect(GOOD, WRONG), "target"),
        (lambda: recontour.match(WRONG, GOOD), "model"),
        (lambda: recontour.match(GOOD, WRONG), "target"),
        (lambda: recontour.detect_many(WRONG, [GOOD]), "model"),
        (lambda: recontour.detect_many([GOOD, WRONG], [GOOD, GOOD]), r"models\[1\]"),
        (lambda: recontour.detect_many(GOOD, [GOOD, GOOD, WRONG]), r"targets\[2\]"),
        (lambda: recontour.shortlist([GOOD, WRONG], GOOD, 1), r"models\[1\]"),
        (lambda: recontour.shortlist([GOOD], WRONG, 1), "target"),
        (lambda: recontour.detect_best([GOOD, WRONG], GOOD), r"models\[1\]"),
    ],
)
def test_a_malformed_argument_is_named(call: Any, name: str) -> None:
    with pytest.raises(TypeError, match=f"^{name} must have shape"):
        call()


@pytest.mark.parametrize("models", [GOOD, GOOD.tolist()])
def test_one_contour_where_several_are_expected_says_so(models: Any) -> None:
    for call in (
        lambda: recontour.shortlist(models, GOOD, 1),
        lambda: recontour.detect_best(models, GOOD),
    ):
        with pytest.raises(ContourError, match=r"for one model use detect\(\)"):
            call()
    with pytest.raises(ContourError, match="models is empty"):
        recontour.shortlist([], GOOD, 1)


def test_resample_takes_three_points_and_no_fewer() -> None:
    assert recontour.resample(GOOD, 3).shape == (3, 2)
    with pytest.raises(ContourError, match="n must be at least 3, got 2"):
        recontour.resample(GOOD, 2)
    with pytest.raises(TypeError, match="n must be an int, got float"):
        recontour.resample(GOOD, 3.0)  # type: ignore[arg-type]


@pytest.mark.parametrize("method", ["ours", "paper", "crude"])
def test_every_scale_floating_point_holds_gives_the_same_detection(method: str) -> None:
    """A shape with a chord cut, spanning 1, and the same scaled to the limits of
    ``ContourError``'s range check (1e-140 and 1e150): the same points flagged."""
    shape = GOOD / np.ptp(GOOD, axis=0).max()
    cut = shape.copy()
    cut[40:80] = cut[40] + (cut[80] - cut[40]) * np.linspace(0, 1, 40)[:, None]
    unit = recontour.detect(shape, cut, method=method)
    assert unit.occluded
    for scale in (1e-140, 1e150):
        det = recontour.detect(shape * scale, cut * scale, method=method)
        assert np.array_equal(det.target_occluded, unit.target_occluded), scale
        assert np.all(np.isfinite(det.recovered))
    with pytest.raises(ContourError, match="floating point cannot hold"):
        recontour.detect(shape, cut * 1.01e150)


def test_self_intersecting_contour_is_handled() -> None:
    """A figure eight is accepted (documented: winding-weighted areas), and nothing is NaN."""
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    eight = np.c_[np.sin(t) * 100, np.sin(2 * t) * 60 + 5 * np.cos(t)]
    # Make the lobes unequal so the net area is not zero.
    eight[:100] *= 1.5
    det = recontour.detect(GOOD, eight)
    assert np.all(np.isfinite(det.evidence)) and np.all(np.isfinite(det.recovered))


def test_huge_contour_works() -> None:
    """10^6 points: resampled in one pass, then the usual cost."""
    big = fourier_shape(1_000_000)
    det = recontour.detect(GOOD, big)
    assert det.target_points.shape == (100, 2)
    assert not det.occluded


def test_clockwise_and_closing_point_are_the_same_contour() -> None:
    closed = np.vstack([GOOD, GOOD[:1]])
    a = recontour.detect(GOOD, GOOD)
    b = recontour.detect(GOOD, closed[::-1])
    assert a.regions == b.regions == []


_COORD = st.floats(-100, 100, allow_nan=False, width=32)


@settings(max_examples=80, deadline=None)
@given(
    model=st.lists(st.tuples(_COORD, _COORD), min_size=3, max_size=30),
    target=st.lists(st.tuples(_COORD, _COORD), min_size=3, max_size=30),
    exponent=st.integers(-12, 12),
    shift=st.sampled_from([0.0, 1e6]),
    method=st.sampled_from(["ours", "paper", "crude"]),
)
def test_any_polygon_gives_a_detection_or_a_contour_error(
    model: list[tuple[float, float]],
    target: list[tuple[float, float]],
    exponent: int,
    shift: float,
    method: str,
) -> None:
    """Arbitrary point lists (mostly self-crossing, some with repeats or collinear), at any
    scale: a finite detection, or a ContourError; never a panic or another exception."""
    m = np.asarray(model) * 10.0**exponent
    t = np.asarray(target) * 10.0**exponent + shift * 10.0**exponent
    try:
        det = recontour.detect(m, t, method=method)
    except ContourError:
        return
    assert np.all(np.isfinite(det.recovered)) and np.all(np.isfinite(det.aligned_model))
    assert len(det.target_occluded) == len(det.target_points)
    assert np.all(np.isfinite(recontour.recovered_contour(det, t)))
