"""Relief valve: a direct-acting conical poppet (I), its spring (C, preload and lift stop),
damping (R) and the seat orifice (modulated R), cracking at 230 bar (seed paper, section
3.2.2).

Poppet: m·ẍ = p·A_eff(x) − (F₀ + k·x) − F_flow − b·ẋ + F_seat, lift x ≥ 0 (the seat is a
stiff damped contact at x = 0, the lift stop another at ``max_lift``); the preload
F₀ = p_crack·A_seat sets the cracking pressure.

* **Seat flow**: a turbulent orifice (laminar near zero drop) of area π·d·x·sin α, the
  frustum of a cone of half angle α lifted by x (Merritt 1967, ch. 3, poppet valves).
* **Flow force**: the jet leaving the seat at angle α carries axial momentum that pulls
  the poppet shut, 2·Cd·A·Δp·cos α (Merritt 1967); relief poppets of this size carry a
  skirt that turns the jet back and cancels most of it, so only ``flow_force_fraction``
  of it acts. It sets the override (the pressure rise with flow) with the spring rate.
* **Hysteresis** (pop action): once the poppet leaves the seat, the seat pressure also
  acts on the rim of the poppet's skirt, raising the effective area from A_seat to
  A_seat·(1 + ε) over the first ``pop_lift`` of travel. The valve therefore snaps open at
  the cracking pressure and reseats only when the pressure has fallen to about
  p_crack/(1 + ε): the blow-down of a spring-loaded relief valve, here 4 %.
* **Damping**: the poppet's guide is a dashpot (``damping``), about 0.7 of critical with
  the spring and the poppet mass, which keeps the open valve from chattering.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Derived, Domain, Law, Parameter, Port, StateVar
from ..laws.angles import cosine, sine
from ..laws.contact import end_stop_force
from ..laws.orifice import critical_pressure, orifice_flow
from ..laws.friction import smoothstep

_CRACKING = 230.0e5  # Pa, seed paper section 3.2.2
_SEAT_DIAMETER = 4.0e-3  # m
#: Spring preload [N] that cracks the default poppet at 230 bar.
RATED_PRELOAD = _CRACKING * 0.25 * math.pi * _SEAT_DIAMETER ** 2


def block(name: str = "relief") -> Block:
    return Block(
        name=name,
        kind="ReliefValve",
        content="I poppet + C spring (preload, lift stop) + R damper + modulated R seat "
                "orifice with flow force",
        ports=(
            Port("inlet", Domain.HYDRAULIC, "supply node"),
            Port("outlet", Domain.HYDRAULIC, "to the reservoir"),
        ),
        states=(
            StateVar("lift", "m", 1e-5, "poppet lift off its seat (negative: pressed into the seat)"),
            StateVar("velocity", "m/s", 0.1, "poppet velocity"),
        ),
        parameters=(
            Parameter("seat_diameter", _SEAT_DIAMETER, "m", 5e-4, 0.05,
                      "seat diameter (guess): passes the pump's full flow at a few tenths of a "
                      "mm of lift"),
            Parameter("cone_angle", math.radians(45.0), "rad", 0.1, 1.5,
                      "half angle of the conical poppet (guess, a common 90 deg cone)"),
            Parameter("spring.preload", RATED_PRELOAD, "N", 0.0, 1e4,
                      "230 bar cracking on the seat area (seed paper)"),
            Parameter("spring.stiffness", 5.0e4, "N/m", 0.0, 1e7,
                      "50 N/mm (guess): with the flow force, a few bar of override at full flow"),
            Parameter("mass", 8.0e-3, "kg", 1e-4, 1.0,
                      "poppet plus a third of the spring mass (guess)"),
            Parameter("damping", 28.0, "N s/m", 0.0, 1e4,
                      "guide dashpot, about 0.7 of critical with the spring and mass (guess)"),
            Parameter("discharge_coefficient", 0.7, "1", 0.1, 1.0, "poppet seat orifice"),
            Parameter("flow_force_fraction", 0.1, "1", 0.0, 1.0,
                      "share of the jet's closing force left by the flow-compensating skirt (guess)"),
            Parameter("pop_area_ratio", 0.04, "1", 0.0, 0.5,
                      "effective area gain once lifted (epsilon): reseat about 4 % below cracking"),
            Parameter("pop_lift", 20.0e-6, "m", 1e-7, 1e-3,
                      "lift over which the skirt rim comes under seat pressure (guess)"),
            Parameter("max_lift", 1.0e-3, "m", 1e-5, 0.01, "lift stop (guess)"),
            Parameter("stop.stiffness", 1.0e8, "N/m", 1e4, 1e11, "seat and lift-stop contact (guess)"),
            Parameter("stop.damping", 1000.0, "N s/m", 0.0, 1e6,
                      "contact damping: about half critical with the poppet mass on the seat stiffness"),
            Parameter("stop.depth", 1.0e-6, "m", 1e-9, 1e-4, "penetration of full contact damping"),
        ),
        laws=(Law(laws, ("q_inlet", "q_outlet", "d_lift", "d_velocity", "g_q_relief",
                         "g_relief_lift")),),
        derived=(Derived("cone_sine", "1", sine, ("cone_angle",), "sin of the poppet's cone half-angle"),
                 Derived("cone_cosine", "1", cosine, ("cone_angle",), "cos of the poppet's cone half-angle")),
    )


@jit
def seat_area(lift: float, diameter: float, cone_sine: float) -> float:
    """Flow area [m²] between the seat and a conical poppet (``cone_sine``: the sine of its
    half-angle) lifted by ``lift`` [m]."""
    if lift <= 0.0:
        return 0.0
    return math.pi * diameter * lift * cone_sine


@jit
def pressure_force(dp: float, lift: float, diameter: float, pop_ratio: float, pop_lift: float) -> float:
    """Opening force [N] of the inlet pressure difference ``dp`` [Pa] on the poppet."""
    a_seat = 0.25 * math.pi * diameter * diameter
    return dp * a_seat * (1.0 + pop_ratio * smoothstep(lift / pop_lift))


@jit
def flow_force(dp: float, area: float, cd: float, cone_cosine: float, fraction: float) -> float:
    """Closing flow force [N] of the seat jet, what the skirt leaves of 2·Cd·A·Δp·cos α
    (``cone_cosine`` = cos α)."""
    return fraction * 2.0 * cd * area * dp * cone_cosine


@jit
def laws(e_inlet, e_outlet, rho, mu, lift, velocity, seat_diameter, cone_sine, cone_cosine,
         discharge_coefficient, spring_preload, spring_stiffness, mass, damping,
         flow_force_fraction, pop_area_ratio, pop_lift, max_lift, stop_stiffness, stop_damping,
         stop_depth, compensator__critical_reynolds):
    """Seat flow [m³/s] through the valve (into it at the inlet, out at the outlet), the
    derivatives of the poppet's lift and velocity, and the flow and lift as signals."""
    dp = e_inlet - e_outlet
    a_relief = seat_area(lift, seat_diameter, cone_sine)
    # hydraulic diameter of the seat gap, floored at 1 nm so the shut valve's critical
    # pressure stays finite (its flow is 0 either way; the analytic Jacobian needs no 0 x inf)
    q = orifice_flow(discharge_coefficient, a_relief, dp, rho,
                     critical_pressure(compensator__critical_reynolds, mu, rho, discharge_coefficient,
                                       max(2.0 * lift * cone_sine, 1e-9)))
    force = (pressure_force(dp, lift, seat_diameter, pop_area_ratio, pop_lift)
             - spring_preload - spring_stiffness * lift
             - flow_force(dp, a_relief, discharge_coefficient, cone_cosine, flow_force_fraction)
             - damping * velocity
             + end_stop_force(lift, velocity, 0.0, max_lift, stop_stiffness, stop_damping,
                              stop_depth))
    return q, -q, velocity, force / mass, q, lift
