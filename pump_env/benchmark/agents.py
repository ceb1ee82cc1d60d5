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

pump-env's runner and CLI depend on this layer, never on the :mod:`agents` package
itself; the baselines in :mod:`agents` depend on :mod:`pump_env`.
"""

from __future__ import annotations

import ast
import hashlib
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


def _import_module(module: str):
    """A module by file path (``.py``) or name, found first in the current folder."""
    if module.endswith(".py"):
        path = pathlib.Path(module)
        if not path.is_file():
            raise ImportError(f"no file {module}")
        spec = importlib.util.spec_from_file_location(path.stem, path)
        loaded = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(loaded)
        return loaded
    if "" not in sys.path and str(pathlib.Path.cwd()) not in sys.path:
        sys.path.insert(0, str(pathlib.Path.cwd()))  # as `python -c` would: the user's folder
    return importlib.import_module(module)


def load_agent(spec: str, env_id: str) -> Agent:
    """The agent ``spec`` (``NAME``, ``NAME=ARG`` or ``module:callable``) for ``env_id``."""
    name, eq, arg = spec.partition("=")
    if eq and not arg:
        raise ValueError(f"agent {spec!r}: give a value after '=' (for instance a model file)")
    factory = _factory(name) if eq else _factory(spec)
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


def _own_modules(path: pathlib.Path, package: str | None) -> list[pathlib.Path]:
    """``path`` and, transitively, the modules of its own top-level ``package`` that it
    imports when it is imported (not the imports inside functions, which the baselines use
    to defer heavy modules: those targets are not followed), sorted."""
    seen, todo = set(), [path.resolve()]
    while todo:
        here = todo.pop()
        if here in seen:
            continue
        seen.add(here)
        if package is None:
            continue
        home = here.relative_to(_package_root(here, package)).with_suffix("").parts[:-1]  # its package
        for node in _import_time_nodes(ast.parse(here.read_text(), filename=str(here))):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:  # relative: level 1 is the module's own package
                    base = ".".join([*home[:len(home) - node.level + 1], *([base] if base else [])])
                names = [base] + [f"{base}.{a.name}" for a in node.names]
            for name in names:
                if name.split(".")[0] != package:
                    continue
                spec = importlib.util.find_spec(name) if _importable(name) else None
                if spec is not None and spec.origin and spec.origin.endswith(".py"):
                    todo.append(pathlib.Path(spec.origin).resolve())
    return sorted(seen)


def _import_time_nodes(tree: ast.AST):
    """The nodes of a module that run when it is imported (function bodies left out)."""
    todo = [tree]
    while todo:
        node = todo.pop()
        yield node
        todo += [c for c in ast.iter_child_nodes(node)
                 if not isinstance(c, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))]


def _package_root(path: pathlib.Path, package: str) -> pathlib.Path:
    for parent in path.parents:
        if parent.name == package:
            return parent.parent
    raise ValueError(f"{path} is not inside package {package!r}")


def _importable(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def agent_digest(spec: str, root: pathlib.Path | None = None) -> str:
    """12 hex digits over what makes agent ``spec`` act: the syntax trees (docstrings left
    out, as :func:`.model_hash.model_hash` does) of its factory's module and of the modules
    of the same package that it imports (:func:`_own_modules`), and the bytes of the file
    its argument names (a model) with that file's sidecars (``FILE.*`` beside it), if it
    names one. The
    leaderboard re-runs a result whose agent digest is not today's, so retraining a model
    under the same name or changing a baseline's code invalidates its rows. A relative
    model path is taken from ``root`` (default: the current folder)."""
    from .model_hash import syntax_of

    name, eq, arg = spec.partition("=")
    factory = _factory(name if eq else spec)
    module = inspect.getmodule(factory)
    source = inspect.getsourcefile(module) if module is not None else None
    digest = hashlib.sha256()
    if source is not None:
        package = module.__name__.split(".")[0] if "." in module.__name__ else None
        for path in _own_modules(pathlib.Path(source), package):
            home = _package_root(path, package) if package else path.parent
            digest.update(path.relative_to(home).as_posix().encode())
            digest.update(syntax_of(path))
    model = (root or pathlib.Path()) / arg if eq else None
    if model is not None and model.is_file():
        for path in [model, *sorted(model.parent.glob(model.name + ".*"))]:
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]
