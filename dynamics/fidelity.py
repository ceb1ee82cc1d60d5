"""Piston fidelity: how a run of the pump with every piston resolved starts.

``build_pump(pistons=N)`` (:mod:`dynamics.pump`) is the piston-resolved assembly: one
chamber block per piston, the shaft angle a state, the valve plate's kidneys and relief
grooves resolved (:mod:`dynamics.blocks.piston_chamber`); ``compiled_model(N)``
(:mod:`dynamics.compiled`) its kernels. A run starts from the mean-value equilibrium of
its t = 0 inputs, with each chamber at the pressure of the kidney it faces, run in for
:data:`RUN_IN` seconds with those inputs held, so t = 0 is on the periodic steady state
(the piston ripple), not on a start-up transient.
"""

from __future__ import annotations

import numpy as np

from .compiled import CompiledModel, compiled_model, tolerances
from .equilibrium import NOT_CONVERGED, steady_states
from .integrator import N_STATS
from .layout import G, MEAN_VALUE, N_SIGNALS

#: Seconds each run is run in with its t = 0 inputs held (30 revolutions at rated speed).
RUN_IN = 0.4
#: The loosest relative tolerance piston fidelity accepts. Looser, the chamber pressures
#: ring at the kidneys' edges and the results go wrong, not just slow (measured with 9
#: pistons on ``paper-jamming-healthy``: the mean delivered flow 7 % low at 4e-4 and 34 %
#: high at 1e-3, with 2 and 9 times the steps; within 0.3 % of the default's at 2e-4).
#: Why: a chamber open to a kidney is a microsecond mode behind the port's square-root
#: law, whose slope changes by orders of magnitude across zero drop. A step a few times
#: that long puts the linearly implicit method's middle stage on the other side of zero
#: drop, and the step's map then has spurious fixed points tens of bar off the kidney's
#: pressure, which the embedded error estimate (of the same linearisation) does not see.
#: Measured by stepping the model's own kernels by hand at rtol 1e-3 (``rated``): a
#: chamber held 24 bar above the outlet for milliseconds, its middle stage 1.5 bar below
#: it, the step's change nearly zero, the error estimate under the tolerance.
MAX_RTOL = 2e-4


def initial_states(model: CompiledModel, params: np.ndarray, mean_states: np.ndarray,
                   inlet: np.ndarray, delivered: np.ndarray) -> np.ndarray:
    """Piston-fidelity states (N, S) from mean-value equilibria ``mean_states``: shared
    states copied by name, shaft angle 0, the outlet line carrying the ``delivered``
    flow [m³/s] at the outlet's pressure, each chamber at the pressure of the kidney it
    faces (the outlet's on the delivery half, the ``inlet`` pressure [Pa gauge] on the
    suction half); one value per case."""
    lay = model.layout
    y = np.zeros((mean_states.shape[0], lay.n_states))
    for name in lay.state_names:
        if name in MEAN_VALUE.state_names:
            y[:, lay.state_names.index(name)] = mean_states[:, MEAN_VALUE.state_names.index(name)]
    y[:, lay.S.line_flow] = delivered
    y[:, lay.S.load_circuit_pressure] = y[:, lay.S.outlet_pressure]
    for k in range(1, model.pistons + 1):
        phase = params[:, lay.parameter_names.index(f"piston_{k}.phase")]
        delivering = np.mod(phase, 2 * np.pi) > np.pi
        y[:, lay.state_names.index(f"piston_{k}.pressure")] = np.where(
            delivering, y[:, lay.state_names.index("outlet.pressure")], inlet)
    return y


def _delivered(states: np.ndarray, params: np.ndarray, inputs: np.ndarray) -> np.ndarray:
    """The mean-value model's delivered flow [m³/s] (its ``q_out`` signal) at each state."""
    evaluate = compiled_model().evaluate
    dy, sig = np.empty(MEAN_VALUE.n_states), np.empty(N_SIGNALS)
    flows = np.empty(states.shape[0])
    for i in range(states.shape[0]):
        evaluate(states[i], params[i], inputs[i], dy, sig)
        flows[i] = sig[G.q_out]
    return flows


def run_in(model: CompiledModel, cases, params: np.ndarray, u0: np.ndarray, rtol: float,
           atol: np.ndarray, how: np.ndarray) -> np.ndarray:
    """The t = 0 states (N, S) of piston-fidelity ``cases``: their mean-value equilibria
    (:func:`dynamics.equilibrium.steady_states`; ``how`` receives how each was found),
    spread over the chambers (:func:`initial_states`), then run for :data:`RUN_IN`
    seconds with the t = 0 inputs held. A member whose run-in fails is marked
    ``NOT_CONVERGED`` in ``how``, as one whose equilibrium was not found. Refuses an
    ``rtol`` above :data:`MAX_RTOL` before anything runs."""
    if not rtol <= MAX_RTOL:
        raise ValueError(f"rtol = {rtol:g}: piston fidelity allows rtol up to {MAX_RTOL:g} (looser, the "
                         "chamber pressures ring at the kidneys' edges and the flows come out wrong)")

    lay = model.layout
    p_mean = np.stack([MEAN_VALUE.parameter_vector(
        {**{k: v for k, v in c.parameters.items() if k in MEAN_VALUE.parameter_specs},
         "piston_bank.count": float(model.pistons)}) for c in cases])
    u_mean = u0[:, [lay.input_names.index(name) for name in MEAN_VALUE.input_names]]
    mean = steady_states(p_mean, u_mean, rtol, tolerances(rtol)[1], how)
    y = initial_states(model, params, mean, u0[:, lay.input_names.index("inlet.pressure")],
                       _delivered(mean, p_mean, u_mean))
    n, nc = u0.shape
    held_t = np.zeros((n, nc, 1))
    held_n = np.ones((n, nc), dtype=np.int64)
    out = np.empty((n, 2, N_SIGNALS))
    stats = np.zeros((n, N_STATS), dtype=np.int64)
    y_run = np.empty_like(y)
    grid = np.repeat(np.array([[0.0, RUN_IN]]), n, axis=0)
    model.integrate_batch(y, params, held_t, u0[:, :, None].copy(), held_n, grid, rtol, atol, np.inf, 10**7,
                          out, stats, y_run, np.ones(n, dtype=np.bool_))
    how[stats[:, 0] != 0] = NOT_CONVERGED
    return y_run
