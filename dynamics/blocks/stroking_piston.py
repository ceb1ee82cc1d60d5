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
from ..bondgraph import Block, Domain, Law, Parameter, Port, StateVar
from ..laws.orifice import critical_pressure, orifice_flow


def block(name: str = "stroking_piston") -> Block:
    return Block(
        name=name,
        kind="StrokingPiston",
        content="C control chamber + TF area + MTF lever L/cos^2(beta)",
        ports=(
            Port("chamber", Domain.HYDRAULIC, "control chamber, fed by the compensator load port",
                 state="pressure"),
            Port("case", Domain.HYDRAULIC, "back face and bleed orifice, open to the case"),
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
        laws=(Law(laws, ("q_chamber", "c_chamber", "q_case", "e_tilt", "g_p_control")),),
    )


@jit
def area(diameter: float) -> float:
    """Piston area [m^2]."""
    return 0.25 * math.pi * diameter * diameter


@jit
def chamber_volume(beta: float, tan_beta_max: float, diameter: float, lever: float,
                   v_dead: float) -> float:
    """Control chamber volume [m^3] at swash angle ``beta`` [rad] (``tan_beta_max``: tan of
    the full-stroke angle)."""
    return v_dead + area(diameter) * lever * (tan_beta_max - math.tan(beta))


@jit
def laws(e_chamber: float, e_case: float, k_chamber: float, f_tilt: float, x_tilt: float,
         rho: float, mu: float, diameter: float, lever: float, dead_volume: float,
         bleed_diameter: float, bleed_discharge_coefficient: float,
         swashplate__tan_max_angle: float, compensator__critical_reynolds: float):
    """Flows [m³/s] into the piston from the control junction (bleed minus the volume the
    tilt sweeps out of the chamber) and from the case (the bleed's return), the chamber's
    capacitance [m³/Pa], its destroking moment on the tilt junction [N m], and the
    control pressure as a signal."""
    cos2 = math.cos(x_tilt) ** 2
    a_sp = area(diameter)
    v_ctl = chamber_volume(x_tilt, swashplate__tan_max_angle, diameter, lever, dead_volume)
    q_bleed = orifice_flow(bleed_discharge_coefficient, 0.25 * math.pi * bleed_diameter * bleed_diameter,
                           e_chamber - e_case, rho,
                           critical_pressure(compensator__critical_reynolds, mu, rho,
                                             bleed_discharge_coefficient, max(bleed_diameter, 1e-6)))
    q_swept = a_sp * lever * f_tilt / cos2
    m_stroking = a_sp * (e_chamber - e_case) * lever / cos2
    return q_bleed - q_swept, v_ctl / k_chamber, -q_bleed, -m_stroking, e_chamber
