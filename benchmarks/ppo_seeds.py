"""The PPO-on-features baselines' training seed, chosen on val, and the spread between seeds.

One PPO run is not a bar: the same ``pump-env train ppo`` command with another ``--seed``
(which also draws other training episodes) gives a policy that can be much better or worse.
This script trains each PPO-on-features model of its leaderboard's ``TRAINING``
(``benchmarks/leaderboard.py``, or ``benchmarks/leaderboard_v3.py`` for a v3 model) once
per seed of :data:`CHOSEN_BY` (its own command, ``--seed`` replaced), scores every
candidate on ``val`` and ``test`` with the leaderboard's own evaluation (the recorded
splits replayed), and chooses on val only:

* Diagnose: the highest val balanced accuracy (the suite's headline);
* Detect: the highest val mean return of the env's own reward (which equals the metric:
  a detection pays up to 1, a false alarm and a miss cost 1 each), as its false-alarm cost
  was chosen.

The chosen seed must be the one ``TRAINING`` gives (a test holds them together); the test
numbers of the other seeds are the spread, reported, never used to choose. Candidates and
their scores live in ``benchmarks/data/ppo-seeds/`` (not committed; kept while their
command, the model and metrics versions, the PPO agent's version, the suite hash and the
features model are the same); the chosen
one is copied to ``benchmarks/models/`` (with its ``.features.npz``) unless the committed
model is already it, and then its leaderboard rows' results are removed, to be scored
again by its leaderboard script. A model whose results entry has today's candidate
keys and whose committed files are the chosen ones is left as it is, so a run
interrupted after it resumes without the candidates. Results: ``benchmarks/results/ppo-seeds.json``
(per model: the seeds' val and test numbers, the chosen seed and the SHA-256 of the chosen
files, and a formatted ``summary`` the README quotes).

Usage, from the repository root: ``python benchmarks/ppo_seeds.py [--only NAME ...]``
(about 12 minutes per Detect candidate and 9 per Diagnose candidate to train on 2 cores
with nothing else running, a few minutes each to score).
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
CHOSEN_BY = {"ppo-features-detect-v2.zip": ("detect-v2", "mean_return", (0, 1, 2)),
             "ppo-features-diagnose-v2.zip": ("diagnose-v2", "balanced_accuracy", (0, 1, 2)),
             "ppo-stop-diagnose-v3.zip": ("diagnose-v3", "balanced_accuracy", (0, 1, 2))}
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


def board(name: str):
    """The leaderboard script whose ``TRAINING`` makes model ``name``: ``leaderboard_v3``
    for a v3 model, else ``leaderboard`` (v2)."""
    import leaderboard
    import leaderboard_v3

    return leaderboard_v3 if name.endswith("-v3.zip") else leaderboard


def seed_of(command: list[str]) -> int:
    """The ``--seed`` of a ``pump-env train`` command (0 when not given, the CLI default)."""
    return int(command[command.index("--seed") + 1]) if "--seed" in command else 0


def _key(name: str, command: list[str], features_sha256: str, lb) -> str:
    """What a candidate of model ``name`` trained by ``command`` and its scores depend on:
    the command, the model and metrics versions, the PPO agent's version, the suite's hash
    and the features model's SHA-256."""
    from pump_env.benchmark.agents import agent_version
    from pump_env.versions import METRICS_VERSION, MODEL_VERSION

    what = [command, MODEL_VERSION, METRICS_VERSION, agent_version("ppo"),
            lb.get_suite(CHOSEN_BY[name][0]).version_hash(), features_sha256]
    return hashlib.sha256(json.dumps(what).encode()).hexdigest()[:16]


def _write_atomic(path: pathlib.Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file beside it."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _stamped(path: pathlib.Path, key: str) -> bool:
    """Whether ``path`` exists with the stamp ``key`` beside it (``PATH.key``)."""
    stamp = path.with_name(path.name + ".key")
    return path.exists() and stamp.exists() and stamp.read_text() == key


def _stamp(path: pathlib.Path, key: str) -> None:
    """Write ``key`` beside ``path`` (``PATH.key``), atomically."""
    _write_atomic(path.with_name(path.name + ".key"), key.encode())


def features_beside_candidates(name: str, lb) -> str:
    """Make the features model that model ``name`` trains on (if missing), copy it beside
    the candidates (the agent reads it there) and return its SHA-256."""
    from pump_env.versions import file_sha256

    lb.train_model(f"x={lb.NEEDS[name]}")
    command = lb.TRAINING[name]
    features = HERE.parent / command[command.index("--features") + 1]
    CANDIDATES.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(features, CANDIDATES / features.name)
    return file_sha256(features)


def candidate(name: str, seed: int, key: str, lb) -> pathlib.Path:
    """The model ``name`` trained with ``seed``, whose key (:func:`_key`) is ``key``
    (trained unless already there with that key), after :func:`features_beside_candidates`."""
    from agents.rl import sidecar

    command = with_seed(lb.TRAINING[name], seed)
    path = CANDIDATES / f"{pathlib.Path(name).stem}-seed{seed}.zip"
    if _stamped(path, key):
        return path
    print(f"$ {lb._command(command + ['--out', str(path.relative_to(HERE.parent))])}")
    lb.pump_env(command + ["--out", str(path)])
    if not sidecar(path).exists():
        raise RuntimeError(f"{path}: trained without its features sidecar")
    _stamp(path, key)
    return path


def score(suite: str, path: pathlib.Path, key: str, split: str, lb) -> dict:
    """The runner's metrics of the candidate at ``path`` (of key ``key``) on a recorded
    split, kept beside it with the candidate's key."""
    out = path.with_name(f"{path.stem}-{split}.json")
    if not _stamped(out, key):
        lb.record_split(split)
        lb.pump_env(lb._evaluate_args(suite, f"ppo={path}", split, out))
        _stamp(out, key)
    return json.loads(out.read_text())["metrics"]


def choose(per_seed: dict[int, dict], criterion: str) -> int:
    """The seed whose val ``criterion`` is highest (the lowest such seed on a tie)."""
    return max(sorted(per_seed), key=lambda s: per_seed[s]["val"][criterion])


#: The metrics kept per seed and split in the results file.
KEEP = ("balanced_accuracy", "macro_f1", "event_detection_rate", "false_alarms_per_flight_hour", "mean_return")


def summary_of(name: str, per_seed: dict[int, dict], chosen: int) -> dict:
    """The numbers the README quotes, formatted as it prints them (Detect: detection,
    false alarms per flight hour, return; Diagnose: balanced accuracy, macro-F1)."""
    from leaderboard import pct

    if CHOSEN_BY[name][0].startswith("detect"):
        def cell(m):
            return {"detection": pct(m["event_detection_rate"]),
                    "false_alarms_per_fh": f"{m['false_alarms_per_flight_hour']:.2f}",
                    "return": f"{m['mean_return']:.2f}"}
    else:
        def cell(m):
            return {"balanced_accuracy": f"{m['balanced_accuracy']:.2f}", "macro_f1": f"{m['macro_f1']:.2f}"}
    return {"chosen_seed": chosen,
            "seeds": {str(s): {split: cell(per_seed[s][split]) for split in ("val", "test")} for s in per_seed}}


def settled(entry: dict | None, keys: dict[str, str], target: pathlib.Path) -> bool:
    """Whether a results entry already holds this choice: its candidates had ``keys`` (so
    they would train and score the same) and the committed model at ``target`` and its
    sidecar are the chosen files. Then nothing is trained again, even where the
    candidates themselves (not committed) are gone."""
    from agents.rl import sidecar
    from pump_env.versions import file_sha256

    return bool(entry) and entry.get("candidate_keys") == keys and target.exists() \
        and sidecar(target).exists() and file_sha256(target) == entry["chosen_sha256"] \
        and file_sha256(sidecar(target)) == entry["chosen_sidecar_sha256"]


def row_results(name: str, lb) -> list[pathlib.Path]:
    """The leaderboard's result files of the row that runs model ``name`` (every split)."""
    tag = lb.tag(f"ppo=benchmarks/models/{name}")
    return sorted(lb.RESULTS.glob(f"{CHOSEN_BY[name][0]}-{tag}-*.json"))


def main(argv=None) -> dict:
    """Try the seeds, choose on val, copy the choice in and write :data:`RESULT` (see the
    module docstring); the results per model."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=(), choices=sorted(CHOSEN_BY),
                        help="model names (default: all)")
    args = parser.parse_args(argv)
    from agents.rl import sidecar
    from pump_env.versions import MODEL_VERSION, file_sha256

    previous = json.loads(RESULT.read_text())["models"] if RESULT.exists() else {}
    # entries of models not run now stay as they are (a stale one is marked pending by its
    # leaderboard); a model run now is settled only with today's candidate keys
    models = {n: m for n, m in previous.items() if n in CHOSEN_BY}
    for name, (suite, criterion, seeds) in CHOSEN_BY.items():
        if args.only and name not in args.only:
            continue
        lb = board(name)
        features_sha256 = features_beside_candidates(name, lb)
        keys = {str(seed): _key(name, with_seed(lb.TRAINING[name], seed), features_sha256, lb) for seed in seeds}
        if settled(models.get(name), keys, lb.MODELS / name):
            print(f"{name}: the committed choice is current (its candidates' keys and files match)")
            continue
        per_seed, paths = {}, {}
        for seed in seeds:
            key = keys[str(seed)]
            paths[seed] = candidate(name, seed, key, lb)
            per_seed[seed] = {split: score(suite, paths[seed], key, split, lb) for split in ("val", "test")}
            print(f"{name} seed {seed}: val {criterion} {per_seed[seed]['val'][criterion]:.3f}")
        chosen = choose(per_seed, criterion)
        best, target = paths[chosen], lb.MODELS / name
        digests = (file_sha256(best), file_sha256(sidecar(best)))
        if not (target.exists() and sidecar(target).exists()) or \
                (file_sha256(target), file_sha256(sidecar(target))) != digests:
            for src, dst in ((sidecar(best), sidecar(target)), (best, target)):
                _write_atomic(dst, src.read_bytes())
            for stale in row_results(name, lb):  # scored with the model replaced
                stale.unlink()
            print(f"copied seed {chosen} to {target} and removed its rows' results: "
                  f"run benchmarks/{lb.__name__}.py to score them")
        if seed_of(lb.TRAINING[name]) != chosen:
            print(f"set --seed {chosen} in {lb.__name__}.TRAINING[{name!r}]")
        models[name] = {
            "suite": suite, "criterion": f"val {criterion}", "chosen_seed": chosen, "model_version": MODEL_VERSION,
            "chosen_sha256": digests[0], "chosen_sidecar_sha256": digests[1], "candidate_keys": keys,
            "per_seed": {str(s): {sp: {k: m[sp][k] for k in KEEP if k in m[sp]} for sp in m}
                         for s, m in per_seed.items()},
            "summary": summary_of(name, per_seed, chosen)}
    RESULT.parent.mkdir(exist_ok=True)
    _write_atomic(RESULT, (json.dumps({"models": models}, indent=1) + "\n").encode())
    return models


if __name__ == "__main__":
    main()
