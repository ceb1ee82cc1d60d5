"""The agent plug-in layer: what an agent is, and how the runner finds one by name.

An agent is any object with ``act(obs, info) -> actions`` over a batch of sub-envs
(:class:`Agent`). A *factory* makes one for an env id: ``factory(env_id)``, or
``factory(env_id, arg)`` for a spec ``NAME=ARG`` (a model file, for instance). The
runner finds factories, in order:

1. registered in this process with :func:`register`;
2. installed as entry points of the group ``pump_env.agents`` (pump-env's own baselines
   are registered this way in its ``pyproject.toml``; another package adds its agents
   the same way, without editing pump-env);
3. ``module:callable`` or ``path/to/file.py:callable`` — imported and called, so it is
   code that runs: give only files you trust.

A factory may carry a ``version`` attribute (a string), bumped by its author whenever
the agent's actions change: a result records it (:func:`agent_version`) with the SHA-256 of
the model file the spec names (:func:`model_files`), and the leaderboard takes a result as
fresh only while both are today's. pump-env's built-in baselines each have one, held to
their behaviour by the behaviour test (``tests/behaviour.py``).

pump-env's runner and CLI depend on this layer, never on the :mod:`agents` package
itself; the baselines in :mod:`agents` depend on :mod:`pump_env`.
"""

from __future__ import annotations

import glob
import importlib
import importlib.metadata
import importlib.util
import inspect
import pathlib
import sys
from typing import Callable, Protocol, runtime_checkable

import numpy as np

GROUP = "pump_env.agents"
_REGISTERED: dict[str, Callable] = {}


@runtime_checkable
class Agent(Protocol):
    """Acts on a batch: ``obs`` (N, ...) observations and ``info`` the vector env's info
    dict of arrays (ground-truth labels included: an honest agent does not read them);
    returns (N,) int actions."""

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray: ...


def register(name: str, factory: Callable) -> None:
    """Make ``factory`` available as agent ``name`` in this process."""
    if not name or "=" in name or ":" in name:
        raise ValueError(f"agent name {name!r}: must be non-empty without '=' or ':'")
    _REGISTERED[name] = factory


def _entry_points() -> dict:
    return {ep.name: ep for ep in importlib.metadata.entry_points(group=GROUP)}


def available() -> list[str]:
    """Names of every registered and installed agent."""
    return sorted(set(_REGISTERED) | set(_entry_points()))


def _factory(name: str) -> Callable:
    if name in _REGISTERED:
        return _REGISTERED[name]
    eps = _entry_points()
    if name in eps:
        return eps[name].load()
    if ":" not in name:
        raise ValueError(f"unknown agent {name!r}: available are {', '.join(available())}, "
                         "or give module:callable or path/to/file.py:callable")
    module, attr = name.rsplit(":", 1)
    try:
        factory = getattr(_import_module(module), attr)
    except (ImportError, AttributeError, OSError, SyntaxError) as err:
        raise ValueError(f"cannot load agent {name!r}: {err}") from None
    if not callable(factory):
        raise ValueError(f"agent {name!r}: {attr} is a {type(factory).__name__}, not a callable "
                         "that makes an agent from the env id")
    return factory


#: Agent files (``path/file.py``) this process has run, by resolved path: a file is run once,
#: however often its agent is looked up (to load it, then to read its version).
_FILES: dict[pathlib.Path, object] = {}


def _import_module(module: str):
    """A module by file path (``.py``, run once per process) or name, found first in the
    current folder."""
    if module.endswith(".py"):
        path = pathlib.Path(module)
        if not path.is_file():
            raise ImportError(f"no file {module}")
        if path.resolve() not in _FILES:
            spec = importlib.util.spec_from_file_location(path.stem, path)
            loaded = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(loaded)
            _FILES[path.resolve()] = loaded
        return _FILES[path.resolve()]
    if "" not in sys.path and str(pathlib.Path.cwd()) not in sys.path:
        sys.path.insert(0, str(pathlib.Path.cwd()))  # as `python -c` would: the user's folder
    return importlib.import_module(module)


def load_agent(spec: str, env_id: str) -> Agent:
    """The agent ``spec`` (``NAME``, ``NAME=ARG`` or ``module:callable``) for ``env_id``."""
    name, eq, arg = spec.partition("=")
    if eq and not arg:
        raise ValueError(f"agent {spec!r}: give a value after '=' (for instance a model file)")
    factory = _factory(name)  # the whole spec when it has no '='
    args = (env_id, arg) if eq else (env_id,)
    try:
        inspect.signature(factory).bind(*args)
    except TypeError:
        raise ValueError(f"agent {spec!r}: {name} takes no argument after '='" if eq else
                         f"agent {spec!r}: it needs an argument, {name}=VALUE") from None
    except ValueError:  # no signature to inspect (a builtin): let the call decide
        pass
    agent = factory(*args)
    if not isinstance(agent, Agent):
        raise ValueError(f"agent {spec!r}: its factory returned {type(agent).__name__}, which has no "
                         "act(obs, info) method")
    return agent


#: Files beside a model that agents read with it (PPO on features keeps its healthy map and
#: standardisation in ``MODEL.features.npz``, the features agent a Detect operating point
#: chosen for its model in ``MODEL.alarm.json`` and a Diagnose declaration rule in
#: ``MODEL.declare.json``): ``MODEL.*`` with these endings.
SIDECAR_ENDINGS = (".npz", ".json")
#: Sidecars that only one task's agent reads, by ending: a rule chosen for Diagnose does
#: not change what acts on Detect, so it is no part of a Detect row's identity (and back).
TASK_SIDECARS = {".alarm.json": "detect", ".declare.json": "diagnose"}


def agent_version(spec: str) -> str | None:
    """The ``version`` of agent ``spec``'s factory (its behaviour: bumped by hand when the
    agent's actions change, held by the behaviour test for the built-in baselines), or
    None for a factory that declares none (its results are never taken as fresh)."""
    version = getattr(_factory(spec.partition("=")[0]), "version", None)
    return None if version is None else str(version)


def model_files(spec: str, root: pathlib.Path | None = None, task: str | None = None) -> dict[str, str]:
    """The SHA-256 of the file agent ``spec``'s argument names (a trained model; an
    argument that is no file, a number say, gives none) and of its sidecars
    (:data:`SIDECAR_ENDINGS`; given the ``task`` it acts on, not those another task's
    agent alone reads, :data:`TASK_SIDECARS`), keyed by the path as the spec gives it. A
    relative path is taken from ``root`` (default: the current folder). With
    :func:`agent_version` this identifies what acts: a model retrained under the same name
    has another digest."""
    from ..versions import file_sha256

    _, eq, arg = spec.partition("=")
    model = (root or pathlib.Path()) / arg if eq else None
    if model is None or not model.is_file():
        return {}
    others = tuple(ending for ending, owner in TASK_SIDECARS.items() if task not in (None, owner))
    sidecars = [p for p in sorted(model.parent.glob(glob.escape(model.name) + ".*"))
                if p.is_file() and p.name.endswith(SIDECAR_ENDINGS) and not (others and p.name.endswith(others))]
    return {arg + path.name[len(model.name):]: file_sha256(path) for path in [model, *sidecars]}
