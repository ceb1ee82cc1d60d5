"""Stroking piston: control chamber (C), piston area (TF) and lever (MTF, angle dependent).

The piston sits at lever arm L from the tilt axis, parallel to the shaft, so its travel
is L·(tan β_max − tan β) and the transformer modulus is L/cos²β (virtual work). Fed by
the compensator's load port, it pushes the swashplate toward zero displacement. A small
fixed bleed orifice drains the chamber to the case, so the compensator always feeds it a
little flow: the spool then regulates on its pressure-to-load edges, on one side of its
null at every operating point (a common design; without it, the spool's operating range
straddles the null and erosion moves the characteristic both ways).
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Domain, Parameter, Port, StateVar


def block(name: str = "stroking_piston") -> Block:
    return Block(
        name=name,
        kind="StrokingPiston",
        content="C control chamber + TF area + MTF lever L/cos^2(beta)",
        ports=(
            Port("chamber", Domain.HYDRAULIC, "control chamber, fed by the compensator load port"),
            Port("tilt", Domain.ROTATION, "destroking moment on the swashplate"),
        ),
        states=(StateVar("pressure", "Pa", 1e6, "control pressure p_control (gauge)"),),
        parameters=(
            Parameter("diameter", 10.0e-3, "m", 2e-3, 50e-3, "(guess)"),
            Parameter("lever", 50.0e-3, "m", 5e-3, 100e-3,
                      "guess: 50 mm damps the dead-head regulation"),
            Parameter("dead_volume", 1.5e-6, "m^3", 1e-8, 1e-4,
                      "chamber volume at full stroke (guess)"),
            Parameter("bleed.diameter", 0.25e-3, "m", 0.0, 2e-3,
                      "bleed orifice from the control chamber to the case (0: none). It keeps "
                      "a small flow through the compensator, so the spool meters on its "
                      "pressure-to-load edges at every flow instead of straddling its null "
                      "(guess: 0.25 mm, 0.2 to 0.3 L/min)"),
            Parameter("bleed.discharge_coefficient", 0.7, "1", 0.1, 1.0, "short bleed orifice"),
        ),
    )


@jit
def area(diameter: float) -> float:
    """Piston area [m^2]."""
    return 0.25 * math.pi * diameter * diameter


@jit
def chamber_volume(beta: float, beta_max: float, diameter: float, lever: float,
                   v_dead: float) -> float:
    """Control chamber volume [m^3] at swash angle ``beta`` [rad]."""
    return v_dead + area(diameter) * lever * (math.tan(beta_max) - math.tan(beta))
