"""The features baseline's Diagnose declaration rule, the rule chosen for benchmark v3's
model on v3's val (``benchmarks/diagnose_rule_v3.py``) and its place in a row's identity."""

import hashlib
import json

import numpy as np
import pytest

from agents.features import DIAGNOSE_CONFIDENCE, DIAGNOSE_PERSISTENCE, DeclareRule
from tests.helpers import ROOT, load_script

CLASSES = np.array([0, 1, 2, 3])


def _p(leader: int, confidence: float) -> np.ndarray:
    """Class probabilities over :data:`CLASSES` with ``leader`` at ``confidence``."""
    p = np.full(CLASSES.size, (1.0 - confidence) / (CLASSES.size - 1))
    p[leader] = confidence
    return p


def _declared(rule, windows, starts=None):
    starts = [k == 0 for k in range(len(windows))] if starts is None else starts
    return [int(rule.update(_p(*w)[None], CLASSES, np.array([s]))[0]) for w, s in zip(windows, starts)]


def test_a_fault_class_is_declared_once_it_has_led_surely_for_the_rules_windows():
    rule = DeclareRule(0.9, 3)
    # sure of class 2 twice, then of class 1: the run restarts; the third sure class-1 window declares
    assert _declared(rule, [(2, 0.95), (2, 0.95), (1, 0.95), (1, 0.97), (1, 0.99)]) == [0, 0, 0, 0, 1]
    # a window under the confidence, or healthy leading, breaks the run
    rule = DeclareRule(0.9, 2)
    assert _declared(rule, [(3, 0.95), (3, 0.85), (3, 0.95), (0, 0.99), (3, 0.95), (3, 0.95)]) == [0, 0, 0, 0, 0, 3]


def test_a_new_episode_restarts_the_declaration_rule():
    rule = DeclareRule(0.9, 2)
    starts = [True, False, True, False]
    assert _declared(rule, [(1, 0.95)] * 4, starts) == [0, 1, 0, 1]


@pytest.mark.parametrize("kwargs, match", [
    (dict(confidence=0.0, persistence=3), "confidence = 0: must lie in"),
    (dict(confidence=1.0, persistence=3), "confidence = 1: must lie in"),
    (dict(confidence=0.9, persistence=0), "persistence = 0 windows: must be >= 1"),
    (dict(confidence=0.9, persistence=2.5), "give a whole number of windows"),
])
def test_bad_declaration_rules_are_refused_naming_the_field(kwargs, match):
    with pytest.raises(ValueError, match=match):
        DeclareRule(**kwargs)


@pytest.mark.parametrize("text, match", [
    ('{"diagnose": {"confidence": 0.9, "persistence": 2}', "not a JSON declaration rule"),
    ('{"detect": {"confidence": 0.9, "persistence": 2, "release": 0.5}}',
     "needs diagnose.confidence and diagnose.persistence"),
    ('{"diagnose": {"confidence": 0.9}}', "needs diagnose.confidence"),
    ('{"diagnose": {"confidence": 1.5, "persistence": 2}}', "features confidence = 1.5: must lie in"),
    ('{"diagnose": {"confidence": 0.9, "persistence": false}}', "must be numbers"),
])
def test_a_bad_declaration_rule_beside_a_model_is_refused_naming_the_file_and_field(tmp_path, text, match):
    from agents.features import DECLARE_RULE_SUFFIX, read_declare_rule
    from tests.helpers import assert_rule_file_refused

    assert_rule_file_refused(tmp_path, read_declare_rule, DECLARE_RULE_SUFFIX, text, match)


def test_a_tasks_rule_beside_a_model_joins_that_tasks_identity_only(tmp_path):
    """The Detect rule is no part of what acts on Diagnose and the declaration rule none of
    what acts on Detect (:data:`pump_env.benchmark.agents.TASK_SIDECARS`): choosing one
    makes only its own task's rows stale. Without a task every sidecar counts."""
    from pump_env.benchmark.agents import model_files

    (tmp_path / "m.skops").write_bytes(b"model")
    (tmp_path / "m.skops.alarm.json").write_text("{}")
    (tmp_path / "m.skops.declare.json").write_text("{}")
    (tmp_path / "m.skops.features.npz").write_bytes(b"npz")
    both = {"m.skops", "m.skops.alarm.json", "m.skops.declare.json", "m.skops.features.npz"}
    assert set(model_files("features=m.skops", tmp_path)) == both
    assert set(model_files("features=m.skops", tmp_path, "detect")) == both - {"m.skops.declare.json"}
    assert set(model_files("features=m.skops", tmp_path, "diagnose")) == both - {"m.skops.alarm.json"}


def _sweep():
    return load_script("benchmarks/diagnose_rule_v3.py")


def test_the_replay_declares_where_the_agent_would():
    """:func:`declarations` reads each episode's first declaration of the rule off probed
    probabilities, and an episode the rule never names a class in is monitored to the end."""
    sweep = _sweep()
    t = np.arange(1, 6) * 0.1
    sure_2 = np.array([_p(0, 0.9), _p(2, 0.95), _p(2, 0.95), _p(1, 0.99), _p(1, 0.99)])
    unsure = np.array([_p(3, 0.6)] * 5)
    episodes = [({"name": "a"}, t, sure_2), ({"name": "b"}, t, unsure)]
    a, b = sweep.declarations(episodes, DeclareRule(0.9, 2), CLASSES)
    assert (a["terminated"], a["action"], a["t_decision"]) == (True, 2, pytest.approx(0.3))
    assert (b["terminated"], b["action"], b["t_decision"]) == (False, 0, pytest.approx(0.5))
    assert a["scenario"] == {"name": "a"}


def test_the_v3_choice_prefers_val_balanced_accuracy_then_the_stricter_rule():
    sweep = _sweep()
    row = lambda c, k, ba: {"confidence": c, "persistence": k, "val_balanced_accuracy": ba}
    rows = [row(0.9, 3, 0.80), row(0.94, 3, 0.85), row(0.99, 1, 0.85), row(0.8, 10, 0.84)]
    assert (sweep.choose(rows)["confidence"], sweep.choose(rows)["persistence"]) == (0.99, 1)
    with pytest.raises(RuntimeError, match="no rule"):
        sweep.choose([])


def test_the_v3_diagnose_row_runs_the_rule_chosen_on_v3_val_alone():
    """Benchmark v3's features Diagnose row acts on the rule its model carries
    (``MODEL.declare.json``), the committed choice on v3's val (the grid's best val
    balanced accuracy), under today's suite and model file; the v2 model carries none and
    keeps ``DIAGNOSE_*``."""
    from agents.features import DECLARE_RULE_SUFFIX, FeatureAgent, read_declare_rule
    from pump_env.benchmark.suites import suite as get_suite

    sweep = _sweep()
    result = json.loads(sweep.RESULT.read_text())
    assert result["suite_hash"] == get_suite("diagnose-v3").version_hash()
    model = ROOT / sweep.MODEL
    assert hashlib.sha256(model.read_bytes()).hexdigest() == result["features_model_sha256"]
    rows = result["rows"]
    assert {(r["confidence"], r["persistence"]) for r in rows} == set(sweep.GRID)
    assert result["val_episodes"] == get_suite("diagnose-v3").split("val").count
    best = max(rows, key=lambda r: (r["val_balanced_accuracy"], r["confidence"], r["persistence"]))
    assert sweep.choose(rows) == best == result["chosen_val"]
    assert result["chosen"] == {"confidence": best["confidence"], "persistence": best["persistence"]}
    rule = read_declare_rule(str(model))
    assert (rule.confidence, rule.persistence) == (best["confidence"], best["persistence"])
    agent = FeatureAgent("PumpHealth/Diagnose-v3", str(model))
    assert (agent.declare.confidence, agent.declare.persistence) == (best["confidence"], best["persistence"])
    assert not (ROOT / (sweep.MODEL.replace("-v3", "-v2") + DECLARE_RULE_SUFFIX)).exists()
    v2 = FeatureAgent("PumpHealth/Diagnose-v3", str(model).replace("-v3", "-v2"))
    assert (v2.declare.confidence, v2.declare.persistence) == (DIAGNOSE_CONFIDENCE, DIAGNOSE_PERSISTENCE)


def test_the_v3_diagnose_replay_of_the_chosen_rule_is_the_runners_own_val_run():
    """The sweep replays rules on the probabilities the agent computes; for the chosen rule
    its val numbers are those of ``pump-env evaluate`` running the agent, which reads the
    rule beside its model, on the recorded val (``diagnose-v3-features-val.json``)."""
    sweep = _sweep()
    result = json.loads(sweep.RESULT.read_text())
    run = json.loads((ROOT / "benchmarks" / "leaderboard" / "diagnose-v3-features-val.json").read_text())
    assert run["suite_hash"] == result["suite_hash"] and run["model_version"] == result["model_version"]
    assert run["model_files"] == {name: hashlib.sha256((ROOT / name).read_bytes()).hexdigest()
                                  for name in (sweep.MODEL, sweep.MODEL + ".declare.json")}
    chosen = result["chosen_val"]
    assert chosen["val_balanced_accuracy"] == run["metrics"]["balanced_accuracy"]
    assert chosen["val_accuracy"] == run["metrics"]["accuracy"]


def test_the_v3_diagnose_rule_figure_is_drawn_from_the_committed_results(tmp_path):
    sweep = _sweep()
    out = tmp_path / "rules.png"
    sweep.draw(json.loads(sweep.RESULT.read_text()), out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
