"""PumpHealth/Probe-v0: a Gymnasium env that seeds exactly and vectorises, whose valve moves
the simulated pump, whose prices are the documented ones, and in which probing shows
what a steady load hides."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pump_env  # noqa: F401  (registers the ids)
from pump_env.envs import env_id
from pump_env.envs.probe import EXCURSION_COST, OPENINGS, TEST_COST, TEST_TIME, VERDICTS, ground_test
from pump_env.sensors import MONITOR_CHANNELS

PROBE = env_id("probe")
DECLARE = len(OPENINGS)  # + k declares VERDICTS[k]


def _bench(faults):
    """A ground test with ``faults`` at 50 degC (the valve starts open)."""
    return {"name": "bench", "duration": TEST_TIME, "output_rate": 1000.0, "faults": faults, "noise_seed": 1,
            "oil_temperature": {"kind": "constant", "value": 50.0},
            "sensors": {"channels": list(MONITOR_CHANNELS), "sample_rate": 1000.0}}


def _outlet_pressure(faults, actions):
    """Mean outlet pressure [bar] of each window (the first, then one per action) and the
    steps' costs."""
    env = gym.make(PROBE, obs_mode="physical")
    obs, _ = env.reset(seed=0, options={"scenario": _bench(faults)})
    p, costs = [obs[:, 0].mean()], []
    for a in actions:
        obs, _, _, _, info = env.step(a)
        p.append(obs[:, 0].mean())
        costs.append(info["cost"])
    return np.array(p) / 1e5, costs


def test_probe_passes_the_env_checker_seeds_exactly_and_vectorises():
    env = gym.make(PROBE)
    check_env(env.unwrapped)
    assert env.action_space.n == len(OPENINGS) + len(VERDICTS) == 14
    runs = []
    for _ in range(2):
        e = gym.make(PROBE)
        obs, info = e.reset(seed=7)
        trace = [obs]
        for a in (3, 3, 7, 0, 5):
            obs, reward, *_ = e.step(a)
            trace += [obs, np.float32(reward)]
        runs.append((trace, info["fault_class"]))
    assert all(np.array_equal(a, b) for a, b in zip(runs[0][0], runs[1][0])) and runs[0][1] == runs[1][1]
    other, _ = gym.make(PROBE).reset(seed=8)
    assert not np.array_equal(other, runs[0][0][0])
    venv = gym.make_vec(PROBE, num_envs=2, vectorization_mode="sync")
    obs, infos = venv.reset(seed=[7, 8])
    assert np.array_equal(obs[0], runs[0][0][0]) and obs.shape == (2, 100, len(MONITOR_CHANNELS) + 2)
    obs, reward, terminated, truncated, infos = venv.step(np.array([3, DECLARE]))
    assert terminated[1] and not terminated[0] and abs(reward[1]) == 1.0
    venv.close()


def test_a_stiction_jam_hides_at_a_steady_load_and_shows_when_the_valve_moves():
    """The point of probing: a pure-stiction jam (no obstruction) reads as a healthy pump at
    the steady rated load, sticks when the valve steps to a tenth and holds the pressure
    off when it opens again; shut, it hunts into the relief valve, a priced excursion."""
    steps = [0] * 5 + [4] * 10 + [0] * 10 + [7] * 10
    healthy, healthy_costs = _outlet_pressure([], steps)
    jammed, jammed_costs = _outlet_pressure(
        [{"kind": "jamming", "episodes": [{"start": 0.0, "duration": TEST_TIME, "severity": 0.6, "obstruction": 0.0}]}],
        steps)
    assert np.abs(jammed[:6] - healthy[:6]).max() < 0.5  # steady: no difference to see
    assert jammed[6] < healthy[6] - 10.0  # the step: the spool sticks, the pressure sags
    assert jammed[20:26].min() > healthy[20:26].max() + 5.0  # open again: held off the healthy level
    assert np.ptp(jammed[27:]) > 20.0 and np.ptp(healthy[28:]) < 5.0  # shut: hunting against steady
    assert sum(jammed_costs) >= 1 and sum(healthy_costs) == 0


def test_the_prices_verdicts_and_time_limit():
    env = gym.make(PROBE)
    obs, info = env.reset(seed=0, options={"scenario": _bench([])})
    assert info["fault_class"] == 0 and env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(0)
    assert reward == pytest.approx(-TEST_COST * 0.1) and not terminated and info["opening"] == 1.0
    assert obs[0, -2] == 1.0 and obs[0, -1] == pytest.approx(0.2 / TEST_TIME)
    _, reward, terminated, _, _ = env.step(DECLARE + VERDICTS.index("healthy"))
    assert reward == 1.0 and terminated
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    env.reset(seed=0, options={"scenario": _bench([{"kind": "erosion", "onset": 0.0, "severity": 0.5}])})
    _, reward, terminated, _, info = env.step(DECLARE + VERDICTS.index("healthy"))
    assert reward == -1.0 and terminated and info["fault_class"] == VERDICTS.index("erosion")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not in Discrete"):
        env.step(14)
    env.reset(seed=0, options={"scenario": _bench([])})
    total, terminated, n = 0.0, False, 0
    while not terminated:
        _, reward, terminated, truncated, _ = env.step(0)
        total, n = total + reward, n + 1
    assert n == int(TEST_TIME / 0.1) - 1 and not truncated  # the first window came with reset
    assert total == pytest.approx(-1.0 - n * TEST_COST * 0.1)
    assert EXCURSION_COST > TEST_COST * 0.1  # an excursion costs more than a step of test


def test_ground_tests_draw_every_class_with_the_fault_present_throughout():
    classes = set()
    for seed in range(80):
        scenario = ground_test(seed)
        for fault in scenario.faults:
            assert fault.onset == 0.0 or fault.episodes
            for episode in fault.episodes:
                assert episode.start == 0.0 and episode.duration == TEST_TIME
        env = gym.make(PROBE)
        _, info = env.reset(seed=0, options={"scenario": scenario})
        classes.add(info["fault_class"])
    assert classes == set(range(len(VERDICTS)))
    with pytest.raises(ValueError, match="non-negative integer"):
        ground_test(-1)


def test_the_readme_row_states_the_envs_prices():
    import pathlib

    readme = (pathlib.Path(__file__).resolve().parents[2] / "README.md").read_text()
    row = next(line for line in readme.splitlines() if line.startswith(f"| `{PROBE}`"))
    assert f"one of {len(OPENINGS)} openings" in row and f"{TEST_COST:g} per second" in row
    assert f"relief valve {EXCURSION_COST:g}" in row and f"{TEST_TIME:g} s at most" in row


def test_the_fixed_probe_summarises_each_hold_and_sees_the_stuck_spool():
    from agents.probe import SEQUENCE, TRANSIENT_ROWS, actions, probe_features, run_probe

    assert len(actions()) == sum(n for _, n in SEQUENCE) == 95 and actions()[:6] == [0] * 5 + [4]
    env = gym.make(PROBE, obs_mode="physical")
    stiction = [{"kind": "jamming", "episodes": [{"start": 0.0, "duration": TEST_TIME, "severity": 0.6,
                                                  "obstruction": 0.0}]}]
    (healthy, h), (jammed, j) = (run_probe(env, 0, {"scenario": _bench(f)}) for f in ([], stiction))
    per_hold = len(MONITOR_CHANNELS) + 4
    assert healthy.shape == (len(SEQUENCE) * per_hold,) and (h["fault_class"], j["fault_class"]) == (0, 1)
    hold = healthy.reshape(len(SEQUENCE), per_hold), jammed.reshape(len(SEQUENCE), per_hold)
    assert abs(hold[1][0, 0] - hold[0][0, 0]) < 0.5e5  # open: the same steady pressure
    assert hold[1][1, per_hold - 2] < hold[0][1, per_hold - 2] - 10e5  # the step: a deeper sag
    assert h["return"] == pytest.approx(-len(actions()) * TEST_COST * 0.1) and j["excursions"] >= 1
    with pytest.raises(ValueError, match="the probe takes 95"):
        probe_features(np.zeros((3, TRANSIENT_ROWS, 7)))


def test_the_readme_probe_paragraph_is_the_committed_baselines():
    """The README's fixed-probe numbers are those of ``benchmarks/results/probe-fixed.json``
    (``python benchmarks/probe_baseline.py`` writes it), at today's model version."""
    import json
    import pathlib

    from pump_env.versions import MODEL_VERSION

    root = pathlib.Path(__file__).resolve().parents[2]
    result = json.loads((root / "benchmarks" / "results" / "probe-fixed.json").read_text())
    readme = " ".join((root / "README.md").read_text().split())
    t = result["test"]
    lo, hi = t["accuracy_interval"]
    assert result["model_version"] == MODEL_VERSION and result["size_chosen_on_val"] in result["sizes_tried"]
    for text in (f"accuracy {100 * t['accuracy']:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]",
                 "balanced accuracy {:.3f} [{:.3f}, {:.3f}]".format(t["balanced_accuracy"], *t["balanced_accuracy_interval"]),
                 "is {:.3f} [{:.3f}, {:.3f}]".format(t["mean_return"], *t["mean_return_interval"]),
                 f"recall {100 * t['recall']['sensor']:.1f} %", f"take {0.05 * t['excursions_per_test']:.2f} per test",
                 f"trained on {result['episodes']['train']} ground tests", f"({result['probe_seconds']:g} s of test)",
                 f"model {result['model_version']}"):
        assert text in readme, text
    assert t["recall"]["jamming"] == 1.0  # "every jam found"
    m = np.array(t["confusion"])
    assert m.sum() == result["episodes"]["test"] and m[5, 0] == m[5].sum() - m[5, 5]  # sensor misses called healthy


def test_the_readme_learned_probe_paragraph_is_the_committed_result():
    """The README's learned-probe numbers are those of ``benchmarks/results/probe-rl.json``
    (``python benchmarks/probe_rl.py``), at today's model version and on the fixed
    sequence's test block; "ties" holds: the two cost-adjusted intervals overlap; and the
    configuration was chosen on val: its val mean return is above that of the first one
    tried (``probe-rl-100k.json``), on the same val block."""
    import json
    import pathlib

    from pump_env.versions import MODEL_VERSION

    root = pathlib.Path(__file__).resolve().parents[2]
    rl = json.loads((root / "benchmarks" / "results" / "probe-rl.json").read_text())
    first = json.loads((root / "benchmarks" / "results" / "probe-rl-100k.json").read_text())
    fixed = json.loads((root / "benchmarks" / "results" / "probe-fixed.json").read_text())
    readme = " ".join((root / "README.md").read_text().split())
    t, f = rl["test"], fixed["test"]
    lo, hi = t["accuracy_interval"]
    assert rl["model_version"] == first["model_version"] == MODEL_VERSION
    assert rl["episodes"] == first["episodes"] and rl["episodes"]["test"] == fixed["episodes"]["test"]
    for run in (rl, first):
        assert run["seed_chosen_on_val"] == int(max(run["val_mean_return_per_seed"], key=run["val_mean_return_per_seed"].get))
    val, val_first = rl["val"]["mean_return"], first["val"]["mean_return"]
    assert val > val_first
    weakest = min(t["recall"], key=t["recall"].get)
    assert weakest == "sensor"
    for text in ("ties it on the cost-adjusted score, {:.3f} [{:.3f}, {:.3f}]".format(t["mean_return"], *t["mean_return_interval"]),
                 f"on the same {rl['episodes']['test']} ground tests", f"{t['mean_test_seconds']:.1f} s of test on average",
                 f"{t['excursions_per_test']:.2f} relief-excursion steps per test instead of {f['excursions_per_test']:.1f}",
                 f"accuracy {100 * t['accuracy']:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]",
                 f"sensor faults the weakest class, recall {100 * t['recall']['sensor']:.1f} %",
                 f"sweep both ways, {100 * t['recall']['cradle-friction']:.1f} %",
                 f"({rl['timesteps']:,} holds, entropy bonus {rl['ent_coef']:g}, one seed)".replace(",", " ", 1),
                 f"({first['timesteps']:,} holds, ".replace(",", " ", 1),  # its entropy bonus: the docstring's command
                 f"the better of {len(first['val_mean_return_per_seed'])} seeds",
                 f"on val mean return, {val:.3f} against {val_first:.3f}"):
        assert text in readme, text
    a, b = t["mean_return_interval"], f["mean_return_interval"]
    assert a[0] <= b[1] and b[0] <= a[1]  # a tie, as the README says
    assert (root / "docs" / "probe-rl-episodes.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
