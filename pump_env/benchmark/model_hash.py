"""The model hash: which code and defaults computed a result's observations, labels and scores.

A suite hash (:meth:`pump_env.benchmark.suites.Suite.version_hash`) says *which episodes*
were scored; the model hash says *what computed them*: the code (:func:`canonical_code`:
tokens, with docstrings, comments and layout left out, so editing prose does not
invalidate results, and the same on every Python from 3.10) of every module that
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
import io
import json
import pathlib
import tokenize

_ROOT = pathlib.Path(__file__).resolve().parents[2]
#: Sources hashed, relative to the repository root (folders: every ``.py`` inside).
SOURCES = ("dynamics", "faults", "pump_env/envs", "pump_env/scenarios", "pump_env/sampler.py",
           "pump_env/loads.py", "pump_env/sensors.py", "pump_env/noise.py", "pump_env/vector.py",
           "pump_env/datasets.py", "pump_env/benchmark/runner.py", "pump_env/benchmark/metrics.py",
           "pump_env/benchmark/suites.py", "pump_env/benchmark/visibility.py")


def _docstring_starts(tree: ast.AST, lines: list[str]) -> set[tuple[int, int]]:
    """Where (line, character column) each docstring of a module's syntax tree starts: the
    string that opens a module's, class's or function's body (or any other block's body:
    such a string does nothing either). ``ast`` counts columns in UTF-8 bytes, ``tokenize``
    in characters."""
    starts = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) \
                and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
            line, col = body[0].lineno, body[0].col_offset
            starts.add((line, len(lines[line - 1].encode()[:col].decode())))
    return starts


def canonical_code(source: str) -> str:
    """The code of a Python source as text to hash: its tokens, with comments, docstrings,
    blank lines, indentation widths and line breaks inside brackets left out (so editing
    prose or layout changes no hash), each f-string one token as written. The same on every
    Python from 3.10 on, which a dump of the syntax tree is not (3.12 and 3.13 add fields),
    and Python 3.12's tokenizer splits f-strings, so they are joined back."""
    lines = io.StringIO(source).readlines()  # split as the tokenizer reads (not str.splitlines)
    docstrings = _docstring_starts(ast.parse(source), lines)
    line_start = [0]
    for line in lines:
        line_start.append(line_start[-1] + len(line))

    def offset(pos):  # a tokenizer (line, column) as an index into source
        return line_start[pos[0] - 1] + pos[1]

    f_open, f_close = getattr(tokenize, "FSTRING_START", None), getattr(tokenize, "FSTRING_END", None)
    structure = ("NEWLINE", "INDENT", "DEDENT")
    out, f_start, depth, drop_newline = [], None, 0, False
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if f_open is not None and tok.type == f_open:
            f_start = tok.start if depth == 0 else f_start
            depth += 1
        elif depth:
            if tok.type == f_close:
                depth -= 1
                if depth == 0:
                    out.append("S" + source[offset(f_start):offset(tok.end)])
        elif tok.type in (tokenize.COMMENT, tokenize.NL, tokenize.ENCODING, tokenize.ENDMARKER):
            continue
        elif tok.type == tokenize.STRING and tok.start in docstrings:
            # a docstring on a line of its own goes with its line end; one after "if a:"
            # or "class E(X):" on the same line leaves the line end, which ends that block
            drop_newline = not out or out[-1] in structure
            continue
        elif tok.type == tokenize.NEWLINE and drop_newline:
            pass
        elif tok.type in (tokenize.INDENT, tokenize.DEDENT, tokenize.NEWLINE):
            out.append(tokenize.tok_name[tok.type])
        else:
            out.append(("S" if tok.type == tokenize.STRING else "T") + tok.string)
        drop_newline = False
    return "\x00".join(out)


def code_of(path: pathlib.Path) -> bytes:
    """:func:`canonical_code` of a Python file, as bytes to hash."""
    return canonical_code(path.read_text(encoding="utf-8")).encode()


#: Left out: modules only the piston-fidelity model runs (:mod:`dynamics.fidelity`). The
#: benchmark's results are mean-value results, which these cannot change; a piston-fidelity
#: result would need a hash of its own.
PISTON_ONLY = ("dynamics/fidelity.py", "dynamics/blocks/piston_chamber.py")
#: Left out: the generators of :mod:`dynamics.model` and :mod:`dynamics.model_jacobian`.
#: What they write is hashed, and tests hold both written files to them, so a change to a
#: generator that changes the equations changes the hash through its output.
GENERATORS = ("dynamics/assemble.py", "dynamics/autodiff.py")


def _files() -> list[pathlib.Path]:
    out = []
    for rel in SOURCES:
        path = _ROOT / rel
        out += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    return [p for p in out if p.relative_to(_ROOT).as_posix() not in PISTON_ONLY + GENERATORS]


@functools.lru_cache(maxsize=1)
def model_hash() -> str:
    """12 hex digits over the hashed sources' code (:func:`canonical_code`) and the
    model's defaults."""
    from dynamics.layout import PARAMETER_SPECS

    digest = hashlib.sha256()
    for path in _files():
        digest.update(path.relative_to(_ROOT).as_posix().encode())
        digest.update(code_of(path))
    defaults = {name: spec.default for name, spec in PARAMETER_SPECS.items()}
    digest.update(json.dumps(defaults, sort_keys=True).encode())
    return digest.hexdigest()[:12]
