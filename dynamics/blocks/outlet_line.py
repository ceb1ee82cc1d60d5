"""Outlet line at piston fidelity: the pressure line from the pump's outlet port to the
loading valve, its oil's inertance (I) and wall friction (R); its volume is part of the
circuit's equivalent volume, at its far end with the relief valve
(:mod:`dynamics.blocks.load_circuit`).

At piston fidelity the pumping ripple drives this line: what the sensor at the pump's port
reads is the ripple flow times the impedance the port sees, the outlet gallery's compliance
in parallel with the line and the circuit behind it. With gallery and circuit as one node
(the mean-value model's lumped outlet) that impedance falls as 1/ω and the ripple came out
at 0.3 % peak-to-peak, several times below the few percent that pumps show into a line;
the line's inertance isolates the circuit's 350 cm³ at the pumping frequency, so the
ripple is set by the 50 cm³ gallery: 3.9 % peak-to-peak at rated, lines of 3.2, 0.56 and
0.26 bar at N·f, 2N·f and 3N·f. The line's Helmholtz mode with the gallery and the
circuit, (1/2π)·√(A/(ρL)·K·(1/V_g + 1/V_c)) ≈ 520 Hz, stands for its first acoustic mode,
and being near N·f it raises the ripple: 2.3 to 2.6 % for lines of 0.1 to 3 m, whose
modes are further away (a 1 cm line instead leaves the circuit behind the port at N·f
and rings on 4N·f; tests/dynamics/test_piston_fidelity.py). The line is lumped (one
L-section), which holds while it is short against a quarter wavelength (c/4L ≈ 1.1 kHz
for the default 0.3 m), so N·f (690 Hz at rated speed) is inside that range and the
higher harmonics are only roughly placed. The compensator spool's own mode (640 Hz) sits
at the pumping frequency; its damping orifice (:mod:`dynamics.blocks.compensator`) keeps
the ripple from driving it into a hunt.

Where the mean-value model differs, and why: it has no line (its cycle-averaged flow does
not excite the mode, and its outlet and circuit are one node, :mod:`dynamics.blocks.outlet_volume`),
so it cannot hammer. At piston fidelity a step closure of the loading valve stops the
line's 27 L/min against the circuit and the surge flicks the relief valve open for about
3 ms (0.3 cm³), and while the relief valve relieves, it chatters on the line's mode; each
relief episode still starts at the same moment and relieves the same volume as the
mean-value model's (tests/dynamics/test_fidelities.py).

Friction: Darcy–Weisbach, Δp = f·(L/d)·ρv²/2 with the larger of the laminar factor 64/Re
and Blasius' 0.316·Re^(−1/4) for smooth tubes (the two meet at Re = 1188), so the drop is
Hagen–Poiseuille's at dead head and turbulent at the rated flow (Re ≈ 7000 in the default
10 mm bore, 0.14 bar over 0.3 m); a drop that follows the line's steady flow (unsteady,
frequency-dependent friction is left out, so the mode's damping is a lower bound).
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Domain, Law, Parameter, Port, StateVar

#: Reynolds number where the laminar factor 64/Re meets Blasius' 0.3164·Re^(−1/4).
RE_SWITCH = (64.0 / 0.3164) ** (4.0 / 3.0)


def block(name: str = "line") -> Block:
    return Block(
        name=name,
        kind="OutletLine",
        content="I oil inertance + R wall friction",
        ports=(
            Port("inlet", Domain.HYDRAULIC, "the pump's outlet port (supply node)"),
            Port("outlet", Domain.HYDRAULIC, "the circuit's end of the line (load node)"),
        ),
        states=(StateVar("flow", "m^3/s", 1e-3, "flow along the line, pump to circuit"),),
        parameters=(
            Parameter("length", 0.3, "m", 0.01, 5.0,
                      "pressure line from the outlet port to the loading valve (guess: a short "
                      "test-bench connection)"),
            Parameter("diameter", 10.0e-3, "m", 2e-3, 0.05,
                      "line bore (guess: a -8 hose or tube for 27 L/min, about 6 m/s)"),
        ),
        laws=(Law(laws, ("q_inlet", "q_outlet", "d_flow")),),
    )


@jit
def friction_drop(flow: float, rho: float, mu: float, length: float, diameter: float) -> float:
    """Pressure drop [Pa] along the line at ``flow`` [m³/s] (sign of the flow): Darcy's
    factor the larger of 64/Re and Blasius' 0.316·Re^(−1/4)."""
    area = 0.25 * math.pi * diameter * diameter
    speed = flow / area
    reynolds = rho * abs(speed) * diameter / mu
    laminar = 32.0 * mu * length * speed / (diameter * diameter)  # 64/Re · L/d · ρv²/2
    if reynolds <= RE_SWITCH:
        return laminar
    return 0.3164 * reynolds ** -0.25 * length / diameter * 0.5 * rho * speed * abs(speed)


@jit
def laws(flow: float, e_inlet: float, e_outlet: float, rho: float, mu: float, length: float,
         diameter: float) -> tuple[float, float, float]:
    """The line's flow [m³/s] out of the supply node and into the load node, and its
    derivative: the pressure difference less the friction drop over the inertance ρL/A
    [kg/m⁴]."""
    area = 0.25 * math.pi * diameter * diameter
    inertance = rho * length / area
    return flow, -flow, (e_inlet - e_outlet - friction_drop(flow, rho, mu, length, diameter)) / inertance
