"""Load circuit: equivalent capacitance (C) and the loading valve (modulated R).

The loading valve is a turbulent orifice, Q = Cd·A_L·opening·sqrt(2Δp/ρ), the load-cycle
input of the test bench (seed paper, figure 12); opening 1 gives the rated point. At
mean-value fidelity the circuit's capacitance sits on the supply node with the outlet
gallery's; at piston fidelity it sits at the far end of the outlet line
(:mod:`dynamics.blocks.outlet_line`) with the relief valve, on a node of its own.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Domain, Law, Parameter, Port, StateVar
from ..laws.orifice import critical_pressure, orifice_flow

_RATED_FLOW = 27.17e-3 / 60.0  # m^3/s, seed paper section 3.2.2
_RATED_DP = 160.0e5  # Pa
_RHO = 813.0  # kg/m^3, default fluid
_CD = 0.62
#: Valve area that passes the rated flow at the rated pressure with opening 1.
RATED_AREA = _RATED_FLOW / (_CD * math.sqrt(2.0 * _RATED_DP / _RHO))


def block(name: str = "load_circuit", own_node: bool = False) -> Block:
    """The circuit; with ``own_node`` (piston fidelity, behind the outlet line) its
    capacitance holds its own node's pressure, the load node's, as a state."""
    return Block(
        name=name,
        kind="LoadCircuit",
        content="C circuit capacitance + modulated R loading valve",
        ports=(
            Port("inlet", Domain.HYDRAULIC, "the circuit's node: the supply node, or at piston "
                                            "fidelity the outlet line's far end",
                 state="pressure" if own_node else None),
            Port("outlet", Domain.HYDRAULIC, "return to the reservoir"),
            Port("opening", Domain.SIGNAL, "loading valve opening, 0 closed .. 1 open "
                                           "(input load_circuit.opening)"),
        ),
        parameters=(
            Parameter("volume", 3.5e-4, "m^3", 1e-6, 1e-1,
                      "equivalent circuit volume 0.35 L, the outlet line's included (guess): with "
                      "it the healthy closure spike stays below the relief cracking and the "
                      "dead-head regulation is damped within half a second"),
            Parameter("valve.area", RATED_AREA, "m^2", 1e-8, 1e-3,
                      "27.17 L/min at 160 bar with Cd 0.62, opening 1"),
            Parameter("valve.discharge_coefficient", _CD, "1", 0.1, 1.0, "sharp orifice"),
            Parameter("valve.hydraulic_diameter", 2.0e-3, "m", 1e-5, 0.05,
                      "sets the laminar branch near zero flow"),
        ),
        states=(StateVar("pressure", "Pa", 1e7, "pressure at the loading valve (gauge)"),) if own_node else (),
        laws=(Law(laws, ("q_inlet", "q_outlet", "c_inlet", "g_q_load", "g_load_opening")),),
    )


@jit
def laws(e_inlet: float, e_outlet: float, k_inlet: float, s_opening: float, rho: float,
         mu: float, volume: float, valve_area: float, valve_discharge_coefficient: float,
         valve_hydraulic_diameter: float, compensator__critical_reynolds: float):
    """Loading-valve flow [m³/s] through the circuit (into it at the inlet, out at the
    outlet), the circuit's capacitance at the inlet node [m³/Pa], and the flow and the
    opening (``s_opening`` clipped to 0..1) as signals."""
    opening = min(max(s_opening, 0.0), 1.0)
    q = orifice_flow(valve_discharge_coefficient, valve_area * opening, e_inlet - e_outlet, rho,
                     critical_pressure(compensator__critical_reynolds, mu, rho,
                                       valve_discharge_coefficient, valve_hydraulic_diameter))
    return q, -q, volume / k_inlet, q, opening
