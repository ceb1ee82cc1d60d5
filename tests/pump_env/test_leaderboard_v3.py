"""Benchmark v3's leaderboard script: its rows, training recipes and table cells."""

import pytest

from pump_env.benchmark.agents import load_agent
from pump_env.benchmark.suites import SHIFTS, SUITES
from tests.helpers import ROOT, load_script

LB = load_script("benchmarks/leaderboard_v3.py")


def test_every_row_is_an_agent_of_its_v3_suite_and_every_model_has_its_recipe():
    for suite, agent in LB.ROWS:
        assert suite in ("detect-v3", "diagnose-v3")
        if "=" in agent and "/" in agent:
            name = agent.split("=", 1)[1].rsplit("/", 1)[1]
            assert name in LB.TRAINING and "-v3" in name
            recipe = LB.TRAINING[name]
            assert recipe[recipe.index("--suite") + 1].endswith("-v3") and recipe[recipe.index("--split") + 1] == "train"
            if (ROOT / "benchmarks" / "models" / name).exists():
                load_agent(agent, SUITES[suite].env_id)
        else:
            load_agent(agent, SUITES[suite].env_id)
    assert LB.SPLITS == ("test", LB.FRESH) + tuple(SHIFTS)
    assert len({LB.tag(a) for s, a in LB.ROWS if s == "detect-v3"}) == sum(s == "detect-v3" for s, _ in LB.ROWS)


def test_the_fresh_column_is_a_simulated_draw_of_test_and_only_its_own_draw_counts():
    """Benchmark v3, item 5: each release scores a fresh draw of test's distribution beside
    its fixed seeds: simulated from the nonce's seed block (a recording holds the fixed
    seeds only), kept apart from test's result, and a result of another draw is not it."""
    args = LB.evaluate_args("detect-v3", "never", LB.FRESH)
    assert args[args.index("--split") + 1] == "test" and "--episodes" not in args
    assert args[args.index("--fresh") + 1] == str(LB.FRESH_COUNT["detect-v3"])
    assert args[args.index("--nonce") + 1] == str(LB.FRESH_NONCE)
    assert "--episodes" in LB.evaluate_args("detect-v3", "never", "test")
    assert LB.result_file("detect-v3", "never", LB.FRESH).name == "detect-v3-never-test-fresh.json"
    assert LB.result_file("detect-v3", "never", "test").name == "detect-v3-never-test.json"
    ours = {"fresh": {"nonce": LB.FRESH_NONCE, "count": LB.FRESH_COUNT["diagnose-v3"], "first_seed": 0}}
    assert LB._drawn(ours, "diagnose-v3", LB.FRESH) is ours
    assert LB._drawn({"fresh": {**ours["fresh"], "nonce": LB.FRESH_NONCE + 1}}, "diagnose-v3", LB.FRESH) is None
    assert LB._drawn({}, "diagnose-v3", LB.FRESH) is None  # a fixed split's result is no fresh draw
    assert LB._drawn({}, "diagnose-v3", "test") == {}


def test_a_cell_gives_each_headline_with_its_interval():
    detect = {"metrics": {"event_detection_rate": 0.8, "false_alarms_per_flight_hour": 0.25},
              "intervals": {"detection_rate_mean_over_kinds": {"value": 0.7, "low": 0.65, "high": 0.75},
                            "false_alarms_per_flight_hour": {"value": 0.25, "low": 0.1, "high": 0.5}},
              "operating_curve": {"partial_auc": 0.61}}
    assert LB.cell(detect) == "70 % [65, 75] (pooled 80 %); 0.25 [0.10, 0.50] FA/FH; pAUC 0.61"
    diagnose = {"metrics": {"balanced_accuracy": 0.9}, "intervals": {"balanced_accuracy": {"value": 0.9, "low": 0.88,
                                                                                            "high": 0.92}}}
    assert LB.cell(diagnose) == "0.90 [0.88, 0.92]"
    found = {("detect-v3", "a"): detect["intervals"],
             ("detect-v3", "b"): {"detection_rate_mean_over_kinds": {"value": 0.6, "low": 0.5, "high": 0.66},
                                  "false_alarms_per_flight_hour": {"value": 3.0, "low": 2.0, "high": 4.0}}}
    text = LB.ties(found)[0]
    assert "mean over kinds: a, b" in text and "false alarms per flight hour: a" in text


def test_readme_v3_table_is_the_committed_results_of_todays_code():
    """Every v3 row has fresh results on test and every shift split (the suite hash, the
    model, metrics and agent versions and the model files are today's), and the README's
    v3 block is exactly what the script writes from them."""
    readme = (ROOT / "README.md").read_text()
    start, end = "<!-- leaderboard:v3 -->\n", "<!-- /leaderboard:v3 -->"
    block = readme[readme.index(start) + len(start):readme.index(end)]
    lines = LB.run(table_only=True)
    rows = [line for line in lines if line.startswith("| ") and not line.startswith("| detect-v3 [")
            and not line.startswith("| diagnose-v3 [")]
    waiting = next((line for line in lines if line.startswith("Rows not scored yet")), "")
    partial = next((line for line in lines if line.startswith("Cells marked - are not scored yet")), "")
    assert len(rows) + waiting.count(",") + bool(waiting) == len(LB.ROWS)
    for row in rows:  # a cell not scored yet is said so under the table
        assert " - |" not in row or f" {row.split(' | ')[0][2:]} (" in partial, row
    assert block == "\n".join(lines) + "\n"


def test_no_blind_row_is_within_the_interval_of_a_real_detector_on_a_headline():
    """Benchmark v3's aim on the blind rows: on test, neither ``never`` nor ``alarm-at``
    reaches into any observing Detect row's interval of the mean detection rate over
    kinds, and no blind Diagnose row into an observing row's balanced accuracy."""
    import json

    def result(suite, agent):
        path = ROOT / "benchmarks" / "leaderboard" / f"{suite}-{LB.tag(agent)}-test.json"
        return json.loads(path.read_text()) if path.exists() else None

    blind = {"detect-v3": ("never", "alarm-at=30"), "diagnose-v3": ("never", "declare-at-once", "declare-at-end")}
    headline = {"detect-v3": "detection_rate_mean_over_kinds", "diagnose-v3": "balanced_accuracy"}
    for suite, names in blind.items():
        real = [a for s, a in LB.ROWS if s == suite and a not in names]
        for b in names:
            top = result(suite, b)["intervals"][headline[suite]]["high"]
            for agent in real:
                got = result(suite, agent)
                if got is not None:  # a row not scored yet is listed as such under the table
                    assert top < got["intervals"][headline[suite]]["low"], (suite, b, agent)


def test_the_readme_analysis_of_v3_quotes_its_table():
    """Every number the README's v3 analysis states stands in the v3 table block."""
    import re

    from tests.helpers import quotes

    readme = (ROOT / "README.md").read_text()
    end = "<!-- /leaderboard:v3 -->"
    block = readme[readme.index("<!-- leaderboard:v3 -->"):readme.index(end)]
    analysis = readme[readme.index(end):readme.index("### Leaderboard (test splits)")]
    numbers = re.findall(r"(?<![\\w.])\\d+(?:\\.\\d+)?(?![\\w.])", analysis.split("What v3 shows", 1)[1])
    allowed = {"0.1", "90", "0.90", "0.6", "5", "1", "38", "2", "36"}  # the aims, the window, the healthy
    # hours, "about 0.6", the issue that takes RL on
    for number in numbers:
        assert number in allowed or quotes(number, block), number


def test_the_docs_quote_the_features_rows_curve_and_point():
    import json

    doc = " ".join((ROOT / "docs" / "benchmark.md").read_text().split())
    r = json.loads((ROOT / "benchmarks" / "leaderboard" / "detect-v3-features-test.json").read_text())
    m = r["metrics"]
    assert (f"partial AUC, {r['operating_curve']['partial_auc']:.2f} on test" in doc
            and f"{100 * m['event_detection_rate']:.0f} % pooled at {m['false_alarms_per_flight_hour']:.2f} false alarms"
            in doc)
    point = json.loads((ROOT / "benchmarks" / "results" / "detect-operating-point-v3.json").read_text())
    chosen = point["chosen_val"]
    windows = "window" if chosen["persistence"] == 1 else "windows"
    assert (f"On model {point['model_version']} that is {chosen['confidence']:g} for {chosen['persistence']} {windows}"
            in doc and f"{100 * chosen['val_detection']:.0f} % of val's events averaged over kinds" in doc)
    assert chosen["val_false_alarms"] == 0 and "at no false alarm in the 11.9 hours" in doc
    rule = json.loads((ROOT / "benchmarks" / "results" / "diagnose-rule-v3.json").read_text())
    chosen, v2 = rule["chosen_val"], next(r for r in rule["rows"] if (r["confidence"], r["persistence"]) == (0.94, 3))
    assert (f"On model {rule['model_version']} that is {chosen['confidence']:g} for {chosen['persistence']} windows: "
            f"val balanced accuracy {chosen['val_balanced_accuracy']:.3f} (accuracy {chosen['val_accuracy']:.3f}, a "
            f"right declaration {chosen['val_mean_time_to_diagnosis_s']:.1f} s after onset" in doc
            and f"v2's constants (0.94 for 3) give {v2['val_balanced_accuracy']:.3f}" in doc)
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert (f"{chosen['confidence']:g} for {chosen['persistence']} windows in place of v2's 0.94 for 3: "
            f"{chosen['val_balanced_accuracy']:.3f} against {v2['val_balanced_accuracy']:.3f} on val" in readme)


def test_every_rows_fresh_draw_overlaps_its_test_interval():
    """README ("What v3 shows"): on the release's fresh draw every row's headline intervals
    overlap its test intervals (the numbers belong to the distribution, not to test's
    fixed seeds), Detect's mean detection rate over kinds and false-alarm rate, Diagnose's
    balanced accuracy."""
    import json

    headlines = {"detect-v3": ("detection_rate_mean_over_kinds", "false_alarms_per_flight_hour"),
                 "diagnose-v3": ("balanced_accuracy",)}
    compared = 0
    for suite, agent in LB.ROWS:
        test, fresh = (LB.result_file(suite, agent, split) for split in ("test", LB.FRESH))
        if not (test.exists() and fresh.exists()):
            continue  # a cell not scored yet is named under the table
        a, b = (json.loads(path.read_text())["intervals"] for path in (test, fresh))
        for name in headlines[suite]:
            assert a[name]["low"] <= b[name]["high"] and b[name]["low"] <= a[name]["high"], (suite, agent, name)
        compared += 1
    assert compared >= 10
