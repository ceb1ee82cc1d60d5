"""The README's leaderboard: trains the learned baselines, scores every baseline on a
split (default ``test``) and writes the table.

Each row runs exactly the ``pump-env`` command printed beside it, so a single row can be
reproduced by hand. Trained models go to ``benchmarks/models/`` and results (the runner's
JSON: suite hash, metrics, per-episode records) to ``benchmarks/leaderboard/``; both are
skipped when already there (a result only when its suite hash is today's), so an
interrupted run resumes. The table is printed, written to the README between its
``<!-- leaderboard:SPLIT -->`` and ``<!-- /leaderboard:SPLIT -->`` markers (if there) and to
``benchmarks/leaderboard/leaderboard-SPLIT.md``; the Diagnose agents' confusion matrices are
drawn to ``docs/diagnose-confusion-SPLIT.png``.

Usage: ``python benchmarks/leaderboard.py [--split test] [--only SUITE ...] [--retrain]
[--table-only]`` (``--table-only``: format the results already there, run nothing).
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import shlex

from pump_env.benchmark.suites import suite as get_suite
from pump_env.cli import main as pump_env

HERE = pathlib.Path(__file__).parent
MODELS = HERE / "models"
RESULTS = HERE / "leaderboard"

#: Learned baselines: model file -> the ``pump-env train`` arguments that make it. The CNN
#: trains on the first 400 episodes of the train split (240 000 windows). Diagnose PPO gets
#: fewer steps: its first policies declare at once, so its episodes are one step long and
#: the steps cost resets (about 70 steps/s against 700 for Detect).
TRAINING = {
    "cnn-diagnose-v2.pt": ["train", "cnn", "--suite", "diagnose-v2", "--split", "train", "--limit", "400",
                           "--epochs", "10", "--workers", "2"],
    "ppo-detect-v2.zip": ["train", "ppo", "--suite", "detect-v2", "--split", "train", "--timesteps", "200000"],
    "ppo-diagnose-v2.zip": ["train", "ppo", "--suite", "diagnose-v2", "--split", "train",
                            "--timesteps", "50000"],
}

#: (suite, agent) rows of the leaderboard, in order.
#: (``never``, the floor, is left out: 0 detections and 0 false alarms by construction.)
ROWS = [
    ("detect-v2", "threshold"), ("detect-v2", "cusum"),
    ("detect-v2", "ppo=benchmarks/models/ppo-detect-v2.zip"),
    ("diagnose-v2", "threshold"), ("diagnose-v2", "cnn=benchmarks/models/cnn-diagnose-v2.pt"),
    ("diagnose-v2", "ppo=benchmarks/models/ppo-diagnose-v2.zip"),
    ("maintain-v2", "run-to-failure"), ("maintain-v2", "fixed-interval"), ("maintain-v2", "condition-based"),
]


def _tag(agent: str) -> str:
    """Short agent name for files and the table: ``ppo=path`` -> ``ppo``."""
    return agent.split("=", 1)[0]


def _evaluate_args(suite: str, agent: str, split: str, out: pathlib.Path) -> list[str]:
    return ["evaluate", agent, "--suite", suite, "--split", split, "--num-envs", "16", "--json", str(out)]


def _command(args: list[str]) -> str:
    return "pump-env " + " ".join(shlex.quote(a) for a in args)


def _result_line(metrics: dict) -> str:
    """The table's result cell, in the units people read (%, per flight hour, s, h)."""
    if "detection_rate" in metrics:
        delay = metrics["median_detection_delay_s"]
        return (f"detection {100 * metrics['detection_rate']:.0f} %, "
                f"{metrics['false_alarms_per_flight_hour']:.1f} false alarms/FH "
                f"({metrics['false_alarms']} in {metrics['episodes']} episodes), "
                + (f"median delay {delay:.2f} s" if delay == delay else "no detection"))
    if "accuracy" in metrics:
        return (f"accuracy {100 * metrics['accuracy']:.0f} %, macro-F1 {metrics['macro_f1']:.2f}, "
                f"mean time to diagnosis {metrics['mean_time_to_diagnosis_s']:.1f} s")
    return (f"{metrics['cost_per_flight_hour']:.3f} cost/FH, "
            f"{metrics['unscheduled_failures_per_1000_fh']:.2f} failures/1000 FH, "
            + (f"{metrics['replacements']} replacements, {metrics['mean_useful_life_thrown_away_h']:.0f} h "
               "of life thrown away each" if metrics["replacements"] else "no replacement"))


def train_model(agent: str, retrain: bool = False) -> None:
    """Train the model a learned agent (``ppo=benchmarks/models/NAME``) names, if missing."""
    name = pathlib.Path(agent.split("=", 1)[1]).name
    path = MODELS / name
    if retrain or not path.exists():
        MODELS.mkdir(exist_ok=True)
        print(f"$ {_command(TRAINING[name] + ['--out', str(path.relative_to(HERE.parent))])}")
        pump_env(TRAINING[name] + ["--out", str(path)])


def run(split: str = "test", only: tuple[str, ...] = (), retrain: bool = False,
        table_only: bool = False) -> list[str]:
    """Score every row on ``split`` (training what a row needs first); the table's lines.
    With ``table_only`` nothing runs and rows without a result are left out."""
    RESULTS.mkdir(exist_ok=True)
    lines = ["| suite [hash] | agent | result | command |", "|---|---|---|---|"]
    for suite, agent in ROWS:
        if only and suite not in only:
            continue
        out = RESULTS / f"{suite}-{_tag(agent)}-{split}.json"
        args = _evaluate_args(suite, agent, split, out.relative_to(HERE.parent))
        digest = get_suite(suite).version_hash()
        fresh = out.exists() and json.loads(out.read_text())["suite_hash"] == digest
        if table_only and not fresh:
            print(f"no {split} result for {agent} on {suite}: run {_command(args)}")
            continue
        if "=" in agent and not table_only:
            train_model(agent, retrain)
        if not fresh:
            print(f"$ {_command(args)}")
            pump_env(_evaluate_args(suite, agent, split, out))
        result = json.loads(out.read_text())
        lines.append(f"| {suite} [{digest}] | {_tag(agent)} | {_result_line(result['metrics'])} | "
                     f"`{_command(args[:-2])}` |")
    return lines


def draw_confusion(split: str) -> None:
    """The Diagnose rows' confusion matrices, from their results, in one figure."""
    from faults import CLASS_NAMES
    from pump_env.plotting import plot_confusion

    matrices = {}
    for suite, agent in ROWS:
        out = RESULTS / f"{suite}-{_tag(agent)}-{split}.json"
        if suite == "diagnose-v2" and out.exists():
            matrices[_tag(agent)] = json.loads(out.read_text())["metrics"]["confusion_matrix"]
    if matrices:
        plot_confusion(matrices, CLASS_NAMES, HERE.parent / "docs" / f"diagnose-confusion-{split}.png",
                       title=f"diagnose-v2 [{get_suite('diagnose-v2').version_hash()}], {split} split: "
                             "episodes by true and declared class")


def episode_scenarios(suite_name: str, split_name: str) -> list[dict]:
    """Every episode's scenario record, drawn by resetting the split's env on its seeds."""
    from pump_env.benchmark.runner import make_vector_env

    suite = get_suite(suite_name)
    split = suite.split(split_name)
    venv = make_vector_env(suite, split, split.count)
    _, info = venv.reset(seed=list(split.seeds))
    return list(info["scenario"])


def _kind(scenario: dict) -> str:
    kinds = sorted({f["kind"].split("-")[0] if f["kind"].startswith("sensor") else f["kind"]
                    for f in scenario["faults"]})
    return "+".join(kinds) or "healthy"


def by_kind(split: str) -> list[str]:
    """Per fault kind and agent: Detect's share of episodes detected (healthy: share with a
    false alarm) and Diagnose's share declared right; a markdown table's lines."""
    from pump_env.benchmark.runner import episode_class_of, first_onset

    columns, cells, kinds = [], {}, set()
    for suite in ("detect-v2", "diagnose-v2"):
        scenarios = None
        for s, agent in ROWS:
            out = RESULTS / f"{suite}-{_tag(agent)}-{split}.json"
            if s != suite or not out.exists():
                continue
            scenarios = scenarios or episode_scenarios(suite, split)
            column = f"{suite.split('-')[0]} {_tag(agent)}"
            columns.append(column)
            for rec, sc in zip(json.loads(out.read_text())["records"], scenarios):
                kind = _kind(sc)
                kinds.add(kind)
                if suite == "detect-v2":
                    alarm = rec["terminated"] and rec["action"] == 1
                    onset = first_onset(sc)  # NaN in a healthy episode: any alarm is false
                    hit = alarm and (math.isnan(onset) or rec["t"] >= onset)
                else:
                    declared = rec["action"] - 1 if rec["terminated"] else 0
                    hit = declared == episode_class_of(sc)
                cells.setdefault((kind, column), []).append(hit)
    if not columns:
        return []
    lines = ["| fault in the episode (episodes) | " + " | ".join(columns) + " |",
             "|---" * (len(columns) + 1) + "|"]
    for kind in sorted(kinds, key=lambda k: (k != "healthy", k)):
        row = [f"{100 * sum(v) / len(v):.0f} %" if (v := cells.get((kind, c))) else "-" for c in columns]
        count = max(len(cells.get((kind, c), [])) for c in columns)
        lines.append(f"| {kind} ({count}) | " + " | ".join(row) + " |")
    return lines


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", default="test")
    parser.add_argument("--only", nargs="*", default=(), help="suites to score (default: all)")
    parser.add_argument("--retrain", action="store_true", help="train the learned baselines again")
    parser.add_argument("--table-only", action="store_true", help="format existing results, run nothing")
    args = parser.parse_args(argv)
    lines = run(args.split, tuple(args.only), args.retrain, args.table_only)
    draw_confusion(args.split)
    kinds = by_kind(args.split)
    if kinds:
        lines += ["", "Per fault kind: Detect, share of episodes alarmed after the onset (healthy row: "
                  "share with a false alarm); Diagnose, share declared right.", ""] + kinds
    table = "\n".join(lines) + "\n"
    (RESULTS / f"leaderboard-{args.split}.md").write_text(table)
    readme = HERE.parent / "README.md"
    start, end = f"<!-- leaderboard:{args.split} -->\n", f"<!-- /leaderboard:{args.split} -->"
    text = readme.read_text()
    if start in text and end in text:
        head, rest = text.split(start, 1)
        readme.write_text(head + start + table + end + rest.split(end, 1)[1])
    print(table)


if __name__ == "__main__":
    main()
