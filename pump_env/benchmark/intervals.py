"""95 % intervals for the benchmark's numbers, and which rows they cannot tell apart.

Each number gets the interval its sampling calls for (docs/benchmark.md, "Intervals"):

* a share of independent trials (healthy flights with a false alarm): the Wilson score
  interval (Wilson 1927), which stays inside 0 .. 1 and keeps its coverage at 0 or n
  successes;
* a count over an exposure (false alarms per flight hour): the exact Poisson interval
  (Garwood 1936), from the chi-square quantiles χ²(α/2; 2k)/2 and χ²(1 − α/2; 2k + 2)/2 on
  the count, divided by the hours. With no alarm the upper bound is 3.69 / hours, so a
  rate of 0.1 per flight hour is resolvable only from 37 healthy hours on;
* a ratio over clustered trials (the event detection rate: one jam flight holds several
  events whose outcomes go together; a Maintain pump's cost over its flight hours): a
  percentile bootstrap that resamples whole episodes (a cluster bootstrap, Field and
  Welsh 2007), so an interval is not narrowed by counting one flight's events as
  independent; at a share of 0 or 1, where no resample moves, the Wilson interval with
  each cluster one trial;
* balanced accuracy: a bootstrap stratified by class (each class's episodes resampled
  among themselves, so every class keeps its count); since a class's recall depends only
  on how many of its episodes were called right, a draw is one binomial per row of the
  confusion matrix. A class called right every time, or never, adds no spread: a blind
  row's score, which no draw changes, has an interval of width 0.

Bootstrap draws come from a fixed seed, so an interval is the same bits on every run.
Two rows are *tied* on a number when their intervals overlap (:func:`tied_with_best`): a
conservative rule, which never calls a difference that the intervals do not show.
"""

from __future__ import annotations

import numpy as np
from scipy import stats

#: Confidence level of every interval.
LEVEL = 0.95
#: Bootstrap resamples per interval, and the seed they are drawn from.
DRAWS = 4000
SEED = 0x1A7E


def _check_level(level: float) -> float:
    if not 0.0 < level < 1.0:
        raise ValueError(f"level = {level}: allowed strictly between 0 and 1")
    return (1.0 - level) / 2.0


def wilson(successes: int, trials: int, level: float = LEVEL) -> tuple[float, float]:
    """Wilson score interval of a share ``successes`` / ``trials`` (NaNs for no trial)."""
    alpha = _check_level(level)
    if not 0 <= successes <= trials:
        raise ValueError(f"successes = {successes}: need 0 <= successes <= trials ({trials})")
    if trials == 0:
        return float("nan"), float("nan")
    z = float(stats.norm.ppf(1.0 - alpha))
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z / (1 + z * z / trials) * np.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials))
    low = 0.0 if successes == 0 else max(0.0, centre - half)  # exact ends, not rounding's
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return float(low), float(high)


def poisson_rate(count: int, exposure: float, level: float = LEVEL) -> tuple[float, float]:
    """Exact (Garwood) interval of a rate ``count`` / ``exposure`` (events per unit of
    ``exposure``, say per flight hour); NaNs for no exposure."""
    alpha = _check_level(level)
    if count < 0:
        raise ValueError(f"count = {count}: must be >= 0")
    if not exposure > 0:
        return float("nan"), float("nan")
    low = 0.0 if count == 0 else float(stats.chi2.ppf(alpha, 2 * count)) / 2.0
    high = float(stats.chi2.ppf(1.0 - alpha, 2 * count + 2)) / 2.0
    return low / exposure, high / exposure


def _percentile(draws: np.ndarray, alpha: float) -> tuple[float, float]:
    draws = draws[np.isfinite(draws)]
    if draws.size == 0:
        return float("nan"), float("nan")
    low, high = np.quantile(draws, [alpha, 1.0 - alpha])
    return float(low), float(high)


def cluster_ratio(numerator, denominator, level: float = LEVEL, macro: bool = False,
                  draws: int = DRAWS, seed: int = SEED) -> tuple[float, float]:
    """Cluster-bootstrap interval of Σ numerator / Σ denominator over clusters (episodes):
    ``numerator`` and ``denominator`` one row per cluster, say detected and scored events
    of each flight. Given columns (one per kind), each resample's ratio is taken per
    column and, with ``macro``, averaged over the columns whose denominator is positive
    (a per-kind headline); without ``macro`` there must be one column. At a statistic of
    0 or 1, which no resample moves, the interval is widened to Wilson's with each
    cluster one trial. NaNs for no cluster or an empty denominator."""
    alpha = _check_level(level)
    num = np.asarray(numerator, dtype=np.float64)
    den = np.asarray(denominator, dtype=np.float64)
    if num.shape != den.shape:
        raise ValueError(f"numerator {num.shape} and denominator {den.shape} must have one shape")
    num, den = num.reshape(num.shape[0], -1), den.reshape(den.shape[0], -1)
    if num.shape[1] > 1 and not macro:
        raise ValueError("several columns need macro=True (their mean is the statistic)")
    if num.shape[0] == 0:
        return float("nan"), float("nan")
    index = np.random.default_rng(seed).integers(0, num.shape[0], size=(draws, num.shape[0]))
    top = np.stack([num[index, k].sum(axis=1) for k in range(num.shape[1])], axis=1)
    bottom = np.stack([den[index, k].sum(axis=1) for k in range(den.shape[1])], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratios = np.where(bottom > 0, top / bottom, np.nan)
    present = den.sum(axis=0) > 0  # the kinds the sample holds; a resample missing one is left out
    statistic = ratios[:, present].mean(axis=1) if present.any() else np.full(draws, np.nan)
    low, high = _percentile(statistic, alpha)
    if present.any():
        share = float(np.mean(num.sum(axis=0)[present] / den.sum(axis=0)[present]))
        if share in (0.0, 1.0):  # no resample can move it: bound it by its clusters as trials
            trials = int((den[:, present] > 0).any(axis=1).sum())
            wide = wilson(int(share) * trials, trials, level)
            low, high = min(low, wide[0]), max(high, wide[1])
    return low, high


def balanced_accuracy(confusion, level: float = LEVEL, draws: int = DRAWS,
                      seed: int = SEED) -> tuple[float, float]:
    """Class-stratified bootstrap interval of balanced accuracy (the mean over the rows
    present of each row's diagonal share) from a confusion matrix: rows the episodes'
    classes, the first columns the declared classes in the rows' order (extra columns, such
    as "premature" or "solver failure", are wrong calls)."""
    alpha = _check_level(level)
    m = np.asarray(confusion, dtype=np.int64)
    if m.ndim != 2 or m.shape[1] < m.shape[0] or (m < 0).any():
        raise ValueError("confusion: a matrix of counts >= 0 with at least as many columns as rows")
    rows = m.sum(axis=1)
    present = np.flatnonzero(rows)
    if present.size == 0:
        return float("nan"), float("nan")
    right = m[present, present]
    rng = np.random.default_rng(seed)
    recall = rng.binomial(rows[present], right / rows[present], size=(draws, present.size)) / rows[present]
    return _percentile(recall.mean(axis=1), alpha)


def tied_with_best(values: dict, intervals: dict, higher_is_better: bool = True) -> list:
    """The keys whose interval overlaps that of the best value's key (the best included),
    in the order of ``values``; keys with a NaN value or interval are left out."""
    finite = [k for k, v in values.items() if np.isfinite(v) and all(np.isfinite(intervals[k]))]
    if not finite:
        return []
    best = (max if higher_is_better else min)(finite, key=lambda k: values[k])
    low, high = intervals[best]
    return [k for k in finite if intervals[k][0] <= high and intervals[k][1] >= low]
