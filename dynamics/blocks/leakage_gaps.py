"""Leakage gaps: modulated R elements from the pistons' high- and low-pressure sides to the case.

Laminar gap flows (Ivantysyn & Ivantysynova, *Hydrostatic Pumps and
Motors*, 2001, ch. 5):

* piston/bore, per piston: Q = π·d·c³·Δp·(1 + 1.5ε²)/(12·μ·L) (eccentric annulus);
* slipper, per slipper: Q = π·h³·p_pocket/(6·μ·ln(r_o/r_i)), pocket at 0.9 of chamber pressure;
* barrel/valve plate, per kidney: (θ/2π)·π·h³·Δp/(6μ)·[1/ln(r₂/r₁) + 1/ln(r₄/r₃)].

At mean-value fidelity half of the pistons face the outlet and half the inlet. Each
wear fault enlarges one gap, so leakage grows as the cube of the gap.

The same films drag (viscous shear, :mod:`dynamics.laws.shear`): the barrel turning on
the valve plate's lands (this block's moment on the barrel), and each slipper on the
swash face and each piston in its bore (:func:`slipper_drag_torque` and
:func:`piston_drag_force`, applied by the piston bank that moves them). Drag falls as a
gap grows (as 1/h), so wear moves the shaft torque too.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Derived, Domain, Law, Parameter, Port
from ..laws.shear import film_drag, film_viscosity


def block(name: str = "leakage", resolved: bool = False) -> Block:
    """The gaps; ``resolved`` (piston fidelity): each chamber block has its own piston and
    slipper gaps (reading these parameters), and this block keeps the valve plate's lands."""
    return Block(
        name=name,
        kind="LeakageGaps",
        content=("modulated R: barrel/valve plate (piston and slipper gaps in each chamber)" if resolved
                 else "modulated R: piston/bore, slipper/swashplate, barrel/valve plate"),
        ports=(
            Port("high", Domain.HYDRAULIC, "high-pressure side (pump outlet)"),
            Port("low", Domain.HYDRAULIC, "low-pressure side (suction kidney)"),
            Port("case", Domain.HYDRAULIC, "leakage into the case"),
            Port("wear_modulation", Domain.SIGNAL, "added gaps (slipper and piston wear faults)"),
            Port("rotation", Domain.ROTATION, "the barrel turning on the valve plate: the lands' film drag"),
        ),
        parameters=(
            Parameter("piston.clearance", 10.0e-6, "m", 1e-6, 1e-4,
                      "piston/bore radial clearance; piston wear grows it",
                      modulable=True),
            Parameter("piston.length", 16.0e-3, "m", 1e-3, 0.1, "guided length"),
            Parameter("piston.eccentricity", 0.6, "1", 0.0, 1.0, "relative eccentricity"),
            Parameter("slipper.film", 7.9e-6, "m", 1e-6, 1e-4,
                      "slipper/swashplate film; slipper wear grows it",
                      modulable=True),
            Parameter("slipper.pocket_radius", 2.6e-3, "m", 1e-4, 0.05, "default pump geometry"),
            Parameter("slipper.outer_radius", 5.2e-3, "m", 2e-4, 0.05, "land outer radius"),
            Parameter("slipper.pocket_ratio", 0.9, "1", 0.0, 1.0,
                      "pocket over chamber pressure"),
            Parameter("valve_plate.film", 4.5259e-6, "m", 1e-6, 1e-4,
                      "barrel/valve plate film; calibrated: 0.63 L/min case drain at rated "
                      "(dynamics.calibration)"),
            Parameter("valve_plate.r1", 14.5e-3, "m", 1e-3, 0.1, "inner land, inner radius (guess)"),
            Parameter("valve_plate.r2", 17.5e-3, "m", 1e-3, 0.1, "inner land, outer radius = kidney inner (guess)"),
            Parameter("valve_plate.r3", 22.5e-3, "m", 1e-3, 0.1, "outer land, inner radius = kidney outer (guess)"),
            Parameter("valve_plate.r4", 25.5e-3, "m", 1e-3, 0.1, "outer land, outer radius (guess)"),
            Parameter("valve_plate.kidney_angle", math.pi, "rad", 0.1, 2 * math.pi,
                      "angular extent of each kidney's sealing land (guess: half a turn)"),
        ),
        laws=(Law(valve_plate_laws if resolved else laws,
                  ("q_high", "q_low", "q_case", "g_q_leakage", "g_q_leak_suction")),
              Law(valve_plate_drag, ("e_rotation",))),
        derived=(Derived("slipper.log_ratio", "1", log_ratio, ("slipper.pocket_radius", "slipper.outer_radius"),
                         "ln(r_out/r_in) of the slipper's sealing land"),
                 Derived("valve_plate.lands", "1", valve_plate_lands,
                         ("valve_plate.r1", "valve_plate.r2", "valve_plate.r3", "valve_plate.r4"),
                         "1/ln(r2/r1) + 1/ln(r4/r3): the two sealing lands' radial conductance factor")),
    )


@jit
def log_ratio(r_in: float, r_out: float) -> float:
    """ln(``r_out``/``r_in``) [1] of an annular land's radii."""
    return math.log(r_out / r_in)


@jit
def valve_plate_lands(r1: float, r2: float, r3: float, r4: float) -> float:
    """1/ln(r2/r1) + 1/ln(r4/r3) [1]: the inner (r1 .. r2) and outer (r3 .. r4) lands'
    radial flow, per unit of the film's 2π·h³/(12μ)·Δp, in parallel."""
    return 1.0 / math.log(r2 / r1) + 1.0 / math.log(r4 / r3)


@jit
def piston_bore_flow(dp: float, d_piston: float, clearance: float, length: float,
                     eccentricity: float, mu: float) -> float:
    """Leakage [m^3/s] past one piston under ``dp`` [Pa]."""
    return (math.pi * d_piston * clearance ** 3 * dp * (1.0 + 1.5 * eccentricity ** 2)
            / (12.0 * mu * length))


@jit
def slipper_flow(dp_pocket: float, film: float, land_log_ratio: float, mu: float) -> float:
    """Leakage [m^3/s] under one slipper with ``dp_pocket`` [Pa] over the case, radially
    across its land of ln(r_out/r_in) = ``land_log_ratio`` (:func:`log_ratio`)."""
    return math.pi * film ** 3 * dp_pocket / (6.0 * mu * land_log_ratio)


@jit
def valve_plate_flow(dp: float, film: float, lands: float, kidney_angle: float, mu: float) -> float:
    """Leakage [m^3/s] across the lands of one kidney under ``dp`` [Pa] (``lands``: their
    conductance factor, :func:`valve_plate_lands`)."""
    return kidney_angle / (2.0 * math.pi) * math.pi * film ** 3 * dp / (6.0 * mu) * lands


@jit
def slipper_drag_torque(omega: float, pitch_radius: float, film: float, r_in: float, r_out: float,
                        mu: float, sensitivity: float, conductivity: float) -> float:
    """Drag torque [N m] of one slipper's land (``r_in`` .. ``r_out`` [m], the pocket's
    deep recess inside drags nothing) sliding on the swash face at ``omega`` [rad/s] on
    ``pitch_radius`` [m] over a ``film`` [m] thick film."""
    land = math.pi * (r_out * r_out - r_in * r_in)
    return film_drag(mu, omega * pitch_radius, land, film, sensitivity, conductivity) * pitch_radius


@jit
def piston_drag_force(speed: float, d_piston: float, clearance: float, length: float,
                      eccentricity: float, mu: float, sensitivity: float, conductivity: float) -> float:
    """Viscous drag [N] on one piston sliding at ``speed`` [m/s] in its bore: Couette shear
    over the guided length of an annulus of mean clearance c at relative eccentricity ε,
    film c·(1 + ε·cos θ) round the piston, so the drag is μ·v·π·d·L/(c·√(1 − ε²))."""
    area = math.pi * d_piston * length
    return film_drag(mu, speed, area, clearance, sensitivity, conductivity) / math.sqrt(1.0 - eccentricity ** 2)


@jit
def valve_plate_drag_torque(omega: float, film: float, r1: float, r2: float, r3: float, r4: float,
                            mu: float, sensitivity: float, conductivity: float) -> float:
    """Drag torque [N m] of the barrel turning at ``omega`` [rad/s] on the valve plate's
    inner (r1 .. r2) and outer (r3 .. r4) sealing lands, full annuli, over a ``film`` [m]:
    ∫ μ·ω·r²/h dA = μ·ω·π·(r_o⁴ − r_i⁴)/(2h) per land, each at its mean sliding speed's
    self-heated viscosity."""
    return (_land_drag(omega, film, r1, r2, mu, sensitivity, conductivity)
            + _land_drag(omega, film, r3, r4, mu, sensitivity, conductivity))


@jit
def _land_drag(omega: float, film: float, r_in: float, r_out: float, mu: float, sensitivity: float,
               conductivity: float) -> float:
    """Drag torque [N m] of one annular land r_in .. r_out [m] (see :func:`valve_plate_drag_torque`)."""
    mu_film = film_viscosity(mu, abs(omega) * 0.5 * (r_in + r_out), sensitivity, conductivity)
    return mu_film * omega * math.pi * (r_out ** 4 - r_in ** 4) / (2.0 * film)


@jit
def valve_plate_drag(f_rotation, mu, mu_sensitivity, valve_plate_film, valve_plate_r1, valve_plate_r2,
                     valve_plate_r3, valve_plate_r4, fluid__thermal_conductivity):
    """Moment [N m] of the valve plate's films on the barrel turning at ``f_rotation`` [rad/s]."""
    return -valve_plate_drag_torque(f_rotation, valve_plate_film, valve_plate_r1, valve_plate_r2,
                                    valve_plate_r3, valve_plate_r4, mu, mu_sensitivity,
                                    fluid__thermal_conductivity)


@jit
def laws(e_high, e_low, e_case, mu, piston_clearance, piston_length, piston_eccentricity,
         slipper_film, slipper_log_ratio, slipper_pocket_ratio, valve_plate_film, valve_plate_lands,
         valve_plate_kidney_angle, piston_bank__count, piston_bank__piston_diameter):
    """Leakage flows [m³/s] into the gaps from the high- and low-pressure kidneys, half the
    pistons on each, and out into the case; the total and the suction side's share as
    signals."""
    half = 0.5 * piston_bank__count
    q_hp = 0.0
    q_lp = 0.0
    for side in range(2):
        p_side = e_high if side == 0 else e_low
        q_side = half * (
            piston_bore_flow(p_side - e_case, piston_bank__piston_diameter, piston_clearance,
                             piston_length, piston_eccentricity, mu)
            + slipper_flow(slipper_pocket_ratio * p_side - e_case, slipper_film, slipper_log_ratio, mu)
        ) + valve_plate_flow(p_side - e_case, valve_plate_film, valve_plate_lands, valve_plate_kidney_angle, mu)
        if side == 0:
            q_hp = q_side
        else:
            q_lp = q_side
    return q_hp, q_lp, -(q_hp + q_lp), q_hp + q_lp, q_lp


@jit
def valve_plate_laws(e_high, e_low, e_case, mu, valve_plate_film, valve_plate_lands,
                     valve_plate_kidney_angle):
    """Leakage flows [m³/s] across the valve plate's lands from the delivery and suction
    kidneys into the case, as :func:`laws` without the pistons' gaps (piston fidelity)."""
    q_hp = valve_plate_flow(e_high - e_case, valve_plate_film, valve_plate_lands, valve_plate_kidney_angle, mu)
    q_lp = valve_plate_flow(e_low - e_case, valve_plate_film, valve_plate_lands, valve_plate_kidney_angle, mu)
    return q_hp, q_lp, -(q_hp + q_lp), q_hp + q_lp, q_lp
