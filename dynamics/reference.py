"""Reference solver for verification: the same model integrated by scipy's Radau.

The equations are the single compiled right-hand side :func:`dynamics.model.evaluate`
(one source of truth: no second copy of the physics to drift apart); what is independent
is the integrator — scipy's fifth-order implicit Runge–Kutta ``Radau`` (or ``LSODA``) at a
tight tolerance, restarted at every input breakpoint so that steps in the inputs are
exact. The generated analytic Jacobian only speeds up its Newton iterations. Slow, and meant only to check the compiled Rosenbrock integrator.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .compiled import tolerances
from .equilibrium import steady_states
from .integrator import advance_segments, inputs_at
from .layout import N_INPUTS, N_SIGNALS, N_STATES, SIGNAL_NAMES, parameter_vector
from .model import evaluate
from .model_jacobian import jacobian
from .simulator import Case, Trajectory, input_tables

_NOSIG = np.empty(0)


def solve_reference(case: Case, rtol: float = 1e-8,
                    method: str = "Radau", y0: np.ndarray | None = None) -> Trajectory:
    """Integrate ``case`` with scipy ``solve_ivp``; signals on the case's output grid.

    ``y0`` overrides the initial state (default: the same t = 0 steady state as the
    compiled path). Run with ``NUMBA_DISABLE_JIT=1`` to evaluate the equations as plain
    Python and numpy, which checks the compiled kernels against their own source.
    """
    case.validate()
    params = parameter_vector(case.parameters)
    in_t, in_v, in_n = (a[0] for a in input_tables([case]))
    rtol_, atol = tolerances(rtol)
    u = np.empty(N_INPUTS)
    slope = np.empty(N_INPUTS)
    seg = np.full(N_INPUTS, -1, dtype=np.int64)
    t_out = case.output_times()
    every = np.arange(N_INPUTS)
    advance_segments(0.0, in_t, in_n, seg)
    inputs_at(0.0, in_t, in_v, in_n, seg, u, slope, every)
    if y0 is None:
        y = steady_states(params[None, :], u[None, :].copy(), *tolerances(1e-10))[0]
    else:
        y = np.asarray(y0, dtype=np.float64).copy()
    breaks = np.unique(in_t[in_n[:, None] > np.arange(in_t.shape[1])[None, :]])
    edges = np.concatenate([[0.0], breaks[(breaks > 0.0) & (breaks < t_out[-1])], [t_out[-1]]])
    out = np.full((t_out.size, N_SIGNALS), np.nan)
    dy = np.empty(N_STATES)
    status, steps = "ok", 0  # steps: right-hand-side evaluations

    def rhs(t, state):
        inputs_at(t, in_t, in_v, in_n, seg, u, slope, every)
        evaluate(np.ascontiguousarray(state), params, u, dy, _NOSIG)
        return dy.copy()

    jac = np.empty((N_STATES, N_STATES))

    def rhs_jacobian(t, state):
        # only speeds up Radau's Newton iterations: the solution is set by rhs alone
        inputs_at(t, in_t, in_v, in_n, seg, u, slope, every)
        jacobian(np.ascontiguousarray(state), params, u, dy, jac)
        return jac.copy()

    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        advance_segments(a, in_t, in_n, seg)
        last = k == len(edges) - 2
        mask = (t_out >= a) & ((t_out <= b) if last else (t_out < b))
        t_eval = np.append(t_out[mask], b) if not last else t_out[mask]
        sol = solve_ivp(rhs, (a, b), y, method=method, rtol=rtol_, atol=atol, t_eval=t_eval,
                        jac=rhs_jacobian)
        steps += sol.nfev
        if not sol.success:
            status = f"reference solver failed: {sol.message}"
            break
        for i, ti, yi in zip(np.flatnonzero(mask), sol.t, sol.y.T):
            inputs_at(ti, in_t, in_v, in_n, seg, u, slope, every)
            evaluate(np.ascontiguousarray(yi), params, u, dy, out[i])
        y = sol.y[:, -1].copy()
    n_valid = int(np.sum(np.all(np.isfinite(out), axis=1)))
    return Trajectory(t=t_out, signals={n: out[:, g].copy() for g, n in enumerate(SIGNAL_NAMES)},
                      status=status, steps=steps, rejected=0, n_valid=n_valid)
