"""Operating curves and the low-false-alarm partial AUC of a Detect row (benchmark v3)."""

import numpy as np
import pytest

from pump_env.benchmark.curves import LOW_FALSE_ALARMS, levels, operating_curve, partial_auc
from pump_env.benchmark.metrics import detection_metrics, score_alarms

T = np.round(np.arange(1, 600) * 0.1, 10)  # a 60 s flight's decision times [s]


def _episode(events, score_fn):
    return events, T, score_fn(T), 60.0


def test_partial_auc_reads_the_staircase_of_the_best_detection_at_no_more_false_alarms():
    assert partial_auc([0.0], [1.0]) == 1.0  # every event, no false alarm
    assert partial_auc([0.0, 5.0], [0.0, 1.0]) == 0.0  # detects only far above the region
    # 50 % from 0.2 per flight hour on, 80 % from 0.6: (0.4 x 0.5 + 0.4 x 0.8) / 1
    assert partial_auc([0.2, 0.6, 3.0], [0.5, 0.8, 1.0]) == pytest.approx(0.52)
    assert partial_auc([0.6, 0.2], [0.4, 0.5]) == pytest.approx(0.4)  # a worse point later adds nothing
    assert np.isnan(partial_auc([np.nan], [np.nan])) and LOW_FALSE_ALARMS == 1.0


def test_levels_crowd_where_the_scores_are_high_resolve_every_decade_and_end_above_them():
    rng = np.random.default_rng(0)
    scores = np.concatenate([np.zeros(50_000), 10.0 ** rng.uniform(-2, 3, 50_000)])  # a floor, five decades
    grid = levels(np.append(scores, np.inf))
    assert np.all(np.diff(grid) > 0) and grid[0] == 0.0 and grid[-1] > scores.max() and np.isfinite(grid).all()
    assert np.mean(grid > 100.0) > 0.4  # half the levels at the top quantiles
    for decade in range(-2, 3):  # and some in every decade
        assert np.sum((grid >= 10.0 ** decade) & (grid < 10.0 ** (decade + 1))) >= 4


def test_each_point_of_the_curve_is_the_benchmark_metric_of_that_threshold():
    """A score that rises in each event (and noise outside): the curve's numbers at every
    level are what score_alarms and detection_metrics give for the alarms raised there,
    and a perfect statistic has a partial AUC of 1."""
    rng = np.random.default_rng(3)
    episodes = []
    for k in range(12):
        events = [(5.0 + 3 * k, 9.0 + 3 * k)] if k % 3 else []
        noise = rng.random(T.size) * 0.5
        episodes.append(_episode(events, lambda t, ev=events, n=noise: n + sum((t >= a) & (t < b) for a, b in ev)))
    curve = operating_curve(episodes)
    for k, level in enumerate(curve["levels"]):
        outcomes = []
        for events, t, s, duration in episodes:
            up = s >= level
            raised = up & ~np.r_[False, up[:-1]]
            outcomes.append(score_alarms(events, list(t[raised]), duration))
        m = detection_metrics(outcomes)
        assert curve["event_detection_rate"][k] == pytest.approx(m["event_detection_rate"])
        assert curve["false_alarms_per_flight_hour"][k] == pytest.approx(m["false_alarms_per_flight_hour"])
    assert curve["partial_auc"] == 1.0  # the levels between 0.5 and 1 separate perfectly
    blind = operating_curve([_episode(ev, lambda t: np.ones_like(t)) for ev, *_ in episodes])
    assert blind["partial_auc"] == 0.0  # a constant score raises once at the start or never


def test_a_detect_agent_with_an_alarm_score_gets_its_curve_and_the_records_stay_small():
    from pump_env.benchmark.runner import evaluate

    result = evaluate("cusum", "detect-v3", "quick", progress=False)
    curve = result["operating_curve"]
    assert len(curve["levels"]) > 10 and 0.0 <= curve["partial_auc"] <= 1.0
    assert all("scores" not in r and "decisions" not in r for r in result["records"])
    assert "operating_curve" not in evaluate("never", "detect-v3", "quick", progress=False)
