"""The features baseline's Detect alarm rule, its operating point and the committed
models the leaderboard's rows name."""

import hashlib
import json
import subprocess

import numpy as np
import pytest

from agents.features import DETECT_CONFIDENCE, DETECT_PERSISTENCE, DETECT_RELEASE, AlarmRule
from tests.helpers import ROOT, load_script


def _run(rule, p, t=None):
    t = np.arange(1, len(p) + 1) * 0.1 + 0.1 if t is None else np.asarray(t)
    return [bool(rule.update(np.array([x]), np.array([s <= 0.15]))[0]) for x, s in zip(p, t)]


def test_the_alarm_goes_up_after_persistent_evidence_and_down_after_persistent_calm():
    rule = AlarmRule(0.9, 3, 0.5)
    # two sure windows are not enough; the third raises it
    assert _run(rule, [0.95, 0.95, 0.2, 0.95, 0.95, 0.95]) == [False, False, False, False, False, True]
    rule = AlarmRule(0.9, 3, 0.5)
    up = _run(rule, [0.95] * 3 + [0.7, 0.4, 0.4, 0.6, 0.4, 0.4, 0.4, 0.95])
    # up at the third; a window between release and confidence keeps it; two calm windows
    # do not lower it, a third in a row does; one sure window alone does not raise it again
    assert up == [False, False, True, True, True, True, True, True, True, False, False]


def test_a_new_episode_restarts_the_rule():
    rule = AlarmRule(0.9, 2, 0.5)
    t = [0.1, 0.2, 0.3, 0.1, 0.2, 0.3]  # the fourth decision begins another episode
    assert _run(rule, [0.95, 0.95, 0.95, 0.95, 0.2, 0.95], t) == [False, True, True, False, False, False]


@pytest.mark.parametrize("kwargs, match", [
    (dict(confidence=0.5, persistence=3, release=0.5), "confidence = 0.5: must lie in"),
    (dict(confidence=1.0, persistence=3, release=0.5), "confidence = 1: must lie in"),
    (dict(confidence=0.9, persistence=0, release=0.5), "persistence = 0 windows: must be >= 1"),
    (dict(confidence=0.9, persistence=2.5, release=0.5), "persistence = 2.5: give a whole number"),
    (dict(confidence=0.9, persistence=3, release=0.6), "release = 0.6: must lie in"),
    (dict(confidence="x", persistence=3, release=0.5), "confidence: give a number"),
])
def test_bad_rules_are_refused_naming_the_field(kwargs, match):
    with pytest.raises(ValueError, match=match):
        AlarmRule(**kwargs)


def test_the_agents_operating_point_is_the_one_chosen_without_the_test_splits():
    """``agents.features.DETECT_*`` are the committed choice, the choice follows its rule
    from the committed rows (the best val detection of the candidates whose false alarms,
    pooled over val's and the calibration flights' healthy hours, keep within the aim's
    rate), and the results are of the committed features model."""
    sweep = load_script("benchmarks/detect_operating_point.py")
    result = json.loads(sweep.RESULT.read_text())
    assert (result["chosen"]["confidence"], result["chosen"]["persistence"]) == (DETECT_CONFIDENCE,
                                                                                DETECT_PERSISTENCE)
    assert result["release"] == DETECT_RELEASE
    calibrations = result["calibration_healthy_hours"]
    assert set(calibrations) == set(sweep.CALIBRATIONS)
    hours = result["val_healthy_hours"] + sum(calibrations.values())
    assert hours > 40.0  # enough to resolve 0.1 per hour: four alarms
    for r in result["rows"]:
        alarms = r["val_false_alarms"] + sum(r[f"{name.replace('-', '_')}_false_alarms_per_fh"] * h
                                             for name, h in calibrations.items())
        assert r["pooled_false_alarms_per_fh"] == pytest.approx(alarms / hours)
    allowed = [r for r in result["rows"] if (r["confidence"], r["persistence"]) in sweep.CANDIDATES
               and r["pooled_false_alarms_per_fh"] <= sweep.AIM[0]]
    best = max(allowed, key=lambda r: (r["val_detection"], r["confidence"], r["persistence"]))
    assert (best["confidence"], best["persistence"]) == (DETECT_CONFIDENCE, DETECT_PERSISTENCE)
    assert sweep.choose(result["rows"]) == best
    # val alone (no false alarm in its 2 hours) would choose another rule, one whose false
    # alarms over the calibration flights break the aim's rate: the one the README quotes
    loose = sweep.choose(result["rows"], lambda r: r["val_false_alarms"] == 0)
    assert loose != best and loose["pooled_false_alarms_per_fh"] > sweep.AIM[0]
    assert result["summary"]["without_calibration"]["rule"] == sweep.rule(loose)
    # among persistent rules only (3 windows or more, the earlier candidates) it detects less on val
    persistent = sweep.choose(result["rows"], lambda r: r["persistence"] >= 3
                              and r["pooled_false_alarms_per_fh"] <= sweep.AIM[0])
    assert persistent["val_detection"] < best["val_detection"]
    assert result["summary"]["persistent_only"]["rule"] == sweep.rule(persistent)
    assert len(result["rows"]) == len(sweep.CONFIDENCES) * len(sweep.PERSISTENCES)
    assert sweep.CANDIDATES <= {(r["confidence"], r["persistence"]) for r in result["rows"]}
    model = ROOT / sweep.MODEL
    assert hashlib.sha256(model.read_bytes()).hexdigest() == result["features_model_sha256"]


def test_the_choice_keeps_within_the_aims_rate_and_prefers_val_detection():
    """:func:`choose` on made-up rows: a rule over the aim's pooled rate is never chosen,
    however well it detects; a rule outside the candidates neither; a rule exactly at the
    aim's rate is allowed; of the allowed, the best val detection wins over a stricter
    rule, and a tie goes to the stricter."""
    sweep = load_script("benchmarks/detect_operating_point.py")
    row = lambda c, k, det, rate: {"confidence": c, "persistence": k, "val_detection": det,
                                   "pooled_false_alarms_per_fh": rate, "val_false_alarms": 0}
    rows = [row(0.8, 3, 0.95, 0.2), row(0.85, 3, 0.9, 0.09), row(0.9, 3, 0.9, 0.0),
            row(0.7, 3, 0.99, 0.0), row(0.85, 9, 0.99, 0.0), row(0.96, 8, 0.5, 0.0)]
    chosen = sweep.choose(rows)
    assert (chosen["confidence"], chosen["persistence"]) == (0.9, 3)  # the tie goes to the stricter
    at_rate = sweep.choose(rows + [row(0.8, 4, 0.91, sweep.AIM[0])])
    assert (at_rate["confidence"], at_rate["persistence"]) == (0.8, 4)  # at the rate, and detects more
    with pytest.raises(RuntimeError, match="no candidate rule is allowed"):
        sweep.choose([row(0.8, 3, 0.95, 0.2)])
    assert sweep.rule(row(0.96, 1, 0.9, 0.0)) == "0.96 for 1 window"
    assert sweep.rule(row(0.88, 3, 0.9, 0.0)) == "0.88 for 3 windows"


def _tracked(path) -> bool:
    out = subprocess.run(["git", "ls-files", "--error-unmatch", str(path)], cwd=ROOT, capture_output=True)
    return out.returncode == 0


def test_every_model_a_leaderboard_row_names_is_committed_and_consistent():
    """A fresh clone can run every row's command (v2's and v3's): the model files are in
    the repository (not retrained, since a retrained model is another model), each under
    4 MiB, and each PPO model on features names the committed features model by its
    SHA-256."""
    rows = load_script("benchmarks/leaderboard.py").ROWS + load_script("benchmarks/leaderboard_v3.py").ROWS
    named = {agent.split("=", 1)[1] for _, agent in rows if "=" in agent and "/" in agent}
    assert len(named) >= 10
    for path in named:
        assert _tracked(path), f"{path} is not committed"
    for path in (ROOT / "benchmarks" / "models").iterdir():
        if _tracked(path.relative_to(ROOT)):
            assert path.stat().st_size <= 4 * 2**20, f"{path.name}: {path.stat().st_size} bytes, over 4 MiB"
    for side in sorted((ROOT / "benchmarks" / "models").glob("*.features.npz")):
        d = np.load(side)
        features = ROOT / "benchmarks" / "models" / str(d["features_model"])
        assert _tracked(features.relative_to(ROOT))
        assert hashlib.sha256(features.read_bytes()).hexdigest() == str(d["features_sha256"]), side.name


def test_the_operating_curve_is_drawn_from_the_committed_results(tmp_path):
    sweep = load_script("benchmarks/detect_operating_point.py")
    out = tmp_path / "curve.png"
    sweep.draw(json.loads(sweep.RESULT.read_text()), out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000


def test_the_sweeps_replay_of_the_chosen_rule_is_the_leaderboards_features_row():
    """The sweep replays rules on the probabilities the agent computes; for the chosen rule
    its numbers are those of the runner's own run of the agent (the leaderboard's row)."""
    sweep = load_script("benchmarks/detect_operating_point.py")
    result = json.loads(sweep.RESULT.read_text())
    row = next(r for r in result["rows"] if (r["confidence"], r["persistence"]) == (DETECT_CONFIDENCE,
                                                                                   DETECT_PERSISTENCE))
    board = ROOT / "benchmarks" / "leaderboard"

    def metric(split, key):
        return json.loads((board / f"detect-v2-features-{split}.json").read_text())["metrics"][key]

    assert row["val_detection"] == metric("val", "event_detection_rate")
    assert row["val_false_alarms"] == metric("val", "false_alarms")
    assert row["test_detection"] == metric("test", "event_detection_rate")
    assert row["healthy_hours_false_alarms_per_fh"] == metric("healthy-hours", "false_alarms_per_flight_hour")


def _v3_sweep():
    return load_script("benchmarks/detect_operating_point_v3.py")


def test_the_v3_features_row_runs_the_rule_chosen_on_v3_val_alone():
    """Benchmark v3's features Detect row acts on the rule its model carries
    (``MODEL.alarm.json``), and that rule is the committed choice on v3's val: of the grid's
    rules whose val false alarms per flight hour keep within the aim's 0.1, the highest val
    detection averaged over kinds. The choice read val only (its rows hold no other split),
    under today's suite and model file. The v2 model carries no rule and keeps
    ``DETECT_*``."""
    from agents.features import ALARM_RULE_SUFFIX, read_alarm_rule
    from pump_env.benchmark.suites import suite as get_suite

    sweep = _v3_sweep()
    result = json.loads(sweep.RESULT.read_text())
    assert result["suite_hash"] == get_suite("detect-v3").version_hash()
    model = ROOT / sweep.MODEL
    assert hashlib.sha256(model.read_bytes()).hexdigest() == result["features_model_sha256"]
    rows = result["rows"]
    assert {(r["confidence"], r["persistence"]) for r in rows} == set(sweep.GRID)
    assert {k for r in rows for k in r} == {"confidence", "persistence", "val_detection", "val_detection_pooled",
                                            "val_false_alarms", "val_false_alarms_per_fh"}
    for r in rows:
        assert r["val_false_alarms_per_fh"] == pytest.approx(r["val_false_alarms"] / result["val_healthy_hours"])
    assert result["val_healthy_hours"] > 10.0  # one alarm is under 0.1 per hour: the aim is a count
    eligible = [r for r in rows if r["val_false_alarms_per_fh"] <= 0.1]
    best = max(eligible, key=lambda r: (r["val_detection"], r["confidence"], r["persistence"]))
    assert sweep.choose(rows) == best == result["chosen_val"]
    assert result["chosen"] == {"confidence": best["confidence"], "persistence": best["persistence"]}
    # a looser rule detects more on val but breaks the aim's rate there
    assert any(r["val_detection"] > best["val_detection"] and r["val_false_alarms_per_fh"] > 0.1 for r in rows)
    rule = read_alarm_rule(str(model))
    assert (rule.confidence, rule.persistence, rule.release) == (best["confidence"], best["persistence"],
                                                                result["release"])
    assert not (ROOT / (sweep.MODEL.replace("-v3", "-v2") + ALARM_RULE_SUFFIX)).exists()


def test_the_v3_choice_keeps_within_the_aim_on_val_and_prefers_val_detection():
    """:func:`choose` of the v3 sweep on made-up rows: over the aim's val rate never,
    at it allowed, the best val detection wins, a tie goes to the stricter rule, and a grid
    with no rule within the aim is refused."""
    sweep = _v3_sweep()
    row = lambda c, k, det, rate: {"confidence": c, "persistence": k, "val_detection": det,
                                   "val_false_alarms_per_fh": rate}
    rows = [row(0.8, 1, 0.95, 0.2), row(0.9, 2, 0.8, 0.08), row(0.95, 2, 0.8, 0.0), row(0.99, 1, 0.6, 0.0)]
    assert (sweep.choose(rows)["confidence"], sweep.choose(rows)["persistence"]) == (0.95, 2)
    assert sweep.choose(rows + [row(0.85, 3, 0.85, 0.1)])["confidence"] == 0.85
    with pytest.raises(RuntimeError, match="no rule of the grid keeps val's false alarms within 0.1"):
        sweep.choose([row(0.8, 1, 0.95, 0.2)])


def test_the_v3_sweeps_replay_of_the_chosen_rule_is_the_runners_own_val_run():
    """The sweep replays rules on the probabilities the agent computes; for the chosen rule
    its val numbers are those of ``pump-env evaluate`` running the agent, which reads the
    rule beside its model, on the recorded val (``detect-v3-features-val.json``)."""
    sweep = _v3_sweep()
    result = json.loads(sweep.RESULT.read_text())
    run = json.loads((ROOT / "benchmarks" / "leaderboard" / "detect-v3-features-val.json").read_text())
    assert run["suite_hash"] == result["suite_hash"] and run["model_version"] == result["model_version"]
    chosen = result["chosen_val"]
    assert chosen["val_detection"] == pytest.approx(run["intervals"]["detection_rate_mean_over_kinds"]["value"])
    assert chosen["val_detection_pooled"] == run["metrics"]["event_detection_rate"]
    assert chosen["val_false_alarms"] == run["metrics"]["false_alarms"]


@pytest.mark.parametrize("text, match", [
    ('{"detect": {"confidence": 0.9, "persistence": 2, "release": 0.5}', "not a JSON alarm rule"),
    ('{"diagnose": {}}', "needs detect.confidence, detect.persistence and detect.release"),
    ('{"detect": {"confidence": 0.9, "persistence": 2}}', "needs detect.confidence"),
    ('[1, 2]', "needs detect.confidence"),
    ('{"detect": {"confidence": 1.2, "persistence": 2, "release": 0.5}}', "features confidence = 1.2: must lie in"),
    ('{"detect": {"confidence": 0.9, "persistence": 0, "release": 0.5}}', "features persistence = 0 windows"),
    ('{"detect": {"confidence": 0.9, "persistence": true, "release": 0.5}}', "must be numbers"),
])
def test_a_bad_alarm_rule_beside_a_model_is_refused_naming_the_file_and_field(tmp_path, text, match):
    from agents.features import ALARM_RULE_SUFFIX, read_alarm_rule
    from tests.helpers import assert_rule_file_refused

    assert_rule_file_refused(tmp_path, read_alarm_rule, ALARM_RULE_SUFFIX, text, match)


def test_the_alarm_rule_beside_a_model_joins_its_identity(tmp_path):
    """A rule kept beside a model is one of the files that identify what acts
    (:func:`pump_env.benchmark.agents.model_files`): choosing another makes the rows
    that run it stale."""
    from pump_env.benchmark.agents import model_files

    (tmp_path / "m.skops").write_bytes(b"model")
    before = model_files("features=m.skops", tmp_path)
    (tmp_path / "m.skops.alarm.json").write_text('{"detect": {"confidence": 0.9, "persistence": 2, "release": 0.5}}')
    after = model_files("features=m.skops", tmp_path)
    assert set(after) == set(before) | {"m.skops.alarm.json"}


def test_the_v3_val_curve_is_drawn_from_the_committed_results(tmp_path):
    sweep = _v3_sweep()
    out = tmp_path / "curve.png"
    sweep.draw(json.loads(sweep.RESULT.read_text()), out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
