"""Pressure compensator: spool (I), spring (C, preload and end stops), friction (R: a
smooth law for the clean spool, Karnopp stick-slip once contamination adds breakaway, the
jamming fault), three rounded metering edges as R-fields (flow and flow force from
opening and pressure drop; edge radius: the erosion fault), the annular chamber (C)
between the two edges in series (seed paper, section 3.2.1, figure 10), and the sensing
pin's chamber (C) behind its damping orifice (R).

Ports: pressure port P (pump outlet), load port A (stroking piston), return port T (case).
The spool position x is positive toward destroking. Edges, with their openings:

* ``edge_supply`` P → annulus, opening  x − lap (orifice α of the paper's series pair),
* ``edge_feed``   annulus → A, opening  x − lap (orifice β),
* ``edge_return`` A → T,      opening −x − lap.

The annular compliance removes the algebraic loop of α and β in series, as the paper
notes.

**The damping orifice.** Outlet pressure reaches the sensing pin through a small orifice,
as compensators port it (Hartmann Controls' PV 320/420 pumps, for one: "discharge
pressure is ported to the compensator spool ... through an orifice"). Each movement of
the spool displaces A_s·v of oil through it, so the orifice is a dashpot on the spool,
A_s²·R_o with R_o its laminar resistance: 8 N·s/m at 60 °C for 0.15 mm (ζ 0.25 of the
spool's 640 Hz mode with the 65 N/mm spring), 3.6 at 100 °C, 500 at −25 °C, where it
slows the spool to a 8 ms lag behind its spring (a compensator is sluggish in cold oil:
the cold closure's overshoot in docs/benchmark.md). The chamber's compliance, 6 mm³, puts
the crossover from dashpot to spring at about 80 kHz (τ = V_s·R_o/K, 2 µs), far above
every mode. Without it the spool's own mode, lightly damped by its film alone, sits at
the pumping frequency (9 × 76.7 Hz = 690 Hz at rated speed) and the ripple behind the
outlet line (:mod:`dynamics.blocks.outlet_line`) drove it into a hunt.

**The jam.** Jamming is contamination: a particle or silt lodged in the spool/sleeve
clearance at a metering edge, where the seed paper places both of its compensator faults
(section 3.2.2: "appear mainly at the valve metering edges"). It can do two different
things, drawn as two components of the fault (:mod:`faults.schedules`):

* **stiction**: its solid contact adds breakaway friction (``friction.breakaway``, the
  paper's fault injection, section 3.2.1), sliding at ``friction.kinetic_ratio`` of it.
  A spool frozen by friction alone is a fixed pressure divider whose control pressure
  still follows the outlet pressure, so at a steady load the pump keeps its pressure:
  stiction shows only when the load moves (the spool cannot follow);
* **obstruction**: lodged in the supply edge α, the first restriction the pump's flow
  (which carries the particles) meets, it blocks a share ``edge_supply.obstruction`` of
  that edge's flow area. The spool must open further to feed the stroking piston, so the
  pressure settles higher at a steady load: a restriction, visible without any motion.

The paper's figure 13 needs both: with 97.4 % of the edge blocked the control pressure
falls, the swash strokes out and the outlet pressure climbs open loop until the pilot
force beats the 25 N breakaway, and the slow destroke through the 2.6 % left open lets each
slip overshoot to the relief valve's cracking pressure (README, "What it reproduces").
Newton's law for the spool:
m·ẍ = A_s·(p_s − p_T) − (F₀ + k·x) − ΣF_flow − F_friction + F_stop, p_s the pin's pressure,
each steady flow force pulling toward closing its own edge.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Derived, Domain, Law, Parameter, Port, StateVar
from ..fluid import effective_bulk_modulus
from ..laws.angles import cosine
from ..laws.contact import end_stop_force
from ..laws.friction import spool_friction
from ..laws.orifice import critical_pressure, notched_edge, orifice_flow

#: The three metering edges, in the order their parameters appear.
EDGES = ("edge_supply", "edge_feed", "edge_return")


#: Notches (width, length, reason) of the two pressure-to-load edges; the return edge has none.
_NOTCHES = (1.0e-3, 120.0e-6,
            "Guess: with the bleed the spool regulates on its notches at every flow, 50 to 65 "
            "um open: far enough past the edge that a 50 um rounding barely changes the flow "
            "gain, so erosion leaves the regulation dynamics almost unchanged (seed paper, "
            "section 3.2.2 (b)); the annulus opens 120 um later, beyond the worn rounding, and "
            "destrokes the pump fast on a load closure")


def _edge_parameters(edge: str, role: str, notch=(0.0, 0.0, ""), width=4.0e-3) -> tuple[Parameter, ...]:
    return (
        Parameter(f"{edge}.radius", 2.5e-6, "m", 0.0, 2e-4,
                  f"equivalent edge radius of {role}: 2.5 um sharp (new), 50 um worn "
                  "(seed paper, section 3.2.2); grown by the erosion fault", modulable=True),
        Parameter(f"{edge}.width", width, "m", 1e-4, 3e-2,
                  f"annular metering width of {role} (guess: wide enough to destroke on a load "
                  "closure without opening the relief valve)"),
        Parameter(f"{edge}.notch_width", notch[0], "m", 0.0, 2e-2,
                  f"total width of the metering notches of {role} (0: a plain annular edge). "
                  + notch[2]),
        Parameter(f"{edge}.notch_length", notch[1], "m", 0.0, 3e-4,
                  f"how far the notches of {role} reach past its annular edge"),
        Parameter(f"{edge}.lap", 10.0e-6, "m", -1e-4, 1e-4,
                  f"overlap of {role} at x = 0 (negative = underlap). Guess: with 10 um the null "
                  "flow gain is about the same for sharp (2.5 um) and worn (50 um) edges, so "
                  "erosion barely changes the regulation dynamics, as the paper found"),
    )


def block(name: str = "compensator") -> Block:
    return Block(
        name=name,
        kind="Compensator",
        content="I spool + C spring/stops + R friction (smooth; Karnopp when jammed) + 3 R-field metering edges "
                "(a lodged contaminant may block part of the supply edge) "
                "+ C annular chamber + C sensing-pin chamber behind an R damping orifice",
        ports=(
            Port("pressure", Domain.HYDRAULIC, "pressure port P, at pump outlet pressure"),
            Port("load", Domain.HYDRAULIC, "load port A, to the stroking piston"),
            Port("return", Domain.HYDRAULIC, "return port T, to the case"),
            Port("friction_modulation", Domain.SIGNAL, "added breakaway force and supply-edge obstruction (jamming fault)"),
            Port("edge_modulation", Domain.SIGNAL, "added edge radii (erosion fault)"),
        ),
        states=(
            StateVar("annulus_pressure", "Pa", 1e6, "pressure between the series edges"),
            StateVar("spool_position", "m", 1e-5, "x, positive toward destroking"),
            StateVar("spool_velocity", "m/s", 1e-3, "dx/dt"),
            StateVar("sensing_pressure", "Pa", 1e6, "pressure on the sensing pin, behind the damping orifice"),
        ),
        parameters=(
            Parameter("sensing_area", 4.0e-6, "m^2", 1e-7, 1e-4,
                      "spool end area under outlet pressure: +25 N breakaway ~ 60 bar error "
                      "(default set)"),
            Parameter("spring.preload", 59.3923, "N", 0.0, 2e3,
                      "calibrated: 160 bar at the rated point (dynamics.calibration)"),
            Parameter("spring.stiffness", 6.5e4, "N/m", 0.0, 1e6,
                      "65 N/mm (guess): sets the regulation loop gain and the droop; with the "
                      "notches it puts the worn (50 um) static characteristic 2 bar below the "
                      "new one, as the seed paper reports (section 3.2.2 (b))"),
            Parameter("spool.mass", 4.0e-3, "kg", 1e-4, 0.1, "4 g spool"),
            Parameter("spool.stroke", 0.3e-3, "m", 1e-5, 5e-3, "end stops at +/-0.3 mm"),
            Parameter("friction.breakaway", 0.0, "N", 0.0, 500.0,
                      "breakaway force of solid contact through contamination (0 for a clean "
                      "spool, which floats on its film: dynamics.laws.friction); raised by "
                      "jamming", modulable=True),
            Parameter("edge_supply.obstruction", 0.0, "1", 0.0, 1.0,
                      "share of the supply edge's flow area a lodged contaminant blocks (0 clean, "
                      "1 fully blocked); the jamming fault's obstruction component",
                      modulable=True),
            Parameter("friction.kinetic_ratio", 0.5, "1", 0.0, 1.0,
                      "sliding over breakaway force of the contaminated contact (guess: "
                      "particles grinding in the clearance keep half the breakaway force)"),
            Parameter("friction.coulomb", 0.1, "N", 0.0, 100.0,
                      "smooth sliding drag of the clean spool (guess)"),
            Parameter("friction.smooth_velocity", 5.0e-3, "m/s", 1e-6, 1.0,
                      "velocity over which the film smooths the clean drag, F_c tanh(v/v_c) (guess)"),
            Parameter("friction.stribeck_velocity", 1.0e-3, "m/s", 1e-6, 1.0,
                      "velocity of the Stribeck drop from breakaway to kinetic (guess)"),
            Parameter("friction.viscous", 1.0, "N s/m", 0.0, 1e3,
                      "film shear in the 4 um clearance (guess; the damping orifice is drawn apart: "
                      "sensing.orifice_diameter)"),
            Parameter("friction.stick_velocity", 1.0e-4, "m/s", 1e-8, 1e-2,
                      "Karnopp stick band half-width"),
            Parameter("friction.stick_time", 1.0e-4, "s", 1e-7, 1e-1,
                      "time constant that damps the residual velocity while stuck"),
            Parameter("stop.stiffness", 1.0e7, "N/m", 1e3, 1e10, "spool/sleeve stop contact (guess)"),
            Parameter("stop.damping", 200.0, "N s/m", 0.0, 1e5,
                      "stop damping: about half critical with the spool mass"),
            Parameter("stop.depth", 1.0e-6, "m", 1e-9, 1e-4, "penetration of full contact damping"),
            Parameter("clearance", 4.0e-6, "m", 1e-7, 5e-5, "spool/sleeve radial clearance"),
            *_edge_parameters("edge_supply", "P -> annulus (alpha)", _NOTCHES, 12.0e-3),
            *_edge_parameters("edge_feed", "annulus -> A (beta)", _NOTCHES, 12.0e-3),
            *_edge_parameters("edge_return", "A -> T"),
            Parameter("discharge_coefficient", 0.62, "1", 0.1, 1.0, "sharp-edged orifice Cd"),
            Parameter("critical_reynolds", 150.0, "1", 1.0, 2000.0,
                      "laminar/turbulent transition of the orifices (order 10^2 for short "
                      "orifices; it smooths the law near zero drop, not the turbulent regime)"),
            Parameter("jet_angle", 1.2043, "rad", 0.0, 1.5707,
                      "69 deg jet angle of a sharp spool edge (von Mises; Merritt 1967)"),
            Parameter("sensing.volume", 6.0e-9, "m^3", 1e-12, 1e-5,
                      "oil in the sensing pin's bore behind the damping orifice, 6 mm^3 (guess: the "
                      "2.3 mm pin's bore 1.5 mm deep); small enough to leave the orifice a pure "
                      "dashpot below about 80 kHz"),
            Parameter("sensing.orifice_diameter", 0.15e-3, "m", 1e-5, 5e-3,
                      "damping orifice from the pressure port to the sensing pin, 0.15 mm (guess): "
                      "a dashpot of 8 N s/m on the spool at 60 degC, which keeps the spool from "
                      "hunting on the pumping ripple behind the outlet line (the module)"),
            Parameter("annulus.volume", 5.0e-8, "m^3", 1e-11, 1e-5,
                      "annular chamber between the series edges (guess, small)"),
        ),
        laws=(Law(laws, ("q_pressure", "q_load", "q_return", "d_annulus_pressure",
                         "d_spool_position", "d_spool_velocity", "d_sensing_pressure", "g_x_spool", "g_v_spool",
                         "g_p_annulus", "g_q_pilot", "g_q_return", "g_spool_friction",
                         "g_breakaway_force")),),
        derived=(Derived("jet_cosine", "1", cosine, ("jet_angle",), "cos of the edges' jet angle"),),
    )


@jit
def laws(e_pressure, e_load, e_return, rho, mu, annulus_pressure, spool_position, spool_velocity,
         sensing_area, spring_preload, spring_stiffness, spool_mass, spool_stroke,
         friction_breakaway, edge_supply_obstruction, friction_kinetic_ratio, friction_coulomb,
         friction_smooth_velocity, friction_stribeck_velocity, friction_viscous, friction_stick_velocity,
         friction_stick_time, stop_stiffness, stop_damping, stop_depth, clearance,
         edge_supply_radius, edge_supply_width, edge_supply_notch_width,
         edge_supply_notch_length, edge_supply_lap,
         edge_feed_radius, edge_feed_width, edge_feed_notch_width, edge_feed_notch_length,
         edge_feed_lap,
         edge_return_radius, edge_return_width, edge_return_notch_width,
         edge_return_notch_length, edge_return_lap,
         discharge_coefficient, critical_reynolds, jet_cosine, sensing_volume, sensing_orifice_diameter,
         annulus_volume, sensing_pressure,
         fluid__bulk_modulus, fluid__air_fraction, fluid__polytropic_index,
         fluid__atmospheric_pressure, fluid__vapour_pressure):
    """Port flows [m³/s] into the valve from the P, A and T junctions (pressures
    ``e_pressure``, ``e_load``, ``e_return`` [Pa]), the derivatives of the annulus pressure,
    spool position and velocity and the sensing pin's pressure, and the valve's signals (spool motion, annulus pressure,
    supply- and return-edge flows, friction, breakaway)."""
    x = spool_position
    v = spool_velocity
    o1 = x - edge_supply_lap
    o2 = x - edge_feed_lap
    o3 = -x - edge_return_lap
    q1, f1 = notched_edge(o1, edge_supply_width, edge_supply_notch_width, edge_supply_notch_length,
                          clearance, edge_supply_radius, e_pressure - annulus_pressure,
                          discharge_coefficient, critical_reynolds, rho, mu, jet_cosine)
    q2, f2 = notched_edge(o2, edge_feed_width, edge_feed_notch_width, edge_feed_notch_length,
                          clearance, edge_feed_radius, annulus_pressure - e_load,
                          discharge_coefficient, critical_reynolds, rho, mu, jet_cosine)
    q3, f3 = notched_edge(o3, edge_return_width, edge_return_notch_width, edge_return_notch_length,
                          clearance, edge_return_radius, e_load - e_return,
                          discharge_coefficient, critical_reynolds, rho, mu, jet_cosine)
    open_share = 1.0 - min(1.0, max(edge_supply_obstruction, 0.0))  # the contaminant's blockage of alpha
    q1 *= open_share
    f1 *= open_share
    f_flow = -f1 - f2 + f3
    a_o = 0.25 * math.pi * sensing_orifice_diameter * sensing_orifice_diameter
    q_s = orifice_flow(discharge_coefficient, a_o, e_pressure - sensing_pressure, rho,
                       critical_pressure(critical_reynolds, mu, rho, discharge_coefficient,
                                         sensing_orifice_diameter))
    f_applied = (sensing_area * (sensing_pressure - e_return) - (spring_preload + spring_stiffness * x)
                 + f_flow - friction_viscous * v)
    # The stop reaction is left out of the force that decides stick or slip: it only
    # holds the spool at the stop and so must not set the spool sliding on its contact spring.
    f_stop = end_stop_force(x, v, -spool_stroke, spool_stroke, stop_stiffness, stop_damping,
                            stop_depth)
    f_fric = spool_friction(v, f_applied, spool_mass, friction_coulomb, friction_smooth_velocity,
                            friction_breakaway, friction_kinetic_ratio, friction_stribeck_velocity,
                            friction_stick_velocity, friction_stick_time)
    e_ann = effective_bulk_modulus(annulus_pressure, fluid__bulk_modulus, fluid__air_fraction,
                                   fluid__polytropic_index, fluid__atmospheric_pressure,
                                   fluid__vapour_pressure)
    e_s = effective_bulk_modulus(sensing_pressure, fluid__bulk_modulus, fluid__air_fraction,
                                 fluid__polytropic_index, fluid__atmospheric_pressure,
                                 fluid__vapour_pressure)
    return (q1 + q_s, q3 - q2, -q3, e_ann / annulus_volume * (q1 - q2), v,
            (f_applied + f_stop - f_fric) / spool_mass,
            e_s / sensing_volume * (q_s - sensing_area * v),  # the pin's bore grows as x does
            x, v, annulus_pressure, q1, q3, f_fric, friction_breakaway)
