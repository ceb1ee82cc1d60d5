"""The evaluation runner on the quick splits, every baseline, and a user agent."""

import json
import sys
import types

import numpy as np
import pytest

from pump_env.benchmark.runner import BASELINES, evaluate
from pump_env.benchmark.suites import SUITES
from pump_env.cli import main


def test_suites_have_their_splits_and_stable_hashes():
    for s in SUITES.values():
        assert set(s.splits) == {"train", "val", "test", "quick"}
        assert s.version_hash() == s.version_hash() and len(s.version_hash()) == 12
    detect = SUITES["detect-v1"]
    assert "flight" not in detect.split("train").config.families  # held out for test
    assert detect.split("test").config.families == ("flight",)
    assert detect.split("test").config.severity_range[0] >= detect.split("train").config.severity_range[1]
    with pytest.raises(ValueError, match="no split 'nope'"):
        detect.split("nope")


@pytest.mark.parametrize("agent, suite_name", [
    ("never", "detect-v1"), ("threshold", "detect-v1"), ("cusum", "detect-v1"), ("threshold", "diagnose-v1"),
    ("run-to-failure", "maintain-v1"), ("fixed-interval", "maintain-v1"), ("condition-based", "maintain-v1")])
def test_every_baseline_runs_on_the_quick_split(agent, suite_name):
    result = evaluate(agent, suite_name, "quick", num_envs=4, progress=False)
    assert result["episodes"] == SUITES[suite_name].split("quick").count
    assert result["suite_hash"] == SUITES[suite_name].version_hash()
    assert len(result["records"]) == result["episodes"]
    m = result["metrics"]
    if agent == "never":
        assert m["detection_rate"] == 0.0 and m["false_alarms"] == 0
    if suite_name == "maintain-v1":
        assert m["cost_per_flight_hour"] >= 0.0
    json.dumps(result, default=float)


def test_condition_based_beats_run_to_failure():
    rtf = evaluate("run-to-failure", "maintain-v1", "quick", progress=False)["metrics"]
    cbm = evaluate("condition-based", "maintain-v1", "quick", progress=False)["metrics"]
    assert cbm["unscheduled_failures_per_1000_fh"] < rtf["unscheduled_failures_per_1000_fh"]
    assert cbm["cost_per_flight_hour"] < rtf["cost_per_flight_hour"]


def test_a_user_agent_loads_from_module_callable(tmp_path, monkeypatch):
    module = types.ModuleType("my_agents")

    class AlarmAtOnce:
        def __init__(self, env_id):
            self.env_id = env_id

        def act(self, obs, info):
            return np.ones(obs.shape[0], dtype=np.int64)

    module.AlarmAtOnce = AlarmAtOnce
    monkeypatch.setitem(sys.modules, "my_agents", module)
    result = evaluate("my_agents:AlarmAtOnce", "detect-v1", "quick", progress=False)
    healthy_at_start = sum(1 for r in result["records"] if r["fault_class"] == 0)
    assert result["metrics"]["false_alarms"] >= healthy_at_start > 0
    with pytest.raises(ValueError, match="unknown agent 'nobody'"):
        evaluate("nobody", "detect-v1", "quick", progress=False)
    assert set(BASELINES) >= {"threshold", "never", "run-to-failure", "fixed-interval", "condition-based"}


def test_declaring_healthy_at_once_earns_only_the_healthy_share(monkeypatch):
    """Diagnose is scored against each whole episode: "healthy" at 0.1 s (right by the
    label of that moment) scores exactly as monitoring to the end, the share of healthy
    episodes, not the near-100 % a label-of-the-moment rule would give."""
    module = types.ModuleType("my_diagnosers")

    class HealthyAtOnce:
        def __init__(self, env_id):
            pass

        def act(self, obs, info):
            return np.ones(obs.shape[0], dtype=np.int64)

    module.HealthyAtOnce = HealthyAtOnce
    monkeypatch.setitem(sys.modules, "my_diagnosers", module)
    at_once = evaluate("my_diagnosers:HealthyAtOnce", "diagnose-v1", "quick", progress=False)
    to_end = evaluate("never", "diagnose-v1", "quick", progress=False)
    healthy = [r["fault_class"] == 0 for r in at_once["records"]]
    assert all(healthy)  # every declaration was right by the label of its moment ...
    share = sum(at_once["metrics"]["confusion_matrix"][0]) / at_once["episodes"]  # truly healthy
    assert at_once["metrics"]["accuracy"] == pytest.approx(share) and share < 0.8  # ... not by the episode
    assert to_end["metrics"]["accuracy"] == pytest.approx(share)
    assert all(r["steps"] == 1 for r in at_once["records"])
    m = at_once["metrics"]
    assert m["confusion_rows"][0] == "healthy" and m["confusion_columns"][-1] == "undeclared"
    assert len(m["confusion_matrix"]) == len(m["confusion_rows"])
    assert len(m["confusion_matrix"][0]) == len(m["confusion_columns"])


def test_evaluate_cli_writes_json(tmp_path, capsys):
    out = tmp_path / "m.json"
    assert main(["evaluate", "threshold", "--suite", "detect-v1", "--split", "quick", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["suite_hash"] == SUITES["detect-v1"].version_hash() and "detection_rate" in data["metrics"]
    assert "detection_rate" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="unknown suite 'x'"):
        main(["evaluate", "threshold", "--suite", "x"])
    with pytest.raises(SystemExit, match="'detect-v0' was retired .* use 'detect-v1'"):
        main(["evaluate", "threshold", "--suite", "detect-v0"])


def test_cusum_healthy_model_matches_the_rated_point():
    from agents.detectors import _healthy_map

    p, q, pc = _healthy_map()
    assert p[-1] == pytest.approx(160e5, abs=2e5) and q[-1] * 6e4 == pytest.approx(0.63, abs=0.03)
    assert np.all(np.diff(q) < 0)  # case drain falls as the valve opens and pressure droops
