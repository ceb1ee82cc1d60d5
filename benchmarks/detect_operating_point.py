"""Detect's operating point for the features baseline, chosen without the test splits,
and its whole detection / false-alarm curve.

The features model gives a probability of a fault per 0.1 s window; the alarm follows
:class:`agents.features.AlarmRule` (up after ``persistence`` windows at or above
``confidence``, down after as many below 0.5). Each rule of a grid is replayed on the
probabilities the agent computes, episode by episode, exactly as ``pump-env evaluate``
would run it (the same :class:`agents.features.FeatureAgent`, the same runner), and
scored by the benchmark's own :func:`pump_env.benchmark.metrics.score_alarms`, on:

* ``val`` (200 one-minute episodes of the training families, 2 healthy hours): event
  detection and false alarms;
* ``calibration``: healthy hour-long ``flight`` missions (a training family; seeds
  600 000.., in no suite split, 20 hours), and ``calibration-retimed``: as many of them
  with their load edges re-timed as the Detect model's training re-timed them
  (:class:`agents.augment.RetimedEdges`; seeds 610 000..): false alarms over enough hours
  that the aim's rate is a count of alarms (four in the 42 pooled hours), which val's 2
  healthy hours are not (one alarm in them is 0.5 per hour);
* ``test`` and ``healthy-hours`` (the held-out profile): the curve shown in the figure,
  never used to choose.

Both val and calibration choose the rule (:func:`choose`): the highest val detection
whose false alarms, pooled over val's and the calibration flights' healthy hours, stay
within the aim's rate (0.1 per flight hour), of confidence 0.80..0.96 and persistence
1..8. The grid and the candidates are a free choice, made partly with an earlier model's
test curve in view (its 0.88 level; the single-window candidates): the summary keeps the
rule chosen among 3 windows or more beside the one chosen.

``agents.features.DETECT_*`` must be the chosen rule (a test holds them to the results
file). The probed probabilities are kept in ``benchmarks/data/probe-*.npz`` while the
features model, the model version, the features agent's version and the split stay the same.

Usage: ``python benchmarks/detect_operating_point.py [--hours N]`` (writes
``benchmarks/results/detect-operating-point.json`` and ``docs/detect-operating-curve.png``;
about 45 minutes on 2 cores from a fresh checkout, of which recording the splits is 15; the
recorded splits and the features model are made first if missing, as
``benchmarks/leaderboard.py`` makes them).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).parent
sys.path.insert(0, str(HERE))

from results_file import save_png  # noqa: E402

#: The rule grid: confidence x persistence (release 0.5).
CONFIDENCES = (0.7, 0.75, 0.8, 0.85, 0.88, 0.9, 0.92, 0.94, 0.95, 0.96, 0.97, 0.98, 0.99, 0.995)
PERSISTENCES = tuple(range(1, 11))
RELEASE = 0.5
#: The rules the operating point is chosen from (confidence 0.80..0.96, persistence 1..8).
CANDIDATES = {(c, k) for c in CONFIDENCES if 0.8 <= c <= 0.96 for k in range(1, 9)}
#: The Detect aim of the benchmark: 90 % of fault events at <= 0.1 false alarms/FH.
AIM = (0.1, 0.9)
MODEL = "benchmarks/models/features-retimed-v2.skops"
RESULT = HERE / "results" / "detect-operating-point.json"
FIGURE = HERE.parent / "docs" / "detect-operating-curve.png"


class Probe:
    """The features agent's fault probability per window (with ``classes``: its class
    probabilities), recorded per step (``t``, ``p``: one row of all sub-envs per call); it
    never acts (no alarm on Detect, no declaration on Diagnose)."""

    def __init__(self, agent, classes: bool = False):
        self.agent, self.classes = agent, classes
        self.t, self.p = [], []

    def act(self, obs, info):
        from agents.features import fault_probability

        p = self.agent.probabilities(obs, info)
        self.t.append(np.asarray(info["t"], dtype=np.float64).copy())
        self.p.append(p if self.classes else fault_probability(p, self.agent.clf.classes_))
        return np.zeros(obs.shape[0], dtype=np.int64)


def probe_split(split_obj, split_name: str, episodes, num_envs: int = 40, suite_name: str = "detect-v2",
                model: str = MODEL, classes: bool = False):
    """Per episode of a split of ``suite_name``: (scenario record, decision times (T,),
    fault probability (T,), or with ``classes`` the class probabilities (T, classes) in the
    order of the classifier's ``classes_``), from one run of the features agent with
    ``model`` through the benchmark's runner."""
    from agents.features import FeatureAgent
    from pump_env.benchmark.runner import drive, make_vector_env
    from pump_env.benchmark.suites import suite as get_suite

    suite = get_suite(suite_name)
    agent = FeatureAgent(suite.env_id, str(HERE.parent / model))
    probe = Probe(agent, classes)
    seeds = list(split_obj.seeds)
    n = max(1, min(num_envs, len(seeds)))
    venv = make_vector_env(suite, split_obj, n, episodes)
    scenarios = []
    drive(venv, probe, seeds, lambda first, obs, info: scenarios.extend(
        info["scenario"][:min(n, len(seeds) - first)]), lambda *a: None)
    t, p = np.array(probe.t), np.array(probe.p)  # (calls, n): one chunk of episodes after another
    starts = np.flatnonzero(t[:, 0] <= 0.15)  # a chunk begins where its first decision is
    if len(starts) != -(-len(seeds) // n) or not (t == t[:, :1]).all():
        raise RuntimeError(f"{split_name}: the sub-envs did not run their episodes in step "
                           "(an episode ended early?); the probe needs whole episodes")
    out = []
    for first, a, b in zip(range(0, len(seeds), n), starts, np.r_[starts[1:], len(t)]):
        for i in range(min(n, len(seeds) - first)):
            out.append((scenarios[first + i], t[a:b, i], p[a:b, i]))
    print(f"{split_name}: {len(out)} episodes probed")
    return out


def model_sha256(model: str = MODEL) -> str:
    """The SHA-256 of the features model file the sweep scores."""
    from pump_env.versions import file_sha256

    return file_sha256(HERE.parent / model)


def probe_cached(split_obj, split_name: str, episodes, num_envs: int = 40, suite_name: str = "detect-v2",
                 model: str = MODEL, cache_dir: pathlib.Path = HERE / "data", classes: bool = False):
    """:func:`probe_split`, kept in ``cache_dir`` (beside the recorded splits, as
    ``probe-SPLIT_NAME.npz``) and read back while the features model file, the model
    version, the features agent's version, the split and what is kept are the same."""
    import sklearn

    from agents.features import FeatureAgent
    from pump_env.versions import MODEL_VERSION

    what = [split_obj.config.asdict(), split_obj.first_seed, split_obj.count, list(split_obj.channels),
            sklearn.__version__, MODEL_VERSION, FeatureAgent.version] + (["classes", suite_name] if classes else [])
    key = model_sha256(model)[:12] + hashlib.sha256(json.dumps(what).encode()).hexdigest()[:12]
    cache = cache_dir / f"probe-{split_name}.npz"
    if cache.exists():
        with np.load(cache) as f:
            if str(f["key"]) == key:
                t, p = f["t"], f["p"]
                scenarios = json.loads(str(f["scenarios"]))
                return [(sc, t[j], p[j]) for j, sc in enumerate(scenarios)]
    out = probe_split(split_obj, split_name, episodes, num_envs, suite_name, model, classes)
    cache.parent.mkdir(exist_ok=True)
    tmp = cache.with_name(f".{cache.stem}.{os.getpid()}.npz")
    np.savez(tmp, key=np.str_(key), t=np.stack([e[1] for e in out]), p=np.stack([e[2] for e in out]),
             scenarios=np.str_(json.dumps([e[0] for e in out])))
    os.replace(tmp, cache)
    return out


def score_rules(episodes, rules) -> list[dict]:
    """The benchmark's Detect metrics of each (confidence, persistence) of ``rules`` on
    probed episodes (all of one length, as a split's are), with benchmark v3's headline,
    the detection rate averaged over the fault kinds present
    (``detection_rate_mean_over_kinds``)."""
    from agents.alarms import episode_starts
    from agents.features import AlarmRule
    from pump_env.benchmark.metrics import detection_metrics
    from pump_env.benchmark.runner import detection_outcomes

    if len({e[1].size for e in episodes}) != 1:
        raise ValueError("probed episodes of one split must have one length")
    t = np.stack([e[1] for e in episodes], axis=1)  # (steps, episodes)
    p = np.stack([e[2] for e in episodes], axis=1)
    scenarios = [e[0] for e in episodes]
    results = []
    for confidence, persistence in rules:
        rule = AlarmRule(confidence, persistence, RELEASE)
        up = np.array([rule.update(p[k], episode_starts({"t": t[k]})) for k in range(t.shape[0])])
        raised = up & ~np.r_[np.zeros((1, up.shape[1]), dtype=bool), up[:-1]]
        outcomes = detection_outcomes([{"alarms": list(t[raised[:, j], j]), "t": float(sc["duration"])}
                                       for j, sc in enumerate(scenarios)], scenarios)
        results.append({**detection_metrics(outcomes), "detection_rate_mean_over_kinds": mean_over_kinds(outcomes)})
    return results


def mean_over_kinds(outcomes: list[dict]) -> float:
    """The event detection rate of each fault kind present, averaged over the kinds
    (benchmark v3's Detect headline), from per-episode outcomes that name their kinds."""
    hits, totals = {}, {}
    for o in outcomes:
        for kind, detected in zip(o["event_kinds"], o["event_detected"]):
            hits[kind] = hits.get(kind, 0) + int(detected)
            totals[kind] = totals.get(kind, 0) + 1
    return float(np.mean([hits[k] / totals[k] for k in totals])) if totals else float("nan")


#: The calibration flights: name -> first seed (each ``--hours`` healthy hour-long missions).
CALIBRATIONS = {"calibration": 600_000, "calibration-retimed": 610_000}


def calibration_split(hours: int, name: str = "calibration"):
    """Healthy hour-long flights of the ``flight`` training family, outside every suite
    split (``calibration-retimed``: their load edges re-timed, :mod:`agents.augment`)."""
    from agents.augment import retimed
    from pump_env.benchmark.suites import MONITOR_CHANNELS, Split
    from pump_env.sampler import SamplerConfig

    config = SamplerConfig(duration=3600.0, families=("flight",), p_healthy=1.0)
    if name == "calibration-retimed":
        config = retimed(config)
    return Split(config, CALIBRATIONS[name], hours, MONITOR_CHANNELS)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=int, default=20, help="calibration flight hours (one per mission)")
    args = parser.parse_args(argv)
    import leaderboard as lb
    from pump_env.benchmark.suites import suite as get_suite
    from pump_env.versions import MODEL_VERSION

    lb.train_model(f"features={MODEL}")
    suite = get_suite("detect-v2")
    probed = {}
    for name in ("val", "test", "healthy-hours"):
        lb.record_split(name)
        probed[name] = probe_cached(suite.split(name), name, f"{lb.data_file(name)}::{name}")
    for name in CALIBRATIONS:
        probed[name] = probe_cached(calibration_split(args.hours, name), name, None, num_envs=args.hours)
    grid = [(c, k) for c in CONFIDENCES for k in PERSISTENCES]
    scored = {s: score_rules(eps, grid) for s, eps in probed.items()}
    rows = []
    for j, (c, k) in enumerate(grid):
        m = {s: scored[s][j] for s in probed}
        rows.append({"confidence": c, "persistence": k,
                     "val_detection": m["val"]["event_detection_rate"],
                     "val_false_alarms": m["val"]["false_alarms"],
                     **{f"{name.replace('-', '_')}_false_alarms_per_fh": m[name]["false_alarms_per_flight_hour"]
                        for name in CALIBRATIONS},
                     "pooled_false_alarms_per_fh": pooled_rate(m["val"], *(m[name] for name in CALIBRATIONS)),
                     "test_detection": m["test"]["event_detection_rate"],
                     "healthy_hours_false_alarms_per_fh": m["healthy-hours"]["false_alarms_per_flight_hour"]})
        r = rows[-1]
        print(f"confidence {c:.3f} x {k:2d}: val {r['val_detection']:.3f} ({r['val_false_alarms']} false), "
              f"calibration {r['calibration_false_alarms_per_fh']:.3f} and "
              f"{r['calibration_retimed_false_alarms_per_fh']:.3f} FA/FH (pooled "
              f"{r['pooled_false_alarms_per_fh']:.3f}) | test {r['test_detection']:.3f}, "
              f"healthy hours {r['healthy_hours_false_alarms_per_fh']:.3f} FA/FH")
    chosen = choose(rows)
    result = {"suite_hash": suite.version_hash(), "model_version": MODEL_VERSION,
              "features_model_sha256": model_sha256(),
              "calibration_hours": args.hours, "release": RELEASE,
              "val_healthy_hours": scored["val"][0]["healthy_flight_hours"],
              "calibration_healthy_hours": {name: scored[name][0]["healthy_flight_hours"] for name in CALIBRATIONS},
              "chosen": {"confidence": chosen["confidence"], "persistence": chosen["persistence"]},
              "summary": summary(rows, chosen, scored["val"][0]["healthy_flight_hours"],
                                 sum(scored[name][0]["healthy_flight_hours"] for name in CALIBRATIONS)),
              "rows": rows}
    RESULT.parent.mkdir(exist_ok=True)
    tmp = RESULT.with_name(f".{RESULT.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(result, indent=1))
    tmp.replace(RESULT)
    print(f"chosen: confidence {chosen['confidence']}, persistence {chosen['persistence']} "
          f"(val {chosen['val_detection']:.3f}; test {chosen['test_detection']:.3f} at "
          f"{chosen['healthy_hours_false_alarms_per_fh']:.3f} FA/FH over the healthy hours)")
    draw(result)
    return result


def pooled_rate(*metrics: dict) -> float:
    """False alarms per flight hour over the healthy hours of val and the calibration
    flights together (the Detect metrics of each)."""
    return sum(m["false_alarms"] for m in metrics) / sum(m["healthy_flight_hours"] for m in metrics)


def summary(rows: list[dict], chosen: dict, val_hours: float, calibration_hours: float) -> dict:
    """What the README quotes, formatted as it quotes it: the grid; the chosen rule on val
    and test, its pooled false-alarm rate and the healthy hours that pool; the best test
    detection of any rule at the aim's false-alarm rate (chosen on test, so an upper bound
    of this model with this rule); the rule the choice would be without the calibration
    hours (no val false alarm at all, as val's 2 hours alone allow) and its pooled rate;
    the rule it would be among persistent rules only (3 windows or more)."""
    from leaderboard import pct

    at_aim = [r for r in rows if r["healthy_hours_false_alarms_per_fh"] <= AIM[0]]
    best = max(at_aim, key=lambda r: (r["test_detection"], -r["healthy_hours_false_alarms_per_fh"]))
    val_only = choose(rows, lambda r: r["val_false_alarms"] == 0)
    persistent = choose(rows, lambda r: r["persistence"] >= 3 and r["pooled_false_alarms_per_fh"] <= AIM[0])

    def quoted(r: dict) -> dict:
        return {"rule": rule(r), "val": pct(r["val_detection"]),
                "test": pct(r["test_detection"]),
                "false_alarms_per_fh": f"{r['healthy_hours_false_alarms_per_fh']:.2f}"}

    return {
        "grid": f"confidence {min(CONFIDENCES):g} .. {max(CONFIDENCES):g}, "
                f"{min(PERSISTENCES)} .. {max(PERSISTENCES)} windows",
        "candidates": f"confidence {min(c for c, _ in CANDIDATES):.2f} .. {max(c for c, _ in CANDIDATES):.2f}, "
                      f"{min(k for _, k in CANDIDATES)} .. {max(k for _, k in CANDIDATES)} windows",
        "pooled_hours": f"{val_hours + calibration_hours:.0f}",
        "chosen": {**quoted(chosen), "val_false_alarms": chosen["val_false_alarms"],
                   "pooled_false_alarms_per_fh": f"{chosen['pooled_false_alarms_per_fh']:.3f}"},
        "without_calibration": {**quoted(val_only),
                                "pooled_false_alarms_per_fh": f"{val_only['pooled_false_alarms_per_fh']:.3f}"},
        "persistent_only": quoted(persistent),
        "best_at_aim": {"rule": rule(best),
                        "test": pct(best["test_detection"]),
                        "false_alarms_per_fh": f"{best['healthy_hours_false_alarms_per_fh']:.3f}"},
    }


def rule(r: dict) -> str:
    """A rule as the README writes it: "0.88 for 3 windows", "0.96 for 1 window"."""
    return f"{r['confidence']:g} for {r['persistence']} window{'s' if r['persistence'] != 1 else ''}"


def choose(rows: list[dict], allowed=lambda r: r["pooled_false_alarms_per_fh"] <= AIM[0]) -> dict:
    """Detect's operating point: of the :data:`CANDIDATES` whose false alarms are
    ``allowed`` (by default: pooled over val's and the calibration flights' healthy hours,
    within the aim's rate), the highest val event detection (ties: the stricter rule)."""
    eligible = [r for r in rows if (r["confidence"], r["persistence"]) in CANDIDATES and allowed(r)]
    if not eligible:
        raise RuntimeError("no candidate rule is allowed (by default: none keeps within the aim's "
                           "false-alarm rate): widen CANDIDATES")
    return max(eligible, key=lambda r: (r["val_detection"], r["confidence"], r["persistence"]))


def draw(result: dict, path: pathlib.Path = FIGURE) -> None:
    """Test-split event detection against the false-alarm rate over the healthy hours for
    every rule of the grid (one line per persistence), the chosen rule, the other Detect
    rows of the leaderboard and the aim."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import leaderboard as lb

    floor = 0.01  # FA/FH plotted at this floor when none was raised (log axis)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    rows = result["rows"]
    rule_lines(ax, rows, "healthy_hours_false_alarms_per_fh", "test_detection", floor,
               lambda k: f"features, {k} window{'s' if k > 1 else ''}" if k in (1, 3, 5, 10) else None)
    pick = next(r for r in rows if r["confidence"] == result["chosen"]["confidence"]
                and r["persistence"] == result["chosen"]["persistence"])
    ax.plot(max(pick["healthy_hours_false_alarms_per_fh"], floor), 100 * pick["test_detection"], "o",
            ms=9, mfc="none", mec="red", mew=2, label="features, rule chosen on val and calibration")
    for suite, agent in lb.ROWS:
        if suite != "detect-v2" or lb.tag(agent) in ("never", "features"):
            continue
        test, hours = (lb.score_row(suite, agent, split, table_only=True) for split in ("test", "healthy-hours"))
        if test is not None and hours is not None:
            ax.plot(max(hours["metrics"]["false_alarms_per_flight_hour"], floor),
                    100 * test["metrics"]["event_detection_rate"], "s", ms=6, label=lb.tag(agent))
    save_figure(fig, ax, path, floor,
                f"false alarms per flight hour over the healthy-hours split (none plotted at {floor})",
                "test fault events detected within 5 s [%]",
                f"detect-v2 [{result['suite_hash']}], model version {result['model_version']}: operating points")


def rule_lines(ax, rows: list[dict], x_key: str, y_key: str, floor: float, label, style: str = "-") -> None:
    """One line per persistence of the grid's rules (over confidence): ``rows[y_key]`` (a
    share, drawn in %) against ``rows[x_key]`` (false alarms per flight hour, drawn at
    ``floor`` where none was raised); ``label(persistence)`` names a line (None: unnamed)."""
    import matplotlib.pyplot as plt

    for k in sorted({r["persistence"] for r in rows}):
        line = sorted((r for r in rows if r["persistence"] == k), key=lambda r: r["confidence"])
        ax.plot([max(r[x_key], floor) for r in line], [100 * r[y_key] for r in line], style, lw=0.8, ms=3,
                color=plt.cm.viridis(k / 11), label=label(k))


def save_figure(fig, ax, path: pathlib.Path, floor: float, xlabel: str, ylabel: str, title: str,
                ncol: int = 1) -> None:
    """A rule sweep's figure finished (the aim's region, the log false-alarm axis from
    ``floor`` / 2, labels, grid, legend) and written to ``path`` atomically."""
    import matplotlib.pyplot as plt

    ax.axvspan(floor / 2, AIM[0], ymin=AIM[1], ymax=1.0, color="green", alpha=0.15, label="aim")
    ax.set_xscale("log")
    ax.set_xlim(floor / 2, 100)
    ax.set_ylim(0, 100)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right", ncol=ncol)
    fig.tight_layout()
    save_png(fig, path)


if __name__ == "__main__":
    main()
