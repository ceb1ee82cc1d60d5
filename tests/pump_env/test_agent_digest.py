"""The agent digest: which code and model file a result's agent acted with, so that a model
retrained under the same name or a baseline's changed code makes its results stale."""

import json
import sys

import pytest

from pump_env.benchmark import agents as plugin
from pump_env.benchmark.agents import agent_digest
from pump_env.cli import main

FACTORY = '''"""An agent package for the digest's tests."""
from ._helpers import ONE


class Up:
    """Always alarms."""

    def __init__(self, env_id, arg=None):
        self.arg = arg

    def act(self, obs, info):
        """Every sub-env alarms."""
        return obs[:, 0, 0].astype(int) * 0 + ONE
'''


@pytest.fixture
def package(tmp_path, monkeypatch):
    """A package ``digest_pkg`` on sys.path: ``agent.Up`` (registered as ``up``), which
    imports ``_helpers`` at import time and ``_lazy`` inside a function."""
    root = tmp_path / "digest_pkg"
    root.mkdir()
    (root / "__init__.py").write_text("")
    (root / "agent.py").write_text(FACTORY)
    (root / "_helpers.py").write_text("ONE = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in [m for m in sys.modules if m.startswith("digest_pkg")]:
        monkeypatch.delitem(sys.modules, name)
    import digest_pkg.agent

    monkeypatch.setitem(plugin._REGISTERED, "up", digest_pkg.agent.Up)
    return root


def test_the_digest_follows_the_factorys_code_and_its_import_time_helpers_not_prose(package):
    before = agent_digest("up")
    assert len(before) == 12
    source = package / "agent.py"
    source.write_text(FACTORY.replace("Always alarms.", "Raises the alarm at every step."))
    assert agent_digest("up") == before  # prose
    (package / "_helpers.py").write_text("ONE = 1  # a comment\n")
    assert agent_digest("up") == before
    (package / "_helpers.py").write_text("ONE = 2\n")
    changed = agent_digest("up")
    assert changed != before  # code the factory's module imports when it is imported
    source.write_text(FACTORY.replace("* 0 + ONE", "* 0 + ONE + 0"))
    assert agent_digest("up") not in (before, changed)


def test_the_digest_follows_the_model_file_and_its_sidecars_bytes(package, tmp_path):
    model = tmp_path / "m.bin"
    model.write_bytes(b"weights one")
    first = agent_digest(f"up={model}")
    assert agent_digest(f"up={model}") == first and first != agent_digest("up")
    model.write_bytes(b"weights two")  # retrained under the same name
    second = agent_digest(f"up={model}")
    assert second != first
    (tmp_path / "m.bin.features.npz").write_bytes(b"sidecar")
    third = agent_digest(f"up={model}")
    assert third not in (first, second)
    assert agent_digest("up=m.bin", root=tmp_path) == third  # a relative path, from root
    assert agent_digest("up=30") == agent_digest("up=31")  # an argument that names no file


def test_a_built_in_baselines_digest_covers_its_package_helpers_only():
    """``never`` lives in ``agents.detectors`` (with ``agents._args``); the features agent
    adds ``agents.features``: a change to the features baseline leaves ``never`` fresh."""
    import inspect
    import pathlib

    def files(name):
        module = inspect.getmodule(plugin._factory(name))
        return {p.name for p in plugin._own_modules(pathlib.Path(module.__file__), "agents")}

    assert files("never") == {"_args.py", "detectors.py"}
    assert files("features") == {"_args.py", "detectors.py", "features.py"}
    with pytest.raises(ValueError, match="unknown agent 'nobody'"):
        agent_digest("nobody")


def test_evaluate_writes_the_agents_digest(tmp_path):
    out = tmp_path / "r.json"
    assert main(["evaluate", "never", "--suite", "detect-v2", "--split", "quick", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["agent"] == "never" and data["agent_digest"] == agent_digest("never")
