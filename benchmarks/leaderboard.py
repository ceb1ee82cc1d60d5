"""The README's leaderboard: records the evaluation splits once, trains the learned
baselines, scores every baseline on a split (default ``test``, with ``val`` beside it for
the generalisation gap and, for Detect, ``healthy-hours`` for the false-alarm rate) and
writes the table.

Detect and Diagnose observations do not depend on the actions, so each evaluation split is
simulated once into ``benchmarks/data/`` (``pump-env dataset``, not committed) and every
agent is scored on its replay (``pump-env evaluate --episodes``): the same result as a live
run, bit for bit. Each row runs exactly the ``pump-env`` commands printed beside it.
Trained models go to ``benchmarks/models/`` and results (the runner's JSON: the agent's
version and model files, suite hash, model and metrics versions, metrics, per-episode
records) to ``benchmarks/leaderboard/``; both are skipped when already there (a result
only when what computed it is today's, :func:`_fresh`), so an interrupted run resumes and
a refactor that changes no version re-runs nothing. The table is printed, written to the README between its
``<!-- leaderboard:SPLIT -->`` and ``<!-- /leaderboard:SPLIT -->`` markers (if there) and to
``benchmarks/leaderboard/leaderboard-SPLIT.md``; the Diagnose agents' confusion matrices are
drawn to ``docs/diagnose-confusion-SPLIT.png``.

Usage: ``python benchmarks/leaderboard.py [--split test] [--only SUITE ...] [--retrain]
[--table-only]`` (``--table-only``: format the results already there, run nothing;
``--only``: score those suites' rows, still writing the table of every fresh row).
"""

from __future__ import annotations

import argparse
import functools
import json
import pathlib
import shlex

from pump_env.benchmark.agents import agent_version, model_files
from pump_env.benchmark.suites import suite as get_suite
from pump_env.cli import main as pump_env
from pump_env.envs import task_of
from pump_env.versions import METRICS_VERSION, MODEL_VERSION

HERE = pathlib.Path(__file__).parent
MODELS = HERE / "models"
RESULTS = HERE / "leaderboard"
DATA = HERE / "data"

#: Learned baselines: model file -> the ``pump-env train`` arguments that make it. The
#: features model trains on the first 600 episodes of the train split (on all 2000 it
#: fits the training families closer and raises more false alarms on the held-out
#: profile); the Detect row's features model on the same 600 and 600 transport missions
#: of the train distribution with their load edges re-timed (agents/augment.py), its
#: Detect classifier the mean of three seeds; the CNN on every second window of all 2000.
TRAINING = {
    "features-v2.skops": ["train", "features", "--suite", "diagnose-v2", "--split", "train", "--limit", "600",
                          "--workers", "2"],
    "features-retimed-v2.skops": ["train", "features", "--suite", "detect-v2", "--split", "train", "--limit",
                                  "600", "--workers", "2", "--retimed", "600", "--detect-seeds", "3"],
    "cnn-diagnose-v2.pt": ["train", "cnn", "--suite", "diagnose-v2", "--split", "train", "--stride", "2",
                           "--epochs", "4", "--workers", "2"],
    "ppo-detect-v2.zip": ["train", "ppo", "--suite", "detect-v2", "--split", "train", "--timesteps", "200000"],
    "ppo-diagnose-v2.zip": ["train", "ppo", "--suite", "diagnose-v2", "--split", "train",
                            "--timesteps", "50000"],
    "ppo-features-detect-v2.zip": ["train", "ppo", "--suite", "detect-v2", "--split", "train",
                                   "--timesteps", "500000", "--features", "benchmarks/models/features-v2.skops",
                                   "--false-alarm-cost", "10"],
    "ppo-features-diagnose-v2.zip": ["train", "ppo", "--suite", "diagnose-v2", "--split", "train",
                                     "--timesteps", "300000", "--features",
                                     "benchmarks/models/features-v2.skops", "--seed", "2"],
}
#: Models a training needs first (the features model provides the healthy map).
NEEDS = {"ppo-features-detect-v2.zip": "features-v2.skops", "ppo-features-diagnose-v2.zip": "features-v2.skops"}

#: (suite, agent) rows of the leaderboard, in order; blind rows first in each suite.
ROWS = [
    ("detect-v2", "never"), ("detect-v2", "alarm-at=30"), ("detect-v2", "threshold"), ("detect-v2", "cusum"),
    ("detect-v2", "cusum=benchmarks/models/features-v2.skops"),
    ("detect-v2", "features=benchmarks/models/features-retimed-v2.skops"),
    ("detect-v2", "ppo=benchmarks/models/ppo-detect-v2.zip"),
    ("detect-v2", "ppo=benchmarks/models/ppo-features-detect-v2.zip"),
    ("diagnose-v2", "never"), ("diagnose-v2", "declare-at-once"), ("diagnose-v2", "declare-at-end"),
    ("diagnose-v2", "threshold"), ("diagnose-v2", "features=benchmarks/models/features-retimed-v2.skops"),
    ("diagnose-v2", "cnn=benchmarks/models/cnn-diagnose-v2.pt"),
    ("diagnose-v2", "ppo=benchmarks/models/ppo-diagnose-v2.zip"),
    ("diagnose-v2", "ppo=benchmarks/models/ppo-features-diagnose-v2.zip"),
    ("maintain-v2", "run-to-failure"), ("maintain-v2", "fixed-interval"), ("maintain-v2", "condition-based"),
    ("maintain-v2", "predictive"),
]
#: Splits scored beside the headline one: val for every monitoring row (the generalisation
#: gap), test-severity (the severity hold-out, reported apart), healthy-hours for Detect
#: (the false-alarm rate over 40 flight hours).
BESIDE = {"detect-v2": ("val", "test-severity", "healthy-hours"), "diagnose-v2": ("val", "test-severity"),
          "maintain-v2": ()}


#: Model versions whose results the table still shows while their re-run waits, and why
#: (a physics revision whose leaderboard the next benchmark version re-runs anyway, say
#: ``{"2.0": "benchmark v3 re-runs every row"}``): ``--table-only`` shows a row scored on
#: one of them, marked pending; a run scores it again. Empty while every row is of today's
#: model.
PENDING: dict[str, str] = {"2.0": "physics III (issue 34) changed the pump and the jam sampler; benchmark v3 "
                                   "(issue 35) re-draws the suites and re-runs every row"}

def pending_mark(name: str, versions) -> str:
    """A row's name marked with each model version in ``versions`` it was scored on while
    that version's re-run is pending (:data:`PENDING`)."""
    return name + "".join(f" (model {v}, pending)" for v in sorted(versions))


#: Tags of rows whose agent name alone would be ambiguous.
TAGS = {"cusum": "cusum-oracle", "cusum=benchmarks/models/features-v2.skops": "cusum-identified",
        "ppo=benchmarks/models/ppo-features-detect-v2.zip": "ppo-features",
        "ppo=benchmarks/models/ppo-features-diagnose-v2.zip": "ppo-features"}


def tag(agent: str) -> str:
    """The short agent name for files and the table: ``ppo=path`` -> ``ppo``, ``alarm-at=30`` ->
    ``alarm-at30``, the two CUSUM rows by their healthy model (:data:`TAGS`)."""
    if agent in TAGS:
        return TAGS[agent]
    name, _, arg = agent.partition("=")
    return name if "/" in arg else agent.replace("=", "")


def data_file(split: str) -> pathlib.Path:
    """The recorded split (written with the detect suite; Diagnose replays the same episodes)."""
    return DATA / f"{split}.h5"


def _evaluate_args(suite: str, agent: str, split: str, out: pathlib.Path | None = None,
                   replay: bool = True) -> list[str]:
    """The ``pump-env`` arguments of one row on one split (``--json out`` if given; the
    recorded split replayed unless ``replay`` is False, as the table shows it)."""
    args = ["evaluate", agent, "--suite", suite, "--split", split, "--num-envs", "40"]
    if out is not None:
        args += ["--json", str(out)]
    if replay and not suite.startswith("maintain"):
        args += ["--episodes", str(data_file(split).relative_to(HERE.parent))]
    return args


def _command(args: list[str]) -> str:
    return "pump-env " + " ".join(shlex.quote(a) for a in args)


def pct(x: float) -> str:
    """A share as the table prints it (``0.857`` -> ``"86 %"``; NaN -> ``"-"``); the
    scripts that quote leaderboard numbers format them with it."""
    return f"{100 * x:.0f} %" if x == x else "-"


def _ci(entry: dict | None, share: bool = True, digits: int = 2) -> str:
    """`` [low, high]`` of an interval entry (:mod:`pump_env.benchmark.metrics`), in % for a
    share; empty without one."""
    if not entry:
        return ""
    if share:
        return f" [{100 * entry['low']:.0f}, {100 * entry['high']:.0f}]"
    return f" [{entry['low']:.{digits}f}, {entry['high']:.{digits}f}]"


def result_line(m: dict, beside: dict, iv: dict | None = None, beside_iv: dict | None = None) -> str:
    """The table's result cell, in the units people read (%, per flight hour, s, h), each
    headline number with its 95 % interval where ``iv`` (this split's) and ``beside_iv``
    (the other splits', by name) have one."""
    iv, beside_iv = iv or {}, beside_iv or {}
    if "event_detection_rate" in m:
        hours = beside.get("healthy-hours", {})
        hours_iv = beside_iv.get("healthy-hours", {})
        delay = m["median_detection_delay_s"]
        kinds = iv.get("detection_rate_mean_over_kinds")
        notes = ([f"mean over kinds {pct(kinds['value'])}{_ci(kinds)}"] if kinds else []) + \
            ([f"median {delay:.2f} s"] if delay == delay else [])
        return (f"{pct(m['event_detection_rate'])}{_ci(iv.get('event_detection_rate'))} of {m['fault_events']} "
                "events within 5 s"
                + (f" ({'; '.join(notes)})" if notes else "")
                + (f"; {hours['false_alarms_per_flight_hour']:.2f}"
                   f"{_ci(hours_iv.get('false_alarms_per_flight_hour'), share=False)} false alarms/FH over "
                   f"{hours['healthy_flight_hours']:.0f} healthy FH" if hours else "")
                + (f" ({hours['cold_start_false_alarms']} of {hours['false_alarms']} on the "
                   f"{hours['cold_starts']} missions starting below {COLD_START:.0f} °C)"
                   if hours.get("false_alarms") and "cold_starts" in hours else "")
                + f"; false alarm in {pct(m['healthy_episodes_with_false_alarm'])}"
                  f"{_ci(iv.get('healthy_episodes_with_false_alarm'))} of healthy flights"
                + (f"; val {pct(beside['val']['event_detection_rate'])}" if "val" in beside else "")
                + (f", severities 0.7..1 {pct(beside['test-severity']['event_detection_rate'])}"
                   if "test-severity" in beside else ""))
    if "balanced_accuracy" in m:
        return (f"balanced accuracy {m['balanced_accuracy']:.2f}{_ci(iv.get('balanced_accuracy'), share=False)} "
                f"(within 5 s {m['balanced_accuracy_within_5s']:.2f}), macro-F1 {m['macro_f1']:.2f}"
                + (f", mean time to diagnosis {m['mean_time_to_diagnosis_s']:.1f} s"
                   if m["mean_time_to_diagnosis_s"] == m["mean_time_to_diagnosis_s"] else "")
                + (f"; val {beside['val']['balanced_accuracy']:.2f}" if "val" in beside else "")
                + (f", severities 0.7..1 {beside['test-severity']['balanced_accuracy']:.2f}"
                   if "test-severity" in beside else ""))
    return (f"{m['cost_per_flight_hour']:.3f}{_ci(iv.get('cost_per_flight_hour'), share=False, digits=3)} cost/FH, "
            f"{m['unscheduled_failures_per_1000_fh']:.2f}"
            f"{_ci(iv.get('unscheduled_failures_per_1000_fh'), share=False)} failures/1000 FH, "
            + (f"{m['replacements']} replacements, {m['mean_useful_life_thrown_away_h']:.0f} h "
               "of life thrown away each" if m["replacements"] else "no replacement"))


@functools.lru_cache(maxsize=None)
def _split_scenarios(suite: str, split: str) -> tuple[dict, ...]:
    return tuple(episode_scenarios(suite, split))


def row_intervals(suite: str, split: str, result: dict) -> dict:
    """The 95 % intervals of a result's numbers (:func:`pump_env.benchmark.runner.intervals`).
    A Detect result keeps only its alarms, so its events are those of the episodes
    today's env draws for its seeds; that is refused (``ValueError``) unless those episodes
    rescore its records to exactly the metrics it holds, the check that a pending row's
    episodes are still the ones it was scored on. A result without records has none."""
    from pump_env.benchmark import metrics as scoring
    from pump_env.benchmark.runner import detection_outcomes, intervals
    from pump_env.envs import task_of

    if not result["records"]:
        return {}
    task = task_of(get_suite(suite).env_id)
    if task != "detect":
        return intervals(task, result["records"], result["metrics"])
    records = result["records"]
    if [r["seed"] for r in records] != list(get_suite(suite).split(split).seeds):
        raise ValueError(f"{suite}/{split}: the result's seeds are not the split's")
    outcomes = detection_outcomes(records, _split_scenarios(suite, split))
    again = scoring.detection_metrics(outcomes)
    if json.dumps(again, sort_keys=True) != json.dumps(result["metrics"], sort_keys=True):
        raise ValueError(f"{result['agent']} on {suite}/{split}: today's episodes of its seeds do not rescore "
                         "its records to its metrics, so its intervals cannot be computed from them")
    return scoring.detection_intervals(outcomes)


#: The headline number of each suite that the sentence on ties reads: (interval name, how
#: it reads, whether higher is better, the split it is read on).
HEADLINES = {"detect-v2": [("event_detection_rate", "events detected within 5 s", True, "test"),
                           ("false_alarms_per_flight_hour", "false alarms per flight hour over the healthy "
                                                            "hours", False, "healthy-hours")],
             "diagnose-v2": [("balanced_accuracy", "balanced accuracy", True, "test")],
             "maintain-v2": [("cost_per_flight_hour", "cost per flight hour", False, "test")]}


def ties(found: dict) -> list[str]:
    """The sentence under the table on which rows the intervals cannot tell from the best:
    ``found`` maps (suite, row tag, split) to that row's intervals."""
    from pump_env.benchmark.intervals import tied_with_best

    parts = []
    for suite, headlines in HEADLINES.items():
        for name, reads, higher, split in headlines:
            rows = {t: iv[name] for (s, t, sp), iv in found.items() if s == suite and sp == split and name in iv}
            tied = tied_with_best({t: e["value"] for t, e in rows.items()},
                                  {t: (e["low"], e["high"]) for t, e in rows.items()}, higher)
            if tied:
                parts.append(f"{suite} {reads}: {', '.join(tied)}")
    if not parts:
        return []
    return ["Rows the 95 % intervals cannot tell apart from the best (their intervals overlap the best "
            "row's; a tie, not a ranking): " + "; ".join(parts) + "."]


#: A healthy-hours mission "starts cold" when its oil is below this at its start [°C]: a
#: false-alarm rate over a split depends on how many such missions it holds, so the table
#: says how many false alarms they raised.
COLD_START = 10.0


@functools.lru_cache(maxsize=None)
def cold_starts(suite: str, split: str) -> frozenset[int]:
    """The seeds of ``split`` whose episode's oil starts below :data:`COLD_START`."""
    out = set()
    for seed, sc in zip(get_suite(suite).split(split).seeds, episode_scenarios(suite, split)):
        temp = sc["oil_temperature"]
        if (temp["value"] if temp["kind"] == "constant" else temp["points"][0][1]) < COLD_START:
            out.add(seed)
    return frozenset(out)


def with_cold_starts(suite: str, split: str, result: dict) -> dict:
    """A result's metrics with the count of ``split``'s cold starts and of the false alarms
    raised on them (every alarm of a healthy episode is false)."""
    cold = cold_starts(suite, split)
    raised = sum(len(r["alarms"]) for r in result["records"] if r["seed"] in cold)
    return {**result["metrics"], "cold_starts": len(cold), "cold_start_false_alarms": raised}


#: Models trained by this run (``--retrain`` trains each once, however many rows use it).
_TRAINED: set[str] = set()


def train_model(agent: str, retrain: bool = False) -> None:
    """Train the model a learned agent (``ppo=benchmarks/models/NAME``) names, if missing
    (or, with ``retrain``, if not yet trained by this run)."""
    name = pathlib.Path(agent.split("=", 1)[1]).name
    path = MODELS / name
    if name in NEEDS:
        train_model(f"x={NEEDS[name]}", retrain=retrain)
    if (retrain and name not in _TRAINED) or not path.exists():
        _TRAINED.add(name)
        MODELS.mkdir(exist_ok=True)
        print(f"$ {_command(TRAINING[name] + ['--out', str(path.relative_to(HERE.parent))])}")
        pump_env(TRAINING[name] + ["--out", str(path)])


def record_split(split: str, suite: str = "detect-v2", path: pathlib.Path | None = None) -> None:
    """Simulate a monitoring split of ``suite`` once into ``path`` (default
    :func:`data_file`; kept if already there and current)."""
    path = data_file(split) if path is None else path
    if path.exists():
        import h5py

        from pump_env.envs.replay import stale_recording

        with h5py.File(path, "r") as f:
            if split in f and stale_recording(f[split].attrs, path) is None and \
                    f[split].attrs.get("suite_hash") == get_suite(suite).version_hash():
                return
        path.unlink()
    path.parent.mkdir(parents=True, exist_ok=True)
    args = ["dataset", suite, "--split", split, "--out", str(path), "--workers", "2"]
    print(f"$ {_command(args)}")
    pump_env(args)


def _fresh(out: pathlib.Path, digest: str, agent: str | None = None, pending: bool = False) -> dict | None:
    """The result in ``out`` if it is under today's suite hash and model and metrics
    versions (:mod:`pump_env.versions`; with ``pending``, a model version of
    :data:`PENDING` too, under the suite hash it was scored on: that version's sampler drew
    its suite) and, given ``agent``, of that agent spec at today's agent version
    with today's model files (their SHA-256: a row pointed at another model file, a model
    retrained under the same name or a baseline whose version was bumped runs again);
    else None."""
    if not out.exists():
        return None
    data = json.loads(out.read_text())
    model = data.get("model_version")
    fresh = ((data["suite_hash"] == digest and model == MODEL_VERSION) or (pending and model in PENDING)) and \
        data.get("metrics_version") == METRICS_VERSION
    if fresh and agent is not None:
        version = agent_version(agent)
        fresh = data.get("agent") == agent and version is not None and data.get("agent_version") == version \
            and data.get("model_files") == model_files(agent, HERE.parent, task_of(get_suite(data["suite"]).env_id))
    return data if fresh else None


def score_row(suite: str, agent: str, split: str, table_only: bool) -> dict | None:
    """The result of one row on one split (run unless fresh; table-only, a pending one
    counts too); None if missing and table-only."""
    out = RESULTS / f"{suite}-{tag(agent)}-{split}.json"
    result = _fresh(out, get_suite(suite).version_hash(), agent, pending=table_only)
    if result is None:
        if table_only:
            print(f"no fresh {split} result for {agent} on {suite}: run "
                  f"{_command(_evaluate_args(suite, agent, split, out.relative_to(HERE.parent)))}")
            return None
        if not suite.startswith("maintain"):
            record_split(split)
        print(f"$ {_command(_evaluate_args(suite, agent, split, out.relative_to(HERE.parent)))}")
        pump_env(_evaluate_args(suite, agent, split, out))
        result = json.loads(out.read_text())
    return result


def run(split: str = "test", only: tuple[str, ...] = (), retrain: bool = False,
        table_only: bool = False) -> list[str]:
    """Score the rows of the suites ``only`` (default: every row) on ``split``, training
    what a row needs first; the table's lines of every row with a fresh result, so
    ``--only`` limits what runs, never what the written table shows. With ``table_only``
    nothing runs, rows without a fresh result are left out and rows scored on a model
    version of :data:`PENDING` are shown, marked pending."""
    RESULTS.mkdir(exist_ok=True)
    lines = [f"model version {MODEL_VERSION}, metrics version {METRICS_VERSION}", "", "| suite [hash] | agent | result | command |", "|---|---|---|---|"]
    pending, found = set(), {}
    for suite, agent in ROWS:
        formatting_only = table_only or (bool(only) and suite not in only)
        if "=" in agent and "/" in agent and not formatting_only:
            train_model(agent, retrain)
        result = score_row(suite, agent, split, formatting_only)
        if result is None:
            continue
        beside, stale = {}, {result["model_version"]} - {MODEL_VERSION}
        iv, beside_iv = row_intervals(suite, split, result), {}
        found[(suite, tag(agent), split)] = iv
        if split == "test":
            for other in BESIDE[suite]:
                got = score_row(suite, agent, other, formatting_only)
                if got is not None:
                    stale |= {got["model_version"]} - {MODEL_VERSION}
                    beside[other] = with_cold_starts(suite, other, got) if other == "healthy-hours" \
                        else got["metrics"]
                    if other == "healthy-hours":
                        beside_iv[other] = found[(suite, tag(agent), other)] = row_intervals(suite, other, got)
        args = _evaluate_args(suite, agent, split, replay=False)
        pending |= stale
        lines.append(f"| {suite} [{result['suite_hash']}] | {pending_mark(tag(agent), stale)} | "
                     f"{result_line(result['metrics'], beside, iv, beside_iv)} | `{_command(args)}` |")
    lines[1:1] = [f"rows marked pending were scored on model version {v}: {PENDING[v]}" for v in sorted(pending)]
    tied = ties(found)
    return lines + ([""] + tied if tied else [])


def draw_confusion(split: str) -> None:
    """The Diagnose rows' confusion matrices, from their results, in one figure."""
    from faults import CLASS_NAMES
    from pump_env.plotting import plot_confusion

    matrices, columns = {}, []
    for suite, agent in ROWS:
        out = RESULTS / f"{suite}-{tag(agent)}-{split}.json"
        if suite == "diagnose-v2" and out.exists():
            m = json.loads(out.read_text())["metrics"]
            matrices[tag(agent)] = m["confusion_matrix"]
            columns = m["confusion_columns"]
    if matrices:
        plot_confusion(matrices, CLASS_NAMES, columns, HERE.parent / "docs" / f"diagnose-confusion-{split}.png",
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


def visibility(split: str, table_only: bool = False, suite: str = "detect-v2") -> dict | None:
    """The twin oracle's ceiling on a split of a Detect ``suite``
    (:mod:`pump_env.benchmark.visibility`): which scored fault events any detector of the
    split's sensors could see within 5 s, per episode kind; computed unless a fresh result
    is there (None if not, table-only)."""
    out = RESULTS / f"{suite}-visibility-{split}.json"
    digest = get_suite(suite).version_hash()
    fresh = _fresh(out, digest, pending=table_only)
    if fresh is not None:
        return fresh
    if table_only:
        print(f"no fresh {split} visibility result: run python benchmarks/leaderboard.py --split {split}")
        return None
    from tqdm import tqdm

    from pump_env.benchmark.visibility import event_visibility

    records = episode_scenarios(suite, split)
    channels = get_suite(suite).split(split).channels
    rows = []
    for k in tqdm(range(0, len(records), 50), desc=f"twin oracle, {split}", unit="batch"):
        rows += event_visibility(records[k:k + 50], channels)
    per_kind, within_1 = {}, []
    for sc, episode in zip(records, rows):
        for r in episode:
            if r["scored"]:
                per_kind.setdefault(_kind(sc), []).append(r["visible"])
                within_1.append(r["visible"] and r["delay"] <= 1.0)
    seen = [v for vs in per_kind.values() for v in vs]
    metrics = {"fault_events": len(seen), "visible_share": sum(seen) / len(seen),
               "visible_within_1s_share": sum(within_1) / len(seen),
               "visible_share_by_kind": {k: sum(v) / len(v) for k, v in sorted(per_kind.items())}}
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps({"suite_hash": digest, "model_version": MODEL_VERSION,
                               "metrics_version": METRICS_VERSION, "split": split,
                               "metrics": metrics, "records": rows}, indent=1))
    tmp.replace(out)
    return json.loads(out.read_text())


def _kind(scenario: dict) -> str:
    kinds = sorted({f["kind"].split("-")[0] if f["kind"].startswith("sensor") else f["kind"]
                    for f in scenario["faults"]})
    return "+".join(kinds) or "healthy"


def by_kind(split: str) -> list[str]:
    """Per fault kind and agent: Detect's share of fault events detected within 5 s
    (healthy row: share of flights with a false alarm) and Diagnose's share of episodes
    judged right; a markdown table's lines."""
    from pump_env.benchmark.metrics import score_alarms
    from pump_env.benchmark.runner import diagnosis_truth, fault_intervals

    columns, cells, kinds = [], {}, set()
    ceiling = visibility(split, table_only=True)
    if ceiling is not None:
        columns.append("visible (twin oracle)")
        for kind, share in ceiling["metrics"]["visible_share_by_kind"].items():
            cells[(kind, columns[0])] = [share]
            kinds.add(kind)
    for suite in ("detect-v2", "diagnose-v2"):
        scenarios = None
        for s, agent in ROWS:
            out = RESULTS / f"{suite}-{tag(agent)}-{split}.json"
            result = _fresh(out, get_suite(suite).version_hash(), agent, pending=True) if s == suite else None
            if result is None:
                continue
            scenarios = scenarios or episode_scenarios(suite, split)
            column = f"{suite.split('-')[0]} {tag(agent)}"
            columns.append(column)
            for rec, sc in zip(result["records"], scenarios):
                kind = _kind(sc)
                kinds.add(kind)
                if suite == "detect-v2":
                    o = score_alarms(fault_intervals(sc), rec["alarms"], rec["t"])
                    hits = [o["false_alarms"] > 0] if kind == "healthy" else \
                        [True] * o["detected"] + [False] * o["missed"]
                else:
                    whole, then, _ = diagnosis_truth(sc, rec["t_decision"])
                    if rec["terminated"] and rec["solver_ok"]:
                        hits = [rec["action"] == then]
                    else:
                        hits = [rec["solver_ok"] and whole == 0]
                cells.setdefault((kind, column), []).extend(hits)
    if not columns:
        return []
    lines = ["| fault in the episode (events or episodes) | " + " | ".join(columns) + " |",
             "|---" * (len(columns) + 1) + "|"]
    for kind in sorted(kinds, key=lambda k: (k != "healthy", k)):
        row = [f"{100 * sum(v) / len(v):.0f} %" if (v := cells.get((kind, c))) else "-" for c in columns]
        lines.append(f"| {kind} | " + " | ".join(row) + " |")
    return lines


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", default="test")
    parser.add_argument("--only", nargs="*", default=(),
                        help="suites to score (default: all); the table written still shows every "
                             "row with a fresh result")
    parser.add_argument("--retrain", action="store_true", help="train the learned baselines again")
    parser.add_argument("--table-only", action="store_true", help="format existing results, run nothing")
    args = parser.parse_args(argv)
    lines = run(args.split, tuple(args.only), args.retrain, args.table_only)
    draw_confusion(args.split)
    ceiling = visibility(args.split, args.table_only) if args.split != "quick" else None
    kinds = by_kind(args.split)
    if kinds:
        lines += ["", "Per fault kind: Detect, share of fault events detected within 5 s (healthy row: "
                  "share of flights with a false alarm); Diagnose, share of episodes judged right."]
        if ceiling is not None:
            m = ceiling["metrics"]
            lines += ["", f"Twin-oracle ceiling (`pump_env.benchmark.visibility`): {pct(m['visible_share'])} "
                      f"of the {m['fault_events']} fault events are visible within 5 s "
                      f"({pct(m['visible_within_1s_share'])} within 1 s) to an oracle that knows each "
                      "episode's healthy twin exactly; no detector of these sensors can detect more."]
        lines += [""] + kinds
    markdown = "\n".join(lines) + "\n"
    (RESULTS / f"leaderboard-{args.split}.md").write_text(markdown)
    readme = HERE.parent / "README.md"
    start, end = f"<!-- leaderboard:{args.split} -->\n", f"<!-- /leaderboard:{args.split} -->"
    text = readme.read_text()
    if start in text and end in text:
        head, rest = text.split(start, 1)
        readme.write_text(head + start + markdown + end + rest.split(end, 1)[1])
    print(markdown)


if __name__ == "__main__":
    main()
