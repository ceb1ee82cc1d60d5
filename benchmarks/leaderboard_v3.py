"""Benchmark v3's leaderboard: every row on ``test``, on a fresh draw of test's
distribution and on each named shift split, each number with its 95 % interval, Detect's
operating curves, and which rows tie.

As ``benchmarks/leaderboard.py`` does for v2 (whose helpers this reuses): each evaluation
split is simulated once into ``benchmarks/data/v3/`` (``pump-env dataset detect-v3``;
Diagnose replays the same episodes, its splits are the first flights of Detect's), every
agent is scored on its replay and on a fresh draw of test's distribution (simulated,
:data:`FRESH`), the learned baselines are trained into ``benchmarks/models/`` (the v2 recipes, on the v3 envelope's ``train`` split; nothing is
tuned on a test or shift split), and each result, fresh while its versions and the suite
hash are today's, goes to ``benchmarks/leaderboard/``. The table is written to the README
between ``<!-- leaderboard:v3 -->`` and ``<!-- /leaderboard:v3 -->``, to
``benchmarks/leaderboard/leaderboard-v3.md``, and the curves to
``docs/detect-v3-operating-curves.png``.

Headlines (benchmark v3, item 2 of its issue): Detect's is the event detection rate
*averaged over the fault kinds present*, so that jams, three quarters of the events, weigh
as much as erosion, leakage and sensor faults, beside the pooled rate, the false alarms per
flight hour over the split's own healthy time, and the partial AUC up to 1 false alarm
per flight hour; Diagnose's the balanced accuracy.

Usage: ``python benchmarks/leaderboard_v3.py [--only SUITE ...] [--splits S ...]
[--table-only]``.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).parent))  # the v2 script beside this one, however this is run
import leaderboard as v2  # noqa: E402
from pump_env.benchmark.suites import SHIFTS  # noqa: E402
from pump_env.benchmark.suites import suite as get_suite  # noqa: E402
from pump_env.versions import METRICS_VERSION, MODEL_VERSION  # noqa: E402

DATA = v2.DATA / "v3"
#: The column of each release's fresh draw (benchmark v3, item 5): a new sample of the test
#: split's distribution beside its fixed seeds, the seed block :data:`FRESH_NONCE` names
#: (:meth:`pump_env.benchmark.suites.Split.fresh`, disjoint from every fixed split),
#: :data:`FRESH_COUNT` flights simulated live and scored as test is. It checks that a score
#: holds beyond the fixed seeds; nothing is chosen on it.
FRESH = "fresh"
FRESH_NONCE = 1
FRESH_COUNT = {"detect-v3": 1000, "diagnose-v3": 300}
SPLITS = ("test", FRESH) + tuple(SHIFTS)

#: The learned baselines of v3: the v2 recipes (``leaderboard.TRAINING``, ``NEEDS``) with
#: every suite and model name moved to v3. The raw-window PPO recipes are not carried over;
#: the PPO-on-features rows of v3's first release (model 2.6) are withdrawn, since their
#: reward pays for flicker (issue 36, whose RL baselines take their place).
_KEPT = ("features-v2.skops", "features-retimed-v2.skops", "cnn-diagnose-v2.pt")


def _v3(text: str) -> str:
    return text.replace("-v2", "-v3")


TRAINING = {_v3(name): [_v3(arg) for arg in v2.TRAINING[name]] for name in _KEPT}
NEEDS = {_v3(name): _v3(need) for name, need in v2.NEEDS.items() if name in _KEPT}
#: RL baselines of issue 36, each trained over the seeds of ``benchmarks/ppo_seeds.py``
#: (which sets the one chosen on val here): PPO as the stopping rule over the Diagnose
#: row's features classifier (``--evidence``: it decides when to declare, the classifier
#: what), on the env's own reward.
TRAINING["ppo-stop-diagnose-v3.zip"] = ["train", "ppo", "--suite", "diagnose-v3", "--split", "train", "--features",
                                        "benchmarks/models/features-retimed-v3.skops", "--evidence",
                                        "--timesteps", "300000", "--seed", "0"]
NEEDS["ppo-stop-diagnose-v3.zip"] = "features-retimed-v3.skops"

#: (suite, agent) rows, blind rows first in each suite.
ROWS = [
    ("detect-v3", "never"), ("detect-v3", "alarm-at=30"), ("detect-v3", "threshold"), ("detect-v3", "cusum"),
    ("detect-v3", "reference"),
    ("detect-v3", "cusum=benchmarks/models/features-v3.skops"),
    ("detect-v3", "features=benchmarks/models/features-retimed-v3.skops"),
    ("diagnose-v3", "never"), ("diagnose-v3", "declare-at-once"), ("diagnose-v3", "declare-at-end"),
    ("diagnose-v3", "threshold"), ("diagnose-v3", "features=benchmarks/models/features-retimed-v3.skops"),
    ("diagnose-v3", "cnn=benchmarks/models/cnn-diagnose-v3.pt"),
    ("diagnose-v3", "ppo=benchmarks/models/ppo-stop-diagnose-v3.zip"),
]
#: Tags of rows whose agent name alone would be ambiguous.
TAGS = {"cusum": "cusum-oracle", "cusum=benchmarks/models/features-v3.skops": "cusum-identified",
        "ppo=benchmarks/models/ppo-stop-diagnose-v3.zip": "ppo-stop"}

#: The headline numbers the sentence on ties reads, all on ``test``.
HEADLINES = {"detect-v3": [("detection_rate_mean_over_kinds", "events detected within 5 s, mean over kinds", True),
                           ("false_alarms_per_flight_hour", "false alarms per flight hour", False)],
             "diagnose-v3": [("balanced_accuracy", "balanced accuracy", True)]}


def tag(agent: str) -> str:
    return TAGS.get(agent) or v2.tag(agent)


def data_file(split: str) -> pathlib.Path:
    """The recorded v3 split (written with detect-v3; Diagnose replays its first flights)."""
    return DATA / f"{split}.h5"


def evaluate_args(suite: str, agent: str, split: str, out: pathlib.Path | None = None, replay: bool = True) -> list[str]:
    """The ``pump-env evaluate`` arguments of one cell: a fixed split replayed from its
    recording (with ``replay``), the :data:`FRESH` column simulated from its seed block."""
    if split == FRESH:
        args = ["evaluate", agent, "--suite", suite, "--split", "test", "--fresh", str(FRESH_COUNT[suite]),
                "--nonce", str(FRESH_NONCE), "--num-envs", "40"]
    else:
        args = ["evaluate", agent, "--suite", suite, "--split", split, "--num-envs", "40"]
    if out is not None:
        args += ["--json", str(out)]
    if replay and split != FRESH:
        args += ["--episodes", str(data_file(split).relative_to(v2.HERE.parent))]
    return args


def result_file(suite: str, agent: str, split: str) -> pathlib.Path:
    """Where one cell's result is kept (the fresh draw's as ``test-fresh``)."""
    return v2.RESULTS / f"{suite}-{tag(agent)}-{'test-fresh' if split == FRESH else split}.json"


def _drawn(result: dict | None, suite: str, split: str) -> dict | None:
    """``result``, unless it is the :data:`FRESH` column's and of another draw."""
    if result is None or split != FRESH:
        return result
    fresh = result.get("fresh") or {}
    return result if (fresh.get("nonce"), fresh.get("count")) == (FRESH_NONCE, FRESH_COUNT[suite]) else None


def record_split(split: str) -> None:
    """Simulate ``split`` of detect-v3 once into :func:`data_file`, unless it is there and current."""
    v2.record_split(split, "detect-v3", data_file(split))


def train(agent: str) -> None:
    """Train the model a learned row names (and what it needs first), if missing."""
    name = pathlib.Path(agent.split("=", 1)[1]).name
    if name in NEEDS:
        train(f"x={NEEDS[name]}")
    path = v2.MODELS / name
    if not path.exists():
        v2.MODELS.mkdir(exist_ok=True)
        print(f"$ {v2._command(TRAINING[name] + ['--out', str(path.relative_to(v2.HERE.parent))])}")
        v2.pump_env(TRAINING[name] + ["--out", str(path)])


#: What ``benchmarks/ppo_seeds.py`` drives, under the v2 script's names.
MODELS, RESULTS, PENDING, pump_env, _command = v2.MODELS, v2.RESULTS, v2.PENDING, v2.pump_env, v2._command
train_model, _evaluate_args = train, evaluate_args


def score_row(suite: str, agent: str, split: str, table_only: bool) -> dict | None:
    """The fresh result of one row on one split (run unless there; None if missing and
    table-only, where a result of a model version in the leaderboard's ``PENDING`` counts)."""
    out = result_file(suite, agent, split)
    result = _drawn(v2._fresh(out, get_suite(suite).version_hash(), agent, pending=table_only), suite, split)
    if result is None and not table_only:
        if "=" in agent and "/" in agent:
            train(agent)
        if split != FRESH:
            record_split(split)
        print(f"$ {v2._command(evaluate_args(suite, agent, split, out.relative_to(v2.HERE.parent)))}")
        v2.pump_env(evaluate_args(suite, agent, split, out))
        result = json.loads(out.read_text())
    return result


def cell(result: dict) -> str:
    """A table cell: the headline numbers of a result with their 95 % intervals."""
    iv, m = result["intervals"], result["metrics"]
    if "event_detection_rate" in m:
        kinds = iv.get("detection_rate_mean_over_kinds")
        curve = result.get("operating_curve")
        return (f"{v2.pct(kinds['value']) if kinds else '-'}{v2._ci(kinds)} (pooled "
                f"{v2.pct(m['event_detection_rate'])}); {m['false_alarms_per_flight_hour']:.2f}"
                f"{v2._ci(iv.get('false_alarms_per_flight_hour'), share=False)} FA/FH"
                + (f"; pAUC {curve['partial_auc']:.2f}" if curve else ""))
    return f"{m['balanced_accuracy']:.2f}{v2._ci(iv.get('balanced_accuracy'), share=False)}"


def ties(found: dict) -> list[str]:
    """Which rows the intervals cannot tell from the best on each headline (``found``
    maps (suite, row tag) to the row's test intervals)."""
    from pump_env.benchmark.intervals import tied_with_best

    parts = []
    for suite, headlines in HEADLINES.items():
        for name, reads, higher in headlines:
            rows = {t: iv[name] for (s, t), iv in found.items() if s == suite and name in iv}
            tied = tied_with_best({t: e["value"] for t, e in rows.items()},
                                  {t: (e["low"], e["high"]) for t, e in rows.items()}, higher)
            if tied:
                parts.append(f"{suite} {reads}: {', '.join(tied)}")
    return ["Rows the 95 % intervals cannot tell apart from the best on `test` (a tie, not a ranking): "
            + "; ".join(parts) + "."] if parts else []


def seed_spread() -> list[str]:
    """A sentence per row trained over seeds (``benchmarks/ppo_seeds.py``,
    ``results/ppo-seeds.json``): each seed's headline on ``test``, their mean ± sample
    standard deviation, and the seed chosen on val, which is the row."""
    import statistics

    path = v2.HERE / "results" / "ppo-seeds.json"
    models = json.loads(path.read_text())["models"] if path.exists() else {}
    out = []
    for suite, agent in ROWS:
        entry = models.get(pathlib.Path(agent.split("=", 1)[-1]).name)
        if not entry or entry["suite"] != suite or entry["model_version"] != MODEL_VERSION:
            continue
        key, reads, _ = HEADLINES[suite][0]
        seeds = sorted(entry["per_seed"], key=int)
        test = [entry["per_seed"][s]["test"][key] for s in seeds]
        chosen = str(entry["chosen_seed"])
        out.append(f"Seeds of {tag(agent)} (`python benchmarks/ppo_seeds.py`): {reads} on `test` "
                   f"{', '.join(f'{v:.2f}' for v in test)} for seeds {', '.join(seeds)} (mean "
                   f"{statistics.mean(test):.2f} ± {statistics.stdev(test):.2f}, sample standard deviation); the row "
                   f"is seed {chosen}, the best on val ({entry['per_seed'][chosen]['val'][key]:.2f}).")
    return out


def run(only: tuple[str, ...] = (), splits: tuple[str, ...] = SPLITS, table_only: bool = False) -> list[str]:
    """Score the rows (of the suites ``only``; default all) on ``splits``; the table's lines
    of every row with fresh results."""
    v2.RESULTS.mkdir(exist_ok=True)
    lines = [f"model version {MODEL_VERSION}, metrics version {METRICS_VERSION}; each cell: Detect, events "
             "detected within 5 s, mean over the fault kinds [95 % interval] (pooled), false alarms per flight "
             "hour over the split's healthy time [interval], partial AUC up to 1 false alarm/FH; Diagnose, "
             "balanced accuracy [interval].", ""]
    missing, partial, found, pending = [], [], {}, set()
    for suite in ("detect-v3", "diagnose-v3"):
        shown = [s for s in SPLITS if s in splits or table_only]
        heads = [f"`test`, fresh draw (nonce {FRESH_NONCE}, {FRESH_COUNT[suite]} flights)" if s == FRESH else f"`{s}`"
                 for s in shown]
        lines += [f"| {suite} [{get_suite(suite).version_hash()}] | " + " | ".join(heads) + " |",
                  "|---" * (len(shown) + 1) + "|"]
        for s, agent in ROWS:
            if s != suite:
                continue
            formatting_only = table_only or (bool(only) and suite not in only)
            results = {sp: score_row(suite, agent, sp, formatting_only or sp not in splits) for sp in shown}
            if results.get("test") is None:
                missing.append(f"{suite} {tag(agent)}")
                continue
            found[(suite, tag(agent))] = results["test"]["intervals"]
            if None in results.values():
                partial.append(f"{suite} {tag(agent)} ({', '.join(sp for sp, r in results.items() if r is None)})")
            stale = {r["model_version"] for r in results.values() if r} - {MODEL_VERSION}
            pending |= stale
            lines.append(f"| {v2.pending_mark(tag(agent), stale)} | "
                         + " | ".join(cell(r) if r else "-" for r in results.values()) + " |")
        lines.append("")
    lines[1:1] = [f"Rows marked pending were scored on model version {v}: {v2.PENDING[v]}." for v in sorted(pending)]
    if missing:
        lines += [f"Rows not scored yet (`python benchmarks/leaderboard_v3.py` scores them): {', '.join(missing)}.", ""]
    if partial:
        lines += [f"Cells marked - are not scored yet: {'; '.join(partial)}.", ""]
    lines += ties(found)
    spread = seed_spread()
    if spread:
        lines += [""] + spread
    ceiling = v2.visibility("test", table_only, "detect-v3") if "test" in splits or table_only else None
    if ceiling is not None:
        m = ceiling["metrics"]
        kinds = ", ".join(f"{k} {v2.pct(v)}" for k, v in m["visible_share_by_kind"].items())
        lines += ["", f"Twin-oracle ceiling on `test` (`pump_env.benchmark.visibility`: an oracle that knows each "
                      f"flight's healthy twin, load, speed and oil temperature exactly): {v2.pct(m['visible_share'])} "
                      f"of the {m['fault_events']} scored events are visible within 5 s "
                      f"({v2.pct(m['visible_within_1s_share'])} within 1 s); by the flight's faults: {kinds}."]
    lines += ["", "Each row's command: `pump-env evaluate AGENT --suite SUITE --split SPLIT` (with `--episodes "
              "benchmarks/data/v3/SPLIT.h5` to replay the recorded split, the same result); the fresh draw's: "
              f"`pump-env evaluate AGENT --suite SUITE --split test --fresh N --nonce {FRESH_NONCE}`, N as its "
              "column says."]
    return lines


def draw_curves(split: str = "test") -> None:
    """Detect's operating curves on ``split``, each row with its own point."""
    from pump_env.plotting import plot_operating_curves

    curves = {}
    for suite, agent in ROWS:
        out = result_file(suite, agent, split)
        if suite == "detect-v3" and out.exists():
            result = json.loads(out.read_text())
            m = result["metrics"]
            curves[tag(agent)] = (result.get("operating_curve"),
                                  (m["false_alarms_per_flight_hour"], m["event_detection_rate"]))
    if curves:
        plot_operating_curves(curves, v2.HERE.parent / "docs" / f"detect-v3-operating-curves-{split}.png",
                              title=f"detect-v3 [{get_suite('detect-v3').version_hash()}], {split} split")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=(), help="suites to score (default: both)")
    parser.add_argument("--splits", nargs="*", default=SPLITS, help="splits to score (default: test, its fresh draw and every shift)")
    parser.add_argument("--table-only", action="store_true", help="format existing results, run nothing")
    args = parser.parse_args(argv)
    lines = run(tuple(args.only), tuple(args.splits), args.table_only)
    draw_curves()
    markdown = "\n".join(lines) + "\n"
    (v2.RESULTS / "leaderboard-v3.md").write_text(markdown)
    readme = v2.HERE.parent / "README.md"
    start, end = "<!-- leaderboard:v3 -->\n", "<!-- /leaderboard:v3 -->"
    text = readme.read_text()
    if start in text and end in text:
        head, rest = text.split(start, 1)
        readme.write_text(head + start + markdown + end + rest.split(end, 1)[1])
    print(markdown)


if __name__ == "__main__":
    main()
