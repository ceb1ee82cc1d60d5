"""The generated analytic Jacobian: current with the model, exact where the model is smooth,
and a generator that handles the constructs the laws use."""

import ast
import math

import numpy as np
import numba
import pytest

from dynamics import autodiff
from dynamics.layout import N_STATES, STATE_SCALES, S, U, parameter_vector
from dynamics.model import evaluate
from dynamics.model_jacobian import jacobian
from dynamics.compiled import tolerances
from dynamics.equilibrium import steady_states
from dynamics.simulator import Case
from dynamics import signals as sg

NOSIG = np.empty(0)


def test_committed_kernel_is_what_the_generator_writes():
    assert autodiff.TARGET.read_text() == autodiff.model_jacobian_source(), \
        "dynamics/model_jacobian.py is stale: run python -m dynamics.autodiff"


def _f(y, p, u):
    out = np.empty(N_STATES)
    evaluate(y, p, u, out, NOSIG)
    return out


def _states(rng, n):
    """Random states around steady states of varied pumps: flows, temperatures, jams, wear."""
    cases, params = [], []
    for i in range(n):
        over = {}
        if i % 3 == 1:
            over = {f"compensator.edge_{e}.radius": 50e-6 for e in ("supply", "feed", "return")}
        inputs = {"load_circuit.opening": sg.constant(rng.uniform(0.0, 1.0)),
                  "fluid.temperature": sg.constant(rng.uniform(-20.0, 120.0))}
        cases.append(Case(duration=1.0, inputs=inputs, parameters=over))
        params.append(parameter_vector(over))
    params = np.stack(params)
    u0 = np.array([[s(0.0) for s in c.channel_signals()] for c in cases])
    y = steady_states(params, u0, *tolerances())
    for i in range(n):
        if i % 2 == 0:
            u0[i, U.compensator_friction_breakaway] = 25.0  # a jam: the Karnopp contact is on
        y[i] += rng.normal(size=N_STATES) * STATE_SCALES * rng.choice([0.001, 0.03, 0.3])
    y[:, S.relief_lift] = np.where(rng.random(n) < 0.3, rng.uniform(0.0, 2e-4, n), y[:, S.relief_lift])
    return y, params, u0


def test_jacobian_matches_finite_differences_at_random_states():
    """Central differences agree with the analytic Jacobian to 1e-5 of each row's scale,
    except where a kink lies inside the difference step (forward and backward
    differences then disagree with each other): the analytic value is one of the sides."""
    rng = np.random.default_rng(7)
    y, params, u0 = _states(rng, 60)
    jac = np.empty((N_STATES, N_STATES))
    dy = np.empty(N_STATES)
    checked = kinks = 0
    for yi, pi, ui in zip(y, params, u0):
        jacobian(yi, pi, ui, dy, jac)
        f0 = _f(yi, pi, ui)
        assert np.array_equal(dy, f0)  # the kernel's f is the model's f, bit for bit
        for j in range(N_STATES):
            h = 1e-6 * max(abs(yi[j]), 1e-3 * STATE_SCALES[j])
            yp, ym = yi.copy(), yi.copy()
            yp[j] += h
            ym[j] -= h
            fp, fm = _f(yp, pi, ui), _f(ym, pi, ui)
            central, forward, backward = (fp - fm) / (2 * h), (fp - f0) / h, (f0 - fm) / h
            for i in range(N_STATES):
                scale = max(np.abs(jac[i]).max(), 1e-300)
                tol = 1e-5 * scale
                checked += 1
                if abs(jac[i, j] - central[i]) <= tol + 1e-4 * abs(central[i]):
                    continue
                kinks += 1
                assert abs(forward[i] - backward[i]) > tol, (i, j, jac[i, j], central[i])
                assert min(abs(jac[i, j] - forward[i]), abs(jac[i, j] - backward[i])) <= 1e-3 * scale + \
                    0.05 * abs(forward[i] - backward[i]), (i, j)
    assert checked == 60 * N_STATES ** 2 and kinks < 0.01 * checked


def test_jacobian_has_the_structure_of_the_bond_graph():
    """Structural zeros: positions integrate velocities only."""
    y, params, u0 = _states(np.random.default_rng(1), 1)
    jac = np.empty((N_STATES, N_STATES))
    jacobian(y[0], params[0], u0[0], np.empty(N_STATES), jac)
    for pos, vel in ((S.compensator_spool_position, S.compensator_spool_velocity),
                     (S.swashplate_angle, S.swashplate_rate), (S.relief_lift, S.relief_velocity)):
        row = np.zeros(N_STATES)
        row[vel] = 1.0
        assert np.array_equal(jac[pos], row)


# --- the generator on a small model that uses every supported construct -------------

@numba.njit
def _law(a, b):
    if a > b:
        return a * b, math.sqrt(a)
    c = b ** 2 + a ** 3
    c += math.tanh(a) - math.log1p(b * b)
    return c / (1.0 + abs(a)), math.exp(-a)


@numba.njit
def _toy(y, p, u, dy, sig):
    g, h = _law(y[0], y[1])
    k = 0.0
    for i in range(2):
        k = k + (y[i] if i == 0 else 2.0 * y[2])
    dy[0] = g * p[0] + min(y[1], y[2]) ** p[1]
    dy[1] = h - max(y[0], 0.5) * k + math.cos(y[2]) / (1.0 + y[1] ** 2)
    dy[2] = (1.5 ** y[0]) * math.log10(2.0 + y[2] ** 2) + u[0]
    if sig.size > 0:
        sig[0] = g


def test_generator_differentiates_every_supported_construct():
    source = autodiff.Generator(_toy, 3, name="toy_jacobian").generate()
    namespace = {"math": math}
    exec(compile(source, "<generated>", "exec"), namespace)  # noqa: S102 - our own generated code
    toy_jacobian = namespace["toy_jacobian"]
    p, u = np.array([1.3, 2.0]), np.array([0.2])
    rng = np.random.default_rng(3)
    for _ in range(50):
        y = rng.uniform(0.1, 2.0, 3)
        dy, jac = np.empty(3), np.empty((3, 3))
        toy_jacobian(y, p, u, dy, jac)
        f0 = np.empty(3)
        _toy(y, p, u, f0, NOSIG)
        np.testing.assert_allclose(dy, f0, rtol=1e-14)
        for j in range(3):
            h = 1e-6
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            fp, fm = np.empty(3), np.empty(3)
            _toy(yp, p, u, fp, NOSIG)
            _toy(ym, p, u, fm, NOSIG)
            np.testing.assert_allclose(jac[:, j], (fp - fm) / (2 * h), rtol=1e-6, atol=1e-7)


def test_fold_returns_moves_the_rest_into_the_other_arm():
    fdef = ast.parse("def f(x):\n    if x > 0:\n        return 1.0\n    y = x\n    return y\n").body[0]
    folded = autodiff.fold_returns(fdef.body)
    assert len(folded) == 1 and isinstance(folded[0], ast.If)
    assert isinstance(folded[0].orelse[-1], ast.Return) and isinstance(folded[0].orelse[0], ast.Assign)


@numba.njit
def _unsupported(y, p, u, dy, sig):
    x = y[0]
    while x > 1.0:
        x = x / 2.0
    dy[0] = x


def test_unsupported_constructs_are_named():
    with pytest.raises(autodiff.UnsupportedSource, match="while"):
        autodiff.Generator(_unsupported, 1).generate()
