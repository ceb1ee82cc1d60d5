"""Benchmark v3's Diagnose declaration rule for the features row, chosen on v3's ``val``
alone, and kept beside the model it was chosen for.

The features model (``benchmarks/models/features-retimed-v3.skops``) gives class
probabilities per 0.1 s window; the agent declares after :class:`agents.features.DeclareRule`
(a fault class the most probable, at least ``confidence``, for ``persistence`` windows in
a row). Until this script the row ran the rule set by hand for v2's model (0.94 for 3
windows). Here every rule of :data:`GRID` is replayed on the class probabilities the
agent computes on v3's recorded ``val`` (the same agent and runner as ``pump-env
evaluate``; the probe never declares, so each episode runs to its end and every rule's
first declaration can be read off it), scored by the runner's own Diagnose scoring
(:func:`pump_env.benchmark.runner.score`), and :func:`choose` picks the rule of the
highest val balanced accuracy (v3's Diagnose headline; ties: the stricter rule). Nothing
of test, of the fresh draw or of a shift split is read.

Writes ``benchmarks/results/diagnose-rule-v3.json`` (every rule's val numbers), the chosen
rule as ``MODEL.declare.json`` (:data:`agents.features.DECLARE_RULE_SUFFIX`: the features
agent reads it on Diagnose, and its digest joins the model's for Diagnose rows only, so
``benchmarks/leaderboard_v3.py`` scores those rows again), the runner's own val run of the
chosen rule (``benchmarks/leaderboard/diagnose-v3-features-val.json``, which a test holds
the replay to) and ``docs/diagnose-v3-rule-val.png``.

Usage: ``python benchmarks/diagnose_rule_v3.py`` (about 5 minutes on 2 cores once ``val``
is recorded; it is recorded first if missing, as the v3 leaderboard records it).
"""

from __future__ import annotations

import json
import os
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).parent
sys.path.insert(0, str(HERE))

import detect_operating_point as sweep  # noqa: E402
from results_file import save_png  # noqa: E402

MODEL = "benchmarks/models/features-retimed-v3.skops"
AGENT = f"features={MODEL}"
SUITE = "diagnose-v3"
RESULT = HERE / "results" / "diagnose-rule-v3.json"
FIGURE = HERE.parent / "docs" / "diagnose-v3-rule-val.png"
CONFIDENCES = (0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.92, 0.94, 0.96, 0.98, 0.99, 0.995, 0.999)
PERSISTENCES = (1, 2, 3, 4, 5, 6, 8, 10, 15, 20)
#: Every rule of the grid is a candidate: no test curve of v3 Diagnose was in view when it was set.
GRID = [(c, k) for c in CONFIDENCES for k in PERSISTENCES]


def declarations(episodes, rule, classes) -> list[dict]:
    """The runner's record of each probed episode (scenario record, decision times (T,),
    class probabilities (T, classes) over the classifier's ``classes``) had the agent
    declared by ``rule`` (:class:`agents.features.DeclareRule`): the first window the rule
    names a class, or none (monitored to the end)."""
    from agents.alarms import episode_starts

    classes = np.asarray(classes)
    t = np.stack([e[1] for e in episodes], axis=1)  # (steps, episodes)
    p = np.stack([e[2] for e in episodes], axis=1)  # (steps, episodes, classes)
    if p.shape[2] != classes.size:
        raise ValueError(f"probed class probabilities have {p.shape[2]} classes, the model {classes.size}")
    declared = np.zeros(t.shape[1], dtype=np.int64)
    when = t[-1].copy()
    for k in range(t.shape[0]):
        now = rule.update(p[k], classes, episode_starts({"t": t[k]}))
        new = (declared == 0) & (now > 0)
        declared[new], when[new] = now[new], t[k, new]
    return [{"scenario": sc, "terminated": bool(d > 0), "action": int(d), "t_decision": float(w),
             "solver_ok": True} for sc, d, w in zip((e[0] for e in episodes), declared, when)]


def score_rules(episodes, split, rules, model: str = MODEL) -> list[dict]:
    """The runner's Diagnose metrics of each (confidence, persistence) of ``rules`` on
    episodes probed with ``model``."""
    from agents.features import DeclareRule, load_model
    from pump_env.benchmark.runner import score

    classes = load_model(HERE.parent / model)["diagnose"].classes_
    return [score("diagnose", split, declarations(episodes, DeclareRule(c, k), classes)) for c, k in rules]


def rows_of(scored: list[dict]) -> list[dict]:
    """One row per rule of :data:`GRID` from its val metrics."""
    return [{"confidence": c, "persistence": k, "val_balanced_accuracy": m["balanced_accuracy"],
             "val_accuracy": m["accuracy"], "val_mean_time_to_diagnosis_s": m["mean_time_to_diagnosis_s"],
             "val_declared": int(sum(sum(row[1:-2]) + row[-2] for row in m["confusion_matrix"]))}
            for (c, k), m in zip(GRID, scored)]


def choose(rows: list[dict]) -> dict:
    """The rule of the highest val balanced accuracy (ties: the higher confidence, then the
    longer persistence)."""
    if not rows:
        raise RuntimeError("no rule to choose from")
    return max(rows, key=lambda r: (r["val_balanced_accuracy"], r["confidence"], r["persistence"]))


def _write(path: pathlib.Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def main(argv=None) -> dict:
    import leaderboard_v3 as v3

    from agents.features import DECLARE_RULE_SUFFIX
    from pump_env.benchmark.suites import suite as get_suite
    from pump_env.versions import MODEL_VERSION

    v3.train(AGENT)  # only if missing
    v3.record_split("val")
    suite = get_suite(SUITE)
    split = suite.split("val")
    episodes = sweep.probe_cached(split, "diagnose-val", f"{v3.data_file('val')}::val", suite_name=SUITE,
                                  model=MODEL, cache_dir=v3.DATA, classes=True)
    rows = rows_of(score_rules(episodes, split, GRID))
    chosen = choose(rows)
    for r in rows:
        print(f"confidence {r['confidence']:.3f} x {r['persistence']:2d}: val balanced accuracy "
              f"{r['val_balanced_accuracy']:.3f}, accuracy {r['val_accuracy']:.3f}, "
              f"{r['val_declared']} declared, {r['val_mean_time_to_diagnosis_s']:.1f} s to a right one")
    result = {"suite": SUITE, "suite_hash": suite.version_hash(), "model_version": MODEL_VERSION,
              "features_model_sha256": sweep.model_sha256(MODEL), "val_episodes": len(episodes),
              "chosen": {"confidence": chosen["confidence"], "persistence": chosen["persistence"]},
              "chosen_val": chosen, "rows": rows}
    RESULT.parent.mkdir(exist_ok=True)
    _write(RESULT, json.dumps(result, indent=1))
    rule = {"diagnose": {"confidence": chosen["confidence"], "persistence": chosen["persistence"]},
            "chosen_on": f"{SUITE} [{suite.version_hash()}] val, model version {MODEL_VERSION}, "
                         f"by benchmarks/diagnose_rule_v3.py (results: {RESULT.relative_to(HERE.parent)})"}
    _write(HERE.parent / (MODEL + DECLARE_RULE_SUFFIX), json.dumps(rule, indent=1) + "\n")
    print(f"chosen: {sweep.rule(chosen)} (val balanced accuracy {chosen['val_balanced_accuracy']:.3f})")
    draw(result)
    v3.score_row(SUITE, AGENT, "val", table_only=False)  # the runner's own run of it, for the replay test
    return result


def draw(result: dict, path: pathlib.Path = FIGURE) -> None:
    """Val balanced accuracy against the rule's confidence, one line per persistence, and
    the chosen rule."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def x(c):  # confidence on a log-odds axis: 0.9, 0.99 and 0.999 equally spaced
        return np.log10(c / (1.0 - c))

    fig, ax = plt.subplots(figsize=(7.5, 5))
    rows = result["rows"]
    for k in sorted({r["persistence"] for r in rows}):
        line = sorted((r for r in rows if r["persistence"] == k), key=lambda r: r["confidence"])
        ax.plot([x(r["confidence"]) for r in line], [r["val_balanced_accuracy"] for r in line], ".-", lw=0.8,
                ms=3, color=plt.cm.viridis(k / 21), label=f"{k} window{'s' if k > 1 else ''}")
    pick = result["chosen_val"]
    ax.plot(x(pick["confidence"]), pick["val_balanced_accuracy"], "o", ms=9, mfc="none", mec="red", mew=2,
            label=f"chosen: {sweep.rule(pick)}")
    ticks = sorted({r["confidence"] for r in rows})
    ax.set_xticks([x(c) for c in ticks], [f"{c:g}" for c in ticks], fontsize=7, rotation=45)
    ax.set_xlabel("confidence the most probable fault class must reach (log-odds axis)")
    ax.set_ylabel("val balanced accuracy")
    ax.set_title(f"{result['suite']} [{result['suite_hash']}] val, model version {result['model_version']}: "
                 "features declaration rules", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower right", ncol=2)
    fig.tight_layout()
    save_png(fig, path)


if __name__ == "__main__":
    main()
