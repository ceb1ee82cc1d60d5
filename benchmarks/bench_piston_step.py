"""Where one integrator step goes at piston fidelity: the cost of each compiled kernel.

One step of :mod:`dynamics.integrator` (the ``ode23s`` Rosenbrock method) at piston
fidelity costs one Jacobian (:mod:`dynamics.autodiff`'s, which also returns f), two
right-hand-side evaluations, one W = I - h d J with its LU factorisation, and three
solves. This times each of them on its own, in a compiled loop on one thread, at the
rated point's periodic state (after the run-in), and puts them beside the whole step's
cost in the integrator's own run of 0.1 s from that state (its wall time over accepted
and rejected steps), so a change to one kernel shows what it buys.

Usage: ``python benchmarks/bench_piston_step.py [--pistons N] [--calls N]``
(prints only; the numbers are for notes, not for the README).
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from dynamics.compiled import compiled_model, tolerances
from dynamics.fidelity import run_in
from dynamics.integrator import N_STATS
from dynamics.layout import N_SIGNALS
from dynamics.simulator import input_tables
from pump_env import scenarios
from pump_env.envs.monitor import at_piston_fidelity


def _loops(model):
    """Compiled timing loops over ``model``'s kernels (each perturbs its input a little,
    so no call can be hoisted out of the loop)."""
    evaluate, jacobian = model.evaluate, model.jacobian
    lu_factor, lu_solve = model.lu_factor, model.lu_solve

    @numba.njit
    def evaluate_loop(y, p, u, n):
        f, none, s = np.empty(y.size), np.empty(0), 0.0
        for _ in range(n):
            y[0] += 1e-12
            evaluate(y, p, u, f, none)
            s += f[1]
        return s

    @numba.njit
    def jacobian_loop(y, p, u, n):
        f, jac, s = np.empty(y.size), np.empty((y.size, y.size)), 0.0
        for _ in range(n):
            y[0] += 1e-12
            jacobian(y, p, u, f, jac)
            s += jac[1, 1]
        return s

    @numba.njit
    def iteration_matrix(jac, hd, w):
        """W = I - h d J, as the integrator forms it."""
        for i in range(jac.shape[0]):
            for j in range(jac.shape[0]):
                w[i, j] = -hd * jac[i, j]
            w[i, i] += 1.0

    @numba.njit
    def factor_loop(jac, hd, n):
        w, piv, s = np.empty_like(jac), np.zeros(jac.shape[0], dtype=np.int64), 0.0
        for _ in range(n):
            iteration_matrix(jac, hd, w)
            lu_factor(w, piv)
            s += w[1, 1]
        return s

    @numba.njit
    def solve_loop(jac, hd, n):
        w, piv = np.empty_like(jac), np.zeros(jac.shape[0], dtype=np.int64)
        iteration_matrix(jac, hd, w)
        lu_factor(w, piv)
        b, s = np.empty(jac.shape[0]), 0.0
        for _ in range(n):
            b[:] = 1.0
            lu_solve(w, piv, b)
            s += b[1]
        return s

    return evaluate_loop, jacobian_loop, factor_loop, solve_loop


def _per_call(loop, args, calls: int) -> float:
    loop(*args, 10)  # compile
    t0 = time.perf_counter()
    loop(*args, calls)
    return (time.perf_counter() - t0) / calls


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pistons", type=int, default=9)
    parser.add_argument("--calls", type=int, default=200_000)
    args = parser.parse_args(argv)
    numba.set_num_threads(1)

    case = at_piston_fidelity(scenarios.builtin("rated"), args.pistons).case()
    model = compiled_model(args.pistons)
    lay = model.layout
    rtol, atol = tolerances(layout=lay)
    params = lay.parameter_vector(case.parameters)[None]
    u0 = np.array([[s(0.0) for s in case.channel_signals()]])
    y = run_in(model, [case], params, u0, rtol, atol, np.empty(1, dtype=np.int64))[0]
    f, jac = np.empty(lay.n_states), np.empty((lay.n_states, lay.n_states))
    model.jacobian(y, params[0], u0[0], f, jac)

    # the integrator alone, from the periodic state, over 0.1 s with 1 kHz output
    in_t, in_v, in_n = (a[0] for a in input_tables([case]))
    t_out = np.linspace(0.0, 0.1, 101)
    out, stats, y_end = np.empty((t_out.size, N_SIGNALS)), np.zeros(N_STATS, dtype=np.int64), np.empty_like(y)
    run = lambda: model.integrate(y, params[0], in_t, in_v, in_n, t_out, rtol, atol, np.inf,
                                  10**7, out, stats, y_end)
    run()
    t0 = time.perf_counter()
    run()
    wall = time.perf_counter() - t0
    revolutions = t_out[-1] * float(u0[0, lay.input_names.index("shaft.speed")]) / (2 * np.pi)
    step = wall / (stats[1] + stats[2])
    hd = t_out[-1] / stats[1] / (2.0 + np.sqrt(2.0))  # h d at the run's mean step [s]

    evaluate_loop, jacobian_loop, factor_loop, solve_loop = _loops(model)
    cost = {"evaluate": _per_call(evaluate_loop, (y.copy(), params[0], u0[0]), args.calls),
            "jacobian": _per_call(jacobian_loop, (y.copy(), params[0], u0[0]), args.calls),
            "W and LU": _per_call(factor_loop, (jac, hd), args.calls),
            "solve": _per_call(solve_loop, (jac, hd), args.calls)}
    per_step = {"evaluate": 2, "jacobian": 1, "W and LU": 1, "solve": 3}

    print(f"{args.pistons} pistons, {lay.n_states} states, {np.count_nonzero(jac)} of {jac.size} "
          f"Jacobian entries non-zero")
    for name, c in cost.items():
        print(f"{name:10s} {1e6 * c:6.2f} us per call, x {per_step[name]} per step")
    kernels = sum(cost[k] * per_step[k] for k in cost)
    print(f"kernels    {1e6 * kernels:6.2f} us per step; whole step {1e6 * step:6.2f} us")
    print(f"rated, 0.1 s: {stats[1] / revolutions:.0f} accepted steps per revolution, "
          f"{stats[2] / revolutions:.0f} rejected, {t_out[-1] / wall:.2f} x real time")
    return {"cost_s": cost, "step_s": step, "real_time_factor": t_out[-1] / wall}


if __name__ == "__main__":
    main()
