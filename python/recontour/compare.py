"""Paired comparison of two evaluation runs, or of two methods in one run; the ``compare``
command.

Two runs of ``recontour evaluate`` with the same options and seed generate the same occluded
cases, so a change to the detector can be judged case by case: which cases it gained, which it
lost. :func:`compare_runs` pairs the rows of two ``cases.csv`` files (or two methods of one) by
class, member, occluder, mode and level, and reports per mode and level (and for the unoccluded
members) both success rates, the cases gained and lost, the difference with its 95 % interval
(a bootstrap resampling members, each with all its cases: :mod:`recontour._stats`) and the
exact sign test's p-value on the gained and lost cases.

Examples
--------
From the shell, a change measured against a run made before it::

    recontour evaluate mpeg7 --members 5 --methods ours-13 --out out/before
    # ... change the detector, rebuild ...
    recontour evaluate mpeg7 --members 5 --methods ours-13 --out out/after
    recontour compare out/before out/after --methods ours-13

Two methods of one run::

    recontour compare out/evaluate-mpeg7 --methods ours,ours-13

From Python::

    from recontour.compare import compare_runs
    print(compare_runs("out/before", "out/after", method="ours-13").table())
"""

from __future__ import annotations

import argparse
import csv
import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from recontour._stats import cluster_interval, sign_test

#: What pairs two rows of ``cases.csv``: one occluded (or unoccluded) case.
CASE_KEY = ("class", "member", "kind", "mode", "level")

#: A case's :data:`CASE_KEY` values, as ``cases.csv`` spells them.
Case = tuple[str, ...]

#: ``cases.csv``'s columns that :func:`compare_runs` reads.
COLUMNS = (*CASE_KEY, "method", "success")


@dataclass(frozen=True, slots=True)
class CellComparison:
    """One cell of a :class:`Comparison`: the paired cases of one mode and level.

    Attributes
    ----------
    mode : str
        ``"add"``, ``"cut"``, or ``"none"`` for the unoccluded members (success is then
        "judged unoccluded").
    level : int or None
        The occlusion level in percent; None for every level of the mode together.
    cases : int
        Cases in both runs.
    baseline, candidate : float
        Their success rates.
    gained, lost : int
        Cases the candidate passes and the baseline fails, and the other way round.
    difference : float
        ``candidate - baseline``.
    interval : tuple of float
        95 % interval of ``difference``, resampling members (each with all its cases).
    p_value : float
        Exact two-sided sign test of ``gained`` against ``lost``.
    """

    mode: str
    level: int | None
    cases: int
    baseline: float
    candidate: float
    gained: int
    lost: int
    difference: float
    interval: tuple[float, float]
    p_value: float


@dataclass(frozen=True, slots=True)
class Comparison:
    """What :func:`compare_runs` finds.

    Attributes
    ----------
    baseline, candidate : str
        What was compared (``"<run>: <method>"``).
    cells : list of CellComparison
        Per mode: each level, then the mode as a whole; the unoccluded members last.
    only_baseline, only_candidate : int
        Cases found in one run only (left out: the runs' options differ).
    """

    baseline: str
    candidate: str
    cells: list[CellComparison]
    only_baseline: int
    only_candidate: int

    def cell(self, mode: str, level: int | None = None) -> CellComparison:
        """The cell of ``mode`` at ``level`` (None: the whole mode).

        Raises
        ------
        KeyError
            If the comparison has no such cell.
        """
        for c in self.cells:
            if c.mode == mode and c.level == level:
                return c
        raise KeyError(f"no cell for mode {mode!r} at level {level!r}")

    def table(self) -> str:
        """The comparison in Markdown, a row per cell."""
        head = ["mode", "level", "cases", "baseline", "candidate", "gained", "lost"]
        head += ["difference (95 %)", "p"]
        lines = [
            f"baseline: {self.baseline}; candidate: {self.candidate}",
            "",
            "| " + " | ".join(head) + " |",
            "|" + "---|" * len(head),
        ]
        for c in self.cells:
            lo, hi = c.interval
            cells = [
                "unoccluded" if c.mode == "none" else c.mode,
                "all" if c.level is None else f"{c.level}%",
                str(c.cases),
                f"{c.baseline:.3f}",
                f"{c.candidate:.3f}",
                str(c.gained),
                str(c.lost),
                f"{c.difference:+.3f} ({lo:+.3f}, {hi:+.3f})",
                f"{c.p_value:.3g}",
            ]
            lines.append("| " + " | ".join(cells) + " |")
        if self.only_baseline or self.only_candidate:
            lines += [
                "",
                f"Left out: {self.only_baseline} cases only in the baseline, "
                f"{self.only_candidate} only in the candidate (the runs' options differ).",
            ]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (every cell holds at least one case: no NaN)."""
        return asdict(self)


def _cases_file(run: str | Path) -> Path:
    path = Path(run)
    if path.is_dir():
        path = path / "cases.csv"
    if not path.is_file():
        raise FileNotFoundError(f"no cases.csv at {run} (give a run's --out folder or its file)")
    return path


def _read(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path} is not a cases.csv of recontour evaluate: no {missing}")
        return list(reader)


def _successes(rows: Sequence[Mapping[str, str]], method: str, where: Path) -> dict[Case, bool]:
    mine = {
        tuple(r[k] for k in CASE_KEY): r["success"] == "1" for r in rows if r["method"] == method
    }
    if not mine:
        known = sorted({r["method"] for r in rows})
        raise ValueError(f"{where} has no rows of method {method!r}; it has {', '.join(known)}")
    return mine


def _cell(mode: str, level: int | None, pairs: list[tuple[Case, bool, bool]]) -> CellComparison:
    a = np.array([x for _, x, _ in pairs], dtype=np.bool_)
    b = np.array([y for _, _, y in pairs], dtype=np.bool_)
    gained, lost = int(np.sum(b & ~a)), int(np.sum(a & ~b))
    members = [(key[0], key[1]) for key, _, _ in pairs]
    return CellComparison(
        mode=mode,
        level=level,
        cases=len(pairs),
        baseline=float(a.mean()),
        candidate=float(b.mean()),
        gained=gained,
        lost=lost,
        difference=float(b.mean() - a.mean()),
        interval=cluster_interval(members, b.astype(np.float64) - a),
        p_value=sign_test(gained, lost),
    )


def compare_runs(
    baseline: str | Path,
    candidate: str | Path | None = None,
    *,
    method: str | None = None,
    candidate_method: str | None = None,
) -> Comparison:
    """Compare two runs of ``recontour evaluate`` (or two methods of one) case by case.

    Parameters
    ----------
    baseline : str or Path
        A run's output folder, or its ``cases.csv``.
    candidate : str or Path, optional
        Another run (default: ``baseline`` itself, comparing two of its methods).
    method : str, optional, keyword-only
        The baseline's method; default: the only one it has.
    candidate_method : str, optional, keyword-only
        The candidate's method; default: ``method``.

    Returns
    -------
    Comparison
        Per mode and level, both success rates, the cases gained and lost, the difference with
        its 95 % interval and the sign test's p-value; cases in one run only are left out and
        counted.

    Raises
    ------
    FileNotFoundError
        If a run has no ``cases.csv``.
    ValueError
        If a file is not a ``cases.csv``, a method is missing or ambiguous, the same method of
        the same run is compared with itself, or no case is in both.
    """
    first = _cases_file(baseline)
    second = first if candidate is None else _cases_file(candidate)
    same = second.resolve() == first.resolve()
    rows_a = _read(first)
    rows_b = rows_a if same else _read(second)
    if method is None:
        known = sorted({r["method"] for r in rows_a})
        if len(known) != 1:
            raise ValueError(f"{first} has methods {', '.join(known)}: name one (method=...)")
        method = known[0]
    other = method if candidate_method is None else candidate_method
    if same and other == method:
        raise ValueError(
            f"both sides are method {method!r} of {first}: give a second run or a second method"
        )
    a = _successes(rows_a, method, first)
    b = _successes(rows_b, other, second)
    common = [k for k in a if k in b]
    if not common:
        raise ValueError(f"no case is in both {first} and {second}: were they run alike?")
    pairs = [(k, a[k], b[k]) for k in common]
    cells: list[CellComparison] = []
    modes = sorted({k[3] for k in common} - {"none"})
    for mode in modes:
        mine = [p for p in pairs if p[0][3] == mode]
        for level in sorted({int(p[0][4]) for p in mine}):
            cells.append(_cell(mode, level, [p for p in mine if int(p[0][4]) == level]))
        cells.append(_cell(mode, None, mine))
    clear = [p for p in pairs if p[0][3] == "none"]
    if clear:
        cells.append(_cell("none", None, clear))
    return Comparison(
        baseline=f"{first.parent.name or first}: {method}",
        candidate=f"{second.parent.name or second}: {other}",
        cells=cells,
        only_baseline=len(a) - len(common),
        only_candidate=len(b) - len(common),
    )


def register(subparsers: Any) -> None:
    """Add the ``compare`` subcommand to the ``recontour`` command's subparsers."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "compare",
        help="compare two evaluation runs (or two methods of one) case by case",
        description=(
            "Pair the cases of two runs of `recontour evaluate` (or two methods of one run) and "
            "print, per mode and level, both success rates, the cases gained and lost, the "
            "difference with its 95 % interval (bootstrap over members) and the sign test's p."
        ),
    )
    p.add_argument("baseline", type=Path, help="a run's --out folder, or its cases.csv")
    p.add_argument("candidate", type=Path, nargs="?", help="another run (default: the same)")
    p.add_argument(
        "--methods",
        default=None,
        metavar="A[,B]",
        help="the baseline's method and the candidate's (default: the same one; one name: "
        "both; needed when a run has several)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of Markdown")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``recontour compare``; returns the exit code."""
    from recontour.cli import UserError

    names = [] if args.methods is None else [m.strip() for m in args.methods.split(",")]
    if len(names) > 2 or any(not m for m in names):
        raise UserError(f"--methods takes one or two names, got {args.methods!r}")
    try:
        result = compare_runs(
            args.baseline,
            args.candidate,
            method=names[0] if names else None,
            candidate_method=names[1] if len(names) == 2 else None,
        )
    except (FileNotFoundError, ValueError) as exc:
        raise UserError(str(exc)) from None
    print(json.dumps(result.to_dict(), indent=1) if args.json else result.table())
    return 0
