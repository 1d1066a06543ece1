"""Scoring, the benchmark runner and the ``evaluate`` command (recontour.evaluation)."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from _cli import evaluate_args
from _data import MPEG7 as DATA
from _data import needs_mpeg7 as needs_data
from recontour import evaluation as ev
from recontour.occlusion import Occlusion, arc_weights


def _core_available() -> bool:
    try:
        import recontour

        recontour.detect  # noqa: B018
    except (ImportError, AttributeError):
        return False
    return True


needs_core = pytest.mark.skipif(not _core_available(), reason="recontour's compiled core not built")


# ------------------------------------------------------------------------------------------
# The paper's rule on hand-made D and T
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("unit", [1.0, 0.1, 0.3])
def test_rule_boundaries_are_inclusive(unit: float) -> None:
    w = np.full(100, unit)
    t = np.zeros(100, bool)
    t[:50] = True
    d = np.zeros(100, bool)
    d[5:50] = True  # 45 of 50 true points: exactly 90 %
    d[50:60] = True  # plus 10 others: |D| = 55, exactly 110 %
    s = ev.score_flags(t, d, w)
    assert s.success
    assert s.overlap == pytest.approx(45 * unit)
    assert s.precision == pytest.approx(45 / 55)
    assert s.recall == pytest.approx(0.9)
    # One point fewer on T: 88 %.
    d2 = d.copy()
    d2[5] = False
    d2[60] = True
    assert not ev.score_flags(t, d2, w).success
    # One point more off T: 112 %.
    d3 = d.copy()
    d3[60] = True
    assert not ev.score_flags(t, d3, w).success


def test_rule_on_lengths_not_counts() -> None:
    t = np.array([True, True, False, False])
    d = np.array([True, False, True, False])
    # By count: overlap 1 of 2 -> fail. By length, the overlapping point carries 0.9 of |T|.
    w = np.array([9.0, 1.0, 1.0, 5.0])
    assert ev.score_flags(t, d, w).success
    assert not ev.score_flags(t, d, np.ones(4)).success


def test_rule_edge_cases() -> None:
    assert ev.success_rule(90.0, 110.0, 100.0)
    assert not ev.success_rule(89.99, 100.0, 100.0)
    assert not ev.success_rule(100.0, 110.01, 100.0)
    assert ev.success_rule(0.0, 0.0, 0.0)  # nothing occluded, nothing detected
    assert not ev.success_rule(0.0, 1.0, 0.0)
    none = ev.score_flags([False, False], [False, False], [1.0, 1.0])
    assert math.isnan(none.precision) and math.isnan(none.recall)
    with pytest.raises(ValueError, match="one length"):
        ev.score_flags([True], [True, False], [1.0, 1.0])


def test_rule_slack_is_relative_to_the_lengths_with_a_floor_of_one() -> None:
    # Sums over thousands of points round: 1e-9 of the larger length is forgiven, no more.
    assert ev.success_rule(0.9e6 - 5e-4, 0.9e6, 1e6)
    assert not ev.success_rule(0.9e6 - 5e-3, 0.9e6, 1e6)
    assert ev.success_rule(0.9 - 0.5e-9, 0.9, 1.0)
    assert not ev.success_rule(0.9 - 2e-9, 0.9, 1.0)


@pytest.mark.parametrize("unit", [1.0, 0.01])
def test_scores_of_short_lengths_and_of_zero_one_flags(unit: float) -> None:
    # Lengths under one pixel still have a precision and a recall; 0/1 integers are flags.
    w = np.full(4, unit)
    s = ev.score_flags([1, 1, 0, 0], [1, 0, 1, 0], w)
    assert s == ev.score_flags([True, True, False, False], [True, False, True, False], w)
    assert (s.true_length, s.detected_length, s.overlap) == pytest.approx(
        (2 * unit, 2 * unit, unit)
    )
    assert (s.precision, s.recall) == pytest.approx((0.5, 0.5))


def _row(**kw: Any) -> ev.CaseResult:
    base: dict[str, Any] = dict(
        class_name="c", member=2, kind="rectangle", mode="add", level=30, achieved=0.3,
        method="m", success=False, precision=1.0, recall=1.0, true_fraction=0.3,
        detected_fraction=0.3, occluded=True, recovery_error=0.0, occluded_error=0.1,
        seconds=0.0,
    )  # fmt: skip
    base.update(kw)
    return ev.CaseResult(**base)


def test_outcome_names_the_half_of_the_rule_a_case_failed() -> None:
    assert ev.outcome(_row(success=True)) == "success"
    assert ev.outcome(_row(occluded=False, detected_fraction=0.0, recall=0.0)) == "missed"
    # Under 90 % of T found, |D| within 110 % of |T|.
    assert ev.outcome(_row(recall=0.85, detected_fraction=0.26)) == "short"
    # All of T, and 20 % more.
    assert ev.outcome(_row(recall=1.0, detected_fraction=0.36)) == "long"
    # Half of T, and twice its length detected: mostly elsewhere.
    assert ev.outcome(_row(recall=0.5, detected_fraction=0.6, precision=0.25)) == "misplaced"
    nan = math.nan
    failed = _row(precision=nan, recall=nan, detected_fraction=nan, occluded=False, error="boom")
    assert ev.outcome(failed) == "failed"
    with pytest.raises(ValueError, match="occluded cases"):
        ev.outcome(_row(mode="none", kind="none", level=0))


def test_a_case_short_only_by_what_barely_shows_is_shallow() -> None:
    # 85 % of T = 0.3 found (0.255); the missed points within SHALLOW_PX of the original
    # contour make up 0.02: with them 0.275 >= 0.27 found and 0.28 <= 0.33 detected.
    assert ev.outcome(_row(recall=0.85, detected_fraction=0.26, shallow_missed=0.02)) == "shallow"
    # 0.265 < 0.27: short even counting them; none measured (NaN) or none missed: short.
    assert ev.outcome(_row(recall=0.85, detected_fraction=0.26, shallow_missed=0.01)) == "short"
    assert ev.outcome(_row(recall=0.85, detected_fraction=0.26)) == "short"
    assert ev.outcome(_row(recall=0.85, detected_fraction=0.26, shallow_missed=0.0)) == "short"
    # Enough with them, but then over 110 % detected: short.
    assert ev.outcome(_row(recall=0.85, detected_fraction=0.32, shallow_missed=0.02)) == "short"
    # Long and misplaced cases stay what they are.
    assert ev.outcome(_row(recall=1.0, detected_fraction=0.36, shallow_missed=0.02)) == "long"


def _sliver_case() -> tuple[Any, np.ndarray]:
    """A 60 px square with a rectangle added over its left part: 10 px out on the left, 3 px
    (a sliver) above and below."""
    from recontour.occlusion import ground_truth

    mask = np.zeros((120, 120), np.uint8)
    mask[30:90, 30:90] = 1
    occluded = mask.copy()
    occluded[27:93, 20:60] = 1
    truth = ground_truth(mask, occluded)
    assert truth is not None
    t = truth.target
    # Distance of each target point to the original square's outline (x, y in 30..89).
    dx = np.maximum(np.maximum(30 - t[:, 0], t[:, 0] - 89), 0)
    dy = np.maximum(np.maximum(30 - t[:, 1], t[:, 1] - 89), 0)
    return truth, np.hypot(dx, dy)


@pytest.mark.parametrize("finds", ["deep", "all"])
def test_score_case_measures_the_undetected_true_points_that_barely_show(finds: str) -> None:
    truth, off = _sliver_case()
    t, occluded = truth.target, truth.target_occluded
    deep = occluded & (off > ev.SHALLOW_PX)
    assert 0 < deep.sum() < occluded.sum()  # the sliver is part of the truth
    flags = deep if finds == "deep" else occluded
    det = _Det(np.zeros((3, 2)), t, flags, truth.original)
    task = ev._Task("square", 2, "square-2", "square-1", "add", (), (), (), 0, None)
    grid = (120, 120)
    # Three templates: this one, one that finds all of T, and one whose detection failed.
    found_all = _Det(np.zeros((3, 2)), t, occluded, truth.original)
    case = ev._Inputs(
        target=t, truth=occluded, achieved=truth.hidden_fraction,
        target_field=ev._Field(t.astype(np.intp), grid), occluded_error=0.1,
        original=truth.original, original_field=ev._Field(truth.original.astype(np.intp), grid),
        area=3600.0,
    )  # fmt: skip
    row = ev._score_case(
        task=task, kind="rectangle", level=30, method="m", det=det, seconds=0.0, error="",
        case=case, refine_ends=False, alternatives=[det, found_all, None],
    )  # fmt: skip
    w = arc_weights(t)
    assert row.templates_succeeding == pytest.approx((1 + (finds == "all")) / 3)
    if finds == "deep":
        sliver = float(w[occluded & ~deep].sum() / w.sum())
        assert row.shallow_missed == pytest.approx(sliver)
        assert row.recall < 0.9 and ev.outcome(row) == "shallow"
    else:
        assert row.shallow_missed == 0.0 and ev.outcome(row) == "success"


def test_outcome_of_an_occluded_reading_that_flags_nothing_is_missed() -> None:
    assert ev.outcome(_row(occluded=True, detected_fraction=0.0, recall=0.0)) == "missed"
    assert ev.outcome(_row(occluded=False, detected_fraction=0.05, recall=0.1)) == "missed"
    assert ev.outcome(_row(occluded=True, detected_fraction=1e-6, recall=0.0)) == "short"


def test_choice_ceiling_per_mode_and_level() -> None:
    # add: one case at 20 % some template passes, one at 30 % none does; cut: both at 20 % pass
    rows = [
        _row(mode="add", level=20, templates_succeeding=0.5),
        _row(mode="add", level=30, templates_succeeding=0.0),
        _row(mode="cut", level=20, templates_succeeding=1 / 13),
        _row(mode="cut", level=20, templates_succeeding=0.2),
    ]
    clear = [
        _row(mode="none", kind="none", level=0, templates_succeeding=1.0),
        _row(mode="none", kind="none", level=0, templates_succeeding=0.0),
    ]
    c = ev._choice_ceiling(rows, clear, ["add", "cut"], [20, 30])
    assert c is not None
    assert c["success"]["add"] == {"overall": 0.5, "by_level": {20: 1.0, 30: 0.0}}
    assert c["success"]["cut"]["overall"] == 1.0
    assert c["success"]["cut"]["by_level"][20] == 1.0
    assert math.isnan(c["success"]["cut"]["by_level"][30])
    assert c["unoccluded_correct"] == 0.5
    assert ev._choice_ceiling([_row()], [], ["add"], [30]) is None  # one template: no ceiling


def _goal_inputs(
    add: dict[int, float], cut: dict[int, float], ratio: dict[int, float], unocc: float
) -> tuple[Any, ...]:
    success = {"add": {"by_level": add}, "cut": {"by_level": cut}}
    recovery = {m: {lv: {"ratio": r} for lv, r in ratio.items()} for m in ("add", "cut")}
    levels = sorted(add)
    return success, {"a": 1.0, "b": unocc}, recovery, ["add", "cut"], levels


def test_goals_are_met_at_their_bounds_and_missed_past_them() -> None:
    levels = [10, 20, 30, 60, 70, 80]
    ok = {10: 0.0, 20: 0.7, 30: 0.9, 60: 0.9, 70: 0.9, 80: 0.0}  # 10 and 80 % count for nothing
    ratio = {10: 5.0, 20: 1 / 3, 30: 1 / 3, 60: 1 / 3, 70: 5.0, 80: 5.0}  # 20-60 % only
    met = ev._goals(*_goal_inputs(ok, ok, ratio, 0.95))
    assert met == {
        "success_30_70": True,
        "success_20": True,
        "unoccluded_per_class": True,
        "recovery_ratio_20_60": True,
    }
    for lv, goal in ((30, "success_30_70"), (70, "success_30_70"), (20, "success_20")):
        low = dict(ok)
        low[lv] -= 1e-6
        assert ev._goals(*_goal_inputs(ok, low, ratio, 0.95))[goal] is False, lv
    for lv in (20, 60):
        high = dict(ratio)
        high[lv] += 1e-6
        assert ev._goals(*_goal_inputs(ok, ok, high, 0.95))["recovery_ratio_20_60"] is False, lv
    assert ev._goals(*_goal_inputs(ok, ok, ratio, 0.95 - 1e-6))["unoccluded_per_class"] is False
    # levels without a goal, or NaN rates: no verdict
    nan = {lv: math.nan for lv in levels}
    assert set(ev._goals(*_goal_inputs(nan, nan, nan, math.nan)).values()) == {None, True}
    assert levels == sorted(ok)


def test_outcome_shares_cover_every_case_once() -> None:
    rows = [
        _row(success=True),
        _row(recall=0.85, detected_fraction=0.26),
        _row(recall=0.85, detected_fraction=0.26),
        _row(occluded=False, detected_fraction=0.0, recall=0.0),
    ]
    shares = ev._outcome_shares(rows)
    assert list(shares) == list(ev.OUTCOMES)
    assert shares["success"] == 0.25 and shares["short"] == 0.5 and shares["missed"] == 0.25
    assert sum(shares.values()) == pytest.approx(1.0)
    assert all(math.isnan(v) for v in ev._outcome_shares([]).values())


# ------------------------------------------------------------------------------------------
# Mapping detections to the contour, distances
# ------------------------------------------------------------------------------------------


def _pixel_square(lo: int = 10, hi: int = 49) -> np.ndarray:
    from recontour.io import contour_from_mask

    m = np.zeros((60, 60), np.uint8)
    m[lo : hi + 1, lo : hi + 1] = 1
    c = contour_from_mask(m)
    assert c is not None
    return c


def test_transfer_flags_reversed_and_shifted_resampling() -> None:
    contour = _pixel_square()  # 156 px perimeter
    n = len(contour)
    pos = np.concatenate([[0.0], np.cumsum(arc_weights(contour))[:-1]])
    # A resampling of 52 points (every 3 px), reversed and starting elsewhere, like a detector's.
    idx = np.arange(0, n, 3)
    points = contour[idx][::-1]
    points = np.roll(points, 17, axis=0) + 0.3  # and slightly off the pixel centres
    flags = (pos[idx][::-1] >= 30) & (pos[idx][::-1] < 90)
    flags = np.roll(flags, 17)
    mapped = ev.transfer_flags(contour, points, flags)
    want = (pos >= 30) & (pos < 90)
    assert (mapped != want).sum() <= 4  # at most a spacing's worth at the two ends
    assert not ev.transfer_flags(contour, points, np.zeros(len(points), bool)).any()
    assert ev.transfer_flags(contour, points, np.ones(len(points), bool)).all()
    # The fast path (a distance field) gives the same answer.
    fieldmap = ev._Field(contour.astype(np.intp), (60, 60))
    np.testing.assert_array_equal(
        ev.transfer_flags(contour, points, flags, _field=fieldmap), mapped
    )


def test_contour_distance() -> None:
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    circle = np.stack([np.cos(t), np.sin(t)], 1)
    assert ev.contour_distance(50 * circle, 50 * circle) == pytest.approx(0.0, abs=1e-6)
    assert ev.contour_distance(50 * circle, 53 * circle) == pytest.approx(3.0, rel=0.01)
    a, b = 50 * circle, 40 * circle + [5.0, 0.0]
    assert ev.contour_distance(a, b) == pytest.approx(ev.contour_distance(b, a), rel=1e-3)
    assert math.isnan(ev.contour_distance(a[:2], b))
    assert math.isnan(ev.contour_distance(np.zeros((5, 2)), b))  # no length
    # the start and the orientation do not matter
    assert ev.contour_distance(np.roll(a, 37, axis=0)[::-1], b) == pytest.approx(
        ev.contour_distance(a, b), rel=1e-3
    )


def test_field_distance_agrees_with_exact() -> None:
    contour = _pixel_square(15, 44).astype(np.float64)
    fieldmap = ev._Field(contour.astype(np.intp), (60, 60))
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    other = np.stack([30 + 20 * np.cos(t), 30 + 17 * np.sin(t)], 1)
    exact = ev.contour_distance(other, contour)
    assert ev._distance_via_field(other, fieldmap, contour) == pytest.approx(exact, abs=0.3)


def test_an_unchanged_contour_scores_as_the_occluded_one_whatever_its_start_or_direction() -> None:
    # The recovered contour of a detection that finds nothing is the target itself, maybe walked
    # the other way from another point: its error must be the occluded contour's, so that the
    # recovered/occluded ratio is 1 for it (resampling either one first made it 1.02-1.06).
    contour = _pixel_square(15, 44).astype(np.float64)
    fieldmap = ev._Field(contour.astype(np.intp), (60, 60))
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    other = np.rint(np.stack([30 + 20 * np.cos(t), 30 + 17 * np.sin(t)], 1))
    base = ev._distance_via_field(other, fieldmap, contour)
    assert base > 1.0
    for same in (other[::-1], np.roll(other, 77, axis=0), np.roll(other[::-1], 5, axis=0)):
        assert ev._distance_via_field(same, fieldmap, contour) == pytest.approx(base, rel=1e-12)
    assert math.isnan(ev._distance_via_field(other[:2], fieldmap, contour))


def test_distances_weigh_points_by_length_and_take_triangles() -> None:
    contour = _pixel_square(15, 44).astype(np.float64)
    fieldmap = ev._Field(contour.astype(np.intp), (60, 60))
    box = np.array([[5.0, 5.0], [15.0, 5.0], [44.0, 5.0], [54.0, 5.0], [54.0, 54.0], [5.0, 54.0]])
    base = ev._distance_via_field(box, fieldmap, contour)
    # 28 more points where the top edge runs 10 px from the square's stand for no more length
    top = np.stack([np.arange(16.0, 44.0), np.full(28, 5.0)], 1)
    dense = np.vstack([box[:2], top, box[2:]])
    assert ev._distance_via_field(dense, fieldmap, contour) == pytest.approx(base, rel=1e-9)
    assert ev._distance_via_field(contour[::-1], fieldmap, contour) == pytest.approx(0.0)
    tri = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    assert ev.contour_distance(tri, tri) == pytest.approx(0.0, abs=1e-9)
    assert np.isfinite(ev._distance_via_field(tri + 20.0, fieldmap, contour))
    assert math.isnan(ev.contour_distance(tri, np.array([[0.0, 0.0], [1.0, np.nan], [2.0, 0.0]])))


@needs_data
def test_find_members_handles_case_and_padding() -> None:
    assert DATA is not None
    members = ev.find_members(DATA)
    assert len(members) == 70
    assert sorted(members["bottle"]) == list(range(1, 21))  # bottle-01.gif ...
    assert sorted(members["bone"]) == list(range(1, 21))  # Bone-1.gif ...
    for name in ev.DEFAULT_CLASSES:
        assert len(members[name]) == 20


# ------------------------------------------------------------------------------------------
# End to end, with stub detectors (no compiled core needed)
# ------------------------------------------------------------------------------------------


@dataclass
class _Det:
    model_points: np.ndarray
    target_points: np.ndarray
    target_occluded: np.ndarray
    recovered: np.ndarray
    evidence: np.ndarray = field(default_factory=lambda: np.zeros(100))
    model_occluded: np.ndarray = field(default_factory=lambda: np.zeros(100, bool))
    regions: list[tuple[int, int]] = field(default_factory=list)

    @property
    def occluded(self) -> bool:
        return bool(self.target_occluded.any())


def never(model: Any, target: Any, **_: Any) -> _Det:
    t = np.asarray(target, float)
    return _Det(np.asarray(model, float), t, np.zeros(len(t), bool), t)


def everywhere(model: Any, target: Any, **_: Any) -> _Det:
    t = np.asarray(target, float)
    return _Det(np.asarray(model, float), t, np.ones(len(t), bool), t)


def random_half(model: Any, target: Any, **_: Any) -> _Det:
    t = np.asarray(target, float)
    rng = np.random.default_rng(len(t))
    flags = np.zeros(len(t), bool)
    start = int(rng.integers(len(t)))
    flags[np.arange(start, start + len(t) // 3) % len(t)] = True
    return _Det(np.asarray(model, float), t, flags, t)


class _Oracle:
    """Knows the truth of the case being evaluated (recorded as it is generated)."""

    def __init__(self, *, resample: int | None = None) -> None:
        self.current: Occlusion | None = None
        self.resample = resample

    def record(self, real: Any) -> Any:
        def wrapper(*args: Any) -> Occlusion | None:
            self.current = real(*args)
            return self.current

        return wrapper

    def __call__(self, model: Any, target: Any, **_: Any) -> _Det:
        t = np.asarray(target, float)
        o = self.current
        if o is None or not np.array_equal(o.truth.target, t):
            return never(model, target)  # an unoccluded member
        truth, recovered = o.truth.target_occluded, o.truth.original
        if self.resample is None:
            return _Det(np.asarray(model, float), t, truth, recovered)
        # Like a real detector: a reversed, shifted resampling of the target, flags on it.
        idx = np.linspace(0, len(t), self.resample, endpoint=False).astype(int)[::-1]
        idx = np.roll(idx, 7)
        return _Det(np.asarray(model, float), t[idx], truth[idx], recovered)


def _run(tmp: Path, detector: Any, **kw: Any) -> ev.Summary:
    options: dict[str, Any] = dict(
        classes=["bell", "bottle"],
        members=2,
        levels=[30, 60],
        methods=["paper"],
        workers=1,
        quiet=True,
        plots=False,
    )
    options.update(kw)
    assert DATA is not None
    return ev.evaluate_mpeg7(DATA, tmp, detector=detector, **options)


def _bounds_ok(s: ev.Summary, method: str = "paper") -> bool:
    """What a working detector must reach on the small run, and a broken one cannot."""
    modes = s.report["config"]["modes"]
    success = min(s.success(method, m) for m in modes)
    unocc = s.unoccluded(method)
    m = s.report["methods"][method]
    precision = min(m["quality"][mode]["precision"] or 0.0 for mode in modes)
    return success >= 0.5 and unocc >= 0.5 and precision >= 0.5


@needs_data
def test_end_to_end_oracle_passes_and_broken_detectors_fail(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = ev.occlusion_case
    oracle = _Oracle()
    monkeypatch.setattr(ev, "occlusion_case", oracle.record(real))
    s = _run(tmp_path / "oracle", oracle)
    cases = s.report["cases"]
    assert cases["occluded"] + cases["skipped"] == 2 * 2 * 5 * 2 * 2
    assert cases["skipped"] <= 4
    assert cases["unoccluded"] == 4
    assert cases["max_level_error"] <= 0.03
    for mode in ("add", "cut"):
        assert s.success("paper", mode) == 1.0
        q = s.report["methods"]["paper"]["quality"][mode]
        assert q["precision"] == pytest.approx(1.0) and q["recall"] == pytest.approx(1.0)
        for rec in s.report["methods"]["paper"]["recovery"][mode].values():
            assert rec["recovered"] < 0.05 * rec["occluded"]  # the oracle recovers the original
    assert s.unoccluded("paper") == 1.0
    assert _bounds_ok(s)
    assert s.report["methods"]["paper"]["goals"] == {
        "success_30_70": True,
        "success_20": None,  # level 20 not run
        "unoccluded_per_class": True,
        "recovery_ratio_20_60": True,
    }

    # A resampling oracle (100 points, reversed, shifted) still succeeds nearly always: the
    # mapping from detector points to contour pixels loses little.
    resampled = _Oracle(resample=100)
    monkeypatch.setattr(ev, "occlusion_case", resampled.record(real))
    s2 = _run(tmp_path / "resampled", resampled)
    assert min(s2.success("paper", m) for m in ("add", "cut")) >= 0.8
    assert _bounds_ok(s2)

    monkeypatch.undo()
    for broken in (never, everywhere, random_half):
        sb = _run(tmp_path / broken.__name__, broken)
        assert not _bounds_ok(sb), broken.__name__
    s_never = _run(tmp_path / "never", never)
    assert s_never.success("paper", "add") == 0.0 and s_never.unoccluded("paper") == 1.0
    s_all = _run(tmp_path / "everywhere", everywhere)
    assert s_all.success("paper", "add") <= 0.1 and s_all.unoccluded("paper") == 0.0


@needs_data
@needs_core
@pytest.mark.xfail(
    reason="issue 3: the detector does not reach these bounds yet; drop this mark when it does",
    strict=False,
)
@pytest.mark.parametrize("method", ["ours", "paper"])
def test_real_detector_meets_the_bounds(tmp_path: Path, method: str) -> None:
    s = _run(tmp_path, None, methods=[method])
    assert s.report["cases"]["detector_errors"] == 0
    assert _bounds_ok(s, method)


@needs_data
def test_outputs(tmp_path: Path) -> None:
    s = _run(
        tmp_path,
        random_half,
        classes="bell",
        members=1,
        kinds=["rectangle", "two"],
        methods=["paper", "crude"],
        plots=True,
    )
    names = {p.name for p in s.files}
    assert {
        "cases.csv",
        "summary.json",
        "summary.md",
        "figure10_add.png",
        "figure10_cut.png",
        "figure11.png",
        "recovery_error.png",
        "success_vs_level.png",
        "gallery_paper.png",
        "gallery_crude.png",
    } <= names
    for p in s.files:
        assert p.stat().st_size > 0
    with (tmp_path / "cases.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(s.rows) == 2 * (2 * 2 * 2 * 1 - s.report["cases"]["skipped"] + 1)
    assert list(rows[0]) == [
        "class", "member", "kind", "mode", "level", "achieved", "method", "success", "precision",
        "recall", "true_fraction", "detected_fraction", "occluded", "recovery_error",
        "occluded_error", "seconds", "error", "shallow_missed", "templates_succeeding",
    ]  # fmt: skip
    for r in rows:
        if r["mode"] != "none":
            assert abs(float(r["achieved"]) - int(r["level"]) / 100) <= 0.03
            assert 0 < float(r["true_fraction"]) <= 1
    report = json.loads((tmp_path / "summary.json").read_text())
    assert report["config"]["classes"] == ["bell"]
    assert set(report["methods"]) == {"paper", "crude"}
    assert "| paper | add |" in (tmp_path / "summary.md").read_text()
    shares = report["methods"]["paper"]["outcomes"]["add"]["overall"]
    assert set(shares) == set(ev.OUTCOMES)
    assert sum(shares.values()) == pytest.approx(1.0)
    assert shares["success"] == pytest.approx(s.success("paper", "add"))
    assert "| method | mode | success | missed | shallow |" in (tmp_path / "summary.md").read_text()
    # Every rate has its interval, around it; one member: every draw is that member.
    for m in report["methods"].values():
        for mode in ("add", "cut"):
            lo, hi = m["success"][mode]["ci95"]
            assert lo <= m["success"][mode]["overall"] <= hi
            for lv, rate in m["success"][mode]["by_level"].items():
                if rate is not None:
                    assert m["success"][mode]["ci95_by_level"][lv] == [rate, rate]
        u = m["unoccluded_correct"]
        assert u["ci95"] == [u["overall"], u["overall"]]
    assert "95 % intervals" in (tmp_path / "summary.md").read_text()
    # One template each: no choice to measure.
    assert all(r["templates_succeeding"] == "" for r in rows)
    assert report["methods"]["paper"]["choice_ceiling"] is None
    assert "perfect choice" not in (tmp_path / "summary.md").read_text()


class _SecondOnly(_Oracle):
    """Knows the truth only when given a case's second template: a method choosing its
    first one fails every occluded case that a perfect choice among the templates passes."""

    def __init__(self) -> None:
        super().__init__()
        self.seen: Occlusion | None = None
        self.calls = 0

    def __call__(self, model: Any, target: Any, **kw: Any) -> _Det:
        if self.current is not self.seen:
            self.seen, self.calls = self.current, 0
        self.calls += 1
        return super().__call__(model, target, **kw) if self.calls == 2 else never(model, target)


@needs_data
@needs_core
def test_the_choice_ceiling_is_what_the_best_template_of_each_case_passes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    oracle = _SecondOnly()
    monkeypatch.setattr(ev, "occlusion_case", oracle.record(ev.occlusion_case))
    monkeypatch.setitem(ev.METHODS, "three", {"method": "paper", "templates": 3})
    s = _run(tmp_path, oracle, classes="bell", levels=[40], kinds=["rectangle"], methods=["three"])
    occluded = [r for r in s.rows if r.mode != "none"]
    assert occluded and all(r.templates_succeeding == pytest.approx(1 / 3) for r in occluded)
    assert all(r.templates_succeeding == 1.0 for r in s.rows if r.mode == "none")
    ceiling = s.report["methods"]["three"]["choice_ceiling"]
    for mode in ("add", "cut"):
        assert s.success("three", mode) == 0.0  # the stubs cannot be ranked: the first is kept
        assert ceiling["success"][mode]["overall"] == 1.0
        assert ceiling["success"][mode]["by_level"]["40"] == 1.0
    assert ceiling["unoccluded_correct"] == 1.0
    md = (tmp_path / "summary.md").read_text()
    assert "perfect choice" in md and "| three | add | 1.00 | 1.00 | 1.00 |" in md


@needs_data
def test_bad_options(tmp_path: Path) -> None:
    assert DATA is not None
    with pytest.raises(ValueError, match="unknown class"):
        ev.evaluate_mpeg7(DATA, tmp_path, classes=["unicorn"], detector=never, quiet=True)
    with pytest.raises(ValueError, match="unknown method"):
        ev.evaluate_mpeg7(DATA, tmp_path, methods=["magic"], detector=never, quiet=True)
    with pytest.raises(ValueError, match="levels"):
        ev.evaluate_mpeg7(DATA, tmp_path, levels=[0, 50], detector=never, quiet=True)
    with pytest.raises(FileNotFoundError):
        ev.evaluate_mpeg7(tmp_path / "nowhere", tmp_path, detector=never, quiet=True)


def crash_on_length(model: Any, target: Any, **_: Any) -> _Det:
    """Kills its worker process on one target (by its length), like a crash in the core."""
    import multiprocessing

    if multiprocessing.parent_process() is not None and len(target) == int(
        os.environ.get("RECONTOUR_TEST_CRASH_LEN", "-1")
    ):
        os._exit(3)
    return random_half(model, target)


@needs_data
def test_a_crashing_worker_fails_its_cases_not_the_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert DATA is not None
    from recontour.io import read_mask
    from recontour.occlusion import prepare

    victim = prepare(read_mask(DATA / "bottle-02.gif")).contour  # its unoccluded case
    monkeypatch.setenv("RECONTOUR_TEST_CRASH_LEN", str(len(victim)))
    s = _run(tmp_path, crash_on_length, members=1, levels=[40], kinds=["rectangle"], workers=2)
    crashed = [r for r in s.rows if r.error]
    assert [(r.class_name, r.member, r.mode) for r in crashed] == [("bottle", 2, "none")]
    assert crashed[0].error == "worker process crashed"
    assert len(s.rows) == 2 * 3  # 2 classes x (add, cut, unoccluded), nothing lost


def square_or_die(n: int) -> int:
    """n * n, but kills its worker process on 3 (a worker, not the test's own process)."""
    import multiprocessing

    if multiprocessing.parent_process() is not None and n == 3:
        os._exit(3)
    return n * n


def test_the_pool_runs_any_task_in_order_and_marks_the_one_that_kills_its_worker() -> None:
    done: list[int] = []
    out = ev._run_pool(
        [5, 3, 1, 4, 2], 2, done.append, run=square_or_die, crashed=lambda t, why: (t, why)
    )
    assert out == [25, (3, "worker process crashed"), 1, 16, 4]
    assert sorted(done) == [1, 2, 3, 4, 5]  # each task reported done once


@needs_data
def test_workers_that_cannot_start_stop_the_run_with_a_reason(tmp_path: Path) -> None:
    """A script without a __main__ guard: each spawned worker runs it again and dies. The run
    says why and how to fix it, instead of recording every case as crashed."""
    import subprocess
    import sys

    script = tmp_path / "unguarded.py"
    script.write_text(
        "import recontour.evaluation as ev\n"
        f"ev.evaluate_mpeg7({str(DATA)!r}, {str(tmp_path / 'out')!r}, classes=['bottle'],\n"
        "    members=1, levels=[40], kinds=['rectangle'], methods=['crude'], workers=2,\n"
        "    quiet=True, plots=False)\n"
    )
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode != 0
    assert "RuntimeError: the evaluation's worker processes died" in done.stderr
    assert "__main__" in done.stderr and "workers=1" in done.stderr
    assert not (tmp_path / "out" / "cases.csv").exists()


# ------------------------------------------------------------------------------------------
# The command
# ------------------------------------------------------------------------------------------


def test_cli_user_errors(tmp_path: Path) -> None:
    from recontour.cli import UserError

    args = evaluate_args(
        ["evaluate", "mpeg7", "--data", str(tmp_path / "nowhere"), "--out", str(tmp_path)]
    )
    assert args.func is ev.run
    with pytest.raises(UserError, match="no such data folder"):
        ev.run(args)
    if DATA is not None:
        args = evaluate_args(["evaluate", "mpeg7", "--data", str(DATA), "--classes", "unicorn"])
        with pytest.raises(UserError, match="unknown class unicorn"):
            ev.run(args)
        args = evaluate_args(["evaluate", "mpeg7", "--data", str(DATA), "--levels", "20,x"])
        with pytest.raises(UserError, match="levels"):
            ev.run(args)


@needs_data
@needs_core
def test_cli_real_detector_small_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A few real cases through the command and two worker processes, against loose bounds."""
    assert DATA is not None
    args = evaluate_args(
        [
            "evaluate", "mpeg7", "--data", str(DATA), "--out", str(tmp_path),
            "--classes", "bottle,bell", "--members", "2", "--levels", "40,60",
            "--kinds", "rectangle,ellipse,blob", "--methods", "paper,crude",
            "--workers", "2", "--quiet", "--no-plots",
        ]
    )  # fmt: skip
    assert ev.run(args) == 0
    out = capsys.readouterr().out
    assert "| paper | add |" in out
    report = json.loads((tmp_path / "summary.json").read_text())
    assert report["cases"]["detector_errors"] == 0
    with (tmp_path / "cases.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert {r["method"] for r in rows} == {"paper", "crude"}
    for r in rows:
        assert r["error"] == ""
        assert 0.0 <= float(r["detected_fraction"]) <= 1.0
        assert float(r["recovery_error"]) >= 0.0


def _five_members(monkeypatch: pytest.MonkeyPatch) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Five made-up class members "p-1" ... "p-5" standing in for the data's (``_template``
    patched, the pools cleared), and a target like none of them exactly."""
    t = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    shapes = {
        f"p-{k}": np.c_[(1 + 0.2 * k) * np.cos(t), np.sin(t) + 0.1 * k * np.sin(3 * t)] * 30
        for k in range(1, 6)
    }
    monkeypatch.setattr(ev, "_template", shapes.__getitem__)
    ev._POOLS.clear()
    return shapes, np.c_[1.5 * np.cos(t), np.sin(t)] * 44 + 3


def _rejects_bad_indices_and_targets(call: Any, target: np.ndarray) -> None:
    """A model set's per-model call (``ModelSet.dissimilarities``, ``ModelSet.detect``, the
    same loop) on a set of five: an index past its models, a degenerate target."""
    from recontour import ContourError

    with pytest.raises(ValueError, match="model index 5 is out of range for a set of 5"):
        call(target, [0, 5])
    with pytest.raises(ContourError, match=r"^target"):
        call(np.zeros((5, 2)), [0])


@needs_core
def test_a_class_pool_compares_as_the_plain_matching_does_and_is_built_once(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from recontour import _core
    from recontour._api import _params

    shapes, target = _five_members(monkeypatch)
    members = tuple(shapes)
    pool, at = ev._pool(members, {"method": "ours", "gain": 2.0})
    assert at == {p: i for i, p in enumerate(members)}
    assert ev._pool(members, {"method": "ours"})[0] is pool  # no Params field changed
    want = _core.dissimilarities([shapes[p] for p in ("p-4", "p-2")], target, _params(None, {}))
    np.testing.assert_array_equal(pool.dissimilarities(target, [3, 1]), want)
    assert len(set(want.tolist())) == 2
    # Other parameters, or other contours under the same names, are another pool.
    assert ev._pool(members, {"radii": [0.1, 0.2]})[0] is not pool
    monkeypatch.setitem(shapes, "p-2", shapes["p-2"] * 2)
    assert ev._pool(members, {})[0] is not pool
    _rejects_bad_indices_and_targets(pool.dissimilarities, target)
    with pytest.raises(TypeError, match="shape"):
        pool.dissimilarities(np.zeros((5, 3)), [0])


@needs_core
def test_a_class_pool_detects_as_detect_does_and_the_evaluation_detects_through_it(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import recontour

    shapes, target = _five_members(monkeypatch)
    members = tuple(shapes)
    options = {"method": "ours", "target_n": 120}
    pool, _ = ev._pool(members, options)
    target[:20] *= 1.3  # something for the detections to find
    found = pool.detect(target, [3, 1])
    assert len(found) == 2
    for d, name in zip(found, ("p-4", "p-2"), strict=True):
        one = recontour.detect(shapes[name], target, **options)
        for key, value in d.items():
            np.testing.assert_array_equal(np.asarray(value), np.asarray(getattr(one, key)), key)
    _rejects_bad_indices_and_targets(pool.detect, target)
    # The evaluation takes that way for recontour.detect and only for it.
    templates = ["p-4", "p-2"]
    pooled = ev._pooled_detections(recontour.detect, templates, target, options, members)
    assert pooled is not None and pooled[1] > 0
    np.testing.assert_array_equal(pooled[0][1].target_occluded, found[1]["target_occluded"])
    assert (
        ev._pooled_detections(lambda m, t, **o: None, templates, target, options, members) is None
    )
    assert ev._pooled_detections(recontour.detect, templates, target, options, ("p-4",)) is None
    custom = {**options, "gain": 2.0}  # an option of some other detector's
    assert ev._pooled_detections(recontour.detect, templates, target, custom, members) is None
    assert (
        ev._pooled_detections(recontour.detect, templates, np.zeros((5, 2)), options, members)
        is None
    )


@needs_core
def test_extra_templates_are_the_members_most_like_the_target_but_never_the_target(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    t = np.linspace(0, 2 * np.pi, 120, endpoint=False)

    def ellipse(a: float) -> np.ndarray:
        return np.c_[a * np.cos(t), np.sin(t) / a] * 40

    square = np.array([[-40, -40], [40, -40], [40, 40], [-40, 40]], float)
    shapes = {"c-1": square, "c-2": ellipse(1.0), "c-3": ellipse(2.2), "c-4": ellipse(1.15)}
    shapes |= {"c-5": ellipse(1.6), "c-6": square * 1.3}
    monkeypatch.setattr(ev, "_template", shapes.__getitem__)
    members = tuple(shapes)
    task = ev._Task("c", 2, "c-2", "c-1", "add", (), (), (), 0, None, members)
    target = ellipse(1.05)
    assert ev._templates(task, 1, target, {}) == ["c-1"]
    # The template first, then the least dissimilar others; the target's own member never.
    assert ev._templates(task, 3, target, {"method": "ours"}) == ["c-1", "c-4", "c-5"]
    # A custom detector's own option is not a matching parameter: the same shortlist.
    assert ev._templates(task, 3, target, {"gain": 2.0}) == ["c-1", "c-4", "c-5"]
    assert ev._templates(task, 9, target, {}) == ["c-1", "c-4", "c-5", "c-3", "c-6"]
    late = dataclasses.replace(task, member=4, path="c-4")
    assert ev._templates(late, 3, target, {}) == ["c-1", "c-2", "c-5"]
    assert ev.METHODS["ours-13"] == {
        "method": "ours",
        "templates": 13,
        "cut_edges": True,
        "target_n": 150,
    }


@needs_data
def test_the_multi_template_choice_is_detect_best_s_whatever_the_detector_s_own_options() -> None:
    import recontour

    assert DATA is not None
    files = ev.find_members(DATA)["bell"]
    occ = ev.occlusion_case(str(files[4]), "bell", 4, "rectangle", 30, "add", 0)
    assert occ is not None
    target = occ.truth.target
    paths = [str(files[k]) for k in (1, 2, 3, 5, 6)]

    def detector(model: Any, target: Any, *, gain: float, **options: Any) -> Any:
        assert gain == 2.0  # the detector's own option reaches it, and only it
        return recontour.detect(model, target, **options)

    det, seconds, error, every = ev._evaluate_best(
        detector, paths, target, {"method": "ours", "gain": 2.0}
    )
    best = recontour.detect_best([ev._template(p) for p in paths], target, threads=1)
    assert best.index != 0  # not the first template, which a failed ranking would fall back to
    assert error == "" and seconds > 0 and det is not None
    np.testing.assert_array_equal(det.model_points, best.detection.model_points)
    assert len(every) == len(paths) and every[best.index] is det  # every template's, in order
    assert det.regions == best.detection.regions
    # Compared through the class's pool (as the evaluation does), the same choice.
    members = tuple(str(files[k]) for k in range(1, 8))
    pooled, _, _, _ = ev._evaluate_best(
        detector, paths, target, {"method": "ours", "gain": 2.0}, members=members
    )
    assert pooled is not None
    np.testing.assert_array_equal(pooled.model_points, best.detection.model_points)
