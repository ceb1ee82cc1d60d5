"""Linearised analysis of the regulation loop: equilibria, Jacobian, regulation mode.

At an equilibrium (steady loading-valve opening) the model is linearised by central
differences; the eigenvalues of the Jacobian are the modes of small motions. The
*regulation mode* is the lightly damped complex pair of the pressure-control loop (outlet
pressure → spool → control chamber → swash angle → flow → outlet pressure): of the
complex modes below 150 Hz, the one in which the outlet pressure takes the largest share
(eigenvector components scaled by each state's typical magnitude). Its natural frequency
|λ|/2π and damping ratio −Re λ/|λ| are what the seed paper calls "the dynamics of the
pressure compensation" (section 3.2.2 (b)).

    python -m dynamics.linear            # the regulation mode at every flow, new and worn edges
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import signals as sg
from .compiled import tolerances
from .equilibrium import steady_states
from .layout import G, N_SIGNALS, S, STATE_SCALES, parameter_vector
from .model import evaluate
from .simulator import Case

#: Edge radii of the seed paper's worn compensator (section 3.2.2 (b)): 50 um on all edges.
WORN_EDGES = {f"compensator.edge_{e}.radius": 50e-6 for e in ("supply", "feed", "return")}


@dataclass(frozen=True)
class OperatingPoint:
    """An equilibrium and its regulation mode (SI; frequency in Hz)."""

    opening: float
    state: np.ndarray
    delivered_flow: float  # m^3/s
    outlet_pressure: float  # Pa
    frequency: float  # Hz
    damping: float  # 1


def equilibrium(opening: float, parameters: dict | None = None, temperature: float = 60.0):
    """Steady state, parameter vector and input vector at a loading-valve ``opening``."""
    case = Case(duration=1.0, parameters=dict(parameters or {}),
                inputs={"load_circuit.opening": sg.constant(opening),
                        "fluid.temperature": sg.constant(temperature)})
    case.validate()
    u = np.array([s(0.0) for s in case.channel_signals()])
    p = parameter_vector(case.parameters)
    y = steady_states(p[None], u[None], *tolerances(1e-10))[0]
    return y, p, u


def jacobian(y: np.ndarray, p: np.ndarray, u: np.ndarray) -> np.ndarray:
    """d(dy/dt)/dy at state ``y`` by central differences (steps 1e-6 of each state's scale)."""
    n = y.size
    jac = np.empty((n, n))
    f_plus, f_minus, nosig = np.empty(n), np.empty(n), np.empty(0)
    for j in range(n):
        h = 1e-6 * max(abs(y[j]), STATE_SCALES[j])
        y_plus, y_minus = y.copy(), y.copy()
        y_plus[j] += h
        y_minus[j] -= h
        evaluate(y_plus, p, u, f_plus, nosig)
        evaluate(y_minus, p, u, f_minus, nosig)
        jac[:, j] = (f_plus - f_minus) / (2.0 * h)
    return jac


def dominant_mode(jac: np.ndarray, state: int, low_hz: float, high_hz: float) -> complex | None:
    """Of the complex modes of natural frequency |λ|/2π in [``low_hz``, ``high_hz``), the
    eigenvalue of the one in which ``state`` takes the largest share (eigenvector
    components scaled by each state's typical magnitude); None if there is none."""
    lam, vec = np.linalg.eig(jac)
    share = np.abs(vec) / STATE_SCALES[:, None]
    share /= share.sum(axis=0)
    candidates = [k for k in range(lam.size)
                  if lam[k].imag > 1e-3 and 2 * np.pi * low_hz <= abs(lam[k]) < 2 * np.pi * high_hz]
    return complex(lam[max(candidates, key=lambda k: share[state, k])]) if candidates else None


def regulation_mode(jac: np.ndarray) -> complex:
    """The regulation loop's eigenvalue (see the module docstring); ValueError if none."""
    lam = dominant_mode(jac, S.outlet_pressure, 0.0, 150.0)
    if lam is None:
        raise ValueError("no complex mode below 150 Hz: the regulation loop is not active "
                         "(swash on a stop?)")
    return lam


def control_mode(jac: np.ndarray) -> complex | None:
    """The stroking piston's mode: the control chamber's oil column against the swash
    plate's inertia, of the complex modes from 300 Hz to 5 kHz the one in which the
    control pressure takes the largest share (about 1.3 kHz at the defaults); None if
    there is none."""
    return dominant_mode(jac, S.stroking_piston_pressure, 300.0, 5000.0)


def operating_point(opening: float, parameters: dict | None = None,
                    temperature: float = 60.0) -> OperatingPoint:
    """The equilibrium at ``opening`` with its regulation mode."""
    y, p, u = equilibrium(opening, parameters, temperature)
    sig = np.empty(N_SIGNALS)
    evaluate(y, p, u, np.empty(y.size), sig)
    lam = regulation_mode(jacobian(y, p, u))
    return OperatingPoint(opening, y, float(sig[G.q_out]), float(y[S.outlet_pressure]),
                          abs(lam) / (2 * np.pi), -lam.real / abs(lam))


if __name__ == "__main__":
    print("opening  flow [L/min]  p_out new [bar]  worn-new [bar]  f new/worn [Hz]  zeta new/worn")
    for opening in (1.0, 0.9, 0.7, 0.5, 0.3, 0.15, 0.05, 0.0):
        new, worn = operating_point(opening), operating_point(opening, WORN_EDGES)
        print(f"{opening:7.2f}  {new.delivered_flow * 6e4:12.2f}  {new.outlet_pressure / 1e5:15.2f}  "
              f"{(worn.outlet_pressure - new.outlet_pressure) / 1e5:+14.2f}  "
              f"{new.frequency:6.1f} / {worn.frequency:5.1f}  {new.damping:6.3f} / {worn.damping:.3f}")
