"""Benchmark metrics on hand-made cases with known answers."""

import math

import numpy as np
import pytest

from pump_env.benchmark.metrics import (detection_metrics, diagnosis_metrics, event_detection,
                                        maintenance_metrics)

NAN = float("nan")


def test_detection_on_a_hand_made_case():
    # 1: fault at 10 s, alarm at 12 s (detected, delay 2); 2: fault at 20 s, alarm at 5 s
    # (false alarm, then missed); 3: healthy, no alarm; 4: healthy, alarm at 30 s (false);
    # 5: fault at 40 s, no alarm (missed); 6: fault at 0 s, alarm at 6 s (delay 6)
    onset = [10.0, 20.0, NAN, NAN, 40.0, 0.0]
    alarm = [12.0, 5.0, NAN, 30.0, NAN, 6.0]
    duration = [12.0, 5.0, 60.0, 30.0, 60.0, 6.0]
    m = detection_metrics(onset, alarm, duration)
    assert m["faulty_episodes"] == 4
    assert m["detection_rate"] == pytest.approx(2 / 4)
    assert m["missed_detections"] == 2
    assert m["false_alarms"] == 2
    healthy_hours = (10 + 5 + 60 + 30 + 40 + 0) / 3600
    assert m["false_alarms_per_flight_hour"] == pytest.approx(2 / healthy_hours)
    assert m["mean_detection_delay_s"] == pytest.approx(4.0)
    assert m["median_detection_delay_s"] == pytest.approx(4.0)


def test_detection_without_faults_or_alarms():
    m = detection_metrics([NAN, NAN], [NAN, NAN], [60.0, 60.0])
    assert math.isnan(m["detection_rate"]) and m["false_alarms_per_flight_hour"] == 0.0
    with pytest.raises(ValueError, match="one length"):
        detection_metrics([1.0], [1.0, 2.0], [3.0])


def test_event_detection():
    m = event_detection([(1.0, 2.0), (5.0, 6.0), (9.0, 9.5)], [1.5, 6.2], grace=0.5)
    assert m["detected_events"] == 2 and m["event_detection_rate"] == pytest.approx(2 / 3)


def test_diagnosis_on_a_hand_made_case():
    true = [0, 0, 1, 1, 2, 2]
    declared = [0, 1, 1, 1, 2, -1]
    ttd = [1.0, 2.0, 3.0, 4.0, 5.0, NAN]
    m = diagnosis_metrics(true, declared, ttd, n_classes=3)
    assert m["accuracy"] == pytest.approx(4 / 6)
    assert m["confusion_matrix"] == [[1, 1, 0, 0], [0, 2, 0, 0], [0, 0, 1, 1]]
    f1 = [2 * 1 / (2 + 0 + 1), 2 * 2 / (4 + 1 + 0), 2 * 1 / (2 + 0 + 1)]
    assert m["macro_f1"] == pytest.approx(np.mean(f1))
    assert m["mean_time_to_diagnosis_s"] == pytest.approx(3.0)
    with pytest.raises(ValueError, match="classes must lie"):
        diagnosis_metrics([3], [0], [1.0], n_classes=3)


def test_maintenance_on_a_hand_made_case():
    m = maintenance_metrics(total_cost=[100.0, 40.0], flight_hours=[500.0, 500.0], failures=[1, 0],
                            thrown_away_h=[[], [120.0, 80.0]])
    assert m["cost_per_flight_hour"] == pytest.approx(0.14)
    assert m["unscheduled_failures_per_1000_fh"] == pytest.approx(1.0)
    assert m["replacements"] == 2 and m["mean_useful_life_thrown_away_h"] == pytest.approx(100.0)
