"""Load randomisation for training the Detect classifier: mission load edges re-timed."""

import dataclasses

import numpy as np
import pytest

from agents.augment import RetimedEdges, retimed, retimed_points
from pump_env.benchmark.suites import suite
from pump_env.cli import main


def test_fast_changes_get_a_drawn_rise_time_and_everything_else_stays():
    # a step pulse (0.02 s edges), a jump (0 s), a slow ramp (1 s) and a flat stretch
    points = [[0.0, 0.1], [1.0, 0.1], [1.02, 0.6], [1.5, 0.6], [1.52, 0.1], [3.0, 0.1], [3.0, 0.3],
              [5.0, 0.3], [6.0, 0.9], [9.0, 0.9]]
    rng = np.random.default_rng(7)
    out = retimed_points(points, rng, (0.05, 0.3))
    assert [v for _, v in out] == [v for _, v in points]  # the levels are kept
    t, t0 = np.array([p[0] for p in out]), np.array([p[0] for p in points])
    assert (np.diff(t) >= 0).all()  # still in time order
    # each fast change starts where it did and takes 0.05 .. 0.3 s (capped at the next point)
    for i in (1, 3, 5):
        assert t[i] == t0[i] and 0.05 <= t[i + 1] - t[i] <= 0.3
    assert t[7] == 5.0 and t[8] == 6.0  # the 1 s ramp is slower than the range: untouched
    assert t[9] == 9.0 and t[0] == 0.0
    # a rise longer than the time to the next point ends at that point
    capped = retimed_points([[0.0, 0.0], [0.02, 1.0], [0.1, 1.0]], np.random.default_rng(0), (0.2, 0.3))
    assert capped[1][0] == pytest.approx(0.1)
    # the same stream gives the same edges; another gives others
    assert retimed_points(points, np.random.default_rng(7), (0.05, 0.3)) == out
    assert retimed_points(points, np.random.default_rng(8), (0.05, 0.3)) != out


def test_a_change_before_a_step_ends_short_of_it_so_no_three_points_share_a_time():
    # a 0.02 s edge whose next point starts a step (1.1 s, twice): a rise capped at 1.1 s
    # would put three points at 1.1 s, which a signal refuses; it ends halfway there instead
    points = [[0.0, 0.2], [1.0, 0.2], [1.02, 0.8], [1.1, 0.8], [1.1, 0.4], [2.0, 0.4]]
    out = retimed_points(points, np.random.default_rng(3), (0.5, 1.5))
    times = [t for t, _ in out]
    assert times[2] == pytest.approx(1.05) and times[3] == 1.1
    assert max(times.count(t) for t in times) <= 2 and times == sorted(times)


@pytest.mark.parametrize("high", [0.3, 1.5, 5.0])
def test_every_retimed_mission_is_a_valid_scenario_at_every_rise_time(high):
    """The utility family's missions hold steps right after fast edges: re-timed up to the
    range's 5 s limit, every draw validates (model 2.5's re-timing made three points share
    a time in 4 to 57 of 200 draws)."""
    from pump_env.sampler import SamplerConfig

    config = retimed(SamplerConfig(families=("utility",)), (0.02, high))
    for seed in range(200):
        config.sample(seed)


def test_the_randomised_sampler_changes_only_the_missions_load_edges():
    config = suite("diagnose-v2").split("train").config
    randomised = retimed(config)
    missions = 0
    for seed in range(24):
        a, b = config.sample(seed).model_dump(mode="json"), randomised.sample(seed).model_dump(mode="json")
        if a["load_opening"]["kind"] == "piecewise":
            missions += 1
            pa, pb = np.array(a["load_opening"]["points"]), np.array(b["load_opening"]["points"])
            assert (pa[:, 1] == pb[:, 1]).all() and (pb[:, 0] >= pa[:, 0]).all()
            rise = np.diff(pb[:, 0])[np.diff(pb[:, 1]) != 0]
            assert rise.min() >= 0.0 and np.median(rise) > 0.05  # the 0.02 s edges are now ramps
        else:
            assert a == b  # not a mission: the very same scenario
        a.pop("load_opening"), b.pop("load_opening")
        assert a == b  # faults, jam times, speed, oil temperature, noise seed: the seed's own
        assert randomised.sample(seed) == randomised.sample(seed)
    assert missions >= 4
    assert isinstance(randomised, RetimedEdges) and randomised.families == config.families


@pytest.mark.parametrize("rise, match", [((0.3, 0.1), "rise_range = \\(0.3, 0.1\\) s: give 0.001 <= low"),
                                         ((0.0, 0.1), "rise_range"), ((0.1, 9.0), "rise_range"),
                                         ("fast", "rise_range = 'fast': give \\(low, high\\)")])
def test_a_bad_rise_range_is_refused_naming_the_field(rise, match):
    with pytest.raises(ValueError, match=match):
        RetimedEdges(rise_range=rise)


@pytest.mark.slow
def test_the_features_model_trains_on_retimed_episodes_too(tmp_path, capsys):
    """``--retimed N`` adds N simulated episodes of the split's mission family, re-timed,
    to what the classifiers learn from (not to the healthy map)."""
    from agents.features import load_model

    plain, more = tmp_path / "plain.skops", tmp_path / "more.skops"
    args = ["train", "features", "--suite", "diagnose-v2", "--split", "quick"]
    assert main(args + ["--out", str(plain)]) == 0
    before = capsys.readouterr().out
    assert main(args + ["--retimed", "2", "--out", str(more)]) == 0
    after = capsys.readouterr().out

    def windows(out):
        return int(out.split("fitting the detect classifier on ")[1].split()[0])

    steps = round(suite("diagnose-v2").split("quick").config.duration / 0.1)  # windows an episode
    assert windows(after) - windows(before) == -(-2 * steps // 3)  # every third window of two more episodes
    assert "simulating 2 re-timed episodes (seeds 900000..)" in after
    a, b = load_model(plain), load_model(more)
    assert np.array_equal(a["coef"], b["coef"])  # the healthy map is the split's alone
    with pytest.raises(SystemExit, match="--retimed = -1: must be >= 0 episodes"):
        main(args + ["--retimed", "-1", "--out", str(tmp_path / "x.skops")])
    steady = dataclasses.replace(suite("diagnose-v2").split("quick"),
                                 config=dataclasses.replace(suite("diagnose-v2").split("quick").config,
                                                            families=("basic",)))
    from agents.features import retimed_windows

    with pytest.raises(ValueError, match="hold no mission"):
        retimed_windows(steady, suite("diagnose-v2").env_id, 1)
