"""Swashplate: tilt inertia (I), cradle friction (R) and end stops (C).

J·β̈ = M_pistons + M_rate − M_stroking − M_friction + M_stop. The cradle
friction is a smooth Coulomb plus viscous law; the stops at 0 and β_max are stiff damped
contacts (:mod:`dynamics.laws.contact`).

The cradle's Coulomb moment has two parts: this block's own (seals, preload: the
cradle-friction fault raises it) and one proportional to the load the pistons press the
swashplate into its cradle with, ``cradle.load_friction`` newton-metres per newton (a
friction coefficient times the cradle's radius), which the pistons apply with their
force (:mod:`dynamics.blocks.piston_bank`, :mod:`dynamics.blocks.piston_chamber`) through
:func:`cradle_friction`. Under the 4.6 kN the pistons press at the rated point it is
about 5.5 N m, the main damping of the stroking piston's mode (the control chamber's oil
column against the swash inertia, about 1.3 kHz) that the rate piston's damper alone
leaves near ζ 0.1.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Derived, Domain, Law, Parameter, Port, StateVar
from ..laws.angles import tangent
from ..laws.contact import end_stop_force


def block(name: str = "swashplate") -> Block:
    return Block(
        name=name,
        kind="Swashplate",
        content="I tilt inertia + R cradle friction + C end stops",
        ports=(
            Port("tilt", Domain.ROTATION, "tilt axis: pistons, stroking and rate pistons",
                 state="rate", displacement="angle"),
            Port("cradle_modulation", Domain.SIGNAL, "added cradle Coulomb moment (fault)"),
        ),
        states=(
            StateVar("angle", "rad", 0.1, "swash angle beta (positive strokes the pump)"),
            StateVar("rate", "rad/s", 10.0, "tilt rate d(beta)/dt"),
        ),
        parameters=(
            Parameter("inertia", 2.6e-4, "kg m^2", 1e-6, 1e-1, "tilt inertia J"),
            Parameter("max_angle", 0.2705260, "rad", 0.05, 0.45,
                      "15.5 deg: 6.35 cm^3/rev with 9 x 9 mm pistons on 20 mm"),
            Parameter("min_angle", 0.0, "rad", -0.1, 0.05, "destroke stop"),
            Parameter("cradle.coulomb", 0.2, "N m", 0.0, 20.0,
                      "cradle bearing Coulomb moment (guess)", modulable=True),
            Parameter("cradle.viscous", 1.0e-3, "N m s/rad", 0.0, 1.0, "cradle film drag (guess)"),
            Parameter("cradle.load_friction", 1.2e-3, "m", 0.0, 1e-2,
                      "cradle friction moment per newton of piston load: friction coefficient 0.04 "
                      "(guess: lubricated polymer-lined plain bearing shells, whose makers give "
                      "0.02 .. 0.08 in oil) on a 30 mm cradle radius (guess); it takes the "
                      "stroking piston's mode from zeta 0.13 to 0.26 at rated (0.15 to 0.32 at "
                      "dead head), the regulation mode barely moves"),
            Parameter("cradle.velocity_scale", 10.0, "rad/s", 1e-5, 100.0,
                      "tilt rate over which the Coulomb moment is smoothed: the pistons' force "
                      "ripple, not resolved at mean-value fidelity, dithers the cradle, so small "
                      "tilt motions see a viscous-like drag rather than stiction"),
            Parameter("stop.stiffness", 1.0e5, "N m/rad", 1e2, 1e8, "stop contact stiffness (guess)"),
            Parameter("stop.damping", 5.0, "N m s/rad", 0.0, 1e3,
                      "stop damping: about half critical with J and the stiffness"),
            Parameter("stop.depth", 1.0e-3, "rad", 1e-6, 0.1, "penetration of full contact damping"),
        ),
        laws=(Law(laws, ("e_tilt", "i_tilt", "g_swash_angle", "g_swash_rate")),),
        derived=(Derived("tan_max_angle", "1", tangent, ("max_angle",),
                         "tan beta_max: the pistons' stroke and the stroking and rate pistons' "
                         "travel are measured from full stroke in tan beta"),),
    )

@jit
def cradle_friction(rate: float, coulomb: float, viscous: float, rate_scale: float) -> float:
    """Cradle friction moment [N m] opposing the tilt ``rate`` [rad/s]."""
    return coulomb * math.tanh(rate / rate_scale) + viscous * rate


@jit
def laws(f_tilt: float, x_tilt: float, inertia: float, min_angle: float, max_angle: float,
         cradle_coulomb: float, cradle_viscous: float, cradle_velocity_scale: float,
         stop_stiffness: float, stop_damping: float, stop_depth: float):
    """Moment [N m] of the cradle friction and the end stops on the tilt junction at tilt
    rate ``f_tilt`` [rad/s] and angle ``x_tilt`` [rad], the tilt inertia [kg m²], and the
    angle and rate as signals."""
    m_cradle = cradle_friction(f_tilt, cradle_coulomb, cradle_viscous, cradle_velocity_scale)
    m_stop = end_stop_force(x_tilt, f_tilt, min_angle, max_angle, stop_stiffness, stop_damping,
                            stop_depth)
    return m_stop - m_cradle, inertia, x_tilt, f_tilt
