"""Rate piston: preloaded spring (C) and damper (R) acting on the swashplate through a lever.

It pushes the swashplate toward full stroke; the spring is compressed as the pump
destrokes, with travel L·(tan β_max − tan β) and lever modulus L/cos²β, like the
stroking piston opposite it.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Domain, Law, Parameter, Port


def block(name: str = "rate_piston") -> Block:
    return Block(
        name=name,
        kind="RatePiston",
        content="C spring (preload) + R damper + TF + MTF lever",
        ports=(Port("tilt", Domain.ROTATION, "stroking moment on the swashplate"),),
        parameters=(
            Parameter("preload", 500.0, "N", 0.0, 5e3,
                      "spring force at beta_max (guess): with the soft spring, a control "
                      "pressure of about 50 bar at full stroke"),
            Parameter("stiffness", 10.0e3, "N/m", 0.0, 1e6,
                      "10 N/mm (guess): a soft, preload-dominated spring keeps the control "
                      "pressure within 50..70 bar over the whole stroke, so the spool meters "
                      "on a narrow band of its notches and the droop stays near 2.5 bar"),
            Parameter("lever", 50.0e-3, "m", 5e-3, 100e-3, "as the stroking piston's lever (guess)"),
            Parameter("damping", 130.0, "N s/m", 0.0, 1e4, "(guess)"),
        ),
        laws=(Law(laws, ("e_tilt",)),),
    )


@jit
def moment(beta: float, rate: float, tan_beta_max: float, preload: float, stiffness: float,
           lever: float, damping: float) -> float:
    """Moment [N m] of spring and damper on the swashplate (positive = stroking);
    ``tan_beta_max`` is the tangent of the full-stroke angle."""
    c2 = math.cos(beta) ** 2
    travel = lever * (tan_beta_max - math.tan(beta))
    travel_rate = -lever * rate / c2
    force = preload + stiffness * travel + damping * travel_rate
    return force * lever / c2


@jit
def laws(f_tilt: float, x_tilt: float, preload: float, stiffness: float, lever: float,
         damping: float, swashplate__tan_max_angle: float) -> float:
    """Moment [N m] of spring and damper on the tilt junction (positive = stroking)."""
    return moment(x_tilt, f_tilt, swashplate__tan_max_angle, preload, stiffness, lever, damping)
