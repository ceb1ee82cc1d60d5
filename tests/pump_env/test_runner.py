"""The evaluation runner on the quick splits: every baseline, the plug-in layer, rewards
that agree with the metrics, hashes, and the Maintain scoring fixes."""

import json
import sys
import types

import numpy as np
import pytest

from pump_env.benchmark import agents as plugin
from pump_env.versions import METRICS_VERSION, MODEL_VERSION
from pump_env.benchmark.runner import evaluate
from pump_env.benchmark.suites import SUITES
from pump_env.cli import main


def test_suites_hold_profiles_and_severities_out_separately():
    for s in SUITES.values():
        assert {"train", "val", "test", "quick"} <= set(s.splits)
        assert len(s.version_hash()) == 12
    detect = SUITES["detect-v2"]
    train, test, sev = (detect.split(k).config for k in ("train", "test", "test-severity"))
    assert set(test.families).isdisjoint(train.families)  # a held-out load profile ...
    assert test.severity_range == train.severity_range  # ... at the training severities
    assert sev.families == train.families and sev.severity_range[0] >= train.severity_range[1]
    hours = detect.split("healthy-hours")
    assert hours.config.p_healthy == 1.0 and hours.count * hours.config.duration >= 40 * 3600
    assert "oil_temperature" in detect.split("train").channels
    with pytest.raises(ValueError, match="no split 'nope'"):
        detect.split("nope")


@pytest.mark.parametrize("agent, suite_name", [
    ("never", "detect-v2"), ("threshold", "detect-v2"), ("cusum", "detect-v2"), ("alarm-at=5", "detect-v2"),
    ("threshold", "diagnose-v2"), ("declare-at-once", "diagnose-v2"), ("declare-at-end=9.9", "diagnose-v2"),
    ("run-to-failure", "maintain-v2"), ("fixed-interval", "maintain-v2"), ("condition-based", "maintain-v2"),
    ("predictive", "maintain-v2")])
@pytest.mark.slow
def test_every_baseline_runs_on_the_quick_split(agent, suite_name):
    result = evaluate(agent, suite_name, "quick", num_envs=4, progress=False)
    assert result["episodes"] == SUITES[suite_name].split("quick").count
    assert result["suite_hash"] == SUITES[suite_name].version_hash()
    assert (result["model_version"], result["metrics_version"]) == (MODEL_VERSION, METRICS_VERSION)
    assert result["agent_version"] is not None and result["model_files"] == {}  # no model file named
    m = result["metrics"]
    if agent == "never":
        assert m["event_detection_rate"] == 0.0 and m["false_alarms"] == 0
    if agent == "declare-at-once":  # a fault named before any began is wrong
        assert m["balanced_accuracy"] == 0.0
    if suite_name == "maintain-v2":
        assert m["cost_per_flight_hour"] >= 0.0
    headline = {"detect-v2": "event_detection_rate", "diagnose-v2": "balanced_accuracy",
                "maintain-v2": "cost_per_flight_hour"}[suite_name]
    ci = result["intervals"].get(headline)  # each headline with its 95 % interval, around the metric's value
    assert (ci is not None) == (suite_name != "detect-v2" or m["fault_events"] > 0)
    if ci is not None:
        assert ci["value"] == pytest.approx(m[headline]) and ci["low"] <= ci["value"] <= ci["high"]
    json.dumps(result, default=float)


@pytest.mark.parametrize("suite_name, agent", [("detect-v2", "threshold"), ("detect-v2", "alarm-at=3"),
                                               ("diagnose-v2", "threshold"), ("diagnose-v2", "declare-at-end=5")])
def test_the_env_reward_agrees_with_the_metric(suite_name, agent):
    """Each episode's return from the env equals what the metric's rules pay for it."""
    from pump_env.benchmark.metrics import score_alarms
    from pump_env.benchmark.runner import diagnosis_truth, fault_intervals
    from pump_env.envs.tasks import DELAY_COST

    result = evaluate(agent, suite_name, "quick", progress=False)
    scenarios = _scenarios(suite_name)
    for rec in result["records"]:
        sc = scenarios[rec["seed"]]
        if suite_name == "detect-v2":
            expected = score_alarms(fault_intervals(sc), rec["alarms"], rec["t"])["reward"]
        else:
            whole, then, onset = diagnosis_truth(sc, rec["t_decision"])
            if rec["terminated"]:
                waited = 0 if np.isnan(onset) else int(round(max(0.0, rec["t_decision"] - onset) / 0.1))
                expected = (1.0 if rec["action"] == then else -1.0) - DELAY_COST * waited
            else:
                waited = 0 if np.isnan(onset) else int(round((rec["t"] - 0.1 - onset) / 0.1 + 0.5))
                expected = (1.0 if whole == 0 else -1.0) - DELAY_COST * waited
        assert rec["return"] == pytest.approx(expected, abs=DELAY_COST * 1.01)


def _scenarios(suite_name):
    from pump_env.benchmark.runner import make_vector_env

    s = SUITES[suite_name]
    split = s.split("quick")
    _, info = make_vector_env(s, split, split.count).reset(seed=list(split.seeds))
    return dict(zip(split.seeds, info["scenario"]))


@pytest.mark.slow
def test_predictive_and_condition_based_beat_run_to_failure():
    rtf = evaluate("run-to-failure", "maintain-v2", "quick", progress=False)["metrics"]
    for agent in ("condition-based", "predictive"):
        m = evaluate(agent, "maintain-v2", "quick", progress=False)["metrics"]
        assert m["unscheduled_failures_per_1000_fh"] < rtf["unscheduled_failures_per_1000_fh"]
        assert m["cost_per_flight_hour"] < rtf["cost_per_flight_hour"]


def test_a_maintain_life_replays_exactly_past_replacements():
    """Replacement pumps derive from (life seed, k): the recorded life replays bit for bit."""
    import gymnasium as gym

    env = gym.make("PumpHealth/Maintain-v2", config={"max_flights": 40, "wear_rates": {"slipper-wear": 0.02}})
    actions = [0] * 5 + [2] + [0] * 5 + [2] + [0] * 5

    def run(**reset):
        obs, info = env.reset(**reset)
        seen = [obs]
        for a in actions:
            obs, *_ = env.step(a)
            seen.append(obs)
        return info["scenario"], np.stack(seen)

    record, first = run(seed=7)
    _, again = run(options={"scenario": record})
    np.testing.assert_array_equal(first, again)
    assert set(record) == {"life_seed", "config", "pistons"} and record["pistons"] is None


def test_life_thrown_away_is_scored_against_the_pump_replaced():
    """Each replaced pump's remaining life comes from its own wear seed and age."""
    from pump_env.benchmark.runner import score, useful_life_left
    from pump_env.envs.maintain import pump_seed

    split = SUITES["maintain-v2"].split("quick")
    rec = {"scenario": {"life_seed": 11}, "replacements": [50.0, 30.0], "return": -40.0, "steps": 80,
           "terminated": False}
    m = score("maintain", split, [rec])
    expected = [useful_life_left(split.config, pump_seed(11, k), age) for k, age in enumerate([50.0, 30.0])]
    assert m["mean_useful_life_thrown_away_h"] == pytest.approx(np.mean(expected))
    assert pump_seed(11, 0) != pump_seed(11, 1)


def test_agents_plug_in_by_name_module_or_file(tmp_path, monkeypatch):
    module = types.ModuleType("my_agents")

    class AlarmUp:
        def __init__(self, env_id):
            self.env_id = env_id

        def act(self, obs, info):
            return np.ones(obs.shape[0], dtype=np.int64)

    module.AlarmUp = AlarmUp
    monkeypatch.setitem(sys.modules, "my_agents", module)
    result = evaluate("my_agents:AlarmUp", "detect-v2", "quick", progress=False)
    assert all(r["alarms"] == [pytest.approx(0.1)] for r in result["records"])  # raised once, held
    assert result["metrics"]["false_alarms"] >= result["metrics"]["healthy_episodes"] > 0
    plugin.register("always", AlarmUp)
    assert "always" in plugin.available() and "threshold" in plugin.available()
    assert isinstance(plugin.load_agent("always", "PumpHealth/Detect-v3"), plugin.Agent)
    with pytest.raises(ValueError, match="unknown agent 'nobody'"):
        evaluate("nobody", "detect-v2", "quick", progress=False)
    with pytest.raises(ValueError, match="no act"):
        plugin.register("broken", lambda env_id: object())
        plugin.load_agent("broken", "PumpHealth/Detect-v3")


def test_pump_env_does_not_import_the_baselines_package():
    """The runner and CLI sit above the agents: importing them loads no module of ``agents``."""
    import subprocess

    code = ("import sys, pump_env.cli, pump_env.benchmark.runner, pump_env.datasets; "
            "print([m for m in sys.modules if m == 'agents' or m.startswith('agents.')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_evaluate_cli_writes_json(tmp_path, capsys):
    out = tmp_path / "m.json"
    assert main(["evaluate", "threshold", "--suite", "detect-v2", "--split", "quick", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["suite_hash"] == SUITES["detect-v2"].version_hash() and data["model_version"] == MODEL_VERSION
    assert "event_detection_rate" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="unknown suite 'x'"):
        main(["evaluate", "threshold", "--suite", "x"])
    with pytest.raises(SystemExit, match="'detect-v1' was retired .* use 'detect-v2'"):
        main(["evaluate", "threshold", "--suite", "detect-v1"])
    with pytest.raises(SystemExit, match="'diagnose-v0' was retired with the second physics"):
        main(["evaluate", "threshold", "--suite", "diagnose-v0"])


def test_cusum_healthy_model_matches_the_rated_point():
    from agents.detectors import _healthy_map

    p, q, pc = _healthy_map()
    assert p[-1] == pytest.approx(160e5, abs=2e5) and q[-1] * 6e4 == pytest.approx(0.63, abs=0.03)
    assert np.all(np.diff(q) < 0)  # case drain falls as the valve opens and pressure droops


def test_a_users_file_agent_runs_once_and_its_result_records_its_version(tmp_path):
    """A ``file.py:callable`` agent's file is run once (to load the agent; reading its
    version does not run it again), and the result records the factory's ``version``."""
    mine = tmp_path / "mine.py"
    mine.write_text("import pathlib\n\nimport numpy as np\n\n"
                    "runs = pathlib.Path(__file__).with_suffix('.runs')\n"
                    "runs.write_text((runs.read_text() if runs.exists() else '') + 'x')\n\n\n"
                    "class Mine:\n    version = '7'\n\n    def __init__(self, env_id):\n        pass\n\n"
                    "    def act(self, obs, info):\n        return np.zeros(obs.shape[0], dtype=np.int64)\n")
    result = evaluate(f"{mine}:Mine", "detect-v2", "quick", num_envs=16, progress=False)
    assert result["agent_version"] == "7" and result["model_files"] == {}
    assert (tmp_path / "mine.runs").read_text() == "x"


def test_a_fresh_draw_is_the_splits_distribution_on_seeds_no_fixed_split_uses():
    from pump_env.benchmark.suites import FRESH_BLOCK

    quick = SUITES["detect-v2"].split("quick")
    fixed = {seed for s in SUITES.values() for split in s.splits.values() for seed in split.seeds}
    a, b = quick.fresh(5, nonce=3), quick.fresh(5, nonce=4)
    assert a.config == quick.config and a.channels == quick.channels and a.count == 5
    assert not (set(a.seeds) & fixed) and not (set(a.seeds) & set(b.seeds))
    assert list(a.seeds) == list(quick.fresh(5, nonce=3).seeds)
    assert list(b.seeds)[0] - list(a.seeds)[0] == FRESH_BLOCK
    for count, nonce, field in ((0, 0, "fresh"), (FRESH_BLOCK + 1, 0, "fresh"), (2.0, 0, "fresh"),
                                (True, 0, "fresh"), (2, -1, "nonce"), (2, 10**9, "nonce"), (2, "1", "nonce")):
        with pytest.raises(ValueError, match=f"^{field} = "):
            quick.fresh(count, nonce)


def test_evaluate_scores_a_fresh_draw_and_says_which(capsys):
    split = SUITES["detect-v2"].split("quick")
    result = evaluate("threshold", "detect-v2", "quick", fresh=3, nonce=5, progress=False)
    seeds = list(split.fresh(3, nonce=5).seeds)
    assert result["fresh"] == {"nonce": 5, "first_seed": seeds[0], "count": 3}
    assert [r["seed"] for r in result["records"]] == seeds and result["episodes"] == 3
    again = evaluate("threshold", "detect-v2", "quick", fresh=3, nonce=5, progress=False)
    assert json.dumps(again, default=float) == json.dumps(result, default=float)  # NaN-safe: the same bits
    other = evaluate("threshold", "detect-v2", "quick", fresh=3, nonce=6, progress=False)
    assert [r["seed"] for r in other["records"]] == list(split.fresh(3, nonce=6).seeds)
    assert [split.config.sample(r["seed"]) for r in other["records"]] != [split.config.sample(s) for s in seeds]
    fixed = evaluate("threshold", "detect-v2", "quick", progress=False)
    assert "fresh" not in fixed and [r["seed"] for r in fixed["records"]] == list(split.seeds)
    with pytest.raises(ValueError, match="fresh draws are simulated"):
        evaluate("threshold", "detect-v2", "quick", fresh=3, episodes="any.h5")
    assert main(["evaluate", "never", "--suite", "diagnose-v2", "--split", "quick", "--fresh", "2",
                 "--nonce", "1"]) == 0
    assert "2 episodes, a fresh draw, nonce 1" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="nonce = -1: give a whole number"):
        main(["evaluate", "never", "--suite", "diagnose-v2", "--fresh", "2", "--nonce", "-1"])
