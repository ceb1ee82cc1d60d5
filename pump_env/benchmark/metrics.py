"""Benchmark metrics, one module, on plain per-episode records.

Detection (:func:`score_alarms` per episode, :func:`detection_metrics` over a split), by
the rules of Detect-v2 (:mod:`pump_env.envs.tasks`, which pays the same as reward): each
fault event has a detection window [start, min(start + 5 s, end + 1 s)); the first alarm
*raised* (action 0 -> 1) in it detects the event; a raise outside every event's
[start, end + 1 s) is a false alarm; an event whose window closes after the time flown
is not scored.

* event detection rate = detected / scored events; missed = scored events not detected;
* false alarms per flight hour = false alarms / healthy hours (time outside every event's
  [start, end + 1 s)); the share of healthy episodes with at least one false alarm;
* mean and median detection delay [s] over detected events.

Diagnosis (:func:`diagnosis_metrics`), by the rules of Diagnose-v2: a declaration is
judged against the class present when it is made; an episode monitored to the end is the
healthy call, judged against its whole class. Headline: balanced accuracy (mean recall
over the episodes' classes present) and macro-F1; also plain accuracy, the confusion
matrix (rows the episode's class, columns declared class, then "premature" — the
episode's class named before its fault appeared — then "solver failure"), mean time from
onset to a correct diagnosis [s], and balanced accuracy when a fault must be named within
1, 5 and 20 s of its onset.

Maintenance (:func:`maintenance_metrics`): cost per flight hour, unscheduled failures per
1000 flight hours, mean useful life thrown away [h] at each replacement.

Intervals (:func:`detection_intervals`, :func:`diagnosis_intervals`,
:func:`maintenance_intervals`): the 95 % interval of each headline number, by the
estimator its sampling calls for (:mod:`.intervals`), as ``{name: {"value", "low",
"high"}}``. Detect's also give the event detection rate per fault kind, its mean over the
kinds present (a headline that jams, most of the events, cannot dominate) and the rate
over overlapping events (those that begin while another is active: detected only by a
raise after their own start).
"""

from __future__ import annotations

import numpy as np

from ..envs.tasks import GRACE, MAX_DELAY, V2_PRICES, DetectPrices, detection_reward
from . import intervals as ci

SECONDS_PER_HOUR = 3600.0
DEADLINES = (1.0, 5.0, 20.0)  # s


def score_alarms(intervals, alarms, duration: float, kinds=None, prices: DetectPrices = V2_PRICES) -> dict:
    """One episode's detection outcome: ``intervals`` the (start, end) [s] of its fault
    events, ``alarms`` the times [s] alarms were raised, ``duration`` the time flown [s],
    ``kinds`` (optional) each event's class name, in the order of ``intervals``.
    Returns counts, delays, healthy seconds and the reward Detect pays for it at
    ``prices`` (default Detect-v2's and v3's), and per
    scored event, in time order: its kind (given ``kinds``), whether it was detected, and
    whether it began inside another event's [start, end + 1 s) (an overlapping event,
    which only a raise after its own start detects: an alarm held up since an earlier
    event does not)."""
    order = sorted(range(len(intervals)), key=lambda k: tuple(intervals[k]))
    ev = np.array([intervals[k] for k in order], dtype=np.float64).reshape(-1, 2)
    named = [None] * len(order) if kinds is None else [kinds[k] for k in order]
    inside = ev[:, 0] < duration
    ev, named = ev[inside], [n for n, keep in zip(named, inside) if keep]
    close = np.minimum(ev[:, 0] + MAX_DELAY, ev[:, 1] + GRACE)
    scored = close <= duration
    detected = np.zeros(len(ev), dtype=bool)
    delays, false, reward = [], 0, 0.0
    for t in sorted(alarms):
        open_ = (ev[:, 0] <= t) & (t < close) & ~detected
        if open_.any():
            for j in np.flatnonzero(open_):
                if scored[j]:
                    delays.append(t - ev[j, 0])
                    reward += float(detection_reward(t - ev[j, 0], prices))
            detected |= open_
        elif not np.any((ev[:, 0] <= t) & (t < ev[:, 1] + GRACE)):
            false += 1
            reward -= prices.false_alarm_cost
    missed = int((scored & ~detected).sum())
    reward -= prices.miss_cost * missed
    spans = sorted((a, min(b + GRACE, duration)) for a, b in ev)
    busy, reach = 0.0, 0.0
    for a, b in spans:  # length of the union of the events' spans
        a = max(a, reach)
        if b > a:
            busy += b - a
            reach = b
    overlapping = [bool(np.any((ev[:, 0] <= a) & (a < ev[:, 1] + GRACE) & (np.arange(len(ev)) != j)))
                   for j, a in enumerate(ev[:, 0])]
    keep = np.flatnonzero(scored)
    return {"healthy_episode": len(ev) == 0, "events": int(scored.sum()), "detected": int((scored & detected).sum()), "missed": missed,
            "delays": delays, "false_alarms": false, "healthy_s": duration - busy, "reward": reward,
            "event_kinds": [named[j] for j in keep], "event_detected": [bool(detected[j]) for j in keep],
            "event_overlapping": [overlapping[j] for j in keep]}


def detection_metrics(outcomes: list[dict]) -> dict[str, float]:
    """Split metrics from per-episode :func:`score_alarms` outcomes."""
    events = sum(o["events"] for o in outcomes)
    detected = sum(o["detected"] for o in outcomes)
    false = sum(o["false_alarms"] for o in outcomes)
    hours = sum(o["healthy_s"] for o in outcomes) / SECONDS_PER_HOUR
    delays = np.array([d for o in outcomes for d in o["delays"]])
    healthy = [o for o in outcomes if o["healthy_episode"]]
    return {
        "episodes": len(outcomes),
        "fault_events": events,
        "event_detection_rate": detected / events if events else float("nan"),
        "missed_events": sum(o["missed"] for o in outcomes),
        "false_alarms": false,
        "healthy_flight_hours": float(hours),
        "false_alarms_per_flight_hour": float(false / hours) if hours > 0 else float("nan"),
        "healthy_episodes": len(healthy),
        "healthy_episodes_with_false_alarm": (sum(o["false_alarms"] > 0 for o in healthy) / len(healthy)
                                              if healthy else float("nan")),
        "mean_detection_delay_s": float(delays.mean()) if delays.size else float("nan"),
        "median_detection_delay_s": float(np.median(delays)) if delays.size else float("nan"),
        "mean_return": float(np.mean([o["reward"] for o in outcomes])) if outcomes else float("nan"),
    }


def _balanced(confusion: np.ndarray, present: np.ndarray) -> float:
    recall = [confusion[k, k] / confusion[k].sum() for k in present]
    return float(np.mean(recall)) if recall else float("nan")


def diagnosis_metrics(true_class, declared, delay, n_classes: int, judged_class=None) -> dict:
    """Diagnosis metrics from per-episode ``true_class`` (int: the episode's class, its
    confusion row), ``declared`` (int: the declared class, 0 for monitoring to the end, −1
    for a solver failure), ``delay`` [s] from the first onset to the declaration (NaN if
    none) and ``judged_class`` (the class the declaration is judged against: the class
    present when it was made; default ``true_class``).

    A declaration is right when it names ``judged_class``. Rows are the episode's class
    (the judged class for a right declaration, which differs only when an episode has
    several faults), so an agent cannot choose its row by when it declares; a declaration
    naming the episode's class before that fault appeared is wrong, in the "premature"
    column. Columns: declared class (0: no declaration), then "premature", then "solver
    failure"."""
    true_class = np.asarray(true_class, dtype=np.int64)
    declared = np.asarray(declared, dtype=np.int64)
    delay = np.asarray(delay, dtype=np.float64)
    judged = true_class if judged_class is None else np.asarray(judged_class, dtype=np.int64)
    if judged.shape != true_class.shape:
        raise ValueError("judged_class must have one entry per episode, as true_class")
    for name, c, low in (("true_class", true_class, 0), ("judged_class", judged, 0), ("declared", declared, -1)):
        if np.any((c < low) | (c >= n_classes)):
            raise ValueError(f"classes must lie in 0 .. {n_classes - 1} ({name}: {low} .. {n_classes - 1})")
    premature, failed = n_classes, n_classes + 1

    def confusion_of(decl):
        right = decl == judged
        row = np.where(right, judged, true_class)
        col = np.where(decl < 0, failed, np.where(~right & (decl == row), premature, decl))
        m = np.zeros((n_classes, n_classes + 2), dtype=np.int64)
        np.add.at(m, (row, col), 1)
        return m

    confusion = confusion_of(declared)
    present = np.flatnonzero(confusion.sum(axis=1))
    f1 = []
    for k in present:
        tp = confusion[k, k]
        fp = confusion[:, k].sum() - tp
        fn = confusion[k].sum() - tp
        f1.append(2 * tp / (2 * tp + fp + fn) if tp + fp + fn else 0.0)
    right_fault = (declared == judged) & (declared > 0)
    out = {
        "episodes": int(true_class.size),
        "balanced_accuracy": _balanced(confusion, present),
        "macro_f1": float(np.mean(f1)) if f1 else float("nan"),
        "accuracy": float(np.mean(declared == judged)) if true_class.size else float("nan"),
        "confusion_matrix": confusion.tolist(),
        "mean_time_to_diagnosis_s": float(delay[right_fault].mean()) if right_fault.any() else float("nan"),
    }
    for d in DEADLINES:  # a fault named right but later than d counts as not named
        late = right_fault & ~(delay <= d)
        out[f"balanced_accuracy_within_{d:g}s"] = _balanced(confusion_of(np.where(late, 0, declared)), present)
    return out


def maintenance_metrics(total_cost, flight_hours, failures, thrown_away_h) -> dict[str, float]:
    """Maintenance metrics from per-episode ``total_cost``, ``flight_hours``, ``failures``
    (count) and ``thrown_away_h`` (a list per episode of the remaining useful life [h] of
    each replaced pump)."""
    cost = np.asarray(total_cost, dtype=np.float64)
    hours = np.asarray(flight_hours, dtype=np.float64)
    fails = np.asarray(failures, dtype=np.float64)
    if hours.sum() <= 0:
        raise ValueError("flight_hours must add up to more than 0")
    thrown = np.array([x for ep in thrown_away_h for x in ep], dtype=np.float64)
    return {
        "episodes": int(cost.size),
        "cost_per_flight_hour": float(cost.sum() / hours.sum()),
        "unscheduled_failures_per_1000_fh": float(1000.0 * fails.sum() / hours.sum()),
        "replacements": int(thrown.size),
        "mean_useful_life_thrown_away_h": float(thrown.mean()) if thrown.size else 0.0,
    }


def _entry(value: float, bounds: tuple[float, float]) -> dict[str, float]:
    return {"value": float(value), "low": float(bounds[0]), "high": float(bounds[1])}


def detection_intervals(outcomes: list[dict]) -> dict[str, dict]:
    """95 % intervals of a Detect split's numbers from per-episode :func:`score_alarms`
    outcomes (given event kinds): the event detection rate and its per-kind rates
    (``detection_rate:KIND``), their mean over kinds, the overlapping events' rate (cluster
    bootstrap by flight), false alarms per flight hour (exact Poisson over the healthy
    hours) and the share of healthy flights with a false alarm (Wilson)."""
    kinds = sorted({k for o in outcomes for k in o["event_kinds"]})
    if any(k is None for k in kinds):
        raise ValueError("detection_intervals needs each event's kind (score_alarms(..., kinds=...))")
    hits = np.array([[sum(d for k, d in zip(o["event_kinds"], o["event_detected"]) if k == kind) for kind in kinds]
                     for o in outcomes], dtype=np.float64).reshape(len(outcomes), len(kinds))
    totals = np.array([[sum(k == kind for k in o["event_kinds"]) for kind in kinds] for o in outcomes],
                      dtype=np.float64).reshape(len(outcomes), len(kinds))
    out = {}
    if totals.sum() > 0:
        out["event_detection_rate"] = _entry(hits.sum() / totals.sum(),
                                             ci.cluster_ratio(hits.sum(axis=1), totals.sum(axis=1)))
        present = totals.sum(axis=0) > 0
        out["detection_rate_mean_over_kinds"] = _entry(np.mean(hits.sum(axis=0)[present] / totals.sum(axis=0)[present]),
                                                       ci.cluster_ratio(hits, totals, macro=True))
        for j, kind in enumerate(kinds):
            out[f"detection_rate:{kind}"] = _entry(hits[:, j].sum() / totals[:, j].sum(),
                                                   ci.cluster_ratio(hits[:, j], totals[:, j]))
        over_hits = [sum(d for d, v in zip(o["event_detected"], o["event_overlapping"]) if v) for o in outcomes]
        over = [sum(o["event_overlapping"]) for o in outcomes]
        if sum(over):
            out["overlapping_detection_rate"] = _entry(sum(over_hits) / sum(over), ci.cluster_ratio(over_hits, over))
    hours = sum(o["healthy_s"] for o in outcomes) / SECONDS_PER_HOUR
    false = sum(o["false_alarms"] for o in outcomes)
    if hours > 0:
        out["false_alarms_per_flight_hour"] = _entry(false / hours, ci.poisson_rate(false, hours))
    healthy = [o for o in outcomes if o["healthy_episode"]]
    if healthy:
        with_alarm = sum(o["false_alarms"] > 0 for o in healthy)
        out["healthy_episodes_with_false_alarm"] = _entry(with_alarm / len(healthy), ci.wilson(with_alarm, len(healthy)))
    return out


def diagnosis_intervals(confusion) -> dict[str, dict]:
    """95 % interval of balanced accuracy from a :func:`diagnosis_metrics` confusion
    matrix (class-stratified bootstrap)."""
    m = np.asarray(confusion, dtype=np.int64)
    present = np.flatnonzero(m.sum(axis=1))
    return {"balanced_accuracy": _entry(_balanced(m, present), ci.balanced_accuracy(m))}


def maintenance_intervals(total_cost, flight_hours, failures) -> dict[str, dict]:
    """95 % intervals of cost per flight hour (bootstrap by pump history) and unscheduled
    failures per 1000 flight hours (exact Poisson) from per-episode values, as
    :func:`maintenance_metrics` takes them."""
    cost = np.asarray(total_cost, dtype=np.float64)
    hours = np.asarray(flight_hours, dtype=np.float64)
    fails = int(np.sum(failures))
    if hours.sum() <= 0:
        raise ValueError("flight_hours must add up to more than 0")
    low, high = ci.poisson_rate(fails, hours.sum() / 1000.0)
    return {"cost_per_flight_hour": _entry(cost.sum() / hours.sum(), ci.cluster_ratio(cost, hours)),
            "unscheduled_failures_per_1000_fh": _entry(1000.0 * fails / hours.sum(), (low, high))}
