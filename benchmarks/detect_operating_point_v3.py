"""Benchmark v3's Detect operating point for the features row, chosen on v3's ``val``
alone, and kept beside the model it was chosen for.

The features model (``benchmarks/models/features-retimed-v3.skops``) gives a fault
probability per 0.1 s window; the alarm follows :class:`agents.features.AlarmRule`. Every
rule of the grid (confidence 0.7 .. 0.995, persistence 1 .. 10 windows, release 0.5) is
replayed on the probabilities the agent computes on v3's recorded ``val`` (1000 one-minute
flights of the training envelope; false alarms over their own healthy time, as v3 scores
test) with the sweep of ``benchmarks/detect_operating_point.py`` (the same agent, runner
and metrics), and :func:`choose` picks the operating point: of the rules whose val false
alarms per flight hour keep within the benchmark's aim (0.1), the highest val detection
averaged over the fault kinds (v3's headline; ties: the stricter rule). Nothing of test,
of the fresh draw or of a shift split is read: v3's val flights hold enough healthy time
(about 11 hours) that the rate is a count, and the calibration flights v2 pooled are not
needed.

Writes ``benchmarks/results/detect-operating-point-v3.json`` (every rule's val numbers),
the chosen rule as ``MODEL.alarm.json`` (:data:`agents.features.ALARM_RULE_SUFFIX`: the
features agent reads it, and its digest joins the model's, so the rows it moves are
scored again by ``benchmarks/leaderboard_v3.py``), and ``docs/detect-v3-operating-point-val.png``.

Usage: ``python benchmarks/detect_operating_point_v3.py`` (about 5 minutes on 2 cores once
``val`` is recorded; it is recorded first if missing, as the v3 leaderboard records it).
"""

from __future__ import annotations

import json
import os
import pathlib
import sys

HERE = pathlib.Path(__file__).parent
sys.path.insert(0, str(HERE))

import detect_operating_point as sweep  # noqa: E402

MODEL = "benchmarks/models/features-retimed-v3.skops"
SUITE = "detect-v3"
RESULT = HERE / "results" / "detect-operating-point-v3.json"
FIGURE = HERE.parent / "docs" / "detect-v3-operating-point-val.png"
#: Every rule of the grid is a candidate: no test curve of v3 was in view when it was set.
GRID = [(c, k) for c in sweep.CONFIDENCES for k in sweep.PERSISTENCES]


def choose(rows: list[dict], aim: float = sweep.AIM[0]) -> dict:
    """The operating point: of ``rows`` whose val false alarms per flight hour are at most
    ``aim``, the highest val detection averaged over kinds (ties: the higher confidence,
    then the longer persistence)."""
    eligible = [r for r in rows if r["val_false_alarms_per_fh"] <= aim]
    if not eligible:
        raise RuntimeError(f"no rule of the grid keeps val's false alarms within {aim} per flight hour: "
                           "widen the grid (detect_operating_point.CONFIDENCES)")
    return max(eligible, key=lambda r: (r["val_detection"], r["confidence"], r["persistence"]))


def rows_of(scored: list[dict]) -> list[dict]:
    """One row per rule of :data:`GRID` from its val metrics."""
    return [{"confidence": c, "persistence": k, "val_detection": m["detection_rate_mean_over_kinds"],
             "val_detection_pooled": m["event_detection_rate"], "val_false_alarms": m["false_alarms"],
             "val_false_alarms_per_fh": m["false_alarms_per_flight_hour"]}
            for (c, k), m in zip(GRID, scored)]


def _write(path: pathlib.Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def main(argv=None) -> dict:
    import leaderboard_v3 as v3

    from agents.features import ALARM_RULE_SUFFIX
    from pump_env.benchmark.suites import suite as get_suite
    from pump_env.versions import MODEL_VERSION

    v3.train(f"features={MODEL}")  # only if missing
    v3.record_split("val")
    suite = get_suite(SUITE)
    episodes = sweep.probe_cached(suite.split("val"), "val", f"{v3.data_file('val')}::val", suite_name=SUITE,
                                  model=MODEL, cache_dir=v3.DATA)
    scored = sweep.score_rules(episodes, GRID)
    rows = rows_of(scored)
    chosen = choose(rows)
    hours = scored[0]["healthy_flight_hours"]
    for r in rows:
        print(f"confidence {r['confidence']:.3f} x {r['persistence']:2d}: val {r['val_detection']:.3f} over kinds "
              f"({r['val_detection_pooled']:.3f} pooled), {r['val_false_alarms']} false alarms "
              f"({r['val_false_alarms_per_fh']:.3f} per FH)")
    result = {"suite": SUITE, "suite_hash": suite.version_hash(), "model_version": MODEL_VERSION,
              "features_model_sha256": sweep.model_sha256(MODEL), "release": sweep.RELEASE,
              "val_episodes": len(episodes), "val_healthy_hours": hours, "aim_false_alarms_per_fh": sweep.AIM[0],
              "chosen": {"confidence": chosen["confidence"], "persistence": chosen["persistence"]},
              "chosen_val": chosen, "rows": rows}
    RESULT.parent.mkdir(exist_ok=True)
    _write(RESULT, json.dumps(result, indent=1))
    rule = {"detect": {"confidence": chosen["confidence"], "persistence": chosen["persistence"],
                       "release": sweep.RELEASE},
            "chosen_on": f"{SUITE} [{suite.version_hash()}] val, model version {MODEL_VERSION}, "
                         f"by benchmarks/detect_operating_point_v3.py (results: {RESULT.relative_to(HERE.parent)})"}
    _write(HERE.parent / (MODEL + ALARM_RULE_SUFFIX), json.dumps(rule, indent=1) + "\n")
    print(f"chosen: {sweep.rule(chosen)} (val {chosen['val_detection']:.3f} over kinds at "
          f"{chosen['val_false_alarms']} false alarms in {hours:.1f} healthy hours)")
    draw(result)
    return result


def draw(result: dict, path: pathlib.Path = FIGURE) -> None:
    """Val detection (mean over kinds) against val's false alarms per flight hour for every
    rule of the grid, one line per persistence, the chosen rule and the aim."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    floor = 0.03  # FA/FH plotted at this floor when none was raised (log axis)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    sweep.rule_lines(ax, result["rows"], "val_false_alarms_per_fh", "val_detection", floor,
                     lambda k: f"{k} window{'s' if k > 1 else ''}", style=".-")
    pick = result["chosen_val"]
    ax.plot(max(pick["val_false_alarms_per_fh"], floor), 100 * pick["val_detection"], "o", ms=9, mfc="none",
            mec="red", mew=2, label=f"chosen: {sweep.rule(pick)}")
    sweep.save_figure(fig, ax, path, floor,
                      f"val false alarms per flight hour over {result['val_healthy_hours']:.1f} healthy hours "
                      f"(none plotted at {floor})",
                      "val fault events detected within 5 s, mean over kinds [%]",
                      f"{result['suite']} [{result['suite_hash']}] val, model version {result['model_version']}: "
                      "features alarm rules", ncol=2)


if __name__ == "__main__":
    main()
