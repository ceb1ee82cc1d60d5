"""Karnopp stick-slip friction with breakaway and Stribeck drop (dry friction only).

Karnopp (1985, *Computer simulation of stick-slip friction in mechanical dynamic
systems*, ASME J. Dyn. Syst. Meas. Control 107) treats |v| below a small band as
sticking: there the friction cancels the net applied force, up to the breakaway
(static) force. Outside the band the friction is Coulomb plus an exponential Stribeck
excess (Armstrong-Hélouvry's standard form).

The viscous part (film shear) is a separate, always-acting damper: the caller adds it to
the applied force, so this law holds only the dry friction.

Two regularisations keep the right-hand side continuous so an implicit integrator can
step through stick-slip without event detection: inside the band the friction also
damps the residual velocity to zero with time constant ``tau_stick``; between one and two
band widths the stick and slip laws are blended with a smoothstep.
"""

from __future__ import annotations

import math

from .._jit import jit


@jit
def smoothstep(s: float) -> float:
    """0 for s <= 0, 1 for s >= 1, C1-smooth cubic in between."""
    if s <= 0.0:
        return 0.0
    if s >= 1.0:
        return 1.0
    return s * s * (3.0 - 2.0 * s)


@jit
def karnopp_friction(v: float, f_applied: float, mass: float, f_breakaway: float,
                     f_coulomb: float, v_stribeck: float, v_stick: float,
                     tau_stick: float) -> float:
    """Dry friction force [N] opposing motion of a mass [kg] sliding at ``v`` [m/s].

    ``f_applied`` [N] is the sum of every other force on the mass. Returns the force to
    subtract from ``f_applied`` in Newton's law.
    """
    f_s = max(f_breakaway, f_coulomb)
    speed = abs(v)
    stick = f_applied + mass * v / tau_stick
    if stick > f_s:
        stick = f_s
    elif stick < -f_s:
        stick = -f_s
    w = smoothstep((speed - v_stick) / v_stick)
    if w == 0.0:
        return stick
    sgn = 1.0 if v > 0.0 else -1.0
    ratio = speed / v_stribeck
    slip = sgn * (f_coulomb + (f_s - f_coulomb) * math.exp(-ratio * ratio))
    return (1.0 - w) * stick + w * slip
