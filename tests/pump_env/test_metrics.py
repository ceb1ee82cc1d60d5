"""Benchmark metrics v2 on hand-made cases with known answers."""

import math

import numpy as np
import pytest

from pump_env.benchmark.metrics import (detection_metrics, diagnosis_metrics, maintenance_metrics,
                                        score_alarms)
from pump_env.envs.tasks import GRACE, MAX_DELAY

NAN = float("nan")


def test_an_alarm_detects_an_event_only_within_the_maximum_delay():
    # a progressive fault from 10 s: alarms at 5 s (false), 12 s (hit, delay 2), 14 s (repeat)
    o = score_alarms([(10.0, math.inf)], [5.0, 12.0, 14.0], 60.0)
    assert (o["events"], o["detected"], o["false_alarms"], o["missed"]) == (1, 1, 1, 0)
    assert o["delays"] == [2.0]
    assert o["healthy_s"] == pytest.approx(10.0)
    assert o["reward"] == pytest.approx(-1.0 + 1.0 - 0.9 * 2.0 / MAX_DELAY)
    # the same fault alarmed after the maximum delay: a miss (and no false alarm: it is late)
    late = score_alarms([(10.0, math.inf)], [10.0 + MAX_DELAY + 0.1], 60.0)
    assert (late["detected"], late["missed"], late["false_alarms"]) == (0, 1, 0)
    assert late["reward"] == pytest.approx(-1.0)


def test_blind_alarms_do_not_pay():
    """An alarm held from t = 0 raises once, before any fault: one false alarm, and the
    faults that follow are all missed (holding an alarm raises nothing new)."""
    events = [(3.0, 3.5), (20.0, 21.0), (40.0, math.inf)]
    o = score_alarms(events, [0.1], 60.0)
    assert (o["detected"], o["missed"], o["false_alarms"]) == (0, 3, 1)
    # a jam (3 .. 3.5 s): an alarm at 4.2 s is within end + grace: detected
    jam = score_alarms([(3.0, 3.5)], [3.0 + 0.5 + GRACE - 0.3], 60.0)
    assert jam["detected"] == 1 and jam["false_alarms"] == 0


def test_events_too_late_to_score_are_neither_hit_nor_miss():
    o = score_alarms([(58.0, math.inf)], [], 60.0)
    assert (o["events"], o["missed"]) == (0, 0)
    o = score_alarms([(58.0, math.inf)], [58.5], 60.0)
    assert (o["events"], o["false_alarms"], o["reward"]) == (0, 0, 0.0)


def test_detection_metrics_over_a_split():
    outcomes = [score_alarms([(10.0, math.inf)], [12.0], 60.0), score_alarms([], [30.0], 3600.0),
                score_alarms([], [], 3600.0), score_alarms([(1.0, 2.0)], [], 60.0)]
    m = detection_metrics(outcomes)
    assert m["fault_events"] == 2 and m["event_detection_rate"] == pytest.approx(0.5)
    assert m["false_alarms"] == 1 and m["missed_events"] == 1
    hours = (10.0 + 3600.0 + 3600.0 + 60.0 - (2.0 + GRACE - 1.0)) / 3600.0
    assert m["healthy_flight_hours"] == pytest.approx(hours)
    assert m["false_alarms_per_flight_hour"] == pytest.approx(1 / hours)
    assert m["healthy_episodes"] == 2 and m["healthy_episodes_with_false_alarm"] == pytest.approx(0.5)
    assert m["median_detection_delay_s"] == pytest.approx(2.0)


def test_diagnosis_headline_is_balanced():
    # truth: 4 healthy, 1 jam, 1 erosion; an agent that never declares is right on 4/6
    # episodes but has balanced accuracy 1/3 (recall 1, 0, 0)
    true = [0, 0, 0, 0, 1, 2]
    m = diagnosis_metrics(true, [0] * 6, [NAN] * 6, n_classes=3)
    assert m["accuracy"] == pytest.approx(4 / 6)
    assert m["balanced_accuracy"] == pytest.approx(1 / 3)
    m = diagnosis_metrics(true, [0, 0, 0, 1, 1, -1], [NAN, NAN, NAN, NAN, 3.0, NAN], n_classes=3)
    assert m["confusion_matrix"] == [[3, 1, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 0, 0, 1]]
    assert m["balanced_accuracy"] == pytest.approx((3 / 4 + 1 + 0) / 3)
    f1 = [2 * 3 / (6 + 0 + 1), 2 * 1 / (2 + 1 + 0), 0.0]
    assert m["macro_f1"] == pytest.approx(np.mean(f1))
    assert m["mean_time_to_diagnosis_s"] == pytest.approx(3.0)
    # named right after 3 s: right within 5 s, not within 1 s
    assert m["balanced_accuracy_within_1s"] == pytest.approx((3 / 4 + 0 + 0) / 3)
    assert m["balanced_accuracy_within_5s"] == pytest.approx(m["balanced_accuracy"])
    with pytest.raises(ValueError, match="classes must lie"):
        diagnosis_metrics([3], [0], [1.0], n_classes=3)


def test_a_wrong_early_declaration_never_becomes_right_at_a_deadline():
    m = diagnosis_metrics([0, 1], [1, 1], [NAN, 30.0], n_classes=2)
    assert m["balanced_accuracy_within_1s"] == pytest.approx(0.0)
    assert m["balanced_accuracy"] == pytest.approx(0.5)


def test_rows_are_the_episode_class_whenever_the_agent_declares():
    """Declaring one class at the first step, on a split where some faults are present
    from t = 0, gets recall 1 only on those episodes: rows follow the episode, not the
    class present at the declaration (which would make the row the agent's choice)."""
    # episodes of class 1, 1, 2, 2; the first of each already faulty at the declaration
    true, judged, declared = [1, 1, 2, 2], [1, 0, 2, 0], [1, 1, 1, 1]
    m = diagnosis_metrics(true, declared, [0.0, NAN, NAN, NAN], n_classes=3, judged_class=judged)
    # right, premature, right-when-present-but-wrong class, wrong
    assert m["confusion_matrix"] == [[0, 0, 0, 0, 0], [0, 1, 0, 1, 0], [0, 2, 0, 0, 0]]
    assert m["balanced_accuracy"] == pytest.approx((1 / 2 + 0) / 2)
    assert m["accuracy"] == pytest.approx(1 / 4)
    # the same declarations scored by the class present at the declaration would put the
    # two early ones in row 0 and give recall 1 for class 1: (0 + 1 + 0) / 3 = 1/3
    with pytest.raises(ValueError, match="judged_class"):
        diagnosis_metrics(true, declared, [NAN] * 4, n_classes=3, judged_class=[1, 0])


def test_a_right_declaration_in_a_two_fault_episode_counts_in_its_own_row():
    # an episode of class 1 (a jam later) with class 2 present first, named as 2 while it was
    m = diagnosis_metrics([1], [2], [1.0], n_classes=3, judged_class=[2])
    assert m["confusion_matrix"][2][2] == 1 and m["accuracy"] == 1.0


def test_maintenance_on_a_hand_made_case():
    m = maintenance_metrics(total_cost=[100.0, 40.0], flight_hours=[500.0, 500.0], failures=[1, 0],
                            thrown_away_h=[[], [120.0, 80.0]])
    assert m["cost_per_flight_hour"] == pytest.approx(0.14)
    assert m["unscheduled_failures_per_1000_fh"] == pytest.approx(1.0)
    assert m["replacements"] == 2 and m["mean_useful_life_thrown_away_h"] == pytest.approx(100.0)
