"""Pressure compensator: spool (I), spring (C, preload and end stops), friction (R: a
smooth law for the clean spool, Karnopp stick-slip once contamination adds breakaway, the
jamming fault), three rounded metering edges as R-fields (flow and flow force from
opening and pressure drop; edge radius: the erosion fault) and the annular chamber (C)
between the two edges in series (seed paper, section 3.2.1, figure 10).

Ports: pressure port P (pump outlet), load port A (stroking piston), return port T (case).
The spool position x is positive toward destroking. Edges, with their openings:

* ``edge_supply`` P → annulus, opening  x − lap (orifice α of the paper's series pair),
* ``edge_feed``   annulus → A, opening  x − lap (orifice β),
* ``edge_return`` A → T,      opening −x − lap.

The annular compliance removes the algebraic loop of α and β in series, as the paper
notes. Newton's law for the spool:
m·ẍ = A_s·(p_P − p_T) − (F₀ + k·x) − ΣF_flow − F_friction + F_stop,
each steady flow force pulling toward closing its own edge.
"""

from __future__ import annotations

from ..bondgraph import Block, Domain, Parameter, Port, StateVar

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
                "+ C annular chamber",
        ports=(
            Port("pressure", Domain.HYDRAULIC, "pressure port P, at pump outlet pressure"),
            Port("load", Domain.HYDRAULIC, "load port A, to the stroking piston"),
            Port("return", Domain.HYDRAULIC, "return port T, to the case"),
            Port("friction_modulation", Domain.SIGNAL, "added breakaway force (jamming fault)"),
            Port("edge_modulation", Domain.SIGNAL, "added edge radii (erosion fault)"),
        ),
        states=(
            StateVar("annulus_pressure", "Pa", 1e6, "pressure between the series edges"),
            StateVar("spool_position", "m", 1e-5, "x, positive toward destroking"),
            StateVar("spool_velocity", "m/s", 1e-3, "dx/dt"),
        ),
        parameters=(
            Parameter("sensing_area", 4.0e-6, "m^2", 1e-7, 1e-4,
                      "spool end area under outlet pressure: +25 N breakaway ~ 60 bar error "
                      "(default set)"),
            Parameter("spring.preload", 59.2581, "N", 0.0, 2e3,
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
                      "film shear in the 4 um clearance plus damping orifices (guess)"),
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
            Parameter("annulus.volume", 5.0e-8, "m^3", 1e-11, 1e-5,
                      "annular chamber between the series edges (guess, small)"),
        ),
    )
