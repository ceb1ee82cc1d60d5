"""Outlet volume: compliance (C) of the pump outlet gallery and line.

It shares the supply 0-junction with the load circuit's capacitance; two C elements on
one 0-junction are one energy store, so the node has one pressure state, p_out.
"""

from __future__ import annotations

from ..bondgraph import Block, Domain, Parameter, Port, StateVar


def block(name: str = "outlet") -> Block:
    return Block(
        name=name,
        kind="OutletVolume",
        content="C pump outlet gallery and line",
        ports=(
            Port("port", Domain.HYDRAULIC, "supply node"),
            Port("tap", Domain.HYDRAULIC, "discharge-pressure sensor tap"),
        ),
        spare_ports=("tap",),
        states=(StateVar("pressure", "Pa", 1e7, "pump discharge pressure p_out (gauge)"),),
        parameters=(
            Parameter("volume", 5.0e-5, "m^3", 1e-7, 1e-2, "outlet gallery and line, 50 cm^3 (guess)"),
        ),
    )
