"""The PPO-on-features baselines' training seed, chosen on val, and the spread between seeds.

One PPO run is not a bar: the same ``pump-env train ppo`` command with another ``--seed``
(which also draws other training episodes) gives a policy that can be much better or worse.
This script trains each PPO-on-features model of ``benchmarks/leaderboard.py``'s
``TRAINING`` once per seed of :data:`CHOSEN_BY` (its own command, ``--seed`` replaced), scores
every candidate on ``val`` and ``test`` with the leaderboard's own evaluation (the recorded
splits replayed), and chooses on val only:

* Diagnose: the highest val balanced accuracy (the suite's headline);
* Detect: the highest val mean return of the env's own reward (which equals the metric:
  a detection pays up to 1, a false alarm and a miss cost 1 each), as its false-alarm cost
  was chosen.

The chosen seed must be the one ``TRAINING`` gives (a test holds them together); the test
numbers of the other seeds are the spread, reported, never used to choose. Candidates and
their results live in ``benchmarks/data/ppo-seeds/`` (not committed; kept while their
command, the model hash and the suite hash are the same); the chosen one is copied to
``benchmarks/models/`` (with its ``.features.npz``) unless the committed model is already
it. Results: ``benchmarks/results/ppo-seeds.json`` (with a formatted ``summary`` the
README quotes).

Usage: ``python benchmarks/ppo_seeds.py [--only NAME ...]`` (about 12 minutes per Detect
candidate and 9 per Diagnose candidate to train on 2 cores, a few minutes each to score).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pathlib
import shutil
import sys

HERE = pathlib.Path(__file__).parent
sys.path.insert(0, str(HERE))

#: The models chosen this way: their suite, what chooses among seeds on val, the seeds tried.
CHOSEN_BY = {"ppo-features-detect-v2.zip": ("detect-v2", "mean_return", (0, 1)),
             "ppo-features-diagnose-v2.zip": ("diagnose-v2", "balanced_accuracy", (0, 1, 2))}
CANDIDATES = HERE / "data" / "ppo-seeds"
RESULT = HERE / "results" / "ppo-seeds.json"


def with_seed(command: list[str], seed: int) -> list[str]:
    """A ``pump-env train`` command with its ``--seed`` set to ``seed``."""
    out = list(command)
    if "--seed" in out:
        out[out.index("--seed") + 1] = str(seed)
    else:
        out += ["--seed", str(seed)]
    return out


def seed_of(command: list[str]) -> int:
    """The ``--seed`` of a ``pump-env train`` command (0 when not given, the CLI default)."""
    return int(command[command.index("--seed") + 1]) if "--seed" in command else 0


def _key(command: list[str]) -> str:
    from pump_env.benchmark.model_hash import model_hash

    return hashlib.sha256(json.dumps([command, model_hash()]).encode()).hexdigest()[:16]


def candidate(name: str, seed: int, lb) -> pathlib.Path:
    """The model ``name`` trained with ``seed`` (trained unless already there for the same
    command and model hash); the features model it reads is copied beside it."""
    from agents.rl import sidecar

    command = with_seed(lb.TRAINING[name], seed)
    path = CANDIDATES / f"{pathlib.Path(name).stem}-seed{seed}.zip"
    stamp = path.with_name(path.name + ".key")
    features = pathlib.Path(command[command.index("--features") + 1])
    CANDIDATES.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(HERE.parent / features, CANDIDATES / features.name)
    if path.exists() and stamp.exists() and stamp.read_text() == _key(command):
        return path
    lb.train_model(f"x={lb.NEEDS[name]}")
    print(f"$ {lb._command(command + ['--out', str(path.relative_to(HERE.parent))])}")
    lb.pump_env(command + ["--out", str(path)])
    if not sidecar(path).exists():
        raise RuntimeError(f"{path}: trained without its features sidecar")
    stamp.write_text(_key(command))
    return path


def score(suite: str, path: pathlib.Path, split: str, lb) -> dict:
    """The runner's metrics of the candidate at ``path`` on a recorded split (kept beside it
    while the model hash and the suite hash are the same)."""
    out = path.with_name(f"{path.stem}-{split}.json")
    if not lb._fresh(out, lb.get_suite(suite).version_hash()):
        lb.record_split(split)
        lb.pump_env(lb._evaluate_args(suite, f"ppo={path}", split, out))
    return json.loads(out.read_text())["metrics"]


def choose(per_seed: dict[int, dict], criterion: str) -> int:
    """The seed whose val ``criterion`` is highest (the lowest such seed on a tie)."""
    return max(sorted(per_seed), key=lambda s: per_seed[s]["val"][criterion])


def _same_file(a: pathlib.Path, b: pathlib.Path) -> bool:
    return b.exists() and a.read_bytes() == b.read_bytes()


def summary_of(name: str, per_seed: dict[int, dict], chosen: int) -> dict:
    """The numbers the README quotes, formatted as it prints them."""
    if name.startswith("ppo-features-detect"):
        def cell(m):
            return {"detection": f"{100 * m['event_detection_rate']:.0f} %",
                    "false_alarms_per_fh": f"{m['false_alarms_per_flight_hour']:.2f}",
                    "return": f"{m['mean_return']:.2f}"}
    else:
        def cell(m):
            return {"balanced_accuracy": f"{m['balanced_accuracy']:.2f}", "macro_f1": f"{m['macro_f1']:.2f}"}
    return {"chosen_seed": chosen,
            "seeds": {str(s): {split: cell(per_seed[s][split]) for split in ("val", "test")} for s in per_seed}}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=(), help="model names (default: both)")
    args = parser.parse_args(argv)
    import leaderboard as lb
    from agents.rl import sidecar
    from pump_env.benchmark.model_hash import model_hash

    previous = json.loads(RESULT.read_text()) if RESULT.exists() else {}
    result = {"model_hash": model_hash(), "models": previous.get("models", {})}
    for name, (suite, criterion, seeds) in CHOSEN_BY.items():
        if args.only and name not in args.only:
            continue
        per_seed = {}
        for seed in seeds:
            path = candidate(name, seed, lb)
            per_seed[seed] = {split: score(suite, path, split, lb) for split in ("val", "test")}
            print(f"{name} seed {seed}: val {criterion} {per_seed[seed]['val'][criterion]:.3f}")
        chosen = choose(per_seed, criterion)
        best = CANDIDATES / f"{pathlib.Path(name).stem}-seed{chosen}.zip"
        target = lb.MODELS / name
        if not (_same_file(best, target) and _same_file(sidecar(best), sidecar(target))):
            for src, dst in ((sidecar(best), sidecar(target)), (best, target)):
                tmp = dst.with_name(f".{dst.name}.{os.getpid()}.tmp")
                shutil.copyfile(src, tmp)
                os.replace(tmp, dst)
            print(f"copied seed {chosen} to {target}: re-score its rows with benchmarks/leaderboard.py")
        if seed_of(lb.TRAINING[name]) != chosen:
            print(f"set --seed {chosen} in leaderboard.TRAINING[{name!r}]")
        keep = ("balanced_accuracy", "macro_f1", "event_detection_rate", "false_alarms_per_flight_hour",
                "mean_return")
        result["models"][name] = {
            "suite": suite, "criterion": f"val {criterion}", "chosen_seed": chosen,
            "per_seed": {str(s): {sp: {k: m[sp][k] for k in keep if k in m[sp]} for sp in m}
                         for s, m in per_seed.items()},
            "summary": summary_of(name, per_seed, chosen)}
    RESULT.parent.mkdir(exist_ok=True)
    tmp = RESULT.with_name(f".{RESULT.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    os.replace(tmp, RESULT)
    return result


if __name__ == "__main__":
    main()
