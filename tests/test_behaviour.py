"""Behaviour changes only with a version bump: the model's and every built-in agent's
behaviour on a few short scenarios and quick-split episodes is what ``tests/behaviour.json``
recorded under today's versions (:mod:`tests.behaviour`)."""

import json

import numpy as np

from tests import behaviour


def test_behaviour_is_what_todays_versions_recorded():
    problems = behaviour.moved(json.loads(behaviour.RECORD.read_text()), behaviour.measure())
    assert not problems, "\n".join(f.text for f in problems)


def test_the_guard_names_the_version_to_bump(tmp_path, monkeypatch):
    """A digest that moved under the same version names what to bump: the model version
    for a model case, the agent's own ``version`` attribute for its records, the metrics
    version for the same records scored otherwise; a bumped or new version asks for a
    record, and recording takes it, but refuses to overwrite a digest that moved under an
    unchanged version."""
    recorded = json.loads(behaviour.RECORD.read_text())
    assert behaviour.moved(recorded, recorded) == []

    def changed(path, value="0" * 16, base=recorded):
        out = json.loads(json.dumps(base))
        node = out
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
        return out

    [f] = behaviour.moved(recorded, changed(("model", "scenario paper-jamming")))
    assert f.bump and "bump MODEL_VERSION in pump_env/versions.py" in f.text and "scenario paper-jamming" in f.text
    [f] = behaviour.moved(recorded, changed(("agents", "threshold on detect-v2", "records")))
    assert f.bump and "bump agents.detectors.ThresholdDetector.version" in f.text
    [f] = behaviour.moved(recorded, changed(("agents", "cusum on detect-v2", "metrics")))
    assert f.bump and "bump METRICS_VERSION" in f.text
    [f] = behaviour.moved(recorded, changed(("model_version",), "9.9"))
    assert not f.bump and "record it" in f.text
    [f] = behaviour.moved(recorded, changed(("model", "a case the guard gained")))
    assert not f.bump and "not recorded" in f.text
    [f] = behaviour.moved(recorded, changed(("digest_format",), 0))
    assert not f.bump and "another form" in f.text
    agent_bumped = changed(("agents", "never on detect-v2", "records"), base=changed(("agents", "never on detect-v2",
                                                                                     "version"), "2"))
    [f] = behaviour.moved(recorded, agent_bumped)
    assert not f.bump and "version 2 is not recorded" in f.text

    monkeypatch.setattr(behaviour, "RECORD", tmp_path / "behaviour.json")
    behaviour.RECORD.write_text(json.dumps(recorded))
    assert [f.bump for f in behaviour.record(changed(("model", "scenario rated")))] == [True]
    assert json.loads(behaviour.RECORD.read_text()) == recorded  # nothing written
    assert behaviour.record(agent_bumped) == [] and json.loads(behaviour.RECORD.read_text()) == agent_bumped
    bumped = changed(("model", "scenario rated"), base=agent_bumped)
    bumped["model_version"] = "9.9"
    assert behaviour.record(bumped) == [] and json.loads(behaviour.RECORD.read_text()) == bumped


def test_the_digest_sees_behaviour_not_the_last_bits():
    """A relative change of 1e-9 moves the digest; one in the last bit of a float almost
    never does (rounding to 34 mantissa bits), and the structure (shape, keys) counts."""
    x = np.linspace(1.0, 2.0, 1000) * 160e5
    base = behaviour.digest({"p": x})
    assert behaviour.digest({"p": x * (1 + 1e-9)}) != base
    assert behaviour.digest({"p": np.nextafter(x, np.inf)}) == base
    assert behaviour.digest({"p": x.reshape(10, 100)}) != base
    assert behaviour.digest({"q": x}) != base


def test_every_built_in_agent_and_leaderboard_row_is_guarded():
    """Each agent pump-env installs (its entry points) is run by the guard with a version,
    and so is every leaderboard row, with the arguments the leaderboard gives it (a
    changed default moves its row); the episodes hold every fault kind."""
    import importlib.metadata

    import gymnasium as gym

    from pump_env.benchmark.agents import agent_version
    from pump_env.benchmark.suites import suite
    from tests.helpers import load_script

    ours = {ep.name for ep in importlib.metadata.entry_points(group="pump_env.agents")
            if ep.value.startswith("agents.")}
    guarded = behaviour.agents()
    assert ours == {spec.partition("=")[0] for spec, _ in guarded}
    assert all(agent_version(spec) is not None for spec, _ in guarded)
    assert {(agent, s) for s, agent in load_script("benchmarks/leaderboard.py").ROWS} <= set(guarded)
    kinds = set()
    for name in ("detect-v2", "diagnose-v2"):
        env = gym.make(suite(name).env_id, **suite(name).split("quick").env_kwargs())
        for seed in behaviour.SEEDS[name]:
            _, info = env.reset(seed=seed)
            kinds |= {f["kind"] for f in info["scenario"]["faults"]} or {"healthy"}
    assert kinds >= {"healthy", "jamming", "erosion", "slipper-wear", "sensor-bias", "sensor-stuck",
                     "sensor-dropout"}
