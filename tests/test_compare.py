"""``recontour compare`` and its statistics: paired cases, intervals over members, the sign test."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from recontour._stats import cluster_interval, sign_test
from recontour.cli import main
from recontour.compare import COLUMNS, compare_runs

# --- the sign test ----------------------------------------------------------------------------


def test_sign_test_known_values() -> None:
    assert sign_test(0, 0) == 1.0
    assert sign_test(3, 3) == 1.0
    assert sign_test(1, 0) == 1.0  # one pair either way: p = 2 x 1/2
    assert sign_test(5, 0) == pytest.approx(2 / 32)
    assert sign_test(9, 1) == pytest.approx(2 * 11 / 1024)
    # Thousands of pairs: exact integers, no overflow.
    assert 0.0 < sign_test(1100, 900) < 1e-5
    with pytest.raises(ValueError, match="non-negative"):
        sign_test(-1, 2)


@given(st.integers(0, 60), st.integers(0, 60))
def test_sign_test_is_symmetric_and_a_probability(g: int, lost: int) -> None:
    p = sign_test(g, lost)
    assert p == sign_test(lost, g)
    assert 0.0 < p <= 1.0
    # One more gained pair on the side already ahead makes it less likely under the null.
    if g > lost:
        assert sign_test(g + 1, lost) < p


# --- intervals over members -------------------------------------------------------------------


def test_the_interval_of_a_constant_is_that_constant() -> None:
    assert cluster_interval(["a", "b", "c"], [0.25, 0.25, 0.25]) == (0.25, 0.25)


def test_cases_of_one_member_move_together() -> None:
    # Two members, 50 cases each, one passing all and one failing all: half the draws pick one
    # member twice, so the interval spans nearly 0 to 1. The same 100 values as 100 members of
    # one case each: the interval of a mean of 100 independent coin flips, about 0.4 to 0.6.
    values = [1.0] * 50 + [0.0] * 50
    lo, hi = cluster_interval(["a"] * 50 + ["b"] * 50, values)
    assert lo == 0.0 and hi == 1.0
    lo, hi = cluster_interval(list(range(100)), values)
    assert 0.35 < lo < 0.45 and 0.55 < hi < 0.65


def test_intervals_are_seeded_and_leave_nan_out() -> None:
    rng = np.random.default_rng(1)
    keys = list(rng.integers(0, 20, 200))
    values = list(rng.random(200))
    assert cluster_interval(keys, values) == cluster_interval(keys, values)
    assert cluster_interval(keys, values, seed=1) != cluster_interval(keys, values)
    lo, hi = cluster_interval(keys, values)
    assert lo < float(np.mean(values)) < hi
    with_nan = cluster_interval([*keys, "x"], [*values, math.nan])
    assert with_nan == (lo, hi)
    assert all(math.isnan(x) for x in cluster_interval(["a"], [math.nan]))
    with pytest.raises(ValueError, match="2 cluster labels for 3 values"):
        cluster_interval(["a", "b"], [1.0, 2.0, 3.0])


# --- compare_runs on hand-made runs -----------------------------------------------------------


def _write(folder: Path, rows: list[tuple[str, int, str, str, int, str, int]]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / "cases.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([*COLUMNS, "precision"])
        for r in rows:
            w.writerow([*r, ""])
    return folder


def _cases(method: str, passes: dict[tuple[int, int], int]) -> list[tuple]:
    """Bell members 2-5, a rectangle added at 20 and 40 %, and the unoccluded members:
    ``passes[(member, level)]`` (level 0: unoccluded), 0 where not given."""
    rows: list[tuple] = []
    for member in range(2, 6):
        for level in (20, 40):
            rows.append(("bell", member, "rectangle", "add", level, method, 0))
        rows.append(("bell", member, "none", "none", 0, method, 0))
    return [(*r[:6], passes.get((r[1], r[4]), 0)) for r in rows]


def test_pairs_cases_and_counts_gains_and_losses(tmp_path: Path) -> None:
    before = _write(tmp_path / "before", _cases("ours", {(2, 20): 1, (3, 20): 1, (2, 0): 1}))
    after = _write(
        tmp_path / "after",
        _cases("ours", {(2, 20): 1, (4, 20): 1, (5, 20): 1, (2, 40): 1, (2, 0): 1, (3, 0): 1}),
    )
    c = compare_runs(before, after, method="ours")
    assert [(x.mode, x.level) for x in c.cells] == [
        ("add", 20),
        ("add", 40),
        ("add", None),
        ("none", None),
    ]
    at20 = c.cell("add", 20)
    assert (at20.cases, at20.baseline, at20.candidate) == (4, 0.5, 0.75)
    assert (at20.gained, at20.lost, at20.difference) == (2, 1, 0.25)
    assert at20.p_value == pytest.approx(1.0)
    lo, hi = at20.interval
    assert lo <= 0.25 <= hi
    whole = c.cell("add")
    assert (whole.cases, whole.gained, whole.lost) == (8, 3, 1)
    assert c.cell("none").difference == 0.25
    assert (c.only_baseline, c.only_candidate) == (0, 0)
    with pytest.raises(KeyError):
        c.cell("cut", 20)
    table = c.table()
    assert "| add | 20% | 4 | 0.500 | 0.750 | 2 | 1 | +0.250" in table
    assert "| unoccluded | all | 4 |" in table
    assert json.loads(json.dumps(c.to_dict()))["cells"][0]["gained"] == 2


def test_two_methods_of_one_run_and_cases_in_one_run_only(tmp_path: Path) -> None:
    rows = _cases("ours", {}) + _cases("ours-13", {(m, 20): 1 for m in range(2, 6)})
    run = _write(tmp_path / "run", rows)
    c = compare_runs(run / "cases.csv", method="ours", candidate_method="ours-13")
    assert c.cell("add", 20).gained == 4 and c.cell("add", 40).gained == 0
    assert c.cell("add", 20).p_value == pytest.approx(2 / 16)
    # A second run with one member fewer: that member's cases are left out, and counted.
    fewer = _write(tmp_path / "fewer", [r for r in rows if r[1] != 5])
    c = compare_runs(run, fewer, method="ours-13")
    assert c.cell("add").cases == 6
    assert (c.only_baseline, c.only_candidate) == (3, 0)
    assert "Left out: 3 cases only in the baseline" in c.table()


def test_bad_comparisons_say_what_is_wrong(tmp_path: Path) -> None:
    run = _write(tmp_path / "run", _cases("ours", {}) + _cases("paper", {}))
    with pytest.raises(FileNotFoundError, match=r"no cases\.csv"):
        compare_runs(tmp_path / "nowhere")
    with pytest.raises(ValueError, match="has methods ours, paper: name one"):
        compare_runs(run)
    with pytest.raises(ValueError, match="both sides are method 'ours'"):
        compare_runs(run, run, method="ours")
    with pytest.raises(ValueError, match="no rows of method 'crude'; it has ours, paper"):
        compare_runs(run, method="ours", candidate_method="crude")
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match=r"is not a cases\.csv"):
        compare_runs(tmp_path / "other.csv")
    elsewhere = _write(tmp_path / "elsewhere", [("car", 2, "none", "none", 0, "ours", 1)])
    with pytest.raises(ValueError, match="no case is in both"):
        compare_runs(run, elsewhere, method="ours")


def test_the_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = _write(tmp_path / "run", _cases("ours", {}) + _cases("paper", {(2, 40): 1}))
    assert main(["compare", str(run), "--methods", "ours,paper"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("baseline: run: ours; candidate: run: paper")
    assert "| add | 40% | 4 | 0.000 | 0.250 | 1 | 0 |" in out
    assert main(["compare", str(run), "--methods", "ours,paper", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["cells"][1]["gained"] == 1
    for argv, message in [
        ([str(run)], "name one"),
        ([str(run), "--methods", "a,b,c"], "one or two names"),
        ([str(tmp_path / "nowhere"), "--methods", "ours"], "no cases.csv"),
    ]:
        assert main(["compare", *argv]) == 2
        err = capsys.readouterr().err
        assert err.startswith("recontour compare: error:") and message in err
        assert err.count("\n") == 1
