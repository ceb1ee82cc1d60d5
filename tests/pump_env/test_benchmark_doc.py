"""docs/benchmark.md against the code: its constants, and the properties of the sampler v2
it claims (one envelope, held-out profiles, jams on load transients)."""

import numpy as np
import pytest

from pump_env import loads
from pump_env.benchmark.suites import SUITES
from pump_env.envs import tasks
from pump_env.sampler import SamplerConfig
from tests.helpers import ROOT

DOC = (ROOT / "docs" / "benchmark.md").read_text()


def test_the_constants_the_page_quotes():
    flat = " ".join(DOC.split())
    assert tasks.MAX_DELAY == 5.0 and "to 5 s after it (`MAX_DELAY`)" in flat
    assert tasks.GRACE == 1.0 and "1 s after it ends (`GRACE`)" in flat
    assert tasks.DELAY_COST == 0.002 and "0.002 (`DELAY_COST`, 0.02 per second)" in flat
    cfg = SamplerConfig()
    assert cfg.onset_fraction == 0.3 and "first 30 % of an episode" in flat
    assert (cfg.jam_rate, cfg.jam_median_duration, cfg.jam_transient_share) == (0.2, 1.0, 0.5)
    assert cfg.fault_weights["cradle-friction"] == 0.0
    split = SUITES["detect-v2"].split("healthy-hours")
    assert split.count * split.config.duration == 40 * 3600.0 and "40 flight hours" in flat


def test_every_family_holds_the_governor_band_and_low_openings():
    rng = np.random.default_rng(0)
    lowest = {}
    for name in loads.CYCLES:
        for _ in range(20):
            opening, speed = loads.cycle(name, rng, 60.0)
            values = [v for _, v in speed["points"]]
            assert np.all(np.abs(np.array(values) / 481.7 - 1.0) < 0.021), name
            level = opening.get("value", opening.get("initial", opening.get("before")))
            if opening["kind"] == "piecewise":
                level = min(v for _, v in opening["points"])
            lowest[name] = min(lowest.get(name, 1.0), level if level is not None else 1.0)
    assert lowest["constant"] < 0.1 and lowest["flight"] < 0.1 and lowest["utility"] < 0.1


def test_the_governor_returns_the_speed_to_rated_over_an_hour():
    """A governor with integral action: the speed error wanders with a 10 s correlation
    time and a 0.7 % spread (docs/benchmark.md) instead of parking at the band's edge."""
    rng = np.random.default_rng(1)
    errors = []
    for _ in range(5):
        values = np.array([v for _, v in loads.governor_speed(rng, 3600.0)["points"]])
        errors.append(values / 481.7 - 1.0)
    dev = np.concatenate(errors)
    assert 0.006 < dev.std() < 0.008 and abs(dev.mean()) < 0.002
    assert np.mean(np.abs(dev) > 0.017) < 0.03  # the clipped walk spent 80 % of an hour there
    lag = np.mean([np.corrcoef(e[:-10], e[10:])[0, 1] for e in errors])
    assert 0.25 < lag < 0.5  # exp(-10 s / 10 s) = 0.37


def test_the_held_out_profile_lies_inside_the_flight_envelope():
    for phase, (_, base, rate, (lo, hi)) in loads.UTILITY_PHASES.items():
        bases = [p[1] for p in loads.PHASES.values()]
        rates = [p[2] for p in loads.PHASES.values()]
        assert min(bases) <= base <= max(bases) and min(rates) <= rate <= max(rates), phase
        assert min(p[3][0] for p in loads.PHASES.values()) <= lo and hi <= max(p[3][1] for p in loads.PHASES.values())
    train, test = (SUITES["diagnose-v2"].split(k).config for k in ("train", "test"))
    assert test.families == ("utility",) and "utility" not in train.families


def _overlap_share(share: float, families=("flight",), seeds=100) -> float:
    cfg = SamplerConfig(families=families, p_healthy=0.0, fault_weights={"jamming": 1.0},
                        jam_transient_share=share)
    overlap, total = 0, 0
    for seed in range(seeds):
        sc = cfg.sample(seed)
        moves = loads.transients(sc.load_opening.model_dump(), sc.duration)
        for ep in sc.faults[0].episodes:
            total += 1
            overlap += bool(np.any((moves >= ep.start) & (moves < ep.start + ep.duration)))
    return overlap / total


def test_jams_are_placed_on_load_transients():
    """On the transport missions 65 % or more of the jams overlap a load transient, against
    about half by chance; on the basic family, with few transients, placement still adds."""
    chance, placed = _overlap_share(0.0), _overlap_share(0.5)
    assert placed >= 0.65 and chance < 0.55
    assert "65 % or more" in " ".join(DOC.split())
    assert _overlap_share(0.5, ("basic",), 60) > _overlap_share(0.0, ("basic",), 60)


def test_the_training_families_cover_the_cold_oil_a_mission_starts_with():
    """The training families' steady episodes reach the coldest cold soak, so a model has
    seen the cold oil a mission starts in; the test split's missions are drawn as the
    sampler's defaults draw them (docs/benchmark.md)."""
    from pump_env.benchmark.suites import STEADY_TEMPERATURES

    flat = " ".join(DOC.split())
    assert STEADY_TEMPERATURES == (-10.0, 100.0) and "anywhere between -10 and 100 °C" in flat
    default = SamplerConfig()
    assert default.cold_soak_range[0] == STEADY_TEMPERATURES[0] and "cold soak (-10 to 40 °C)" in flat
    for name in ("detect-v2", "diagnose-v2"):
        suite = SUITES[name]
        for split in ("train", "val", "test-severity", "quick"):
            assert suite.split(split).config.steady_temperature_range == STEADY_TEMPERATURES, (name, split)
        assert suite.split("test").config.steady_temperature_range == default.steady_temperature_range
    cfg = SUITES["detect-v2"].split("train").config
    steady = np.array([t.value for t in (cfg.sample(seed).oil_temperature for seed in range(300))
                       if t.kind == "constant"])
    assert steady.min() < 0.0 and steady.max() > 90.0 and np.mean(steady < 10.0) > 0.12
    # the missions' draws do not depend on the steady range: the same seed, the same warm-up
    base = SamplerConfig(**{**cfg.asdict(), "steady_temperature_range": default.steady_temperature_range})
    for seed in range(40):
        a, b = cfg.sample(seed), base.sample(seed)
        if a.oil_temperature.kind != "constant":
            assert a == b
        else:
            assert 40.0 <= b.oil_temperature.value <= 100.0
