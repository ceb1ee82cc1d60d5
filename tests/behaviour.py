"""The behaviour guard: digests of what the model and every built-in agent do, held to the
values recorded under today's versions (:mod:`pump_env.versions`).

Results are fresh while their versions are today's, so a change of behaviour must bump a
version. This module measures behaviour cheaply: it simulates a few short scenarios and
quick-split episodes (the model: trajectories, observations, labels, rewards, costs) and
runs each built-in agent on a few quick-split episodes (its records: alarms, declarations,
replacements; and the metrics scored from them). Each is reduced to a digest of its values
rounded to :data:`MANTISSA_BITS` bits, so that only behaviour, not the last bit of a float
sum, is compared. ``tests/test_behaviour.py`` fails when a digest moved while its version
stayed, and says which version to bump; after a bump, record the new behaviour:

    python -m tests.behaviour --record

which refuses to overwrite a digest that moved under an unchanged version. Piston
fidelity is held by its own tests (no benchmark result is computed at piston fidelity).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pathlib
import sys

import numpy as np

RECORD = pathlib.Path(__file__).with_name("behaviour.json")
ROOT = pathlib.Path(__file__).resolve().parents[1]
#: Mantissa bits kept before digesting (about 10 significant digits).
MANTISSA_BITS = 34
#: Built-in scenarios simulated whole (the paper's stories: a jam, worn edges, the rated point).
SCENARIOS = ("rated", "paper-jamming", "paper-erosion-worn")
#: Quick-split episodes stepped through each monitoring env, and Maintain lives.
EPISODES, LIVES = 3, 2
#: Each built-in agent, as the leaderboard runs it, and the suite it acts on.
AGENTS = (
    ("never", "detect-v2"), ("alarm-at=5", "detect-v2"), ("threshold", "detect-v2"), ("cusum", "detect-v2"),
    ("cusum=benchmarks/models/features-v2.skops", "detect-v2"),
    ("features=benchmarks/models/features-retimed-v2.skops", "detect-v2"),
    ("ppo=benchmarks/models/ppo-detect-v2.zip", "detect-v2"),
    ("ppo=benchmarks/models/ppo-features-detect-v2.zip", "detect-v2"),
    ("declare-at-once", "diagnose-v2"), ("declare-at-end=9.9", "diagnose-v2"), ("threshold", "diagnose-v2"),
    ("features=benchmarks/models/features-retimed-v2.skops", "diagnose-v2"),
    ("cnn=benchmarks/models/cnn-diagnose-v2.pt", "diagnose-v2"),
    ("ppo=benchmarks/models/ppo-diagnose-v2.zip", "diagnose-v2"),
    ("ppo=benchmarks/models/ppo-features-diagnose-v2.zip", "diagnose-v2"),
    ("run-to-failure", "maintain-v2"), ("fixed-interval=40", "maintain-v2"), ("condition-based", "maintain-v2"),
    ("predictive", "maintain-v2"),
)


def rounded(a: np.ndarray) -> np.ndarray:
    """Float array ``a`` as float64 with its mantissas rounded to :data:`MANTISSA_BITS`
    bits (NaN and infinities kept)."""
    a = np.asarray(a, dtype=np.float64)
    mantissa, exponent = np.frexp(a)
    r = np.ldexp(np.round(mantissa * 2.0**MANTISSA_BITS) / 2.0**MANTISSA_BITS, exponent)
    return np.where(np.isfinite(a), r, a)


def _feed(h, value) -> None:
    """Feed ``value`` (arrays, numbers, strings, nested lists, tuples and dicts, keys in
    sorted order) to hash ``h``, floats :func:`rounded`."""
    if isinstance(value, dict):
        h.update(b"{%d" % len(value))
        for k in sorted(value, key=str):
            h.update(str(k).encode() + b":")
            _feed(h, value[k])
        return
    if isinstance(value, (list, tuple)):
        h.update(b"[%d" % len(value))
        for v in value:
            _feed(h, v)
        return
    if isinstance(value, (str, type(None))):
        h.update(b"s" + repr(value).encode())
        return
    a = np.asarray(value)
    h.update(f"a{a.dtype.kind}{a.shape}".encode())
    h.update((rounded(a) if a.dtype.kind == "f" else a.astype(np.int64)).tobytes())


def digest(value) -> str:
    """16 hex digits of the SHA-256 of ``value`` (:func:`_feed`)."""
    h = hashlib.sha256()
    _feed(h, value)
    return h.hexdigest()[:16]


def model_behaviour() -> dict[str, str]:
    """Digest per model case: each of :data:`SCENARIOS` (every signal, the solver's
    status), and the first :data:`EPISODES` quick-split episodes of Detect and Diagnose
    and :data:`LIVES` Maintain lives stepped with fixed actions (observations, rewards,
    labels, costs)."""
    import gymnasium as gym

    import pump_env  # noqa: F401  (registers the ids)
    from dynamics.simulator import simulate
    from pump_env import scenarios
    from pump_env.benchmark.suites import suite

    out = {}
    for name in SCENARIOS:
        run = simulate(scenarios.builtin(name).case())
        out[f"scenario {name}"] = digest({"signals": run.signals, "status": run.status, "t": run.t})
    for suite_name, steps in (("detect-v2", None), ("diagnose-v2", None), ("maintain-v2", 12)):
        s = suite(suite_name)
        split = s.split("quick")
        env = gym.make(s.env_id, **split.env_kwargs())
        for seed in list(split.seeds)[:LIVES if steps else EPISODES]:
            obs, info = env.reset(seed=seed)
            trace = [obs, _info(info)]
            for k in range(steps or 10**6):
                action = (k % 3 == 2) if steps else 0  # Maintain: inspect every third flight
                obs, reward, terminated, truncated, info = env.step(int(action))
                trace += [obs, reward, terminated, truncated, _info(info)]
                if terminated or truncated:
                    break
            out[f"{suite_name} quick seed {seed}"] = digest(trace)
        env.close()
    return out


def _info(info: dict) -> dict:
    """An env's step info without the scenario record's objects (kept as their JSON)."""
    return {k: json.dumps(v, sort_keys=True, default=str) if k == "scenario" else v for k, v in info.items()}


def agent_behaviour() -> dict[str, dict]:
    """Per agent of :data:`AGENTS` (``SPEC on SUITE``): its version, the digest of its
    records over the first quick-split episodes (:data:`EPISODES`; :data:`LIVES` for
    Maintain) and the digest of the metrics scored from them."""
    from pump_env.benchmark.agents import agent_version
    from pump_env.benchmark.runner import episode_records, score
    from pump_env.benchmark.suites import suite
    from pump_env.envs import task_of

    out, here = {}, os.getcwd()
    os.chdir(ROOT)  # the agents' model files are named from the repository root
    try:
        for spec, suite_name in AGENTS:
            s = suite(suite_name)
            split = s.split("quick")
            seeds = list(split.seeds)[:LIVES if suite_name.startswith("maintain") else EPISODES]
            records = episode_records(spec, suite_name, "quick", seeds, len(seeds))
            out[f"{spec} on {suite_name}"] = {"version": agent_version(spec), "records": digest(records),
                                              "metrics": digest(score(task_of(s.env_id), split, records))}
    finally:
        os.chdir(here)
    return out


def measure() -> dict:
    """Today's behaviour under today's versions, in :data:`RECORD`'s form."""
    from pump_env.versions import METRICS_VERSION, MODEL_VERSION

    return {"model_version": MODEL_VERSION, "metrics_version": METRICS_VERSION, "mantissa_bits": MANTISSA_BITS,
            "model": model_behaviour(), "agents": agent_behaviour()}


def _version_home(spec: str) -> str:
    """Where agent ``spec``'s version is set (its factory's ``version`` attribute)."""
    from pump_env.benchmark.agents import _factory

    factory = _factory(spec.partition("=")[0])
    return f"{factory.__module__}.{factory.__qualname__}.version"


def moved(recorded: dict, now: dict) -> list[str]:
    """What behaved otherwise than recorded under the same version, one line each naming
    the version to bump; empty when behaviour and versions agree. A model change moves
    every agent's records too, so agents are judged only while the model held."""
    fix = "then record it: python -m tests.behaviour --record (and re-run what the bump makes stale)"
    if recorded["model_version"] != now["model_version"]:
        return [f"MODEL_VERSION is {now['model_version']} but {RECORD.name} holds the behaviour of "
                f"{recorded['model_version']}: record it: python -m tests.behaviour --record"]
    cases = sorted(k for k in set(recorded["model"]) | set(now["model"])
                   if recorded["model"].get(k) != now["model"].get(k))
    if cases:
        return [f"the model's behaviour changed under MODEL_VERSION {now['model_version']} ({', '.join(cases)}): "
                f"bump MODEL_VERSION in pump_env/versions.py, {fix}"]
    out = []
    for key, agent in sorted(now["agents"].items()):
        was = recorded["agents"].get(key)
        spec = key.rsplit(" on ", 1)[0]
        if was is None or was["version"] != agent["version"]:
            out.append(f"agent {key}: version {agent['version']} is not recorded: {fix}")
        elif was["records"] != agent["records"]:
            out.append(f"agent {key}: its actions changed under version {agent['version']}: bump "
                       f"{_version_home(spec)}, {fix}")
        elif was["metrics"] != agent["metrics"] and recorded["metrics_version"] == now["metrics_version"]:
            out.append(f"agent {key}: the same records score otherwise: bump METRICS_VERSION in "
                       f"pump_env/versions.py, {fix}")
    if recorded["metrics_version"] != now["metrics_version"]:
        out.append(f"METRICS_VERSION is {now['metrics_version']} but {RECORD.name} holds the scores of "
                   f"{recorded['metrics_version']}: record it: python -m tests.behaviour --record")
    return out


def record(now: dict) -> list[str]:
    """Write ``now`` to :data:`RECORD` (atomically) unless a digest moved under an
    unchanged version; the refusals (empty when written)."""
    if RECORD.exists():
        recorded = json.loads(RECORD.read_text())
        refusals = [line for line in moved(recorded, now) if "bump" in line]
        if refusals:
            return refusals
    tmp = RECORD.with_name(f".{RECORD.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, RECORD)
    return []


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Measure the model's and the built-in agents' behaviour "
                                                 "and compare it with (or --record it into) tests/behaviour.json.")
    parser.add_argument("--record", action="store_true", help="write today's behaviour under today's versions")
    args = parser.parse_args(argv)
    now = measure()
    problems = record(now) if args.record else moved(json.loads(RECORD.read_text()), now)
    for line in problems:
        print(line, file=sys.stderr)
    if args.record and not problems:
        print(f"recorded {RECORD.relative_to(ROOT)}: model {now['model_version']}, metrics "
              f"{now['metrics_version']}, {len(now['agents'])} agents")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
