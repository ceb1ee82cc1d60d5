"""Relief valve: cracking at 230 bar (seed paper, section 3.2.2), flow to the reservoir.

Static pressure–flow law with a few bar of override at full flow, which pump-model.md
allows in place of the poppet dynamics: zero below cracking, a C1 quadratic onset over
``transition``, then linear with slope full_flow/override.
"""

from __future__ import annotations

from .._jit import jit
from ..bondgraph import Block, Domain, Parameter, Port


def block(name: str = "relief") -> Block:
    return Block(
        name=name,
        kind="ReliefValve",
        content="R seat flow with spring-set cracking pressure (static law)",
        ports=(
            Port("inlet", Domain.HYDRAULIC, "supply node"),
            Port("outlet", Domain.HYDRAULIC, "to the reservoir"),
        ),
        parameters=(
            Parameter("cracking_pressure", 230.0e5, "Pa", 1e6, 1e8, "230 bar (seed paper)"),
            Parameter("override", 5.0e5, "Pa", 1e4, 1e7, "rise above cracking at full flow (guess)"),
            Parameter("full_flow", 29.2e-3 / 60.0, "m^3/s", 1e-6, 1e-2,
                      "pump's full geometric flow at rated speed"),
            Parameter("transition", 0.5e5, "Pa", 1e2, 1e6, "width of the smooth opening onset"),
        ),
    )


@jit
def flow(dp: float, cracking: float, override: float, full_flow: float, transition: float) -> float:
    """Relief flow [m^3/s] at pressure difference ``dp`` [Pa] across the valve."""
    d = dp - cracking
    if d <= 0.0:
        return 0.0
    gain = full_flow / override
    if d < transition:
        return gain * d * d / (2.0 * transition)
    return gain * (d - 0.5 * transition)
