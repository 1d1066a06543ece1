"""Uncertainty of the benchmark's rates: intervals that resample whole members, and the exact
sign test on paired cases.

The benchmark's cases are not independent: one member is occluded by five occluders at seven
levels in two modes, and a member that one template reads badly tends to fail in all of them.
An interval that treated the cases as independent draws would be too narrow, so
:func:`cluster_interval` resamples *clusters* (members): each bootstrap draw picks as many
members as there are, with replacement, and takes all of each picked member's cases. Paired
comparisons (two methods or two runs on the same cases) resample the per-case differences the
same way, and :func:`sign_test` gives the exact two-sided p-value of the discordant pairs
(McNemar's exact test).
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence

import numpy as np
from numpy.typing import ArrayLike

#: Bootstrap draws of :func:`cluster_interval`.
DRAWS = 2000

#: The central share of the bootstrap distribution an interval covers.
COVERAGE = 0.95


def cluster_interval(
    clusters: Sequence[Hashable],
    values: ArrayLike,
    *,
    draws: int = DRAWS,
    seed: int = 0,
) -> tuple[float, float]:
    """The 95 % percentile bootstrap interval of the mean of ``values``, resampling whole
    clusters (``values[i]`` belongs to ``clusters[i]``).

    Each draw picks as many clusters as there are, with replacement, and takes the mean of all
    their values (a cluster picked twice counts twice). Seeded: the same inputs give the same
    interval. NaN values are left out; ``(nan, nan)`` when nothing is left.

    Examples
    --------
    >>> lo, hi = cluster_interval(["a", "a", "b", "b"], [1.0, 1.0, 0.0, 0.0])
    >>> 0.0 <= lo <= 0.5 <= hi <= 1.0
    True
    >>> cluster_interval(["a", "b"], [1.0, 1.0])
    (1.0, 1.0)
    """
    v = np.asarray(values, dtype=np.float64)
    if len(v) != len(clusters):
        raise ValueError(f"{len(clusters)} cluster labels for {len(v)} values")
    keep = ~np.isnan(v)
    if not keep.any():
        return math.nan, math.nan
    labels: dict[Hashable, int] = {}
    index = np.array(
        [labels.setdefault(c, len(labels)) for c, k in zip(clusters, keep, strict=True) if k],
        dtype=np.intp,
    )
    k = len(labels)
    sums = np.bincount(index, weights=v[keep], minlength=k)
    counts = np.bincount(index, minlength=k).astype(np.float64)
    picks = np.random.default_rng(seed).integers(0, k, size=(draws, k))
    means = sums[picks].sum(axis=1) / counts[picks].sum(axis=1)
    tail = 100.0 * (1.0 - COVERAGE) / 2.0
    lo, hi = np.percentile(means, [tail, 100.0 - tail])
    return float(lo), float(hi)


def sign_test(gained: int, lost: int) -> float:
    """The exact two-sided p-value of ``gained`` against ``lost`` discordant pairs under the
    null that either is equally likely (McNemar's exact test); 1 when there are none.

    Examples
    --------
    >>> sign_test(0, 0)
    1.0
    >>> round(sign_test(9, 1), 4)
    0.0215
    """
    if gained < 0 or lost < 0:
        raise ValueError(f"counts must be non-negative, got {gained} and {lost}")
    n = gained + lost
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(gained, lost) + 1))
    return min(1.0, 2 * tail / (1 << n))  # exact integers: no overflow at any n
