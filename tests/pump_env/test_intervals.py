"""The benchmark's 95 % intervals: each estimator against values worked by hand or from its
definition, and the properties a wrong one would break (clustering widens, strata hold)."""

import numpy as np
import pytest

from pump_env.benchmark import intervals as ci
from pump_env.benchmark.metrics import (detection_intervals, diagnosis_intervals, maintenance_intervals,
                                        score_alarms)


def test_wilson_matches_the_score_interval_worked_by_hand():
    """5 of 10: centre 0.5, half-width z/(1+z²/n)·sqrt(p(1-p)/n + z²/4n²) = 0.2634; 0 of 10
    starts at exactly 0 and reaches z²/(n+z²) = 0.2775."""
    assert ci.wilson(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert ci.wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert ci.wilson(0, 10)[0] == 0.0 and ci.wilson(10, 10)[1] == 1.0
    with pytest.raises(ValueError, match="successes"):
        ci.wilson(11, 10)


def test_garwood_puts_one_alarm_in_40_hours_above_the_aim():
    """The exact Poisson interval: one false alarm in 40 healthy hours has the upper bound
    χ²(0.975; 4)/2 / 40 = 0.139 per hour, above the 0.1 aim; with none, 3.689 / hours, so
    37 hours are the least that resolve 0.1."""
    low, high = ci.poisson_rate(1, 40.0)
    assert high == pytest.approx(0.1393, abs=1e-4) and low == pytest.approx(0.000633, abs=1e-6)
    assert ci.poisson_rate(0, 1.0) == pytest.approx((0.0, 3.689), abs=1e-3)
    assert ci.poisson_rate(0, 37.0)[1] < 0.1 < ci.poisson_rate(0, 36.0)[1]
    assert np.isnan(ci.poisson_rate(0, 0.0)[0])


def test_a_cluster_bootstrap_is_wider_when_a_flights_events_go_together():
    """Ten flights of ten events each, five flights all detected and five all missed: 100
    events, but ten independent outcomes. Resampling flights gives about the width of ten
    trials; resampling events (a wrong estimator) would give that of a hundred."""
    hits = np.array([10] * 5 + [0] * 5)
    low, high = ci.cluster_ratio(hits, np.full(10, 10))
    events_width = np.subtract(*ci.wilson(50, 100)[::-1])
    assert high - low > 2.5 * events_width
    assert low < 0.5 < high
    # independent events, one a flight: about Wilson's interval
    rng = np.random.default_rng(3)
    single = (rng.random(400) < 0.8).astype(float)
    got = ci.cluster_ratio(single, np.ones(400))
    assert got == pytest.approx(ci.wilson(int(single.sum()), 400), abs=0.01)
    assert ci.cluster_ratio(single, np.ones(400)) == got  # the same bits on every run
    # every event of 50 flights detected: no resample moves, so each flight is a trial
    assert ci.cluster_ratio(np.full(50, 3), np.full(50, 3)) == ci.wilson(50, 50)
    assert ci.cluster_ratio(np.zeros(50), np.full(50, 3)) == ci.wilson(0, 50)


def test_the_mean_over_kinds_weighs_each_kind_once():
    """Two kinds: 90 events of one all detected, 10 of the other all missed. The pooled
    rate is 0.9; the mean over kinds 0.5, and its interval holds 0.5 (a pooled or an
    event-weighted mean would not)."""
    hits = np.array([[9, 0]] * 10, dtype=float)
    totals = np.array([[9, 1]] * 10, dtype=float)
    low, high = ci.cluster_ratio(hits, totals, macro=True)
    assert low <= 0.5 <= high and high < 0.6
    with pytest.raises(ValueError, match="macro"):
        ci.cluster_ratio(hits, totals)


def test_balanced_accuracy_resamples_within_each_class():
    """Recalls 0.9 (of 50) and 0.8 (of 50): 0.85, with the normal half-width
    1.96·sqrt(0.9·0.1/50 + 0.8·0.2/50)/2 = 0.069; a perfect matrix has no spread; the
    extra columns (premature, solver failure) count as wrong."""
    low, high = ci.balanced_accuracy([[45, 5, 0, 0], [10, 40, 0, 0]])
    assert low == pytest.approx(0.85 - 0.069, abs=0.012) and high == pytest.approx(0.85 + 0.069, abs=0.012)
    assert ci.balanced_accuracy([[30, 0, 0], [0, 7, 0]]) == (1.0, 1.0)
    assert ci.balanced_accuracy([[0, 0, 5], [0, 5, 0]])[1] == 0.5
    entry = diagnosis_intervals([[45, 5, 0, 0], [10, 40, 0, 0]])["balanced_accuracy"]
    assert entry["value"] == pytest.approx(0.85) and entry["low"] == low


def test_ties_are_the_rows_whose_interval_meets_the_best_rows():
    values = {"a": 0.9, "b": 0.85, "c": 0.5, "d": float("nan")}
    bounds = {"a": (0.86, 0.94), "b": (0.8, 0.9), "c": (0.4, 0.6), "d": (0.0, 1.0)}
    assert ci.tied_with_best(values, bounds) == ["a", "b"]
    assert ci.tied_with_best({"x": 2.0, "y": 0.1}, {"x": (1.0, 3.0), "y": (0.0, 0.5)},
                             higher_is_better=False) == ["y"]


def test_an_event_that_begins_during_another_needs_its_own_raise():
    """The rule for overlapping events (docs/benchmark.md): an event that begins inside
    another's [start, end + 1 s) is detected only by an alarm raised after its own start.
    An alarm held up since the first event detects only the first; lowered and raised
    again inside the second's window, it detects both; one raise after both began, inside
    both windows, detects both at once."""
    events, kinds = [(10.0, 30.0), (20.0, 40.0)], ["erosion", "jamming"]
    held = score_alarms(events, [12.0], 60.0, kinds)
    assert held["event_detected"] == [True, False] and held["event_overlapping"] == [False, True]
    again = score_alarms(events, [12.0, 21.0], 60.0, kinds)
    assert again["event_detected"] == [True, True] and again["false_alarms"] == 0
    late = score_alarms([(10.0, 30.0), (12.0, 40.0)], [14.0], 60.0, kinds)
    assert late["event_detected"] == [True, True] and late["delays"] == [4.0, 2.0]
    past = score_alarms(events, [22.0], 60.0, kinds)  # the first's window [10, 15) has closed
    assert past["event_detected"] == [False, True]
    alone = score_alarms([(10.0, 12.0), (20.0, 22.0)], [11.0, 21.0], 60.0, kinds)
    assert alone["event_overlapping"] == [False, False]


def test_detection_intervals_per_kind_and_over_overlapping_events():
    """Per kind, the rate of that kind's events; the overlapping events' rate only over
    them; false alarms over the healthy hours; an outcome without kinds is refused."""
    events, kinds = [(10.0, 30.0), (20.0, 40.0)], ["erosion", "jamming"]
    outcomes = [score_alarms(events, [12.0], 60.0, kinds)] * 6 + \
               [score_alarms([], [5.0], 3600.0, [])] * 2 + [score_alarms([], [], 3600.0, [])] * 2
    got = detection_intervals(outcomes)
    assert got["detection_rate:erosion"]["value"] == 1.0 and got["detection_rate:jamming"]["value"] == 0.0
    assert got["event_detection_rate"]["value"] == 0.5
    assert got["detection_rate_mean_over_kinds"]["value"] == 0.5
    over = got["overlapping_detection_rate"]  # none of 6 flights' overlapping events: Wilson over 6 flights
    assert (over["value"], over["low"], over["high"]) == (0.0, *ci.wilson(0, 6))
    healthy_hours = (4 * 3600.0 + 6 * 29.0) / 3600.0  # 60 s flights, events' spans 10 .. 41 s
    assert got["false_alarms_per_flight_hour"]["value"] == pytest.approx(2 / healthy_hours)
    assert got["false_alarms_per_flight_hour"]["high"] == pytest.approx(ci.poisson_rate(2, healthy_hours)[1])
    assert got["healthy_episodes_with_false_alarm"]["value"] == 0.5
    with pytest.raises(ValueError, match="kind"):
        detection_intervals([score_alarms(events, [12.0], 60.0)])


def test_maintenance_intervals_bootstrap_pump_histories():
    got = maintenance_intervals([10.0, 30.0, 20.0, 40.0], [100.0, 100.0, 100.0, 100.0], [0, 1, 0, 1])
    assert got["cost_per_flight_hour"]["value"] == pytest.approx(0.25)
    assert 0.1 <= got["cost_per_flight_hour"]["low"] < 0.25 < got["cost_per_flight_hour"]["high"] <= 0.4
    assert got["unscheduled_failures_per_1000_fh"]["high"] == pytest.approx(1000 * ci.poisson_rate(2, 400.0)[1])
