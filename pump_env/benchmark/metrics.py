"""Benchmark metrics, one module, on plain per-episode records.

Detection (:func:`detection_metrics`), per episode: an episode is *faulty* if a fault
started (``onset`` finite); an alarm at or after the onset detects it, an alarm before the
onset or in a healthy episode is a false alarm. Healthy operation time is the time before
the onset (the whole episode if healthy), in flight hours.

* detection rate = detected / faulty episodes; missed = faulty episodes not detected;
* false alarms per flight hour = false alarms / healthy flight hours;
* mean and median detection delay [s] over detected episodes.

Per fault event (:func:`event_detection`): an event (start, end) is detected when an alarm
falls in [start, end + grace).

Diagnosis (:func:`diagnosis_metrics`): accuracy (an episode without a declaration counts
as wrong), macro-F1 over the true classes present, the confusion matrix (rows true class,
columns declared class, last column "no declaration"), mean time to diagnosis [s].

Maintenance (:func:`maintenance_metrics`): cost per flight hour, unscheduled failures per
1000 flight hours, mean useful life thrown away [h] at each replacement.
"""

from __future__ import annotations

import numpy as np

SECONDS_PER_HOUR = 3600.0


def detection_metrics(onset, alarm, duration) -> dict[str, float]:
    """Detection metrics from per-episode ``onset`` [s] (NaN if healthy), ``alarm`` [s]
    (NaN if none) and episode ``duration`` [s] (time actually flown)."""
    onset, alarm, duration = (np.asarray(a, dtype=np.float64) for a in (onset, alarm, duration))
    if not (onset.shape == alarm.shape == duration.shape) or onset.ndim != 1:
        raise ValueError("onset, alarm and duration must be 1-D arrays of one length")
    faulty = np.isfinite(onset)
    raised = np.isfinite(alarm)
    detected = faulty & raised & (alarm >= onset)
    false = raised & ~detected
    healthy_s = np.where(faulty, np.minimum(onset, duration), duration)
    hours = healthy_s.sum() / SECONDS_PER_HOUR
    delays = (alarm - onset)[detected]
    n_faulty = int(faulty.sum())
    return {
        "episodes": int(onset.size),
        "faulty_episodes": n_faulty,
        "detection_rate": float(detected.sum() / n_faulty) if n_faulty else float("nan"),
        "missed_detections": int((faulty & ~detected).sum()),
        "false_alarms": int(false.sum()),
        "false_alarms_per_flight_hour": float(false.sum() / hours) if hours > 0 else float("nan"),
        "mean_detection_delay_s": float(delays.mean()) if delays.size else float("nan"),
        "median_detection_delay_s": float(np.median(delays)) if delays.size else float("nan"),
    }


def event_detection(events, alarms, grace: float = 0.0) -> dict[str, float]:
    """Per-event detection: ``events`` a list of (start, end) [s], ``alarms`` alarm times [s]."""
    alarms = np.asarray(alarms, dtype=np.float64)
    hits = [bool(np.any((alarms >= a) & (alarms < b + grace))) for a, b in events]
    return {"events": len(events), "detected_events": int(sum(hits)),
            "event_detection_rate": float(np.mean(hits)) if hits else float("nan")}


def diagnosis_metrics(true_class, declared, time_to_diagnosis, n_classes: int) -> dict:
    """Diagnosis metrics from per-episode ``true_class`` (int), ``declared`` (int, −1 for no
    declaration) and ``time_to_diagnosis`` [s] (NaN if none)."""
    true_class = np.asarray(true_class, dtype=np.int64)
    declared = np.asarray(declared, dtype=np.int64)
    ttd = np.asarray(time_to_diagnosis, dtype=np.float64)
    if np.any((true_class < 0) | (true_class >= n_classes)) or np.any((declared < -1) | (declared >= n_classes)):
        raise ValueError(f"classes must lie in 0 .. {n_classes - 1} (declared may be -1)")
    confusion = np.zeros((n_classes, n_classes + 1), dtype=np.int64)
    for t, d in zip(true_class, declared):
        confusion[t, d if d >= 0 else n_classes] += 1
    f1 = []
    for k in np.unique(true_class):
        tp = confusion[k, k]
        fp = confusion[:, k].sum() - tp
        fn = confusion[k].sum() - tp
        f1.append(2 * tp / (2 * tp + fp + fn) if tp + fp + fn else 0.0)
    declared_mask = declared >= 0
    return {
        "episodes": int(true_class.size),
        "accuracy": float(np.mean(declared == true_class)) if true_class.size else float("nan"),
        "macro_f1": float(np.mean(f1)) if f1 else float("nan"),
        "confusion_matrix": confusion.tolist(),
        "mean_time_to_diagnosis_s": float(ttd[declared_mask].mean()) if declared_mask.any() else float("nan"),
    }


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
