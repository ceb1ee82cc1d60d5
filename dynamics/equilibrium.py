"""Steady states of the mean-value pump: where every run starts.

The equilibrium of a pump with its t = 0 inputs held (a jam's stiction released, so it is
unique) is continued from the rated one by Newton's method; a member whose continuation
fails is run for :data:`SETTLE_TIME` from a generic guess and polished by Newton instead.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .compiled import compiled_model, tolerances
from .integrator import N_STATS, NEWTON_TOLERANCE
from .layout import MEAN_VALUE, N_SIGNALS, P, S, U

#: Time the released-friction pump is run with its t = 0 inputs before the Newton polish [s].
SETTLE_TIME = 1.0
#: How :func:`steady_states` found each member's state.
CONTINUED, SETTLED, NOT_CONVERGED = 0, 1, 2


def _initial_guess() -> np.ndarray:
    y = np.zeros(MEAN_VALUE.n_states)
    y[S.outlet_pressure] = 160e5
    y[S.stroking_piston_pressure] = 55e5
    y[S.compensator_annulus_pressure] = 107e5
    y[S.case_pressure] = 2e5
    y[S.swashplate_angle] = 0.25
    y[S.relief_lift] = -2.9e-6  # seated: the preload presses the poppet into its seat
    return y


def _settle(params: np.ndarray, u0: np.ndarray, rtol: float, atol: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Run each pump for :data:`SETTLE_TIME` with its inputs held from a generic guess, then
    Newton; the state and Newton's last scaled step per member."""
    model = compiled_model()
    n, nc = u0.shape
    in_t = np.zeros((n, nc, 1))
    in_v = u0[:, :, None].copy()
    in_n = np.ones((n, nc), dtype=np.int64)
    y0 = np.repeat(_initial_guess()[None, :], n, axis=0)
    out = np.empty((n, 2, N_SIGNALS))
    stats = np.zeros((n, N_STATS), dtype=np.int64)
    y = np.empty_like(y0)
    grid = np.repeat(np.array([[0.0, SETTLE_TIME]]), n, axis=0)
    model.integrate_batch(y0, params, in_t, in_v, in_n, grid, rtol, atol, np.inf, 10**6, out, stats, y,
                          np.ones(n, dtype=np.bool_))
    res = np.array([model.newton_steady_state(y[i], params[i], u0[i], atol, 30) for i in range(n)])
    return y, res


@lru_cache(maxsize=1)
def reference_equilibrium() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(state, parameters, inputs) of the default pump at its default inputs (the rated
    point), found once per process by settling at a fixed tight tolerance, so that every
    process starts its continuations from the same bits."""
    p = MEAN_VALUE.default_parameters()[None, :]
    u = MEAN_VALUE.default_inputs()[None, :]
    y, _ = _settle(p, u, *tolerances(1e-8))
    return y[0], p[0], u[0]


def steady_states(params: np.ndarray, u0: np.ndarray, rtol: float, atol: np.ndarray,
                  how: np.ndarray | None = None) -> np.ndarray:
    """Equilibrium of each pump with its t = 0 inputs held, any jam released (N, S).

    Continued from the rated equilibrium (:func:`reference_equilibrium`) by Newton's method
    (:func:`dynamics.integrator.continue_steady_state`, no time integration); a member
    whose continuation fails is settled by a :data:`SETTLE_TIME` run and Newton instead.
    ``how`` (N,), if given, receives :data:`CONTINUED`, :data:`SETTLED` or
    :data:`NOT_CONVERGED` (Newton did not converge even after settling, or only to a
    state outside the physical domain of :func:`dynamics.integrator.physical`) per member.
    """
    model = compiled_model()
    n = u0.shape[0]
    free = params.copy()
    free[:, P.compensator_friction_breakaway] = 0.0
    u_free = u0.copy()
    u_free[:, U.compensator_friction_breakaway] = 0.0
    y_ref, p_ref, u_ref = reference_equilibrium()
    y = np.repeat(y_ref[None, :], n, axis=0)
    res = np.empty(n)
    model.continue_steady_states(y, p_ref, u_ref, free, u_free, atol, res)
    found = np.full(n, CONTINUED, dtype=np.int64)
    ok = (res < NEWTON_TOLERANCE) & np.array([model.physical(y[i], free[i]) for i in range(n)], dtype=bool)
    failed = np.flatnonzero(~ok)
    if failed.size:
        y[failed], res_settled = _settle(free[failed], u_free[failed], rtol, atol)
        good = (res_settled < NEWTON_TOLERANCE) & np.array([model.physical(y[i], free[i]) for i in failed],
                                                           dtype=bool)
        found[failed] = np.where(good, SETTLED, NOT_CONVERGED)
    if how is not None:
        how[:] = found
    return y
