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
import glob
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


def _spec(name: str):
    """The import spec of module ``name``, or None (finding it imports its parent
    packages, which the agent's own module has imported already)."""
    try:
        return importlib.util.find_spec(name)
    except (ImportError, ValueError, AttributeError):  # not a module (a class, a constant)
        return None


def _own_modules(name: str) -> dict[str, pathlib.Path]:
    """Module ``name`` and the modules of its top-level package that it imports, anywhere
    in it (inside functions too: the baselines defer heavy modules so), then, transitively,
    those that these import when they are imported, with the packages they all lie in
    (their ``__init__`` runs too): module name -> source file. Not followed: imports inside
    the functions of the modules reached, and imports under ``if TYPE_CHECKING:``."""
    package = name.split(".")[0]
    found, todo = {}, [name]
    while todo:
        module = todo.pop()
        spec = None if module in found else _spec(module)
        if spec is None or not (spec.origin or "").endswith(".py"):
            continue
        found[module] = pathlib.Path(spec.origin)
        home = module if spec.submodule_search_locations is not None else module.rpartition(".")[0]
        tree = ast.parse(found[module].read_text(encoding="utf-8"), filename=spec.origin)
        for node in _import_time_nodes(tree, functions=module == name):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = importlib.util.resolve_name("." * node.level + (node.module or ""), home) \
                    if node.level else node.module
                names = [base] + [f"{base}.{a.name}" for a in node.names]
            else:
                continue
            for imported in names:
                parts = imported.split(".")
                if parts[0] == package:
                    todo += [".".join(parts[:k]) for k in range(1, len(parts) + 1)]
    return dict(sorted(found.items()))


def _import_time_nodes(tree: ast.AST, functions: bool = False):
    """The nodes of a module that run when it is imported (with ``functions``, also those
    of its function bodies); ``if TYPE_CHECKING:`` blocks left out."""
    skip = () if functions else (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)
    todo = [tree]
    while todo:
        node = todo.pop()
        yield node
        todo += [c for c in ast.iter_child_nodes(node) if not isinstance(c, skip) and not _type_checking(c)]


def _type_checking(node: ast.AST) -> bool:
    test = getattr(node, "test", None) if isinstance(node, ast.If) else None
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or \
        (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


#: Files beside a model that agents read with it (PPO on features keeps its healthy map and
#: standardisation in ``MODEL.features.npz``): ``MODEL.*`` with these endings.
SIDECAR_ENDINGS = (".npz",)


def agent_digest(spec: str, root: pathlib.Path | None = None) -> str:
    """12 hex digits over what makes agent ``spec`` act: the code (docstrings, comments and
    layout left out: :func:`.model_hash.canonical_code`) of its factory's module and of the modules
    of its package that it imports (:func:`_own_modules`; for a
    ``path/file.py:callable`` spec, that file), and the bytes of the file its argument
    names (a model; not a folder) with the model's sidecars (:data:`SIDECAR_ENDINGS`). The
    leaderboard re-runs a result whose agent digest is not today's, so retraining a model
    under the same name or changing the code of a baseline's module runs it again. A
    relative model path is taken from ``root`` (default: the current folder)."""
    from .model_hash import code_of

    name, eq, arg = spec.partition("=")
    factory_name = name if eq else spec
    module_part = factory_name.rpartition(":")[0]
    if module_part.endswith(".py"):  # a user's file: that file alone (not run again here)
        if not pathlib.Path(module_part).is_file():
            raise ValueError(f"cannot load agent {factory_name!r}: no file {module_part}")
        sources = {pathlib.Path(module_part).name: pathlib.Path(module_part)}
    else:
        module = inspect.getmodule(_factory(factory_name))
        sources = _own_modules(module.__name__) if module is not None and module.__name__ != "__main__" else {}
    digest = hashlib.sha256()
    for key, path in sources.items():
        digest.update(key.encode())
        digest.update(code_of(path))
    model = (root or pathlib.Path()) / arg if eq else None
    if model is not None and model.is_file():
        sidecars = [p for p in sorted(model.parent.glob(glob.escape(model.name) + ".*"))
                    if p.is_file() and p.name.endswith(SIDECAR_ENDINGS)]
        for path in [model, *sidecars]:
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]
