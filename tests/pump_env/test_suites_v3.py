"""Benchmark v3's suites against docs/benchmark.md: one envelope, onsets anywhere, enough
healthy time where detection is scored, the named shift splits, and the hidden clock."""

import dataclasses

import numpy as np
import pytest

from pump_env.benchmark.intervals import poisson_rate
from pump_env.benchmark.metrics import score_alarms
from pump_env.benchmark.suites import ENVELOPE, FRESH_BASE, SHIFTS, SUITES, onsets_anywhere
from pump_env.envs import env_id
from pump_env.envs.tasks import MAX_DELAY
from pump_env.sampler import SamplerConfig
from tests.helpers import ROOT

V3 = ("detect-v3", "diagnose-v3")
DOC = " ".join((ROOT / "docs" / "benchmark.md").read_text().split())


def _healthy_hours(split) -> float:
    """Healthy flight hours of a split: time outside every event's span, summed."""
    total = 0.0
    for seed in split.seeds:
        sc = split.config.sample(seed)
        total += score_alarms([iv for ev in sc.fault_events() for iv in ev.intervals()], [], sc.duration)["healthy_s"]
    return total / 3600.0


def test_the_v3_suites_run_on_the_v3_envs_hide_the_clock_and_keep_the_v2_hashes_apart():
    for name in V3:
        s = SUITES[name]
        assert s.env_id == f"PumpHealth/{name.split('-')[0].capitalize()}-v3" and s.hidden_clock
        assert set(s.shifts) == set(SHIFTS) and set(SHIFTS) <= set(s.splits)
        v2 = SUITES[name.replace("v3", "v2")]
        assert not v2.hidden_clock and v2.env_id.endswith("-v2")
        assert s.version_hash() != dataclasses.replace(s, hidden_clock=False).version_hash()
    seeds = [set(sp.seeds) for s in V3 for sp in SUITES[s].splits.values()]
    for s in V3:  # Detect and Diagnose splits may share seeds with each other, not within a suite
        own = [set(sp.seeds) for sp in SUITES[s].splits.values()]
        assert sum(map(len, own)) == len(set().union(*own))
    assert max(max(x) for x in seeds) < FRESH_BASE


def test_every_split_is_the_envelope_but_for_what_its_shift_names():
    for name in V3:
        splits = SUITES[name].splits
        for k in ("train", "val", "test"):
            assert splits[k].config == SamplerConfig(**ENVELOPE)
        assert splits["quick"].config.duration == 10.0
        for shift, (change, why) in SHIFTS.items():
            assert splits[shift].config == SamplerConfig(**{**ENVELOPE, **change})
            assert f"`{shift}`" in DOC and len(why) > 40
    assert ENVELOPE["steady_temperature_range"] == (-40.0, 120.0) and ENVELOPE["cold_soak_range"][0] == -40.0
    assert "-40 °C, to the hot end, 120 °C" in DOC and "one faulty flight in ten with a second fault" in DOC


def test_onsets_come_anywhere_in_the_flight_and_every_window_closes_inside_it():
    """Every progressive and sensor fault's window closes inside the flight; a jam episode
    is left unscored only when it begins in the last 5 s and outlasts the flight."""
    split = SUITES["detect-v3"].split("val")
    starts = []
    for seed in list(split.seeds)[:300]:
        sc = split.config.sample(seed)
        spans = [iv for ev in sc.fault_events() for iv in ev.intervals()]
        starts += [a for a, _ in spans]
        late = [(a, b) for a, b in spans if min(a + MAX_DELAY, b + 1.0) > sc.duration]
        assert all(a > sc.duration - MAX_DELAY for a, _ in late)
        assert all(ev.kind == "jamming" for ev in sc.fault_events() for a, b in ev.intervals() if (a, b) in late)
        assert score_alarms(spans, [], sc.duration)["events"] == len(spans) - len(late)
    starts = np.array(starts)
    assert starts.max() > 50.0 and np.mean(starts > 30.0) > 0.3  # v2: none after 18 s
    assert onsets_anywhere(60.0) * 60.0 + MAX_DELAY == pytest.approx(60.0)


def test_detect_scores_false_alarms_over_enough_healthy_time_where_detection_is():
    """Zero alarms on Detect-v3's test bound the false-alarm rate below the 0.1 per flight
    hour aim, and on every shift split below 1 (docs: about 38 h; 4.4 .. 5.8 h)."""
    suite = SUITES["detect-v3"]
    hours = _healthy_hours(suite.split("test"))
    assert 37.0 < hours < 40.0 and poisson_rate(0, hours)[1] < 0.1
    for shift in SHIFTS:
        hours = _healthy_hours(suite.split(shift))
        assert 4.3 < hours < 6.0 and poisson_rate(0, hours)[1] < 1.0, shift
    assert "about 38 healthy flight hours" in DOC and "4.4 to 5.8 healthy hours" in DOC


def test_an_agent_on_a_v3_suite_sees_only_where_episodes_begin():
    from pump_env.benchmark import runner

    seen = []

    class Spy:
        def act(self, obs, info):
            seen.append(info)
            return np.zeros(obs.shape[0], dtype=np.int64)

    runner.episode_records("never", "detect-v3", "quick", [300_000, 300_001], 2, agent=Spy())
    assert all(set(info) == {"episode_start"} for info in seen)
    assert seen[0]["episode_start"].all() and not any(info["episode_start"].any() for info in seen[1:])
    assert len(seen) == 99  # 10 s flights: the first window is observed, then 99 decisions
    seen.clear()
    runner.episode_records("never", "detect-v2", "quick", [300_000], 1, agent=Spy())
    assert {"t", "fault_class"} <= set(seen[0])  # v2 suites hand over the env's step info


def test_the_episode_clock_counts_decisions_from_each_start():
    from agents.alarms import EpisodeClock

    clock = EpisodeClock()
    starts = [[True, True], [False, False], [False, True], [False, False]]
    times = [clock.time({"episode_start": np.array(s)}) for s in starts]
    assert np.allclose(times, [[0.1, 0.1], [0.2, 0.2], [0.3, 0.1], [0.4, 0.2]])
    assert np.array_equal(EpisodeClock().time({"t": np.array([0.7])}), [0.7])


def test_a_blind_clock_policy_acts_the_same_with_the_clock_hidden():
    """alarm-at counts its own steps on v3 and raises at the same decision as with
    ``info["t"]`` (the v2 view)."""
    from agents.blind import AlarmAt

    hidden, shown = AlarmAt(env_id("detect"), "0.5"), AlarmAt(env_id("detect"), "0.5")
    for k in range(10):
        t = np.array([0.1 * (k + 1)])
        a = hidden.act(np.zeros((1, 100, 5)), {"episode_start": np.array([k == 0])})
        b = shown.act(np.zeros((1, 100, 5)), {"t": t})
        assert a[0] == b[0] == int(k >= 4)


def test_the_cli_help_names_every_suite_and_split():
    from pump_env.cli import SPLITS_HELP, build_parser

    text = " ".join(build_parser().format_help().split())
    helps = " ".join(a.help or "" for p in build_parser()._subparsers._group_actions[0].choices.values()
                     for a in p._actions)
    for name, s in SUITES.items():
        assert name in helps, name
        assert all(split in SPLITS_HELP or split in ("train", "val", "test", "quick") for split in s.splits)
    assert "pump-env" in text


def test_jams_are_three_quarters_of_the_events_so_the_headline_averages_over_kinds():
    from faults import CLASS_NAMES, CLASS_OF, group_of

    split = SUITES["detect-v3"].split("test")
    counts = {}
    for seed in list(split.seeds)[:800]:
        for ev in split.config.sample(seed).fault_events():
            kind = CLASS_NAMES[CLASS_OF[group_of(ev)]]
            counts[kind] = counts.get(kind, 0) + len(ev.intervals())
    assert 0.65 < counts["jamming"] / sum(counts.values()) < 0.8
    assert "Jams are about three quarters of the events, in v3 as in v2" in DOC
