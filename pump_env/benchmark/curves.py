"""Operating curves of a Detect row: how many events it detects against how many false
alarms it raises, as its alarm statistic is thresholded at every level, and the partial
area under that curve at low false-alarm rates.

A Detect agent may expose the statistic its alarm thresholds: after each ``act`` its
attribute ``alarm_score`` holds one number per sub-env, higher meaning surer of a fault
(a probability, a CUSUM over its threshold, a run length over its persistence). The
runner then records every decision's score, and the curve is the family of detectors
"alarm up while the score is at or above θ" over levels θ spanning the scores seen
(:data:`LEVELS` of them, denser where the scores are high, since that is where false
alarms are rare), each scored by the benchmark's own rules
(:func:`.metrics.score_alarms`). The row's own point, from its own alarms, stands beside
the curve: for a rule with persistence or hysteresis it can lie off it. An agent without
``alarm_score`` (a blind row, say) has its point alone.

The partial AUC (:func:`partial_auc`) is the mean event detection rate over false-alarm
rates from 0 to :data:`LOW_FALSE_ALARMS` per flight hour, reading at each rate the best
detection of a level whose rate is no higher (a staircase, so a curve is never credited
with a point between two levels it does not reach): 1 for a detector that detects every
event without a false alarm, 0 for one that detects nothing there.
"""

from __future__ import annotations

import numpy as np

from .metrics import SECONDS_PER_HOUR, score_alarms

#: Threshold levels per curve.
LEVELS = 64
#: The low-false-alarm region of the partial AUC [false alarms per flight hour]: the
#: v3 aim on the shift splits (the headline aim, 0.1, is resolved only over 37 healthy
#: hours or more, so a curve's shape below it is mostly noise).
LOW_FALSE_ALARMS = 1.0


def levels(scores: np.ndarray, count: int = LEVELS) -> np.ndarray:
    """Up to ``count`` threshold levels (ascending, distinct) for ``scores`` (every
    decision's): the lowest score (every window alarms); of the scores above it (most
    scores of a quiet detector sit at its floor), half the levels at the quantiles
    1 - 10^-k for k from 0 to 6 (crowded among the highest) and half spaced evenly from
    the lowest to the highest (on a log scale when they are all positive, so a statistic
    spanning decades is resolved at each); and one above the highest (no alarm at all).
    Non-finite scores (an agent's "certain", say) lie above every finite level."""
    finite = scores[np.isfinite(scores)]
    if finite.size == 0:
        return np.array([np.inf])
    floor, top = finite.min(), finite.max()
    above = finite[finite > floor]
    parts = [[floor], [np.nextafter(top, np.inf)]]
    if above.size:
        half = (count - 2) // 2
        low = above.min()
        spread = np.geomspace(low, top, count - 2 - half) if low > 0 else np.linspace(low, top, count - 2 - half)
        parts += [np.quantile(above, 1.0 - np.logspace(0.0, -6.0, half)), spread]
    return np.unique(np.concatenate(parts))


def operating_curve(episodes, count: int = LEVELS) -> dict:
    """The curve of ``episodes``, each ``(intervals, t, score, duration)``: its fault
    events' (start, end) [s], the decision times [s] and alarm scores of its steps, and the
    time flown [s]. Returns ``levels`` and, per level, ``event_detection_rate`` and
    ``false_alarms_per_flight_hour`` (over the healthy hours, as the metric counts them),
    plus ``partial_auc``."""
    episodes = list(episodes)
    if not episodes:
        raise ValueError("an operating curve needs at least one episode")
    grid = levels(np.concatenate([np.asarray(s, dtype=np.float64) for _, _, s, _ in episodes]), count)
    events = np.zeros(grid.size)
    detected = np.zeros(grid.size)
    false = np.zeros(grid.size)
    healthy_s = 0.0
    for intervals, t, score, duration in episodes:
        t, score = np.asarray(t, dtype=np.float64), np.asarray(score, dtype=np.float64)
        up = score[None, :] >= grid[:, None]
        raised = up & ~np.concatenate([np.zeros((grid.size, 1), dtype=bool), up[:, :-1]], axis=1)
        for k in range(grid.size):
            out = score_alarms(intervals, list(t[raised[k]]), duration)
            events[k] += out["events"]
            detected[k] += out["detected"]
            false[k] += out["false_alarms"]
        healthy_s += out["healthy_s"]  # the same at every level: it depends on the events alone
    hours = healthy_s / SECONDS_PER_HOUR
    rate = np.where(events > 0, detected / np.maximum(events, 1), np.nan)
    fa = false / hours if hours > 0 else np.full(grid.size, np.nan)
    return {"levels": grid.tolist(), "event_detection_rate": rate.tolist(),
            "false_alarms_per_flight_hour": fa.tolist(), "partial_auc": partial_auc(fa, rate)}


def partial_auc(false_alarms: np.ndarray, detection: np.ndarray, limit: float = LOW_FALSE_ALARMS) -> float:
    """Mean detection rate over false-alarm rates 0 .. ``limit`` [per flight hour] of the
    curve's points (``false_alarms``, ``detection``), on the staircase of the best
    detection at a rate no higher (0 below the lowest rate reached); NaN if no point has
    a detection rate."""
    fa, dr = np.asarray(false_alarms, dtype=np.float64), np.asarray(detection, dtype=np.float64)
    keep = np.isfinite(fa) & np.isfinite(dr)
    if not keep.any():
        return float("nan")
    fa, dr = fa[keep], dr[keep]
    order = np.argsort(fa, kind="stable")
    fa, best = fa[order], np.maximum.accumulate(dr[order])
    edges = np.clip(np.append(fa, limit), 0.0, limit)
    return float(np.sum(best * np.diff(edges)) / limit)
