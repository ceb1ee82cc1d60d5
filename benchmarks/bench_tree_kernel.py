"""Speed of the compiled gradient-boosting predictor (``agents.tree_kernel``) beside
scikit-learn's own ``predict_proba``, measured side by side in one run on a classifier of
the learned probe's shape (6 classes, the belief's width, 200 rounds, missing slots), for
one row (a probe's step) and for 40 rows (an evaluation batch). The two agree to 1e-12
(a test holds it); this measures only the time.

Writes ``benchmarks/results/tree-kernel.json``. Usage: ``python benchmarks/bench_tree_kernel.py
[--rounds N]``.
"""

from __future__ import annotations

import argparse
import pathlib
import time

import numpy as np
from results_file import write_results

OUT = pathlib.Path(__file__).parent / "results" / "tree-kernel.json"


def _best(fn, repeats: int) -> float:
    """The fastest of ``repeats`` calls [s]."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None) -> dict:
    from sklearn.ensemble import HistGradientBoostingClassifier

    from agents.probe_rl import BELIEF_SIZE
    from agents.tree_kernel import CompiledClassifier
    from pump_env.envs.probe import VERDICTS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=200, help="boosting rounds of the classifier timed")
    parser.add_argument("--json", default=str(OUT))
    args = parser.parse_args(argv)
    if args.rounds < 1:
        raise SystemExit(f"--rounds {args.rounds}: at least 1")
    rng = np.random.default_rng(0)
    x = rng.normal(size=(6000, BELIEF_SIZE))
    y = np.argmax(x[:, :len(VERDICTS)] + 0.5 * rng.normal(size=(6000, len(VERDICTS))), axis=1)
    x[rng.random(x.shape) < 0.5] = np.nan
    model = HistGradientBoostingClassifier(max_iter=args.rounds, early_stopping=False, random_state=0).fit(x, y)
    fast = CompiledClassifier(model)
    rows = {}
    for n in (1, 40):
        batch = x[:n]
        fast.predict_proba(batch)  # compiled before timing
        sk, compiled = _best(lambda: model.predict_proba(batch), 20), _best(lambda: fast.predict_proba(batch), 200)
        rows[str(n)] = {"scikit_learn_s": sk, "compiled_s": compiled, "ratio": sk / compiled}
        print(f"{n} row(s): scikit-learn {1e3 * sk:.2f} ms, compiled {1e6 * compiled:.1f} µs, {sk / compiled:.0f}x")
    result = {"classes": len(VERDICTS), "features": BELIEF_SIZE, "rounds": args.rounds,
              "trees": len(model._predictors) * len(VERDICTS), "rows": rows}
    write_results(args.json, result)
    return result


if __name__ == "__main__":
    main()
