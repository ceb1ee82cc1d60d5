"""Outlet volume: compliance (C) of the pump outlet gallery and line.

It shares the supply 0-junction with the load circuit's capacitance; two C elements on
one 0-junction are one energy store, so the node has one pressure state, p_out.
"""

from __future__ import annotations

from .._jit import jit
from ..bondgraph import Block, Domain, Law, Parameter, Port, StateVar


def block(name: str = "outlet") -> Block:
    return Block(
        name=name,
        kind="OutletVolume",
        content="C pump outlet gallery and line",
        ports=(
            Port("port", Domain.HYDRAULIC, "supply node", state="pressure"),
            Port("tap", Domain.HYDRAULIC, "discharge-pressure sensor tap"),
        ),
        spare_ports=("tap",),
        states=(StateVar("pressure", "Pa", 1e7, "pump discharge pressure p_out (gauge)"),),
        parameters=(
            Parameter("volume", 5.0e-5, "m^3", 1e-7, 1e-2, "outlet gallery and line, 50 cm^3 (guess)"),
        ),
        laws=(Law(laws, ("c_port", "g_p_out")),),
    )


@jit
def laws(e_port: float, k_port: float, volume: float) -> tuple[float, float]:
    """Capacitance [m³/Pa] of the gallery at its node's bulk modulus ``k_port`` [Pa], and
    the discharge pressure as a signal."""
    return volume / k_port, e_port
