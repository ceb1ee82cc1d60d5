"""Piston fidelity: one chamber block per piston, and the bank's shared geometry.

At piston fidelity the bank is N chamber blocks (:func:`chamber`), one per piston, each
bonded to the outlet, inlet and case junctions, the tilt junction and the barrel's
rotation junction; this block (:func:`resolved_block`) only holds what the pistons
share: their geometry and the valve plate's kidneys.

Angles: a piston's angle φ is measured from top dead centre (TDC, smallest chamber) in
the direction of rotation; it is the shaft angle plus the piston's phase 2π(k−1)/N. The
swashplate tilts about an axis through the shaft axis, so the chamber volume is
V = V_dead + A·R·(tan β_max − tan β·cos φ): V_dead at TDC at full stroke, suction on
0 < φ < π, delivery on π < φ < 2π.

Valve plate (Ivantysyn & Ivantysynova, *Hydrostatic Pumps and Motors*, 2001, ch. 5:
reversing the chamber pressure through sealed arcs and relief grooves): the suction
kidney opens after a sealed decompression arc past TDC, the delivery kidney after a
sealed pre-compression arc past BDC; each is entered first through a V-shaped relief
groove (area growing with the square of how far the barrel port has moved onto it),
then through the kidney's edge (area growing linearly over ``port.ramp`` to the full
barrel-port area); each closes linearly over ``port.ramp`` ending at the next dead
centre.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Domain, Law, Parameter, Port, StateVar
from ..fluid import mixture
from ..laws.orifice import orifice_flow
from .leakage_gaps import piston_bore_flow, piston_drag_force, slipper_drag_torque, slipper_flow
from .piston_bank import block as mean_value_block, kidney_area, valve_plate_kidney
from .swashplate import cradle_friction

_TWO_PI = 2.0 * math.pi


def resolved_block(count: int, name: str = "piston_bank") -> Block:
    """The piston bank's shared geometry and valve plate at piston fidelity (``count``
    pistons): parameters only, read by every chamber."""
    mean = mean_value_block(name)
    shared = [p for p in mean.parameters
              if p.name in ("piston_diameter", "pitch_radius", "port.area", "port.discharge_coefficient",
                            "port.transition_pressure", "port.ramp", "decompression_angle",
                            "suction_groove.length", "suction_groove.area")]
    return Block(
        name=name,
        kind="PistonBank (piston-resolved)",
        content=f"shared geometry of {count} pistons and the valve plate's kidneys (timing, relief grooves)",
        ports=(),
        parameters=(
            Parameter("count", float(count), "1", float(count), float(count),
                      "number of pistons N: structural at piston fidelity (one chamber block each)"),
            *shared,
            Parameter("dead_volume", next(p.default for p in mean.parameters if p.name == "dead_volume"),
                      "m^3", 0.0, 2e-5,
                      "chamber volume at top dead centre at full stroke (guess, the mean-value "
                      "bank's value); the swashplate tilts about the shaft axis, so at smaller "
                      "angles the TDC volume grows by A R (tan b_max - tan b)"),
            *valve_plate_kidney("delivery", "precompression_angle", "BDC", ": it fills the chamber's "
                     "pre-compression over the groove without a flow spike"),
        ),
    )


def chamber(k: int, count: int) -> Block:
    """Piston ``k`` (1-based) of ``count``: its chamber (C, volume modulated by the shaft
    and swash angles), its ports to the kidneys (modulated R), its piston/bore and
    slipper gaps (R, own wear), and its force on the swashplate and the barrel (MTFs)."""
    return Block(
        name=f"piston_{k}",
        kind="PistonChamber",
        content="C chamber (V from shaft and swash angles) + modulated R kidney ports + R gaps "
                "+ MTF to swashplate and barrel",
        ports=(
            Port("rotation", Domain.ROTATION, "barrel rotation (shaft angle and speed)"),
            Port("swash", Domain.ROTATION, "force on the swashplate"),
            Port("outlet", Domain.HYDRAULIC, "delivery kidney"),
            Port("inlet", Domain.HYDRAULIC, "suction kidney"),
            Port("case", Domain.HYDRAULIC, "piston/bore and slipper leakage into the case"),
            Port("wear_modulation", Domain.SIGNAL, "added gaps of this piston (its wear faults)"),
        ),
        states=(StateVar("pressure", "Pa", 1e8, "chamber pressure (gauge); its scale sets an "
                                                  "absolute tolerance of 0.1 bar at rtol 1e-4, which "
                                                  "halves the rejected steps at the kidneys' edges "
                                                  "with the same ripple (measured)"),),
        parameters=(
            Parameter("phase", _TWO_PI * (k - 1) / count, "rad", 0.0, _TWO_PI,
                      f"angle of piston {k} ahead of the shaft angle, 2 pi (k-1)/N"),
            Parameter("slipper_wear", 0.0, "m", 0.0, 1e-4,
                      "slipper film added to the bank's (leakage.slipper.film) on this piston only",
                      modulable=True),
            Parameter("bore_wear", 0.0, "m", 0.0, 1e-4,
                      "piston/bore clearance added to the bank's (leakage.piston.clearance) on "
                      "this piston only", modulable=True),
        ),
        laws=(Law(chamber_laws, ("q_outlet", "q_inlet", "q_case", "e_swash",
                                 "d_pressure", "g_q_geometric", "g_q_precompression",
                                 "g_q_leakage", "g_q_leak_suction")),
              Law(chamber_torque, ("e_rotation",))),
    )


@jit
def kinematics(phi: float, omega: float, beta: float, beta_rate: float, area: float,
               radius: float, dead_volume: float, tan_beta_max: float) -> tuple[float, float, float]:
    """A chamber at angle ``phi`` from TDC [rad]: its volume [m³], the part of dV/dt the
    shaft's turning at ``omega`` [rad/s] sweeps, and the whole dV/dt [m³/s] with the
    swashplate at ``beta`` moving at ``beta_rate`` (``tan_beta_max``: the tangent of the
    full-stroke angle, where ``dead_volume`` [m³] is left at TDC)."""
    tan_b = math.tan(beta)
    cos_phi = math.cos(phi)
    volume = dead_volume + area * radius * (tan_beta_max - tan_b * cos_phi)
    swept = area * radius * tan_b * math.sin(phi) * omega
    return volume, swept, swept - area * radius * cos_phi * beta_rate / math.cos(beta) ** 2


@jit
def stroke_force(pressure: float, e_case: float, volume_rate: float, area: float, d_piston: float,
                 clearance: float, length: float, eccentricity: float, mu: float, sensitivity: float,
                 conductivity: float) -> float:
    """Force [N] on a piston toward a larger chamber: its pressure over the case's, and the
    drag of its bore's film, which opposes its stroke speed −dV/dt / A (``volume_rate``
    [m³/s]); it acts on the barrel and the swashplate through the chamber's lever arms."""
    drag = piston_drag_force(-volume_rate / area, d_piston, clearance, length, eccentricity, mu,
                             sensitivity, conductivity)
    return area * (pressure - e_case) + drag


@jit
def chamber_laws(pressure, e_outlet, e_inlet, e_case, f_rotation, x_rotation, f_swash, x_swash,
                 rho, mu, mu_sensitivity, phase, slipper_wear, bore_wear,
                 piston_bank__piston_diameter, piston_bank__pitch_radius, piston_bank__dead_volume,
                 piston_bank__port_area, piston_bank__port_ramp,
                 piston_bank__port_discharge_coefficient, piston_bank__port_transition_pressure,
                 piston_bank__precompression_angle, piston_bank__delivery_groove_length,
                 piston_bank__delivery_groove_area, piston_bank__decompression_angle,
                 piston_bank__suction_groove_length, piston_bank__suction_groove_area,
                 leakage__piston_clearance, leakage__piston_length, leakage__piston_eccentricity,
                 leakage__slipper_film, leakage__slipper_log_ratio, leakage__slipper_pocket_ratio,
                 swashplate__tan_max_angle, swashplate__cradle_load_friction,
                 swashplate__cradle_velocity_scale,
                 fluid__bulk_modulus, fluid__air_fraction, fluid__polytropic_index,
                 fluid__atmospheric_pressure, fluid__vapour_pressure, fluid__thermal_conductivity):
    """One piston at shaft angle ``x_rotation`` and speed ``f_rotation``, swash angle
    ``x_swash`` and rate ``f_swash``: flows [m³/s] from the outlet, inlet and case
    junctions into it, its moment on the swashplate [N m] (its force, :func:`stroke_force`,
    and the cradle friction that force makes), the derivative of its chamber pressure, and
    its parts of the bank's flow signals; its torque on the barrel is :func:`chamber_torque`."""
    area = 0.25 * math.pi * piston_bank__piston_diameter * piston_bank__piston_diameter
    radius = piston_bank__pitch_radius
    phi = (x_rotation + phase) % _TWO_PI
    volume, swept, volume_rate = kinematics(phi, f_rotation, x_swash, f_swash, area, radius,
                                            piston_bank__dead_volume, swashplate__tan_max_angle)
    a_out = kidney_area(phi, math.pi + piston_bank__precompression_angle,
                        piston_bank__delivery_groove_length, piston_bank__delivery_groove_area,
                        piston_bank__port_ramp, _TWO_PI, piston_bank__port_area)
    a_in = kidney_area(phi, piston_bank__decompression_angle, piston_bank__suction_groove_length,
                       piston_bank__suction_groove_area, piston_bank__port_ramp, math.pi,
                       piston_bank__port_area)
    cd = piston_bank__port_discharge_coefficient
    p_cr = piston_bank__port_transition_pressure
    q_out = orifice_flow(cd, a_out, pressure - e_outlet, rho, p_cr)  # chamber -> outlet
    q_in = orifice_flow(cd, a_in, pressure - e_inlet, rho, p_cr)  # chamber -> inlet
    q_gap = (piston_bore_flow(pressure - e_case, piston_bank__piston_diameter,
                              leakage__piston_clearance + bore_wear, leakage__piston_length,
                              leakage__piston_eccentricity, mu)
             + slipper_flow(leakage__slipper_pocket_ratio * pressure - e_case,
                            leakage__slipper_film + slipper_wear, leakage__slipper_log_ratio, mu))
    # a cavitating chamber takes in liquid only (its flows are inflows there): each unit
    # of it fills more than a unit of the chamber's vapour-laden mixture (swell)
    e_oil, swell = mixture(pressure, fluid__bulk_modulus, fluid__air_fraction, fluid__polytropic_index,
                           fluid__atmospheric_pressure, fluid__vapour_pressure)
    dp = e_oil / volume * (-volume_rate - swell * (q_out + q_in + q_gap))
    cos_phi = math.cos(phi)
    cos2 = math.cos(x_swash) ** 2
    force = stroke_force(pressure, e_case, volume_rate, area, piston_bank__piston_diameter,
                         leakage__piston_clearance + bore_wear, leakage__piston_length,
                         leakage__piston_eccentricity, mu, mu_sensitivity, fluid__thermal_conductivity)
    if phi > math.pi:  # on the delivery half: its stroke is the bank's geometric flow
        q_geo = -swept
        q_pre = q_geo - q_out - q_gap
        q_gap_suction = 0.0
    else:  # the delivery kidney is shut on this half (a_out = 0)
        q_geo = 0.0
        q_pre = 0.0
        q_gap_suction = q_gap
    # the piston presses the swashplate into its cradle, whose friction grows with that load
    m_cradle = -cradle_friction(f_swash, swashplate__cradle_load_friction * abs(force), 0.0,
                                swashplate__cradle_velocity_scale)
    return (-q_out, -q_in, -q_gap, -force * radius * cos_phi / cos2 + m_cradle, dp, q_geo, q_pre,
            q_gap, q_gap_suction)


@jit
def chamber_torque(pressure, e_case, f_rotation, x_rotation, f_swash, x_swash, mu, mu_sensitivity,
                   phase, slipper_wear, bore_wear, piston_bank__piston_diameter,
                   piston_bank__pitch_radius, piston_bank__dead_volume, leakage__piston_clearance,
                   leakage__piston_length, leakage__piston_eccentricity, leakage__slipper_film,
                   leakage__slipper_pocket_radius, leakage__slipper_outer_radius,
                   swashplate__tan_max_angle, fluid__thermal_conductivity):
    """Torque [N m] of one piston on the barrel: its force (:func:`stroke_force`) through the
    swash's slope, less its slipper's film drag. Only the shaft-torque signal reads it (the
    shaft's speed is imposed), so it runs only when signals are asked for."""
    area = 0.25 * math.pi * piston_bank__piston_diameter * piston_bank__piston_diameter
    radius = piston_bank__pitch_radius
    phi = (x_rotation + phase) % _TWO_PI
    _, _, volume_rate = kinematics(phi, f_rotation, x_swash, f_swash, area, radius,
                                   piston_bank__dead_volume, swashplate__tan_max_angle)
    force = stroke_force(pressure, e_case, volume_rate, area, piston_bank__piston_diameter,
                         leakage__piston_clearance + bore_wear, leakage__piston_length,
                         leakage__piston_eccentricity, mu, mu_sensitivity, fluid__thermal_conductivity)
    slipper_drag = slipper_drag_torque(f_rotation, radius, leakage__slipper_film + slipper_wear,
                                       leakage__slipper_pocket_radius, leakage__slipper_outer_radius,
                                       mu, mu_sensitivity, fluid__thermal_conductivity)
    return force * radius * math.tan(x_swash) * math.sin(phi) - slipper_drag
