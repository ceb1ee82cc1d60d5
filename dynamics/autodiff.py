"""Analytic Jacobian kernels generated from the model's own source (forward-mode AD).

The integrator needs J = ∂f/∂y of the right-hand side at every step. A forward-difference
Jacobian costs one right-hand-side evaluation per state and is accurate to about √ε; this
module instead reads the Python source of a model function (``dynamics.model.evaluate_given``
and every compiled block or law it calls) and writes a new Python function that computes
f and J together, exactly, by the chain rule — forward-mode automatic differentiation by
source transformation (Griewank & Walther, *Evaluating Derivatives*, SIAM 2008, ch. 3).
A future model (the piston-resolved one) gets its Jacobian the same way.

How the code is written:

* Every called kernel is inlined, so the generated function is one straight block of
  scalar code that numba compiles to registers, with no calls and no allocation.
* Each scalar carries the tangents only of the states it can depend on, found statically
  (the union over both arms of every branch), so the structural zeros of J cost nothing.
* Branches stay branches: the derivative of a piecewise law is the derivative of the arm
  taken, as the integrator's error control assumes; ``min``, ``max``, ``abs`` and
  conditional expressions become branches too. Early ``return`` statements are folded
  into if/else first. Loops over ``range(constant)`` are unrolled.
* Block ``if sig.size > 0:`` (signal output) is dropped: the Jacobian needs only f.
* Kernels may be called with keyword arguments (the written model names every one).

The supported subset is what the model uses: arithmetic, ``**``, ``math`` functions
(sqrt, exp, log, log10, log1p, sin, cos, tan, tanh), ``abs``/``min``/``max``, comparisons,
``and``/``or``/``not``, conditional expressions, tuple returns and unpacking, augmented
assignment, constant-index reads of the state ``y`` and of ``p`` and ``u``, writes to
``dy``, and ``x % c`` for a constant ``c`` (an angle wrapped to one turn). Anything else
raises :class:`UnsupportedSource` naming the construct.

``python -m dynamics.autodiff`` rewrites ``dynamics/model_jacobian.py``; a test checks the
committed file is what the generator writes today, so it cannot drift from the model.
"""

from __future__ import annotations

import ast
import inspect
import math
import pathlib
import textwrap

_MATH_UNARY = ("sqrt", "exp", "log", "log10", "log1p", "sin", "cos", "tan", "tanh")


class UnsupportedSource(ValueError):
    """A construct of the model source the generator does not differentiate."""


class Value:
    """A generated scalar: the expression holding its value and its nonzero tangents."""

    __slots__ = ("code", "tangents")

    def __init__(self, code: str, tangents: dict[int, str] | None = None):
        self.code = code
        self.tangents = tangents or {}

    @property
    def constant(self) -> bool:
        return not self.tangents


def _always_returns(stmts: list[ast.stmt]) -> bool:
    if not stmts:
        return False
    last = stmts[-1]
    if isinstance(last, ast.Return):
        return True
    return isinstance(last, ast.If) and _always_returns(last.body) and _always_returns(last.orelse)


def fold_returns(stmts: list[ast.stmt]) -> list[ast.stmt]:
    """Rewrite early returns so that every return ends its path: the statements after an
    ``if`` whose one arm returns move into the other arm."""
    out: list[ast.stmt] = []
    for i, s in enumerate(stmts):
        if isinstance(s, ast.Return):
            out.append(s)
            return out
        if isinstance(s, ast.If):
            body, orelse = fold_returns(s.body), fold_returns(s.orelse)
            rest = stmts[i + 1:]
            b_ret, o_ret = _always_returns(body), _always_returns(orelse)
            if rest and (b_ret or o_ret):
                if not b_ret:
                    body = fold_returns(body + rest)
                elif not o_ret:
                    orelse = fold_returns(orelse + rest)
                out.append(ast.If(test=s.test, body=body, orelse=orelse))
                return out
            out.append(ast.If(test=s.test, body=body, orelse=orelse))
            continue
        if isinstance(s, (ast.For, ast.While)) and any(isinstance(n, ast.Return) for n in ast.walk(s)):
            raise UnsupportedSource("return inside a loop")
        out.append(s)
    return out


def _function_ast(func) -> tuple[ast.FunctionDef, dict]:
    """The FunctionDef of a (compiled) Python function and its module globals."""
    py = getattr(func, "py_func", func)
    tree = ast.parse(textwrap.dedent(inspect.getsource(py)))
    fdef = tree.body[0]
    if not isinstance(fdef, ast.FunctionDef):
        raise UnsupportedSource(f"{py.__name__}: not a plain function")
    return fdef, py.__globals__


class _Scope:
    """Source names of one (inlined) function -> Values, with the function's globals."""

    def __init__(self, names: dict[str, Value], globals_: dict, label: str):
        self.names = names
        self.globals = globals_
        self.label = label


class Generator:
    """Writes the forward-mode derivative of one model function.

    ``func(y, a, b, ..., dy, sig)`` is the model's right-hand side, with any number of
    constant arrays between the state and ``dy`` (parameters, inputs, the input laws'
    values); the generated function ``name(y, a, b, ..., dy, jac)`` writes f into ``dy``
    and ∂f/∂y into ``jac`` (n × n).
    """

    def __init__(self, func, n_states: int, name: str = "jacobian"):
        self.func = func
        self.n = n_states
        self.name = name
        self.lines: list[str] = []
        self.indent = 1
        self.count = 0
        self.outputs: dict[int, Value] = {}

    # -- emission helpers ---------------------------------------------------------
    def emit(self, line: str) -> None:
        self.lines.append("    " * self.indent + line)

    def fresh(self) -> str:
        self.count += 1
        return f"t{self.count}"

    def bind(self, code: str, tangents: dict[int, str]) -> Value:
        """Assign a value expression and its tangent expressions to fresh variables."""
        name = self.fresh()
        self.emit(f"{name} = {code}")
        out = {}
        for k, expr in sorted(tangents.items()):
            out[k] = f"{name}_d{k}"
            self.emit(f"{out[k]} = {expr}")
        return Value(name, out)

    # -- entry point --------------------------------------------------------------
    def generate(self) -> str:
        fdef, globals_ = _function_ast(self.func)
        args = [a.arg for a in fdef.args.args]
        if len(args) < 4:
            raise UnsupportedSource(f"{fdef.name}: expected (y, arrays..., dy, sig)")
        self.state, self.arrays, self.dy, self.sig = args[0], set(args[1:-2]), args[-2], args[-1]
        scope = _Scope({}, globals_, fdef.name)
        self.block(_body(fdef), scope)
        self.emit("# outputs: f and its Jacobian")
        for i in range(self.n):
            v = self.outputs.get(i)
            if v is None:
                raise UnsupportedSource(f"{fdef.name}: dy[{i}] is never written")
            self.emit(f"dy[{i}] = {v.code}")
            for k in range(self.n):
                self.emit(f"jac[{i}, {k}] = {v.tangents.get(k, '0.0')}")
        given = ", ".join(args[:-2])
        head = [f"def {self.name}({given}, dy, jac):",
                f'    """f = {fdef.name}({given}) into ``dy`` and df/dy into ``jac`` (generated)."""']
        return "\n".join(head + self.lines) + "\n"

    # -- statements ---------------------------------------------------------------
    def block(self, stmts: list[ast.stmt], scope: _Scope) -> None:
        for s in stmts:
            self.statement(s, scope)

    def statement(self, s: ast.stmt, scope: _Scope) -> None:
        if isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant):
            return  # docstring
        if isinstance(s, ast.Assign):
            if len(s.targets) != 1:
                raise UnsupportedSource(f"{scope.label}: chained assignment")
            self.assign(s.targets[0], s.value, scope)
        elif isinstance(s, ast.AugAssign):
            if not isinstance(s.target, ast.Name):
                raise UnsupportedSource(f"{scope.label}: augmented assignment to {ast.unparse(s.target)}")
            value = ast.BinOp(left=ast.Name(id=s.target.id, ctx=ast.Load()), op=s.op, right=s.value)
            self.assign(s.target, value, scope)
        elif isinstance(s, ast.If):
            if self.sig in {n.id for n in ast.walk(s.test) if isinstance(n, ast.Name)}:
                return  # signal output only
            cond = self.condition(s.test, scope)
            self.branch(cond, lambda sc: self.block(s.body, sc), lambda sc: self.block(s.orelse, sc), scope)
        elif isinstance(s, ast.For):
            self.unroll(s, scope)
        elif isinstance(s, ast.Return):
            values = s.value.elts if isinstance(s.value, ast.Tuple) else [s.value]
            for i, node in enumerate(values):
                scope.names[f"__return{i}"] = self.expr(node, scope)
        else:
            raise UnsupportedSource(f"{scope.label}: statement {ast.unparse(s)!r}")

    def assign(self, target: ast.expr, value: ast.expr, scope: _Scope) -> None:
        if isinstance(target, ast.Name):
            scope.names[target.id] = self.expr(value, scope)
        elif isinstance(target, ast.Tuple):
            if not isinstance(value, ast.Call):
                raise UnsupportedSource(f"{scope.label}: tuple assignment from {ast.unparse(value)!r}")
            results = self.call(value, scope, len(target.elts))
            for t, v in zip(target.elts, results):
                if not isinstance(t, ast.Name):
                    raise UnsupportedSource(f"{scope.label}: unpacking into {ast.unparse(t)}")
                scope.names[t.id] = v
        elif (isinstance(target, ast.Subscript) and isinstance(target.value, ast.Name)
              and target.value.id == self.dy):
            self.outputs[self.index(target.slice, scope)] = self.expr(value, scope)
        else:
            raise UnsupportedSource(f"{scope.label}: assignment to {ast.unparse(target)}")

    def unroll(self, s: ast.For, scope: _Scope) -> None:
        it = s.iter
        if not (isinstance(s.target, ast.Name) and isinstance(it, ast.Call)
                and isinstance(it.func, ast.Name) and it.func.id == "range" and not s.orelse):
            raise UnsupportedSource(f"{scope.label}: loop {ast.unparse(s.iter)!r} (only range(constant))")
        for i in range(*[self.index(a, scope) for a in it.args]):
            scope.names[s.target.id] = Value(repr(i))
            self.block(s.body, scope)

    def branch(self, cond: str, then, otherwise, scope: _Scope) -> None:
        """Emit ``if cond: then else: otherwise``; names assigned in the arms are merged
        into fresh variables whose tangents are the union of both arms'."""
        before = dict(scope.names)
        arms = []
        for fill in (then, otherwise):
            sub = _Scope(dict(before), scope.globals, scope.label)
            start = len(self.lines)
            self.indent += 1
            fill(sub)
            self.indent -= 1
            arms.append((sub.names, self.lines[start:]))
            del self.lines[start:]
        changed = [k for k in arms[0][0] if k in arms[1][0]
                   and (arms[0][0][k] is not before.get(k) or arms[1][0][k] is not before.get(k))]
        merged = {}
        for k in changed:
            comps = sorted(set(arms[0][0][k].tangents) | set(arms[1][0][k].tangents))
            name = self.fresh()
            merged[k] = Value(name, {c: f"{name}_d{c}" for c in comps})
        for (names, lines), keyword in zip(arms, ("if", "else")):
            self.emit(f"if {cond}:" if keyword == "if" else "else:")
            self.lines.extend(lines)
            self.indent += 1
            for k, m in merged.items():
                v = names[k]
                self.emit(f"{m.code} = {v.code}")
                for c, tname in m.tangents.items():
                    self.emit(f"{tname} = {v.tangents.get(c, '0.0')}")
            if not lines and not merged:
                self.emit("pass")
            self.indent -= 1
        for k in set(before) | set(merged):
            scope.names[k] = merged.get(k, before.get(k))
        scope.names = {k: v for k, v in scope.names.items() if v is not None}

    # -- expressions --------------------------------------------------------------
    def index(self, node: ast.expr, scope: _Scope) -> int:
        """A constant integer (an array index, a range bound): a literal, a global, or an
        unrolled loop's index. Read from the source, never evaluated."""
        if isinstance(node, ast.Name) and node.id in scope.names:  # an unrolled loop index
            v = scope.names[node.id]
            if v.constant and v.code.isdigit():
                return int(v.code)
        value = self.resolve(node, scope)
        if not isinstance(value, int):
            raise UnsupportedSource(f"{scope.label}: index {ast.unparse(node)!r} is not a constant")
        return value

    def resolve(self, node: ast.expr, scope: _Scope):
        """A global name or attribute chain (``S.case_pressure``, ``math.pi``) -> object."""
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Name):
            if node.id in scope.globals:
                return scope.globals[node.id]
            import builtins
            if hasattr(builtins, node.id):
                return getattr(builtins, node.id)
            raise UnsupportedSource(f"{scope.label}: unknown name {node.id!r}")
        if isinstance(node, ast.Attribute):
            return getattr(self.resolve(node.value, scope), node.attr)
        raise UnsupportedSource(f"{scope.label}: cannot resolve {ast.unparse(node)!r}")

    def condition(self, node: ast.expr, scope: _Scope) -> str:
        """A boolean expression's code (no tangents)."""
        if isinstance(node, ast.Compare):
            parts = [self.expr(node.left, scope).code]
            for op, right in zip(node.ops, node.comparators):
                parts += [_CMP[type(op)], self.expr(right, scope).code]
            return "(" + " ".join(parts) + ")"
        if isinstance(node, ast.BoolOp):
            word = " and " if isinstance(node.op, ast.And) else " or "
            return "(" + word.join(self.condition(v, scope) for v in node.values) + ")"
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            return f"(not {self.condition(node.operand, scope)})"
        v = self.expr(node, scope)
        return f"({v.code} != 0.0)"

    def expr(self, node: ast.expr, scope: _Scope) -> Value:
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise UnsupportedSource(f"{scope.label}: constant {node.value!r}")
            return Value(repr(float(node.value)) if isinstance(node.value, float) else repr(node.value))
        if isinstance(node, ast.Name):
            if node.id in scope.names:
                return scope.names[node.id]
            return self.global_value(node, scope)
        if isinstance(node, ast.Attribute):
            return self.global_value(node, scope)
        if isinstance(node, ast.Subscript):
            return self.subscript(node, scope)
        if isinstance(node, ast.UnaryOp):
            a = self.expr(node.operand, scope)
            if isinstance(node.op, ast.USub):
                if a.constant:
                    return self.bind(f"-{a.code}", {})
                return self.bind(f"-{a.code}", {k: f"-{t}" for k, t in a.tangents.items()})
            if isinstance(node.op, ast.UAdd):
                return a
            raise UnsupportedSource(f"{scope.label}: operator {ast.unparse(node)!r}")
        if isinstance(node, ast.BinOp):
            return self.binop(node, scope)
        if isinstance(node, ast.Call):
            return self.call(node, scope, 1)[0]
        if isinstance(node, ast.IfExp):
            cond = self.condition(node.test, scope)
            key = f"__ifexp{self.count}"

            def arm(branch):
                return lambda sc: sc.names.__setitem__(key, self.expr(branch, sc))

            scope.names[key] = None
            self.branch(cond, arm(node.body), arm(node.orelse), scope)
            return scope.names.pop(key)
        raise UnsupportedSource(f"{scope.label}: expression {ast.unparse(node)!r}")

    def global_value(self, node: ast.expr, scope: _Scope) -> Value:
        value = self.resolve(node, scope)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise UnsupportedSource(f"{scope.label}: {ast.unparse(node)!r} is not a number")
        return Value(repr(value))

    def subscript(self, node: ast.Subscript, scope: _Scope) -> Value:
        if not isinstance(node.value, ast.Name):
            raise UnsupportedSource(f"{scope.label}: subscript {ast.unparse(node)!r}")
        array = node.value.id
        if array in scope.names:
            raise UnsupportedSource(f"{scope.label}: subscript of a local {array!r}")
        k = self.index(node.slice, scope)
        if array == self.state:
            return self.bind(f"y[{k}]", {k: "1.0"})
        if array in self.arrays:
            return Value(f"{array}[{k}]")
        raise UnsupportedSource(f"{scope.label}: read of {array!r}")

    def binop(self, node: ast.BinOp, scope: _Scope) -> Value:
        a, b = self.expr(node.left, scope), self.expr(node.right, scope)
        op = type(node.op)
        symbol = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**",
                  ast.Mod: "%"}.get(op)
        if symbol is None:
            raise UnsupportedSource(f"{scope.label}: operator {ast.unparse(node)!r}")
        code = f"{a.code} {symbol} {b.code}"
        if a.constant and b.constant:
            return self.bind(code, {})
        if op is ast.Mod:  # x mod c: slope 1 between the jumps
            if not b.constant:
                raise UnsupportedSource(f"{scope.label}: modulo by a state-dependent value")
            return self.bind(code, dict(a.tangents))
        comps = sorted(set(a.tangents) | set(b.tangents))
        ta, tb = a.tangents, b.tangents
        if op in (ast.Add, ast.Sub):
            sign = "+" if op is ast.Add else "-"
            tangents = {}
            for k in comps:
                if k in ta and k in tb:
                    tangents[k] = f"{ta[k]} {sign} {tb[k]}"
                elif k in ta:
                    tangents[k] = ta[k]
                else:
                    tangents[k] = tb[k] if op is ast.Add else f"-{tb[k]}"
            return self.bind(code, tangents)
        if op is ast.Mult:
            tangents = {}
            for k in comps:
                terms = ([f"{ta[k]} * {b.code}"] if k in ta else []) + ([f"{a.code} * {tb[k]}"] if k in tb else [])
                tangents[k] = " + ".join(terms)
            return self.bind(code, tangents)
        if op is ast.Div:
            value = self.bind(code, {})
            if b.constant:
                return self.bind(value.code, {k: f"{ta[k]} / {b.code}" for k in comps}) if comps else value
            inv = self.bind(f"1.0 / {b.code}", {}).code
            tangents = {}
            for k in comps:
                num = (f"{ta[k]} - " if k in ta else "-") + f"{value.code} * {tb[k]}" if k in tb else ta[k]
                tangents[k] = f"({num}) * {inv}"
            return self.bind(value.code, tangents)
        # power
        value = self.bind(code, {})
        if b.constant:
            if b.code in ("2", "2.0"):
                factor = f"2.0 * {a.code}"
            else:
                factor = self.bind(f"{b.code} * {a.code} ** ({b.code} - 1.0)", {}).code
            return self.bind(value.code, {k: f"{factor} * {ta[k]}" for k in comps})
        log_a = self.bind(f"math.log({a.code})", {}).code
        tangents = {}
        for k in comps:
            terms = ([f"{tb[k]} * {log_a}"] if k in tb else []) + (
                [f"{b.code} * {ta[k]} / {a.code}"] if k in ta else [])
            tangents[k] = f"{value.code} * ({' + '.join(terms)})"
        return self.bind(value.code, tangents)

    def call(self, node: ast.Call, scope: _Scope, n_results: int) -> list[Value]:
        func = self.resolve(node.func, scope)
        args = [self.expr(a, scope) for a in node.args]
        if node.keywords:
            if not hasattr(func, "py_func") or any(k.arg is None for k in node.keywords):
                raise UnsupportedSource(f"{scope.label}: keyword arguments in {ast.unparse(node)!r}")
            return self.inline(func, args, n_results, {k.arg: self.expr(k.value, scope) for k in node.keywords})
        if func in (abs, min, max):
            return [self.selection(func, args, scope)]
        if getattr(func, "__module__", None) == "math" or func in (getattr(math, f) for f in _MATH_UNARY):
            return [self.math_call(func.__name__, args, scope)]
        if hasattr(func, "py_func"):
            return self.inline(func, args, n_results)
        raise UnsupportedSource(f"{scope.label}: call of {ast.unparse(node.func)!r}")

    def selection(self, func, args: list[Value], scope: _Scope) -> Value:
        if func is abs:
            (a,) = args
            if a.constant:
                return self.bind(f"abs({a.code})", {})
            sign = self.bind(f"1.0 if {a.code} >= 0.0 else -1.0", {}).code
            return self.bind(f"abs({a.code})", {k: f"{sign} * {t}" for k, t in a.tangents.items()})
        if len(args) != 2:
            raise UnsupportedSource(f"{scope.label}: {func.__name__} of {len(args)} arguments")
        a, b = args
        if a.constant and b.constant:
            return self.bind(f"{func.__name__}({a.code}, {b.code})", {})
        cond = f"{a.code} <= {b.code}" if func is min else f"{a.code} >= {b.code}"
        key = f"__select{self.count}"
        scope.names[key] = None
        self.branch(cond, lambda sc: sc.names.__setitem__(key, a), lambda sc: sc.names.__setitem__(key, b), scope)
        return scope.names.pop(key)

    def math_call(self, name: str, args: list[Value], scope: _Scope) -> Value:
        if name not in _MATH_UNARY or len(args) != 1:
            raise UnsupportedSource(f"{scope.label}: math.{name}")
        (a,) = args
        if a.constant:
            return self.bind(f"math.{name}({a.code})", {})
        value = self.bind(f"math.{name}({a.code})", {})
        v, x = value.code, a.code
        factor = {"sqrt": f"0.5 / {v}", "exp": v, "log": f"1.0 / {x}",
                  "log10": f"1.0 / ({x} * {math.log(10.0)!r})", "log1p": f"1.0 / (1.0 + {x})",
                  "sin": f"math.cos({x})", "cos": f"-math.sin({x})", "tan": f"1.0 + {v} * {v}",
                  "tanh": f"1.0 - {v} * {v}"}[name]
        g = self.bind(factor, {}).code
        return self.bind(v, {k: f"{g} * {t}" for k, t in a.tangents.items()})

    def inline(self, func, args: list[Value], n_results: int,
               keywords: dict[str, Value] | None = None) -> list[Value]:
        fdef, globals_ = _function_ast(func)
        params = [a.arg for a in fdef.args.args]
        bound = dict(zip(params, args))
        for name, value in (keywords or {}).items():
            if name not in params or name in bound:
                raise UnsupportedSource(f"{fdef.name}: argument {name!r} unknown or given twice")
            bound[name] = value
        if len(bound) != len(params) or len(args) > len(params) or fdef.args.defaults:
            raise UnsupportedSource(f"{fdef.name}: called with {len(bound)} of {len(params)} arguments")
        self.emit(f"# {fdef.name}")
        scope = _Scope(bound, globals_, fdef.name)
        body = fold_returns(_body(fdef))
        if not _always_returns(body):
            raise UnsupportedSource(f"{fdef.name}: a path without return")
        self.block(body, scope)
        results = [scope.names.get(f"__return{i}") for i in range(n_results)]
        if any(r is None for r in results):
            raise UnsupportedSource(f"{fdef.name}: returns fewer than {n_results} values")
        return results


_CMP = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!="}


def _body(fdef: ast.FunctionDef) -> list[ast.stmt]:
    body = fdef.body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]
    return body


MODULE_HEADER = '''"""Generated by ``python -m dynamics.assemble`` (or ``python -m dynamics.autodiff``) from ``dynamics.model.evaluate_given``: do not edit.

The right-hand side f(y) of the mean-value model and its exact Jacobian df/dy in one
straight-line kernel (forward-mode automatic differentiation, see :mod:`dynamics.autodiff`).
"""

import math

import numpy as np

from ._jit import jit
from .model import N_INPUT_VALUES, input_values
'''

#: The Jacobian that evaluates the input laws itself, after the generated one that takes
#: their values (:func:`jacobian_functions`).
JACOBIAN = '''

@jit
def jacobian(y, p, u, dy, jac):
    """f = evaluate(y, p, u) into ``dy`` and df/dy into ``jac``: the input laws run first
    (``input_values``), then :func:`jacobian_given` on their values."""
    w = np.empty(N_INPUT_VALUES)
    input_values(p, u, w)
    jacobian_given(y, p, u, w, dy, jac)
'''


def jacobian_functions(evaluate_given, n_states: int) -> str:
    """The source of ``jacobian_given(y, p, u, w, dy, jac)``, the derivative of a written
    model's ``evaluate_given`` with ``n_states`` states, and of ``jacobian(y, p, u, dy,
    jac)``, which runs the model's input laws first; the module that holds them imports
    ``math``, ``numpy as np``, ``jit`` and the model's ``N_INPUT_VALUES`` and ``input_values``."""
    return "\n\n@jit\n" + Generator(evaluate_given, n_states, "jacobian_given").generate() + JACOBIAN


TARGET = pathlib.Path(__file__).with_name("model_jacobian.py")


def model_jacobian_source() -> str:
    """The source of :mod:`dynamics.model_jacobian` as the generator writes it today."""
    from .layout import N_STATES
    from .model import evaluate_given

    return MODULE_HEADER + jacobian_functions(evaluate_given, N_STATES)


def write_source(path: pathlib.Path, source: str) -> None:
    """Write a generated module atomically (a temporary file, then a rename) and say so."""
    tmp = path.with_suffix(".py.tmp")
    tmp.write_text(source)
    tmp.replace(path)
    print(f"wrote {path} ({source.count(chr(10))} lines)")


def main() -> None:
    write_source(TARGET, model_jacobian_source())


if __name__ == "__main__":
    main()
