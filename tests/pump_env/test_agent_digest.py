"""The agent digest: which code and model file a result's agent acted with, so that a model
retrained under the same name or a baseline's changed code makes its results stale."""

import json
import sys

import pytest

from pump_env.benchmark import agents as plugin
from pump_env.benchmark.agents import agent_digest
from pump_env.cli import main

FACTORY = '''"""An agent package for the digest's tests."""
from typing import TYPE_CHECKING

from ._helpers import ONE
from .sub import deep

if TYPE_CHECKING:
    from . import _typing_only


class Up:
    """Always alarms."""

    def __init__(self, env_id, arg=None):
        from . import _lazy  # deferred, in the factory's own module: followed

        self.arg = arg

    def act(self, obs, info):
        """Every sub-env alarms."""
        return obs[:, 0, 0].astype(int) * 0 + ONE
'''


HELPERS = "ONE = 1\n\n\ndef later():\n    from . import _helpers_deferred\n"


@pytest.fixture
def package(tmp_path, monkeypatch):
    """A package ``digest_pkg`` on sys.path: ``agent.Up`` (registered as ``up``), which
    imports ``_helpers`` and ``sub.deep`` at import time (``deep`` imports ``.._base``
    and ``from . import leaf``; ``_helpers`` imports ``_helpers_deferred`` inside a
    function), ``_lazy`` inside a function and ``_typing_only`` for type checkers only."""
    root = tmp_path / "digest_pkg"
    (root / "sub").mkdir(parents=True)
    (root / "__init__.py").write_text("")
    (root / "agent.py").write_text(FACTORY)
    for name, text in (("_helpers", HELPERS), ("_helpers_deferred", "X = 1\n"), ("_lazy", "X = 1\n"),
                       ("_typing_only", "X = 1\n"),
                       ("_base", "X = 1\n"), ("sub/__init__", ""), ("sub/leaf", "X = 1\n"),
                       ("sub/deep", "from .._base import X\nfrom . import leaf\n")):
        (root / f"{name}.py").write_text(text)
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
    (package / "_helpers.py").write_text(HELPERS + "# a comment\n")
    assert agent_digest("up") == before
    (package / "_helpers.py").write_text(HELPERS.replace("ONE = 1", "ONE = 2"))
    changed = agent_digest("up")
    assert changed != before  # code the factory's module imports when it is imported
    source.write_text(FACTORY.replace("* 0 + ONE", "* 0 + ONE + 0"))
    assert agent_digest("up") not in (before, changed)


def test_the_digest_follows_relative_imports_packages_and_the_factorys_deferred_ones(package):
    """Level-2 and ``from . import`` imports are followed, with the packages they lie in,
    and so are the factory module's imports inside functions; a helper's imports inside
    functions and imports under ``if TYPE_CHECKING:`` are not."""
    followed = set(plugin._own_modules("digest_pkg.agent"))
    assert followed == {"digest_pkg", "digest_pkg.agent", "digest_pkg._helpers", "digest_pkg.sub",
                        "digest_pkg.sub.deep", "digest_pkg.sub.leaf", "digest_pkg._base", "digest_pkg._lazy"}
    before = agent_digest("up")
    for name in ("_helpers_deferred", "_typing_only"):
        (package / f"{name}.py").write_text("X = 2\n")
    assert agent_digest("up") == before
    for name in ("_lazy", "_base", "sub/leaf", "sub/__init__"):
        (package / f"{name}.py").write_text("X = 3\n")
        assert agent_digest("up") != before, name
        before = agent_digest("up")


def test_a_users_file_agent_is_digested_by_that_file(tmp_path):
    path = tmp_path / "json.py"  # named as a module already imported: that one must not be hashed
    path.write_text(FACTORY.replace("from ._helpers import ONE\nfrom .sub import deep\n", "ONE = 1\n")
                    .replace("from . import _typing_only", "pass").replace("from . import _lazy  # deferred: not followed", "pass"))
    spec = f"{path}:Up"
    first = agent_digest(spec)
    path.write_text(path.read_text().replace("+ ONE", "+ ONE + 0"))
    assert agent_digest(spec) != first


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
    (tmp_path / "m.bin.tmp").write_bytes(b"a crash's leftover")  # not a sidecar
    (tmp_path / "m.bin.key.npz").mkdir()  # nor is a folder
    assert agent_digest(f"up={model}") == third
    assert agent_digest("up=m.bin", root=tmp_path) == third  # a relative path, from root
    assert agent_digest("up=30") == agent_digest("up=31")  # an argument that names no file


def test_a_built_in_baselines_digest_covers_the_code_it_runs():
    """The PPO agent computes its observations with ``agents.features`` (imported inside
    its functions), so its digest covers that module; the blind agents' does not."""
    assert set(plugin._own_modules("agents.rl")) == {"agents", "agents._args", "agents.detectors",
                                                     "agents.features", "agents.rl"}
    assert set(plugin._own_modules("agents.blind")) == {"agents", "agents._args", "agents.blind"}
    with pytest.raises(ValueError, match="unknown agent 'nobody'"):
        agent_digest("nobody")


def test_evaluate_writes_the_agents_digest(tmp_path):
    out = tmp_path / "r.json"
    assert main(["evaluate", "never", "--suite", "detect-v2", "--split", "quick", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["agent"] == "never" and data["agent_digest"] == agent_digest("never")
