"""The behaviour guard: digests of what the model and every built-in agent do, held to the
values recorded under today's versions (:mod:`pump_env.versions`).

Results are fresh while their versions are today's, so a change of behaviour must bump a
version. This module measures behaviour cheaply: it simulates the paper's scenarios, a
short piston-fidelity run and quick-split episodes chosen to hold every fault kind (the
model: trajectories, observations, labels, rewards, costs, the regulation mode, the twin
oracle's visibility of each event), and runs every built-in agent, with the arguments the
leaderboard gives it and with quick-split ones, on those episodes (its records: alarms,
declarations, replacements; and the metrics scored from them). Each is reduced to a
digest of its values with floats rounded to :data:`MANTISSA_BITS` mantissa bits, NaN and
-0.0 made one value each. That is in effect exact, as the project's determinism asks
(same scenario, same seed, same bits): a refactor that reorders floating-point arithmetic
usually moves a digest too, and then the bump is honest, since results would change in
their last bits. ``tests/test_behaviour.py`` fails when a digest moved while its version
stayed, and says which version to bump; after a bump, record the new behaviour:

    python -m tests.behaviour --record

which refuses to overwrite a digest that moved under an unchanged version.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pathlib
import sys
from typing import NamedTuple

import numpy as np

RECORD = pathlib.Path(__file__).with_name("behaviour.json")
ROOT = pathlib.Path(__file__).resolve().parents[1]
#: The form of the digests (2: NaN and -0.0 canonical, episodes chosen by content): a
#: record of another form is recorded again, whatever its digests.
DIGEST_FORMAT = 2
#: Mantissa bits kept before digesting (about 10 significant digits; float32 observations,
#: with 24, are digested whole).
MANTISSA_BITS = 34
#: Built-in scenarios simulated whole (the paper's stories: a jam, worn edges, the rated point).
SCENARIOS = ("rated", "paper-jamming", "paper-erosion-worn")
#: Quick-split seeds of each task: between them healthy flights, a jam, slipper wear,
#: erosion and every sensor fault (the monitoring suites share their episodes, so each
#: task takes its own seeds); Maintain: service lives; detect-v3: its first six.
SEEDS = {"detect-v2": (300000, 300003, 300007, 300011, 300013, 300014),
         "detect-v3": (300000, 300001, 300002, 300003, 300004, 300005),
         "diagnose-v2": (300001, 300002, 300007, 300011, 300012, 300013),
         "maintain-v2": (300000, 300001)}
#: The runner record's keys of a Detect agent's alarm statistic (decision times and scores):
#: digested apart from its actions.
SCORE_KEYS = ("decisions", "scores")
#: Loading-valve openings at which the regulation mode is digested.
OPENINGS = (1.0, 0.3)
#: The leaderboard's agents (``benchmarks/leaderboard.py`` ROWS, each on its suite), and
#: variants whose arguments make them act within a quick-split episode (10 s flights,
#: Maintain lives of at most 60 flights), and benchmark v3's reference detector (on its
#: suite until the v3 leaderboard names it).
QUICK_VARIANTS = (("alarm-at=5", "detect-v2"), ("declare-at-end=9.9", "diagnose-v2"),
                  ("fixed-interval=40", "maintain-v2"), ("reference", "detect-v3"))


def agents() -> list[tuple[str, str]]:
    """Every (agent spec, suite) the guard runs: the leaderboard's rows and
    :data:`QUICK_VARIANTS`."""
    from tests.helpers import load_script

    rows = load_script("benchmarks/leaderboard.py").ROWS
    return [(agent, suite) for suite, agent in rows] + list(QUICK_VARIANTS)


def rounded(a: np.ndarray) -> np.ndarray:
    """Float array ``a`` as float64 with its mantissas rounded to :data:`MANTISSA_BITS`
    bits, every NaN one NaN and -0.0 as 0.0 (infinities kept)."""
    a = np.asarray(a, dtype=np.float64)
    mantissa, exponent = np.frexp(a)
    r = np.ldexp(np.round(mantissa * 2.0**MANTISSA_BITS) / 2.0**MANTISSA_BITS, exponent)
    return np.where(np.isnan(a), np.nan, np.where(np.isfinite(a), r, a)) + 0.0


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
    status); ``rated`` at piston fidelity for 50 ms; the regulation mode at
    :data:`OPENINGS`; each task's :data:`SEEDS` stepped with fixed actions (observations,
    rewards, labels, costs; Maintain inspects every third flight); and the twin oracle's
    visibility of the Detect episodes' events."""
    import gymnasium as gym

    import pump_env  # noqa: F401  (registers the ids)
    from dynamics.linear import operating_point
    from dynamics.simulator import simulate
    from pump_env import scenarios
    from pump_env.benchmark.suites import suite
    from pump_env.benchmark.visibility import event_visibility

    out = {}
    for name in SCENARIOS:
        run = simulate(scenarios.builtin(name).case())
        out[f"scenario {name}"] = digest({"signals": run.signals, "status": run.status, "t": run.t})
    piston = simulate(scenarios.from_dict({"base": "rated", "duration": 0.05, "output_rate": 50_000.0,
                                           "fidelity": "piston"}).case())
    out["scenario rated at piston fidelity"] = digest({"signals": piston.signals, "status": piston.status})
    modes = [operating_point(opening) for opening in OPENINGS]
    out["regulation mode"] = digest([[m.state, m.frequency, m.damping] for m in modes])
    for suite_name, seeds in SEEDS.items():
        s = suite(suite_name)
        env = gym.make(s.env_id, **s.split("quick").env_kwargs())
        maintain = suite_name.startswith("maintain")
        records = []
        for seed in seeds:
            obs, info = env.reset(seed=seed)
            trace = [obs, _info(info)]
            records.append(info["scenario"])
            for k in range(12 if maintain else 10**6):
                obs, reward, terminated, truncated, info = env.step(int(k % 3 == 2) if maintain else 0)
                trace += [obs, reward, terminated, truncated, _info(info)]
                if terminated or truncated:
                    break
            out[f"{suite_name} quick seed {seed}"] = digest(trace)
        env.close()
        if suite_name == "detect-v2":
            out["twin-oracle visibility"] = digest(event_visibility(records, s.split("quick").channels))
    return out


def _info(info: dict) -> dict:
    """An env's step info without the scenario record's objects (kept as their JSON)."""
    return {k: json.dumps(v, sort_keys=True, default=str) if k == "scenario" else v for k, v in info.items()}


def agent_behaviour() -> dict[str, dict]:
    """Per agent of :func:`agents` (``SPEC on SUITE``): its version, the digest of its
    records over the suite's :data:`SEEDS` (its actions), of the metrics scored from them
    and of the alarm statistic it exposes (:data:`SCORE_KEYS`: what its operating curve
    is drawn from)."""
    from pump_env.benchmark.agents import agent_version
    from pump_env.benchmark.runner import episode_records, score
    from pump_env.benchmark.suites import suite
    from pump_env.envs import task_of

    out, here = {}, os.getcwd()
    os.chdir(ROOT)  # the agents' model files are named from the repository root
    try:
        for spec, suite_name in agents():
            s = suite(suite_name)
            seeds = list(SEEDS[suite_name])
            records = episode_records(spec, suite_name, "quick", seeds, len(seeds))
            actions = [{k: v for k, v in r.items() if k not in SCORE_KEYS} for r in records]
            out[f"{spec} on {suite_name}"] = {"version": agent_version(spec), "records": digest(actions),
                                              "metrics": digest(score(task_of(s.env_id), s.split("quick"), records)),
                                              "scores": digest([[r.get(k) for k in SCORE_KEYS] for r in records])}
    finally:
        os.chdir(here)
    return out


def measure() -> dict:
    """Today's behaviour under today's versions, in :data:`RECORD`'s form."""
    from pump_env.versions import METRICS_VERSION, MODEL_VERSION

    return {"model_version": MODEL_VERSION, "metrics_version": METRICS_VERSION, "digest_format": DIGEST_FORMAT,
            "mantissa_bits": MANTISSA_BITS, "model": model_behaviour(), "agents": agent_behaviour()}


def _version_home(spec: str) -> str:
    """Where agent ``spec``'s version is set (its factory's ``version`` attribute)."""
    from pump_env.benchmark.agents import _factory

    factory = _factory(spec.partition("=")[0])
    return f"{factory.__module__}.{factory.__qualname__}.version"


class Finding(NamedTuple):
    """A way today's behaviour differs from the record: ``text`` says what to do;
    ``bump``: a digest moved under an unchanged version (a version must be bumped), else
    the record only lags a bumped or new version (recording fixes it)."""

    text: str
    bump: bool


def moved(recorded: dict, now: dict) -> list[Finding]:
    """How today's behaviour differs from the record, one finding each; empty when
    behaviour and versions agree. A model change moves every agent's records too, so
    agents are judged only while the model held."""
    record_it = "record it: python -m tests.behaviour --record"
    fix = f"then {record_it} (and re-run what the bump makes stale)"
    if recorded.get("digest_format") != now["digest_format"] or recorded["mantissa_bits"] != now["mantissa_bits"]:
        return [Finding(f"{RECORD.name} holds digests of another form: {record_it}", False)]
    if recorded["model_version"] != now["model_version"]:
        return [Finding(f"MODEL_VERSION is {now['model_version']} but {RECORD.name} holds the behaviour of "
                        f"{recorded['model_version']}: {record_it}", False)]
    cases = sorted(k for k in set(recorded["model"]) & set(now["model"]) if recorded["model"][k] != now["model"][k])
    if cases:
        return [Finding(f"the model's behaviour changed under MODEL_VERSION {now['model_version']} "
                        f"({', '.join(cases)}): bump MODEL_VERSION in pump_env/versions.py, {fix}", True)]
    out = [Finding(f"model case {k} is not recorded: {record_it}", False) for k in sorted(set(now["model"]) - set(recorded["model"]))]
    for key, agent in sorted(now["agents"].items()):
        was = recorded["agents"].get(key)
        spec = key.rsplit(" on ", 1)[0]
        if was is None or was["version"] != agent["version"]:
            out.append(Finding(f"agent {key}: version {agent['version']} is not recorded: {record_it}", False))
        elif was["records"] != agent["records"]:
            out.append(Finding(f"agent {key}: its actions changed under version {agent['version']}: bump "
                               f"{_version_home(spec)}, {fix}", True))
        elif "scores" not in was:
            out.append(Finding(f"agent {key}: its alarm statistic is not recorded: {record_it}", False))
        elif was["scores"] != agent["scores"]:
            out.append(Finding(f"agent {key}: its alarm statistic (the operating curve's) changed under "
                               f"version {agent['version']}: bump {_version_home(spec)}, {fix}", True))
        elif was["metrics"] != agent["metrics"] and recorded["metrics_version"] == now["metrics_version"]:
            out.append(Finding(f"agent {key}: the same records score otherwise: bump METRICS_VERSION in "
                               f"pump_env/versions.py, {fix}", True))
    if recorded["metrics_version"] != now["metrics_version"]:
        out.append(Finding(f"METRICS_VERSION is {now['metrics_version']} but {RECORD.name} holds the scores of "
                           f"{recorded['metrics_version']}: {record_it}", False))
    return out


def record(now: dict) -> list[Finding]:
    """Write ``now`` to :data:`RECORD` (atomically) unless a digest moved under an
    unchanged version; those findings (empty when written)."""
    if RECORD.exists():
        refusals = [f for f in moved(json.loads(RECORD.read_text()), now) if f.bump]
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
    for finding in problems:
        print(finding.text, file=sys.stderr)
    if args.record and not problems:
        print(f"recorded {RECORD.relative_to(ROOT)}: model {now['model_version']}, metrics "
              f"{now['metrics_version']}, {len(now['agents'])} agents")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
