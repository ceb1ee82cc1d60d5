"""The assembled mean-value pump model: state derivatives and output signals.

One compiled function, :func:`evaluate`, composes the block laws along the bonds of
:func:`dynamics.pump.build_pump`: it reads the efforts of each junction (node pressures,
tilt rate), asks each block for its flows and forces, and sums them at the junctions.
The state vector, parameter vector, input vector and signal vector use the layouts of
:mod:`dynamics.layout`. All quantities SI, pressures gauge to the reservoir.
"""

from __future__ import annotations

import math

from ._jit import jit
from .blocks import (case_volume, leakage_gaps, piston_bank, rate_piston, relief_valve, shaft,
                     stroking_piston, swashplate)
from .fluid import bulk_modulus, density, viscosity_on_line
from .laws.contact import end_stop_force
from .laws.friction import spool_friction
from .laws.orifice import critical_pressure, notched_edge, orifice_flow
from .layout import G, P, S, U

TWO_PI = 2.0 * math.pi


@jit
def evaluate(y, p, u, dy, sig):
    """Write dy/dt of state ``y`` into ``dy``; if ``sig`` is non-empty, also the signals.

    ``p``: parameters, ``u``: input channel values at the current time.
    """
    temperature = u[U.fluid_temperature]
    rho = density(temperature, p[P.fluid_density], p[P.fluid_expansion])
    mu = rho * viscosity_on_line(temperature, p[P.fluid_walther_40], p[P.fluid_walther_slope])
    e_liq = p[P.fluid_bulk_modulus]
    air = p[P.fluid_air_fraction]
    n_poly = p[P.fluid_polytropic_index]
    p_atm = p[P.fluid_atmospheric_pressure]
    p_vap = p[P.fluid_vapour_pressure]

    opening = min(max(u[U.load_circuit_opening], 0.0), 1.0)
    omega = u[U.shaft_speed]
    rev = omega / TWO_PI

    p_out = y[S.outlet_pressure]
    p_ctl = y[S.stroking_piston_pressure]
    p_ann = y[S.compensator_annulus_pressure]
    p_case = y[S.case_pressure]
    x = y[S.compensator_spool_position]
    v = y[S.compensator_spool_velocity]
    beta = y[S.swashplate_angle]
    rate = y[S.swashplate_rate]
    lift = y[S.relief_lift]
    v_lift = y[S.relief_velocity]
    p_in = 0.0  # suction kidney at reservoir pressure

    # --- piston bank (mean value) ---
    n_pist = p[P.piston_bank_count]
    d_pist = p[P.piston_bank_piston_diameter]
    r_pitch = p[P.piston_bank_pitch_radius]
    e_out = bulk_modulus(p_out, e_liq, air, n_poly, p_atm, p_vap)
    disp = piston_bank.displacement(beta, n_pist, d_pist, r_pitch)
    q_geo = disp * rev
    q_pre = piston_bank.precompression_flow(beta, rev, p_out - p_in, e_out, n_pist, d_pist,
                                            r_pitch, p[P.piston_bank_dead_volume])
    m_pistons = piston_bank.swash_moment(beta, p_out - p_in, n_pist, d_pist, r_pitch,
                                         p[P.piston_bank_timing_offset_1],
                                         p[P.piston_bank_timing_offset_2])

    # --- leakage gaps: half the pistons on each kidney ---
    clearance = p[P.leakage_piston_clearance] + u[U.leakage_piston_clearance]
    film = p[P.leakage_slipper_film] + u[U.leakage_slipper_film]
    half = 0.5 * n_pist
    ratio = p[P.leakage_slipper_pocket_ratio]
    q_hp = 0.0
    q_lp = 0.0
    for side in range(2):
        p_side = p_out if side == 0 else p_in
        q_side = half * (
            leakage_gaps.piston_bore_flow(p_side - p_case, d_pist, clearance,
                                          p[P.leakage_piston_length],
                                          p[P.leakage_piston_eccentricity], mu)
            + leakage_gaps.slipper_flow(ratio * p_side - p_case, film,
                                        p[P.leakage_slipper_pocket_radius],
                                        p[P.leakage_slipper_outer_radius], mu)
        ) + leakage_gaps.valve_plate_flow(p_side - p_case, p[P.leakage_valve_plate_film],
                                          p[P.leakage_valve_plate_r1], p[P.leakage_valve_plate_r2],
                                          p[P.leakage_valve_plate_r3], p[P.leakage_valve_plate_r4],
                                          p[P.leakage_valve_plate_kidney_angle], mu)
        if side == 0:
            q_hp = q_side
        else:
            q_lp = q_side

    # --- compensator: three metering edges, spool ---
    c_rad = p[P.compensator_clearance]
    cd = p[P.compensator_discharge_coefficient]
    re_cr = p[P.compensator_critical_reynolds]
    jet = p[P.compensator_jet_angle]
    r1 = p[P.compensator_edge_supply_radius] + u[U.compensator_edge_supply_radius]
    r2 = p[P.compensator_edge_feed_radius] + u[U.compensator_edge_feed_radius]
    r3 = p[P.compensator_edge_return_radius] + u[U.compensator_edge_return_radius]
    w1 = p[P.compensator_edge_supply_width]
    w2 = p[P.compensator_edge_feed_width]
    w3 = p[P.compensator_edge_return_width]
    o1 = x - p[P.compensator_edge_supply_lap]
    o2 = x - p[P.compensator_edge_feed_lap]
    o3 = -x - p[P.compensator_edge_return_lap]
    q1, f1 = notched_edge(o1, w1, p[P.compensator_edge_supply_notch_width],
                          p[P.compensator_edge_supply_notch_length], c_rad, r1, p_out - p_ann, cd,
                          re_cr, rho, mu, jet)
    q2, f2 = notched_edge(o2, w2, p[P.compensator_edge_feed_notch_width],
                          p[P.compensator_edge_feed_notch_length], c_rad, r2, p_ann - p_ctl, cd,
                          re_cr, rho, mu, jet)
    q3, f3 = notched_edge(o3, w3, p[P.compensator_edge_return_notch_width],
                          p[P.compensator_edge_return_notch_length], c_rad, r3, p_ctl - p_case, cd,
                          re_cr, rho, mu, jet)
    f_flow = -f1 - f2 + f3
    stroke = p[P.compensator_spool_stroke]
    mass = p[P.compensator_spool_mass]
    f_applied = (p[P.compensator_sensing_area] * (p_out - p_case)
                 - (p[P.compensator_spring_preload] + p[P.compensator_spring_stiffness] * x)
                 + f_flow - p[P.compensator_friction_viscous] * v)
    # The stop reaction is left out of the force that decides stick or slip: it only
    # holds the spool at the stop and so must not set the spool sliding on its contact spring.
    f_stop = end_stop_force(x, v, -stroke, stroke, p[P.compensator_stop_stiffness],
                            p[P.compensator_stop_damping], p[P.compensator_stop_depth])
    f_break = p[P.compensator_friction_breakaway] + u[U.compensator_friction_breakaway]
    f_fric = spool_friction(v, f_applied, mass, p[P.compensator_friction_coulomb],
                            p[P.compensator_friction_smooth_velocity], f_break,
                            p[P.compensator_friction_kinetic_ratio],
                            p[P.compensator_friction_stribeck_velocity],
                            p[P.compensator_friction_stick_velocity],
                            p[P.compensator_friction_stick_time])
    e_ann = bulk_modulus(p_ann, e_liq, air, n_poly, p_atm, p_vap)

    # --- stroking piston, rate piston, swashplate ---
    beta_max = p[P.swashplate_max_angle]
    d_sp = p[P.stroking_piston_diameter]
    lever = p[P.stroking_piston_lever]
    cos2 = math.cos(beta) ** 2
    a_sp = stroking_piston.area(d_sp)
    v_ctl = stroking_piston.chamber_volume(beta, beta_max, d_sp, lever, p[P.stroking_piston_dead_volume])
    e_ctl = bulk_modulus(p_ctl, e_liq, air, n_poly, p_atm, p_vap)
    m_stroking = a_sp * (p_ctl - p_case) * lever / cos2
    m_rate = rate_piston.moment(beta, rate, beta_max, p[P.rate_piston_preload],
                                p[P.rate_piston_stiffness], p[P.rate_piston_lever],
                                p[P.rate_piston_damping])
    m_cradle = swashplate.cradle_friction(
        rate, p[P.swashplate_cradle_coulomb] + u[U.swashplate_cradle_coulomb],
        p[P.swashplate_cradle_viscous], p[P.swashplate_cradle_velocity_scale])
    m_stop = end_stop_force(beta, rate, p[P.swashplate_min_angle], beta_max,
                            p[P.swashplate_stop_stiffness], p[P.swashplate_stop_damping],
                            p[P.swashplate_stop_depth])

    # --- case, load circuit, relief valve ---
    e_case = bulk_modulus(p_case, e_liq, air, n_poly, p_atm, p_vap)
    q_drain = case_volume.drain_flow(p_case, p[P.case_drain_return_pressure],
                                     p[P.case_drain_check_cracking], p[P.case_drain_check_transition],
                                     p[P.case_drain_check_area],
                                     p[P.case_drain_check_discharge_coefficient],
                                     p[P.case_drain_filter_permeance], p[P.case_drain_line_length],
                                     p[P.case_drain_line_diameter], mu, rho)
    cd_load = p[P.load_circuit_valve_discharge_coefficient]
    q_load = orifice_flow(cd_load, p[P.load_circuit_valve_area] * opening, p_out, rho,
                          critical_pressure(re_cr, mu, rho, cd_load,
                                            p[P.load_circuit_valve_hydraulic_diameter]))
    d_seat = p[P.relief_seat_diameter]
    cone = p[P.relief_cone_angle]
    cd_relief = p[P.relief_discharge_coefficient]
    a_relief = relief_valve.seat_area(lift, d_seat, cone)
    # hydraulic diameter of the seat gap, floored at 1 nm so the shut valve's critical
    # pressure stays finite (its flow is 0 either way; the analytic Jacobian needs no 0 x inf)
    q_relief = orifice_flow(cd_relief, a_relief, p_out, rho,
                            critical_pressure(re_cr, mu, rho, cd_relief, max(2.0 * lift * math.sin(cone), 1e-9)))
    f_poppet = (relief_valve.pressure_force(p_out, lift, d_seat, p[P.relief_pop_area_ratio],
                                            p[P.relief_pop_lift])
                - p[P.relief_spring_preload] - p[P.relief_spring_stiffness] * lift
                - relief_valve.flow_force(p_out, a_relief, cd_relief, cone, p[P.relief_flow_force_fraction])
                - p[P.relief_damping] * v_lift
                + end_stop_force(lift, v_lift, 0.0, p[P.relief_max_lift], p[P.relief_stop_stiffness],
                                 p[P.relief_stop_damping], p[P.relief_stop_depth]))
    c_outlet = p[P.outlet_volume] / e_out
    c_load = p[P.load_circuit_volume] / e_out
    q_pump = q_geo - q_pre - q_hp - q1  # into the supply node from the pump side

    # --- junction balances ---
    dp_out = (q_pump - q_load - q_relief) / (c_outlet + c_load)
    dy[S.outlet_pressure] = dp_out
    d_bleed = p[P.stroking_piston_bleed_diameter]
    cd_bleed = p[P.stroking_piston_bleed_discharge_coefficient]
    q_bleed = orifice_flow(cd_bleed, 0.25 * math.pi * d_bleed * d_bleed, p_ctl - p_case, rho,
                           critical_pressure(re_cr, mu, rho, cd_bleed, max(d_bleed, 1e-6)))
    dy[S.stroking_piston_pressure] = e_ctl / v_ctl * (q2 - q3 - q_bleed + a_sp * lever * rate / cos2)
    dy[S.compensator_annulus_pressure] = e_ann / p[P.compensator_annulus_volume] * (q1 - q2)
    dy[S.case_pressure] = e_case / p[P.case_volume] * (q_hp + q_lp + q3 + q_bleed - q_drain)
    dy[S.compensator_spool_position] = v
    dy[S.compensator_spool_velocity] = (f_applied + f_stop - f_fric) / mass
    dy[S.swashplate_angle] = rate
    dy[S.swashplate_rate] = (m_pistons + m_rate - m_stroking - m_cradle + m_stop) / p[P.swashplate_inertia]
    dy[S.relief_lift] = v_lift
    dy[S.relief_velocity] = f_poppet / p[P.relief_mass]

    if sig.size > 0:
        sig[G.speed] = omega
        sig[G.p_out] = p_out
        sig[G.p_control] = p_ctl
        sig[G.p_case] = p_case
        sig[G.x_spool] = x
        sig[G.v_spool] = v
        sig[G.swash_angle] = beta
        sig[G.q_out] = q_pump - c_outlet * dp_out
        sig[G.q_load] = q_load
        sig[G.q_relief] = q_relief
        sig[G.q_case] = q_drain
        sig[G.torque] = (p_out - p_in) * disp / TWO_PI + shaft.friction_torque(
            omega, p[P.shaft_bearing_coulomb], p[P.shaft_bearing_viscous])
        sig[G.load_opening] = opening
        sig[G.p_annulus] = p_ann
        sig[G.swash_rate] = rate
        sig[G.q_geometric] = q_geo
        sig[G.q_precompression] = q_pre
        sig[G.q_leakage] = q_hp + q_lp
        sig[G.q_leak_suction] = q_lp
        sig[G.q_pilot] = q1
        sig[G.q_return] = q3
        sig[G.spool_friction] = f_fric
        sig[G.breakaway_force] = f_break
        sig[G.oil_temperature] = temperature
        sig[G.relief_lift] = lift
        sig[G.viscosity] = mu
