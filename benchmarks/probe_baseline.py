"""The fixed-sequence baseline of ``PumpHealth/Probe-v0`` (:mod:`agents.probe`): trained on
one seed block of ground tests, its size chosen on a second (``val``), scored once on a
third (``test``), with 95 % intervals: accuracy (Wilson), balanced accuracy (stratified
bootstrap) and the cost-adjusted score, the mean episode return (verdict ±1 plus the
test's time and excursion costs; episode bootstrap). Nothing is chosen on ``test``.

Writes ``benchmarks/results/probe-fixed.json`` (atomically), which a test holds the
README's Probe paragraph to.

Usage: ``python benchmarks/probe_baseline.py [--train N] [--val N] [--test N] [--workers N]``
"""

from __future__ import annotations

import argparse
import multiprocessing
import pathlib

import numpy as np
from results_file import write_results
from tqdm import tqdm

#: Each split's seed block (ground tests are :func:`pump_env.envs.probe.ground_test` of a seed).
BLOCKS = {"train": 0, "val": 1_000_000, "test": 2_000_000}
#: The classifier sizes tried on ``val`` (boosting rounds).
SIZES = (50, 100, 200, 400)
OUT = pathlib.Path(__file__).parent / "results" / "probe-fixed.json"


def _probe(seed: int):
    import gymnasium as gym

    import pump_env  # noqa: F401
    from agents.probe import run_probe
    from pump_env.envs import env_id
    from pump_env.envs.probe import ground_test

    env = gym.make(env_id("probe"))
    features, info = run_probe(env, seed=seed, options={"scenario": ground_test(seed)})
    return features, info["fault_class"], info["return"], info["excursions"]


def _split(name: str, count: int, workers: int):
    seeds = range(BLOCKS[name], BLOCKS[name] + count)
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        rows = list(tqdm(pool.imap(_probe, seeds, chunksize=8), total=count, desc=f"probing {name}"))
    features, classes, returns, excursions = (np.array(c) for c in zip(*rows))
    return features, classes, returns, excursions


def confusion(classes: np.ndarray, verdicts: np.ndarray) -> np.ndarray:
    """The confusion matrix (true class by row, verdict by column)."""
    from pump_env.envs.probe import VERDICTS

    m = np.zeros((len(VERDICTS), len(VERDICTS)), dtype=np.int64)
    np.add.at(m, (np.asarray(classes), np.asarray(verdicts)), 1)
    return m


def balanced(m: np.ndarray) -> float:
    """Balanced accuracy of a confusion matrix: the mean recall over the classes present."""
    rows = m.sum(axis=1)
    return float(np.mean(np.diag(m)[rows > 0] / rows[rows > 0]))


def scores(classes, verdicts, probe_return, excursions) -> dict:
    """A split's scores with 95 % intervals from each test's class, verdict, return before
    the verdict (test time and excursion costs) and excursion steps: accuracy (Wilson),
    balanced accuracy (stratified bootstrap), the mean return with the verdict's ±1 (the
    cost-adjusted score; episode bootstrap), recall per class and the confusion matrix."""
    from pump_env.benchmark.intervals import balanced_accuracy, cluster_ratio, wilson
    from pump_env.envs.probe import VERDICTS

    classes, verdicts = np.asarray(classes), np.asarray(verdicts)
    m = confusion(classes, verdicts)
    right = verdicts == classes
    returns = np.asarray(probe_return, dtype=np.float64) + np.where(right, 1.0, -1.0)
    return {"accuracy": float(right.mean()), "accuracy_interval": wilson(int(right.sum()), right.size),
            "balanced_accuracy": balanced(m), "balanced_accuracy_interval": balanced_accuracy(m),
            "mean_return": float(returns.mean()),
            "mean_return_interval": cluster_ratio(returns[:, None], np.ones((returns.size, 1))),
            "excursions_per_test": float(np.mean(excursions)),
            "recall": {VERDICTS[k]: float(m[k, k] / m[k].sum()) for k in range(len(VERDICTS)) if m[k].sum()},
            "confusion": m.tolist()}


def main(argv=None) -> dict:
    from agents.probe import SEQUENCE, fit_classifier
    from pump_env.envs.probe import DECISION_DT, VERDICTS
    from pump_env.versions import MODEL_VERSION

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train", type=int, default=1200)
    parser.add_argument("--val", type=int, default=300)
    parser.add_argument("--test", type=int, default=600)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", default=str(OUT))
    args = parser.parse_args(argv)
    for name in ("train", "val", "test", "workers"):
        if getattr(args, name) < 1:
            raise SystemExit(f"--{name} {getattr(args, name)}: at least 1")

    data = {name: _split(name, getattr(args, name), args.workers) for name in ("train", "val", "test")}
    x, y = data["train"][:2]

    def on_val(model) -> np.ndarray:
        return confusion(data["val"][1], model.predict(data["val"][0]))

    fits = {size: fit_classifier(x, y, size) for size in SIZES}
    chosen = max(SIZES, key=lambda size: balanced(on_val(fits[size])))
    model = fits[chosen]
    val = on_val(model)
    features, classes, probe_return, excursions = data["test"]
    probe_s = sum(n for _, n in SEQUENCE) * DECISION_DT
    result = {
        "model_version": MODEL_VERSION, "sizes_tried": list(SIZES), "size_chosen_on_val": chosen,
        "episodes": {"train": args.train, "val": args.val, "test": args.test},
        "probe_seconds": probe_s, "classes": list(VERDICTS),
        "val": {"balanced_accuracy": balanced(val), "confusion": val.tolist()},
        "test": scores(classes, model.predict(features), probe_return, excursions),
    }
    write_results(args.json, result)
    t = result["test"]
    print(f"size {chosen} (val balanced accuracy {result['val']['balanced_accuracy']:.3f}); test: accuracy "
          f"{t['accuracy']:.3f} {t['accuracy_interval']}, balanced {t['balanced_accuracy']:.3f} "
          f"{t['balanced_accuracy_interval']}, mean return {t['mean_return']:.3f} {t['mean_return_interval']}")
    return result


if __name__ == "__main__":
    main()
