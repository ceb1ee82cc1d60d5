"""The README's leaderboard is the committed results of today's code, and its analysis
quotes them."""

import json
import re

import pytest

from tests.helpers import ROOT, load_script


def _block(readme: str, split: str) -> str:
    start = f"<!-- leaderboard:{split} -->"
    return readme[readme.index(start) + len(start):readme.index(f"<!-- /leaderboard:{split} -->")]


def test_readme_table_is_the_committed_results_of_todays_model():
    """Every row has a result whose suite hash and versions are today's (a stale result is
    left out by ``--table-only``, and this fails), and the README shows exactly it."""
    lb = load_script("benchmarks/leaderboard.py")
    block = _block((ROOT / "README.md").read_text(), "test")
    lines = lb.run("test", table_only=True)
    reasons = [line for line in lines if line.startswith("rows marked pending were scored on model version")]
    ties = [line for line in lines if line.startswith("Rows the 95 % intervals cannot tell apart")]
    assert len(lines) == 4 + len(reasons) + len(lb.ROWS) + 2 * len(ties) and len(ties) == 1
    for line in lines:
        assert line in block, line


def test_the_false_alarms_of_the_cold_starts_are_counted_on_the_missions_that_start_cold():
    """The healthy-hours cell says how many false alarms the missions starting in cold oil
    raised: those seeds are the ones whose episode, drawn by the env itself, starts below
    10 degC, and only their alarms are counted."""
    import gymnasium as gym

    from pump_env.benchmark.suites import suite

    lb = load_script("benchmarks/leaderboard.py")
    split = suite("detect-v2").split("healthy-hours")
    cold = lb.cold_starts("detect-v2", "healthy-hours")
    assert 0 < len(cold) < split.count / 4
    env = gym.make("PumpHealth/Detect-v3", **split.env_kwargs())
    for seed in sorted(cold)[:1] + [min(set(split.seeds) - cold)]:
        _, info = env.reset(seed=seed)
        assert (info["scenario"]["oil_temperature"]["points"][0][1] < lb.COLD_START) == (seed in cold)
    records = [{"seed": s, "alarms": [1.0, 2.0] if s in cold else [3.0]} for s in split.seeds]
    got = lb.with_cold_starts("detect-v2", "healthy-hours", {"metrics": {"false_alarms": 1}, "records": records})
    assert (got["cold_starts"], got["cold_start_false_alarms"], got["false_alarms"]) == (len(cold), 2 * len(cold), 1)


def test_the_scripts_main_shadows_none_of_its_functions():
    """``main`` once assigned the Markdown to a local ``table``, shadowing the function it
    called, so every run raised UnboundLocalError (the unit tests call the functions
    directly, not ``main``)."""
    import ast

    tree = ast.parse((ROOT / "benchmarks" / "leaderboard.py").read_text())
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    main = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main")
    assigned = {t.id for n in ast.walk(main) if isinstance(n, (ast.Assign, ast.AugAssign, ast.AnnAssign))
                for t in ast.walk(n) if isinstance(t, ast.Name) and isinstance(t.ctx, ast.Store)}
    assert not assigned & functions


def test_scoring_one_suite_still_writes_the_whole_table():
    """``leaderboard.py --only SUITE`` scores that suite's rows but the table it writes into
    the README keeps every row with a fresh result (it once wrote only that suite's)."""
    lb = load_script("benchmarks/leaderboard.py")
    lines = lb.run("test", ("maintain-v2",), table_only=True)
    reasons = [line for line in lines if line.startswith("rows marked pending were scored on model version")]
    ties = [line for line in lines if line.startswith("Rows the 95 % intervals cannot tell apart")]
    assert len(lines) == 4 + len(reasons) + len(lb.ROWS) + 2 * len(ties)
    assert sum(line.startswith("| detect-v2 [") for line in lines) == sum(s == "detect-v2" for s, _ in lb.ROWS)


def test_a_result_is_fresh_only_for_the_agent_it_was_run_with(tmp_path, monkeypatch):
    """A row pointed at another model file (another agent spec) runs again: a result under
    today's versions counts only for the spec it records (it once counted for any), and only
    while its agent version and model file are today's (a model retrained under the same
    name runs again, and so does a row of a bumped model, metrics or agent version), in the
    rows' scoring as in the check itself."""
    from pump_env.benchmark.agents import agent_version, model_files
    from pump_env.benchmark.suites import suite
    from pump_env.versions import METRICS_VERSION, MODEL_VERSION

    lb = load_script("benchmarks/leaderboard.py")
    for name, folder in (("HERE", "benchmarks"), ("RESULTS", "benchmarks/leaderboard"), ("DATA", "benchmarks/data")):
        monkeypatch.setattr(lb, name, tmp_path / folder)
    lb.RESULTS.mkdir(parents=True)
    (tmp_path / "benchmarks/models").mkdir()
    model = tmp_path / "benchmarks/models/a.skops"
    model.write_bytes(b"a model")
    a, b = "features=benchmarks/models/a.skops", "features=benchmarks/models/b.skops"
    digest = suite("detect-v2").version_hash()
    out = lb.RESULTS / "detect-v2-features-val.json"
    result = {"agent": a, "agent_version": agent_version(a), "model_files": model_files(a, tmp_path, "detect"),
              "suite": "detect-v2", "suite_hash": digest, "model_version": MODEL_VERSION, "metrics_version": METRICS_VERSION, "metrics": {}}
    assert list(result["model_files"]) == ["benchmarks/models/a.skops"]
    out.write_text(json.dumps(result))
    assert lb._fresh(out, digest, a) == result and lb._fresh(out, digest, b) is None
    assert lb._fresh(out, digest) == result  # results without an agent (the twin oracle's) by their hashes
    assert lb._fresh(out, "0" * 12, a) is None
    assert lb.score_row("detect-v2", a, "val", table_only=True) == result
    assert lb.score_row("detect-v2", b, "val", table_only=True) is None  # would run again
    for bumped in ("model_version", "metrics_version", "agent_version"):
        out.write_text(json.dumps({**result, bumped: "0.9"}))
        assert lb._fresh(out, digest, a) is None, bumped
    for missing in ("agent", "agent_version", "model_files"):
        out.write_text(json.dumps({k: v for k, v in result.items() if k != missing}))
        assert lb._fresh(out, digest, a) is None
    out.write_text(json.dumps(result))
    (tmp_path / "benchmarks/models/a.skops.declare.json").write_text("{}")  # Diagnose's rule: not Detect's
    assert lb._fresh(out, digest, a) == result
    (tmp_path / "benchmarks/models/a.skops.alarm.json").write_text("{}")  # Detect's own rule: runs again
    assert lb._fresh(out, digest, a) is None
    model.write_bytes(b"a model, retrained")
    assert lb._fresh(out, digest, a) is None
    assert lb.score_row("detect-v2", a, "val", table_only=True) is None


_NUMBER = re.compile(r"(?<![\d.])-?\d+\.\d+|\d+ %")  # a sign is part of the number


def quoted_from(number: str, sources: str) -> bool:
    """``number`` as the analysis writes it ("0.89", "-1.05", "86 %") is one of the
    sources' numbers: written so, or rounded to its decimals from a longer one (results
    JSON keeps full precision). Whole tokens only: "0.8" is not quoted from "10.85"."""
    if number.endswith("%"):
        return re.search(rf"(?<![\d.]){re.escape(number)}", sources) is not None
    decimals = len(number.split(".")[1])
    value = float(number)
    for token in re.findall(r"(?<![\d.])-?\d+\.\d+(?:[eE]-?\d+)?", sources):
        if "e" not in token.lower() and len(token.split(".")[1]) < decimals:
            continue
        if f"{float(token):.{decimals}f}" == f"{value:.{decimals}f}":
            return True
    return False


def test_quoted_numbers_are_whole_source_numbers():
    """The check below matches whole numbers at the written precision, not substrings."""
    assert quoted_from("0.89", '{"a": 0.8912}')
    assert quoted_from("-1.05", "val -1.046")
    assert not quoted_from("0.8", '{"a": 10.85}')
    assert not quoted_from("0.89", "0.9")  # a source less precise than the quote
    assert not quoted_from("2.73", '{"a": 12.734}')
    assert quoted_from("86 %", "| 86 % |") and not quoted_from("6 %", "| 86 % |")


def test_readme_analysis_quotes_the_results():
    readme = (ROOT / "README.md").read_text()
    start = readme.index("What the table says")
    analysis = " ".join(readme[start:readme.index("## Scenarios", start)].split())
    results = ROOT / "benchmarks" / "leaderboard"
    sources = _block(readme, "test") + " ".join(
        json.dumps(json.loads(f.read_text())["metrics"]) for f in sorted(results.glob("*-v2-*.json")))
    sources += (ROOT / "docs" / "fault-signatures.md").read_text()
    operating = json.loads((ROOT / "benchmarks" / "results" / "detect-operating-point.json").read_text())
    sources += json.dumps(operating["summary"])  # what the sweep formats for quoting, not its rows
    seeds = json.loads((ROOT / "benchmarks" / "results" / "ppo-seeds.json").read_text())
    sources += json.dumps([m["summary"] for m in seeds["models"].values()])  # the PPO seeds' spread
    quoted = _NUMBER.findall(analysis)
    assert len(quoted) >= 15
    for number in quoted:
        assert quoted_from(number, sources), number


def test_a_row_of_a_pending_model_version_is_shown_marked_and_run_again(tmp_path, monkeypatch):
    """A result of a model version in ``PENDING`` (its re-run waits for the next benchmark
    version) is shown by ``--table-only``, its row marked and the reason stated, but is
    not fresh for a run, which scores it again; a version not in ``PENDING`` is left out."""
    from pump_env.benchmark.agents import agent_version, model_files
    from pump_env.benchmark.suites import suite
    from pump_env.versions import METRICS_VERSION

    lb = load_script("benchmarks/leaderboard.py")
    for name, folder in (("HERE", "benchmarks"), ("RESULTS", "benchmarks/leaderboard"), ("DATA", "benchmarks/data")):
        monkeypatch.setattr(lb, name, tmp_path / folder)
    lb.RESULTS.mkdir(parents=True)
    agent = "run-to-failure"
    result = {"agent": agent, "agent_version": agent_version(agent), "model_files": model_files(agent),
              "suite": "maintain-v2", "suite_hash": suite("maintain-v2").version_hash(), "model_version": "1.9",
              "metrics_version": METRICS_VERSION, "records": [],
              "metrics": {"cost_per_flight_hour": 0.146, "unscheduled_failures_per_1000_fh": 1.46, "replacements": 0}}
    out = lb.RESULTS / "maintain-v2-run-to-failure-test.json"
    out.write_text(json.dumps(result))
    digest = result["suite_hash"]
    assert lb.run("test", table_only=True)[4:] == []  # 1.9 is not pending: left out
    monkeypatch.setattr(lb, "PENDING", {"1.9": "benchmark v3 re-runs every row"})
    assert lb._fresh(out, digest, agent) is None and lb._fresh(out, digest, agent, pending=True) == result
    assert lb.score_row("maintain-v2", agent, "test", table_only=True) == result
    lines = lb.run("test", table_only=True)
    assert lines[1] == "rows marked pending were scored on model version 1.9: benchmark v3 re-runs every row"
    [row] = [line for line in lines if line.startswith("| maintain-v2")]
    assert "| run-to-failure (model 1.9, pending) | 0.146 cost/FH" in row


def test_every_row_has_its_intervals_from_the_episodes_it_was_scored_on():
    """A Detect result keeps only alarms, so its intervals come from the events of the
    episodes today's env draws for its seeds: every committed row's records rescore on
    them to exactly its metrics (checked inside ``row_intervals``), and a record changed
    by one alarm is refused. The features row's false-alarm rate over the healthy hours,
    one alarm in 40 hours, has the exact upper bound 0.139 per flight hour (above the
    0.1 aim); the table prints each interval."""
    from pump_env.benchmark.suites import suite

    lb = load_script("benchmarks/leaderboard.py")
    detect = suite("detect-v2").version_hash()
    features = "features=benchmarks/models/features-retimed-v2.skops"
    out = lb.RESULTS / f"detect-v2-{lb.tag(features)}-healthy-hours.json"
    result = lb._fresh(out, detect, features, pending=True)
    iv = lb.row_intervals("detect-v2", "healthy-hours", result)["false_alarms_per_flight_hour"]
    assert result["metrics"]["false_alarms"] == 1 and iv["high"] == pytest.approx(0.139, abs=5e-4)
    test = lb._fresh(lb.RESULTS / f"detect-v2-{lb.tag(features)}-test.json", detect, features, pending=True)
    got = lb.row_intervals("detect-v2", "test", test)
    rate = got["event_detection_rate"]
    assert rate["low"] < test["metrics"]["event_detection_rate"] == rate["value"] < rate["high"]
    tampered = json.loads(json.dumps(test))
    hit = next(r for r in tampered["records"] if r["alarms"])
    hit["alarms"] = hit["alarms"][1:]
    with pytest.raises(ValueError, match="rescore"):
        lb.row_intervals("detect-v2", "test", tampered)
    block = _block((ROOT / "README.md").read_text(), "test")
    assert f"{100 * rate['value']:.0f} % [{100 * rate['low']:.0f}, {100 * rate['high']:.0f}] of" in block
