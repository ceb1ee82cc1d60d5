"""Friction laws: smooth Coulomb friction for lubricated sliding, and Karnopp stick-slip
for a contaminated (jammed) contact.

**Why two laws.** A clean compensator spool is centred in its sleeve by balancing grooves
and floats on an oil film: there is no metal contact, hence no stiction, only film shear
(a viscous force, kept apart by the caller) and a small Coulomb-like drag from the
residual side load, which the film smears out at low speed. It is modelled as
F = F_c·tanh(v/v_c), a smooth, odd, monotone law with a finite slope F_c/v_c at rest. A
breakaway force above the sliding friction of a spool in a loop with integrating
dynamics (the stroking piston integrates the control flow) makes a self-excited
stick-slip limit cycle, the "hunting" of valves with stiction (Olsson & Åström,
*Friction generated limit cycles*, IEEE Trans. Control Syst. Technol. 9(4), 2001); a
healthy pump does not hunt, so the clean spool gets none.

Contamination (silting, a particle wedged in the clearance) makes solid contact: that
contact has a breakaway (static) force F_s and, once sliding, a lower kinetic force
κ·F_s, with the exponential Stribeck drop between them (Armstrong-Hélouvry's standard
form). It is added on top of the smooth law with Karnopp's stick band (Karnopp 1985,
*Computer simulation of stick-slip friction in mechanical dynamic systems*, ASME J. Dyn.
Syst. Meas. Control 107): for |v| inside a small band the contact cancels the net applied
force, up to F_s. With F_s = 0 the contact law is exactly zero, so the sum is continuous
in F_s and reduces to the clean law; the jam (seed paper, section 3.2.1: "increase the
breakaway force") is the only source of stiction in the model.

Two regularisations keep the right-hand side continuous so an implicit integrator can
step through stick-slip without event detection: inside the band the contact also damps
the residual velocity to zero with time constant ``tau_stick``; between one and two band
widths the stick and slip laws are blended with a smoothstep.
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
def smooth_coulomb(v: float, f_coulomb: float, v_smooth: float) -> float:
    """Lubricated sliding friction [N] at velocity ``v`` [m/s]: F_c·tanh(v/v_c)."""
    return f_coulomb * math.tanh(v / v_smooth)


@jit
def karnopp_friction(v: float, f_applied: float, mass: float, f_breakaway: float,
                     f_kinetic: float, v_stribeck: float, v_stick: float,
                     tau_stick: float) -> float:
    """Dry contact friction [N] opposing motion of a mass [kg] sliding at ``v`` [m/s].

    ``f_applied`` [N] is the sum of every other force on the mass; ``f_breakaway`` the
    static force, ``f_kinetic`` the sliding force it drops to over ``v_stribeck``.
    Returns the force to subtract from ``f_applied`` in Newton's law.
    """
    f_s = max(f_breakaway, f_kinetic)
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
    slip = sgn * (f_kinetic + (f_s - f_kinetic) * math.exp(-ratio * ratio))
    return (1.0 - w) * stick + w * slip


@jit
def spool_friction(v: float, f_applied: float, mass: float, f_coulomb: float, v_smooth: float,
                   f_jam: float, kinetic_ratio: float, v_stribeck: float, v_stick: float,
                   tau_stick: float) -> float:
    """Friction [N] on a spool: clean smooth Coulomb plus, when ``f_jam`` > 0 [N], a
    contaminated contact with breakaway ``f_jam`` and kinetic ``kinetic_ratio``·``f_jam``.
    ``f_applied`` [N] is every other force on the spool (viscous film shear included)."""
    smooth = smooth_coulomb(v, f_coulomb, v_smooth)
    if f_jam <= 0.0:
        return smooth
    return smooth + karnopp_friction(v, f_applied - smooth, mass, f_jam, kinetic_ratio * f_jam,
                                     v_stribeck, v_stick, tau_stick)
