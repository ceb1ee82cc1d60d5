"""Outlet volume: compliance (C) of the pump's outlet gallery and port fittings.

At mean-value fidelity it shares the supply 0-junction with the load circuit's
capacitance; two C elements on one 0-junction are one energy store, so the node has one
pressure state, p_out, and the 400 cm³ of both is what the regulation loop and the load
cycle's closures see. At piston fidelity the outlet line (:mod:`dynamics.blocks.outlet_line`)
stands between them, and this gallery alone is what the pumping ripple sees at the pump's
port, where p_out is sensed.
"""

from __future__ import annotations

from .._jit import jit
from ..bondgraph import Block, Domain, Law, Parameter, Port, StateVar


def block(name: str = "outlet") -> Block:
    return Block(
        name=name,
        kind="OutletVolume",
        content="C pump outlet gallery",
        ports=(
            Port("port", Domain.HYDRAULIC, "supply node", state="pressure"),
            Port("tap", Domain.HYDRAULIC, "discharge-pressure sensor tap"),
        ),
        spare_ports=("tap",),
        states=(StateVar("pressure", "Pa", 1e7, "pump discharge pressure p_out (gauge)"),),
        parameters=(
            Parameter("volume", 5.0e-5, "m^3", 1e-7, 1e-2, "outlet gallery and port fittings, 50 cm^3 (guess). At piston fidelity it sets the "
                      "ripple at the port: 3.9 % peak-to-peak at rated"),
        ),
        laws=(Law(laws, ("c_port", "g_p_out")),),
    )


@jit
def laws(e_port: float, k_port: float, volume: float) -> tuple[float, float]:
    """Capacitance [m³/Pa] of the gallery at its node's bulk modulus ``k_port`` [Pa], and
    the discharge pressure as a signal."""
    return volume / k_port, e_port
