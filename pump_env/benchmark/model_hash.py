"""The model hash: which code and defaults computed a result's observations, labels and scores.

A suite hash (:meth:`pump_env.benchmark.suites.Suite.version_hash`) says *which episodes*
were scored; the model hash says *what computed them*: the syntax trees (docstrings and
comments left out, so editing prose does not invalidate results) of every module that
computes observations, labels, rewards and metrics — the simulator (:mod:`dynamics`), the
fault models (:mod:`faults`), the sensors, load cycles, sampler, scenarios, environments
and the benchmark's runner and metrics — and the default parameter values of the model.
Results carry both hashes; the leaderboard re-runs a row whose model hash is not today's,
and a test refuses committed results that are stale.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import json
import pathlib

_ROOT = pathlib.Path(__file__).resolve().parents[2]
#: Sources hashed, relative to the repository root (folders: every ``.py`` inside).
SOURCES = ("dynamics", "faults", "pump_env/envs", "pump_env/scenarios", "pump_env/sampler.py",
           "pump_env/loads.py", "pump_env/sensors.py", "pump_env/noise.py", "pump_env/vector.py",
           "pump_env/datasets.py", "pump_env/benchmark/runner.py", "pump_env/benchmark/metrics.py",
           "pump_env/benchmark/suites.py", "pump_env/benchmark/visibility.py")


def _without_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) \
                and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
            node.body = body[1:] or [ast.Pass()]
    return tree


#: Left out: modules only the piston-fidelity model runs (:mod:`dynamics.fidelity`). The
#: benchmark's results are mean-value results, which these cannot change; a piston-fidelity
#: result would need a hash of its own.
PISTON_ONLY = ("dynamics/fidelity.py", "dynamics/blocks/piston_chamber.py")
#: Left out: the generators of :mod:`dynamics.model` and :mod:`dynamics.model_jacobian`.
#: What they write is hashed, and tests hold both written files to them, so a change to a
#: generator that changes the equations changes the hash through its output.
GENERATORS = ("dynamics/assemble.py", "dynamics/autodiff.py")


def syntax_of(path: pathlib.Path) -> bytes:
    """The syntax tree of a Python file, docstrings left out, as bytes to hash (so editing
    prose changes no hash)."""
    return ast.dump(_without_docstrings(ast.parse(path.read_text(), filename=str(path))),
                    annotate_fields=False).encode()


def _files() -> list[pathlib.Path]:
    out = []
    for rel in SOURCES:
        path = _ROOT / rel
        out += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    return [p for p in out if p.relative_to(_ROOT).as_posix() not in PISTON_ONLY + GENERATORS]


@functools.lru_cache(maxsize=1)
def model_hash() -> str:
    """12 hex digits over the hashed sources' syntax trees and the model's defaults."""
    from dynamics.layout import PARAMETER_SPECS

    digest = hashlib.sha256()
    for path in _files():
        digest.update(path.relative_to(_ROOT).as_posix().encode())
        digest.update(syntax_of(path))
    defaults = {name: spec.default for name, spec in PARAMETER_SPECS.items()}
    digest.update(json.dumps(defaults, sort_keys=True).encode())
    return digest.hexdigest()[:12]
