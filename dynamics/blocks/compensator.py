"""Pressure compensator: spool (I), spring (C, preload and end stops), friction (R with
breakaway: the jamming fault), three rounded metering edges as R-fields (flow and flow
force from opening and pressure drop; edge radius: the erosion fault) and the annular
chamber (C) between the two edges in series (seed paper, section 3.2.1, figure 10).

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


def _edge_parameters(edge: str, role: str) -> tuple[Parameter, ...]:
    return (
        Parameter(f"{edge}.radius", 2.5e-6, "m", 0.0, 2e-4,
                  f"equivalent edge radius of {role}: 2.5 um sharp (new), 50 um worn "
                  "(seed paper, section 3.2.2); grown by the erosion fault", modulable=True),
        Parameter(f"{edge}.width", 4.0e-3, "m", 1e-4, 2e-2,
                  f"metering width of {role} (guess: wide enough to destroke on a load "
                  "closure without opening the relief valve)"),
        Parameter(f"{edge}.lap", 10.0e-6, "m", -1e-4, 1e-4,
                  f"overlap of {role} at x = 0 (negative = underlap). Guess: with 10 um the null "
                  "flow gain is about the same for sharp (2.5 um) and worn (50 um) edges, so "
                  "erosion barely changes the regulation dynamics, as the paper found"),
    )


def block(name: str = "compensator") -> Block:
    return Block(
        name=name,
        kind="Compensator",
        content="I spool + C spring/stops + R Karnopp friction + 3 R-field metering edges "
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
                      "(pump-model.md)"),
            Parameter("spring.preload", 63.4565, "N", 0.0, 2e3,
                      "calibrated: 160 bar at the rated point (dynamics.calibration)"),
            Parameter("spring.stiffness", 3.0e4, "N/m", 0.0, 1e6,
                      "30 N/mm (guess): sets the regulation loop gain; softer springs make the "
                      "dead-head regulation oscillate"),
            Parameter("spool.mass", 4.0e-3, "kg", 1e-4, 0.1, "4 g spool (pump-model.md)"),
            Parameter("spool.stroke", 0.3e-3, "m", 1e-5, 5e-3, "end stops at +/-0.3 mm (pump-model.md)"),
            Parameter("friction.breakaway", 0.1, "N", 0.0, 500.0,
                      "static (breakaway) friction of a clean spool (guess: the outlet pressure "
                      "ripple dithers a clean spool, so it shows no stiction above its Coulomb "
                      "friction); raised by jamming", modulable=True),
            Parameter("friction.coulomb", 0.1, "N", 0.0, 100.0, "sliding friction (guess)"),
            Parameter("friction.stribeck_velocity", 1.0e-3, "m/s", 1e-6, 1.0,
                      "velocity of the Stribeck drop from breakaway to Coulomb (guess)"),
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
            Parameter("clearance", 4.0e-6, "m", 1e-7, 5e-5, "spool/sleeve radial clearance (pump-model.md)"),
            *_edge_parameters("edge_supply", "P -> annulus (alpha)"),
            *_edge_parameters("edge_feed", "annulus -> A (beta)"),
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
