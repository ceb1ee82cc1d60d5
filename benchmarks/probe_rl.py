"""The learned probe of ``PumpHealth/Probe-v0`` (:mod:`agents.probe_rl`) beside the fixed
sequence (``benchmarks/probe_baseline.py``), from the same seed blocks.

1. The verdict classifier is fitted on the beliefs after every hold of random probes of
   ``train`` ground tests (``--random N`` of them), its size chosen on random probes of
   ``val``.
2. PPO (stable-baselines3, ``MlpPolicy``) learns the probing and stopping on ``train``
   ground tests, once per seed of ``--seeds``; each seed's policy is run on ``val``, and
   the seed with the highest val mean return is chosen.
3. The chosen policy is scored once on ``test`` (1200 ground tests), with the fixed
   sequence's scores and intervals (:func:`probe_baseline.scores`) and the mean test
   time; every seed's val return is kept, so the spread over seeds shows.

Nothing is chosen on ``test``. Writes ``benchmarks/results/probe-rl.json`` (atomically),
which a test holds the README's Probe paragraph to.

The defaults are the configuration chosen on val mean return over the first one tried,
``--timesteps 100000 --ent-coef 0.01 --seeds 0 1`` (its result kept as
``benchmarks/results/probe-rl-100k.json``, written with ``--json``): longer training with
more entropy, so that PPO finds the longer probes that pay.

Usage: ``python benchmarks/probe_rl.py [--random N] [--timesteps N] [--seeds S ...]
[--val N] [--test N] [--workers N]``
"""

from __future__ import annotations

import argparse
import multiprocessing
import pathlib

import numpy as np
from probe_baseline import BLOCKS, balanced, confusion, scores
from results_file import write_results
from tqdm import tqdm

#: The verdict classifier's sizes tried on ``val`` (boosting rounds).
SIZES = (100, 200, 400)
OUT = pathlib.Path(__file__).parent / "results" / "probe-rl.json"
FIGURE = pathlib.Path(__file__).parents[1] / "docs" / "probe-rl-episodes.png"
#: The ground tests the figure shows, one of each (a jam of pure stiction: the one a steady
#: load hides).
FIGURE_CLASSES = ("healthy", "stiction", "erosion", "cradle-friction")


def _random_probe(seed: int):
    import gymnasium as gym

    import pump_env  # noqa: F401
    from agents.probe_rl import belief_prefixes
    from pump_env.envs import env_id
    from pump_env.envs.probe import ground_test

    return belief_prefixes(gym.make(env_id("probe")).unwrapped, seed, options={"scenario": ground_test(seed)})


def _random_probes(block: str, count: int, workers: int):
    seeds = range(BLOCKS[block], BLOCKS[block] + count)
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        rows = list(tqdm(pool.imap(_random_probe, seeds, chunksize=16), total=count, desc=f"random probes, {block}"))
    return np.concatenate([r for r, _ in rows]), np.concatenate([np.full(len(r), c) for r, c in rows])


def _probe(env, policy, seed: int) -> tuple[dict, list[np.ndarray], float, int]:
    """Ground test ``seed`` probed on ``env`` (a :class:`agents.probe_rl.ProbeHoldEnv`) by
    ``policy`` (deterministic): the verdict's info, the observations of the first window and
    of every hold, and the return and excursion steps before the verdict."""
    from pump_env.envs.probe import ground_test

    obs, _ = env.reset(seed=0, options={"scenario": ground_test(seed)})
    windows, total, excursions = [env.windows], 0.0, 0
    while True:
        obs, reward, done, _, info = env.step(int(policy.predict(obs, deterministic=True)[0]))
        if "verdict" in info:
            return info, windows, total, excursions
        if done:
            raise RuntimeError(f"ground test {seed} ended without a verdict (solver failure?)")
        windows.append(env.windows)
        total += reward
        excursions += int(info["cost"] > 0)


def _run_policy(policy, classifier, seeds, desc: str):
    """Each ground test of ``seeds`` probed by ``policy``: per test its class, verdict,
    return before the verdict, excursion steps and test seconds (after the first window)."""
    from agents.probe_rl import HOLD_STEPS, ProbeHoldEnv
    from pump_env.envs.probe import DECISION_DT

    env = ProbeHoldEnv(classifier, seeds)
    rows = []
    for seed in tqdm(seeds, desc=desc):
        info, windows, total, excursions = _probe(env, policy, seed)
        rows.append((info["fault_class"], info["verdict"], total, excursions,
                     (len(windows) - 1) * HOLD_STEPS * DECISION_DT))
    return tuple(np.array(c) for c in zip(*rows))


def _trace(policy, classifier, seed: int) -> dict:
    """Ground test ``seed`` probed by ``policy``: its readings for the figure
    (:func:`pump_env.plotting.plot_probe_episodes`)."""
    from agents.probe_rl import ProbeHoldEnv
    from pump_env.envs.probe import VERDICTS
    from pump_env.sensors import CHANNELS

    info, windows, _, _ = _probe(ProbeHoldEnv(classifier, range(seed, seed + 1)), policy, seed)
    rows = np.concatenate([w.reshape(-1, w.shape[-1]) for w in windows])
    return {"t": (np.arange(len(rows)) + 1) / 1000.0, "opening": rows[:, -2],
            "p_out": rows[:, 0] * CHANNELS["p_out"].nominal,
            "title": f"{VERDICTS[info['fault_class']]} pump, verdict {VERDICTS[info['verdict']]} "
                     f"at {len(rows) / 1000.0:.1f} s"}


def draw(policy, classifier, seeds, path=FIGURE) -> None:
    """The policy's probes of the first ground test of each class in :data:`FIGURE_CLASSES`
    among ``seeds`` (a pure-stiction jam for jamming), side by side."""
    from faults import episode_class
    from pump_env.envs.probe import VERDICTS, ground_test
    from pump_env.plotting import plot_probe_episodes

    def kind(seed) -> str:
        scenario = ground_test(seed)
        name = VERDICTS[episode_class(scenario.fault_events(), scenario.duration)]
        jam = scenario.faults[0].episodes[0] if name == "jamming" else None
        return "stiction" if jam is not None and jam.obstruction == 0.0 else name

    kinds = {}
    for seed in seeds:
        kinds.setdefault(kind(seed), seed)
        if all(name in kinds for name in FIGURE_CLASSES):
            break
    picked = [kinds[name] for name in FIGURE_CLASSES if name in kinds]
    plot_probe_episodes([_trace(policy, classifier, s) for s in picked], path,
                        title="PumpHealth/Probe-v0: the learned probe (agents/probe_rl.py) on test ground tests")


def main(argv=None) -> dict:
    from stable_baselines3 import PPO

    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.probe_rl import ProbeHoldEnv, fit_verdict_classifier
    from agents.tree_kernel import CompiledClassifier
    from pump_env.versions import MODEL_VERSION

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=3000, help="random probes of train for the classifier")
    parser.add_argument("--random-val", type=int, default=600, help="random probes of val for its size")
    parser.add_argument("--timesteps", type=int, default=300_000, help="PPO holds per seed")
    parser.add_argument("--ent-coef", type=float, default=0.03, help="PPO's entropy bonus")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--val", type=int, default=600)
    parser.add_argument("--test", type=int, default=1200)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", default=str(OUT))
    args = parser.parse_args(argv)
    for name in ("random", "random_val", "timesteps", "val", "test", "workers"):
        if getattr(args, name) < 1:
            raise SystemExit(f"--{name.replace('_', '-')} {getattr(args, name)}: at least 1")

    x, y = _random_probes("train", args.random, args.workers)
    xv, yv = _random_probes("val", args.random_val, args.workers)
    fits = {n: fit_verdict_classifier(x, y, n) for n in SIZES}
    size = max(SIZES, key=lambda n: balanced(confusion(yv, fits[n].predict(xv))))
    classifier = CompiledClassifier(fits[size])

    train_seeds = range(BLOCKS["train"], BLOCKS["train"] + 1_000_000)
    val_seeds = range(BLOCKS["val"], BLOCKS["val"] + args.val)
    test_seeds = range(BLOCKS["test"], BLOCKS["test"] + args.test)
    per_seed, best = {}, None
    for seed in args.seeds:
        venv = DummyVecEnv([lambda: ProbeHoldEnv(classifier, train_seeds) for _ in range(8)])
        venv.seed(seed)
        model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, ent_coef=args.ent_coef, seed=seed, verbose=0, device="cpu")
        model.learn(args.timesteps, progress_bar=True)
        val = scores(*_run_policy(model, classifier, val_seeds, f"seed {seed} on val")[:4])
        per_seed[seed] = val["mean_return"]
        print(f"seed {seed}: val mean return {val['mean_return']:.3f}, accuracy {val['accuracy']:.3f}", flush=True)
        if best is None or val["mean_return"] > per_seed[best[0]]:
            best = (seed, model, val)
    seed, model, val = best
    classes, verdicts, probe_return, excursions, seconds = _run_policy(model, classifier, test_seeds, "test")
    result = {
        "model_version": MODEL_VERSION, "classifier_sizes_tried": list(SIZES), "classifier_size_chosen_on_val": size,
        "random_probes": {"train": args.random, "val": args.random_val}, "timesteps": args.timesteps,
        "ent_coef": args.ent_coef,
        "val_mean_return_per_seed": {str(k): v for k, v in per_seed.items()}, "seed_chosen_on_val": seed,
        "episodes": {"val": args.val, "test": args.test},
        "val": val,
        "test": {**scores(classes, verdicts, probe_return, excursions), "mean_test_seconds": float(seconds.mean())},
    }
    write_results(args.json, result)
    draw(model, classifier, test_seeds)
    t = result["test"]
    print(f"seed {seed} (val mean return {val['mean_return']:.3f}); test: accuracy {t['accuracy']:.3f} "
          f"{t['accuracy_interval']}, balanced {t['balanced_accuracy']:.3f} {t['balanced_accuracy_interval']}, "
          f"mean return {t['mean_return']:.3f} {t['mean_return_interval']}, {t['mean_test_seconds']:.1f} s per test")
    return result


if __name__ == "__main__":
    main()
