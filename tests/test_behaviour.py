"""Behaviour changes only with a version bump: the model's and every built-in agent's
behaviour on a few short scenarios and quick-split episodes is what ``tests/behaviour.json``
recorded under today's versions (:mod:`tests.behaviour`)."""

import json

import numpy as np

from tests import behaviour


def test_behaviour_is_what_todays_versions_recorded():
    problems = behaviour.moved(json.loads(behaviour.RECORD.read_text()), behaviour.measure())
    assert not problems, "\n".join(problems)


def test_the_guard_names_the_version_to_bump(tmp_path, monkeypatch):
    """A digest that moved under the same version names what to bump: the model version
    for a model case, the agent's own ``version`` attribute for its records, the metrics
    version for the same records scored otherwise; a bumped version asks for a record,
    and recording refuses to overwrite a digest that moved under an unchanged version."""
    recorded = json.loads(behaviour.RECORD.read_text())
    assert behaviour.moved(recorded, recorded) == []

    def changed(path, value="0" * 16):
        out = json.loads(json.dumps(recorded))
        node = out
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
        return out

    [line] = behaviour.moved(recorded, changed(("model", "scenario paper-jamming")))
    assert "bump MODEL_VERSION in pump_env/versions.py" in line and "scenario paper-jamming" in line
    [line] = behaviour.moved(recorded, changed(("agents", "threshold on detect-v2", "records")))
    assert "bump agents.detectors.ThresholdDetector.version" in line
    [line] = behaviour.moved(recorded, changed(("agents", "cusum on detect-v2", "metrics")))
    assert "bump METRICS_VERSION" in line
    [line] = behaviour.moved(recorded, changed(("model_version",), "9.9"))
    assert "record it" in line and "bump" not in line
    [line] = behaviour.moved(recorded, changed(("agents", "never on detect-v2", "version"), "2"))
    assert "version 2 is not recorded" in line

    monkeypatch.setattr(behaviour, "RECORD", tmp_path / "behaviour.json")
    behaviour.RECORD.write_text(json.dumps(recorded))
    assert behaviour.record(changed(("model", "scenario rated"))) != []
    assert json.loads(behaviour.RECORD.read_text()) == recorded  # nothing written
    bumped = changed(("model", "scenario rated"))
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


def test_every_built_in_agent_is_guarded():
    """Each agent pump-env installs (its entry points) is run by the guard and has a
    version, so none can change its actions unseen."""
    import importlib.metadata

    from pump_env.benchmark.agents import agent_version

    ours = {ep.name for ep in importlib.metadata.entry_points(group="pump_env.agents")
            if ep.value.startswith("agents.")}
    guarded = {spec.partition("=")[0] for spec, _ in behaviour.AGENTS}
    assert ours == guarded
    assert all(agent_version(spec) is not None for spec, _ in behaviour.AGENTS)
