"""Mean-value piston bank: N pistons stroked by the swashplate, ported by the valve
plate, as one block of cycle averages (at piston fidelity each piston is its own block:
:mod:`dynamics.blocks.piston_chamber`).

Per piston the bond graph has a chamber C (volume modulated by stroke), a TF (piston
area) and MTFs to the shaft and the swashplate; at mean-value fidelity their cycle
averages are used"):

* geometric flow Q_geo = N·A_p·2R·tan β·n (n shaft speed in rev/s);
* pre-compression loss Q_c = N·n·V_BDC·ε(p_in, p_out): each chamber's fluid at bottom
  dead centre is compressed to outlet pressure by back-flow from the outlet and expands
  back to the inlet, so it never reaches the circuit; ε is the shrinkage of the oil's
  specific volume from inlet to outlet pressure (:func:`dynamics.fluid.compression_strain`:
  the entrained air, which the outlet's modulus alone leaves out, adds about half to the
  liquid's share). The swashplate tilts about the shaft axis, so a chamber holds V_dead + A·R·(tan β_max − tan β·cos φ)
  (:mod:`dynamics.blocks.piston_chamber`): at BDC V_BDC = V_dead + A·R·(tan β_max + tan β),
  which at zero stroke is the dead volume plus half the full stroke's swept volume, not
  the dead volume alone;
* filling loss Q_f = N·n·V_u: at a low inlet pressure a chamber's suction port cannot
  pass the flow its growth asks for, and the chamber fills with vapour
  (:func:`unfilled_volume`: the vapour left at BDC, which the delivery stroke must first
  collapse, so it is lost like the pre-compression volume). The suction kidney's
  geometry is the resolved valve plate's (:func:`kidney_area`, shared with
  :mod:`dynamics.blocks.piston_chamber`);
* mean pressure moment on the swashplate from the valve-plate timing offsets δ₁, δ₂,
  −N·A_p·R·Δp·(sin δ₁ + sin δ₂)/(2π·cos²β), tending to destroke for positive offsets. The
  offsets are effective ones: the angles past the dead centres at which a chamber's
  pressure has risen or fallen, which move later as the stroke shrinks (the piston barely
  compresses its oil, the relief groove does); they are interpolated in tan β from
  ``timing_offset_zero_stroke`` at zero stroke to ``timing_offset_1``, ``_2`` at full
  stroke, both calibrated so that this moment is the resolved bank's cycle average
  (:func:`dynamics.calibration.moment_offsets`);
* shaft torque Δp·V_geo/(2π), V_geo = N·A_p·2R·tan β, plus the viscous drag of the
  N slippers on the swash face and of the N pistons in their bores
  (:mod:`dynamics.blocks.leakage_gaps`); a piston's axial speed is ω·R·tan β·sin φ, so
  its drag, averaged over a turn, is that of its RMS speed ω·R·tan β/√2 (whose power it
  dissipates), and the tilt rate adds a moment −c·R²·β̇/(2·cos⁴β) per piston, c its
  drag per unit speed.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Derived, Domain, Law, Parameter, Port
from ..fluid import CAVITATION_BAND, compression_strain
from ..laws.angles import sine, sine_sum
from ..laws.orifice import orifice_flow
from .leakage_gaps import piston_drag_force, slipper_drag_torque
from .swashplate import cradle_friction


def valve_plate_kidney(kidney: str, sealed: str, after: str, area_reason: str) -> tuple[Parameter, ...]:
    """The timing parameters of one kidney: the sealed arc before it, its relief groove."""
    return (
        Parameter(sealed, 0.05, "rad", 0.0, 0.5,
                  f"sealed arc after {after} before the {kidney} groove, 3 deg (guess)"),
        Parameter(f"{kidney}_groove.length", 0.17, "rad", 1e-3, 0.6,
                  f"relief groove ahead of the {kidney} kidney, 10 deg (guess)"),
        Parameter(f"{kidney}_groove.area", 1.0e-6, "m^2", 1e-9, 1e-4,
                  f"groove flow area where the {kidney} kidney begins, 1 mm^2 (guess){area_reason}"),
    )


def block(name: str = "piston_bank") -> Block:
    return Block(
        name=name,
        kind="PistonBank (mean-value)",
        content="N x (chamber C + TF area + MTF to shaft and swashplate), cycle-averaged",
        ports=(
            Port("rotation", Domain.ROTATION, "barrel rotation from the shaft"),
            Port("swash", Domain.ROTATION, "tilt moment on the swashplate"),
            Port("outlet", Domain.HYDRAULIC, "delivery kidney to the pump outlet"),
            Port("inlet", Domain.HYDRAULIC, "suction kidney, from the pump's inlet"),
            Port("case", Domain.HYDRAULIC, "the pistons' back faces, in the case"),
        ),
        parameters=(
            Parameter("count", 9.0, "1", 1.0, 15.0,
                      "number of pistons N; any integer, odd in practice"),
            Parameter("piston_diameter", 9.0e-3, "m", 2e-3, 40e-3, "kinematics of the default pump"),
            Parameter("pitch_radius", 20.0e-3, "m", 5e-3, 100e-3, "kinematics of the default pump"),
            Parameter("port.area", 30.0e-6, "m^2", 1e-7, 1e-3,
                      "barrel-port (and full kidney) flow area, about half the piston area (guess)"),
            Parameter("port.discharge_coefficient", 0.7, "1", 0.1, 1.0, "port orifice"),
            Parameter("port.transition_pressure", 1.25e5, "Pa", 1e3, 1e6,
                      "drop below which the port law turns laminar (linear through zero): a "
                      "smoothing of the square-root law, independent of the oil temperature; "
                      "1.25 bar, what Reynolds 150 over a 0.1 mm groove depth gives at 60 degC. "
                      "The kidney's own transition (Reynolds 150 over its 2 mm) lies far lower, "
                      "but that near-zero slope makes the linearly implicit integrator chatter "
                      "at dead head (measured: paper-jamming-healthy runs out of steps with "
                      "it). Derived from the viscosity, the smoothing grows as its square, to "
                      "over 100 bar at 0 degC, and the chambers no longer fill on suction"),
            Parameter("port.ramp", 0.35, "rad", 0.01, 1.0,
                      "angle over which a barrel port crosses a kidney edge, 20 deg (guess)"),
            *valve_plate_kidney("suction", "decompression_angle", "TDC", ""),
            Parameter("dead_volume", 0.35e-6, "m^3", 0.0, 2e-5,
                      "chamber volume at top dead centre at full stroke (guess)"),
            Parameter("timing_offset_1", 0.119972, "rad", -0.3, 0.3,
                      "effective valve-plate timing offset at TDC at full stroke, 6.9 deg: calibrated "
                      "on the resolved bank (dynamics.calibration.moment_offsets)"),
            Parameter("timing_offset_2", 0.119972, "rad", -0.3, 0.3,
                      "effective timing offset at BDC at full stroke, 6.9 deg (calibrated with _1)"),
            Parameter("timing_offset_zero_stroke", 0.166454, "rad", -0.3, 0.3,
                      "effective offset of each dead centre at zero stroke, 9.5 deg: near zero stroke the "
                      "pistons barely compress their oil, so a chamber's pressure rises and falls later "
                      "past the dead centres, through the relief grooves (calibrated with _1)"),
        ),
        laws=(Law(laws, ("q_outlet", "q_inlet", "e_swash", "g_q_geometric", "g_q_precompression")),
              Law(torque, ("e_rotation",))),
        derived=(Derived("full_stroke_sines", "1", sine_sum, ("timing_offset_1", "timing_offset_2"),
                         "sin delta_1 + sin delta_2 of the full-stroke timing offsets"),
                 Derived("zero_stroke_sine", "1", sine, ("timing_offset_zero_stroke",),
                         "sin delta_0 of the zero-stroke timing offset")),
    )


@jit
def displacement(beta: float, count: float, d_piston: float, radius: float) -> float:
    """Geometric displacement [m^3/rev] at swash angle ``beta`` [rad]."""
    area = 0.25 * math.pi * d_piston * d_piston
    return count * area * 2.0 * radius * math.tan(beta)


@jit
def precompression_flow(beta: float, rev_per_s: float, strain: float, count: float,
                        d_piston: float, radius: float, v_dead: float, tan_beta_max: float) -> float:
    """Flow [m^3/s] lost to compressing each chamber's bottom-dead-centre volume
    (``v_dead`` [m³] at TDC at full stroke, where the swash angle's tangent is
    ``tan_beta_max``) by the relative ``strain`` [1] from inlet to outlet pressure."""
    area = 0.25 * math.pi * d_piston * d_piston
    v_bdc = v_dead + area * radius * (tan_beta_max + math.tan(beta))
    return count * rev_per_s * v_bdc * strain


@jit
def kidney_area(phi: float, start: float, groove_length: float, groove_area: float,
                ramp: float, end: float, full_area: float) -> float:
    """Flow area [m²] between a barrel port at angle ``phi`` [rad] and a kidney whose
    relief groove begins at ``start`` and whose closing edge ends at ``end``."""
    if phi <= start or phi >= end:
        return 0.0
    s = phi - start
    if s < groove_length:
        opening = groove_area * (s / groove_length) ** 2
    else:
        opening = min(groove_area + (full_area - groove_area) * (s - groove_length) / ramp, full_area)
    return min(opening, full_area * (end - phi) / ramp)


#: How far [Pa] above the vapour pressure a cavitating chamber sits: where the barotropic
#: band (:func:`dynamics.fluid.vapour_share`) holds a tenth of vapour, w·ln 10.
CAVITATING_ABOVE_VAPOUR = CAVITATION_BAND * math.log(10.0)

#: Midpoint steps of the suction stroke in :func:`unfilled_volume` (12 give its loss
#: within 0.1 L/min of 2000 at every inlet pressure, measured at rated speed).
SUCTION_STEPS = 12


@jit
def unfilled_volume(grow: float, omega: float, p_inlet_abs: float, p_vap: float, rho: float,
                    port_area: float, cd: float, p_transition: float, ramp: float,
                    decompression: float, groove_length: float, groove_area: float) -> float:
    """Vapour volume [m³] one chamber still holds at bottom dead centre when its suction
    port cannot keep up with its growth, at shaft speed ``omega`` [rad/s], the chamber
    growing by ``grow`` = A·R·tan β [m³/rad] times sin φ per radian of shaft (φ from
    TDC): over the suction stroke (TDC to BDC) it grows at grow·ω·sin φ; through the
    suction kidney's area at φ (:func:`kidney_area`: the sealed arc, the relief groove,
    the edge ramps) the port passes at most its flow
    (:func:`dynamics.laws.orifice.orifice_flow`) at the whole drop from the inlet
    (``p_inlet_abs`` [Pa] absolute) to a cavitating chamber's pressure. The vapour grows
    by the difference while the demand exceeds what the port passes and condenses while
    it falls below, never below zero; a forward sweep of :data:`SUCTION_STEPS` midpoints
    integrates that, unless a bound shows that nothing can be left (the common case: the
    inlet at the reservoir's pressure). The chamber's pressure while it cavitates is
    p_vap + :data:`CAVITATING_ABOVE_VAPOUR`, where the resolved chambers sit. Measured against the
    piston model at rated speed and full stroke, the loss is within 0.8 L/min of its
    from 0.6 to 0.8 bar below the reservoir; at 0.5 bar below, where the loss sets in,
    it is 1.7 against 3.4 L/min (the resolved grooves throttle earlier)."""
    head = p_inlet_abs - p_vap - CAVITATING_ABOVE_VAPOUR
    if head <= 0.0:
        return 2.0 * grow  # nothing enters: the whole stroke is vapour
    if omega <= 0.0:
        return 0.0
    # No vapour is left when the full port outruns k times the peak demand A·R·tan β·ω:
    # then it outruns the demand everywhere past full opening (φ_f) and, over the rest of
    # the open kidney, passes at least (π − ramp − φ_f)·k·A·R·tan β ≥ 2·A·R·tan β, more than
    # the vapour the stroke can have made before φ_f, A·R·tan β·(1 − cos φ_f), plus the
    # demand it has to meet there. The common case (the inlet at the reservoir's pressure)
    # skips the sweep; the test is on fourth powers of the orifice law (no square roots).
    opened = decompression + groove_length + ramp
    k = max(1.0, 2.0 / (math.pi - ramp - opened))
    peak = k * grow * omega
    port_squared = 2.0 / rho * (cd * port_area * head) ** 2  # (Cd A √(2/ρ) Δp)²
    if port_squared * port_squared >= peak ** 4 * (head * head + p_transition * p_transition):
        return 0.0
    per_area = orifice_flow(cd, 1.0, head, rho, p_transition) / omega  # [m³/rad per m² of port]
    vapour = 0.0
    step = math.pi / SUCTION_STEPS
    for i in range(SUCTION_STEPS):
        phi = (i + 0.5) * step
        area = kidney_area(phi, decompression, groove_length, groove_area, ramp, math.pi, port_area)
        vapour = max(0.0, vapour + (grow * math.sin(phi) - per_area * area) * step)
    return vapour


@jit
def swash_moment(beta: float, dp: float, count: float, d_piston: float, radius: float,
                 full_sines: float, zero_sine: float, tan_beta_max: float) -> float:
    """Mean pressure moment [N m] of the pistons on the swashplate (positive = stroking),
    from the offsets δ₁, δ₂ at full stroke (``full_sines`` = sin δ₁ + sin δ₂; the swash
    angle's tangent is ``tan_beta_max`` there) and δ₀ at zero stroke (``zero_sine`` = sin δ₀)."""
    area = 0.25 * math.pi * d_piston * d_piston
    c = math.cos(beta)
    stroke = math.tan(beta) / tan_beta_max
    offsets = stroke * full_sines + (1.0 - stroke) * 2.0 * zero_sine
    return -count * area * radius * dp * offsets / (2.0 * math.pi * c * c)


@jit
def piston_drag_per_speed(d_piston: float, clearance: float, length: float, eccentricity: float,
                          mu: float) -> float:
    """Viscous drag [N s/m] per unit speed of one piston in its bore, at the bulk viscosity
    (the tilt rate's share of a piston's speed is small, and so is the heating it adds)."""
    return mu * math.pi * d_piston * length / (clearance * math.sqrt(1.0 - eccentricity ** 2))


@jit
def laws(e_outlet, e_inlet, e_case, f_rotation, f_swash, x_swash, rho, mu, count, piston_diameter,
         pitch_radius, port_area, port_discharge_coefficient, port_transition_pressure, port_ramp,
         decompression_angle, suction_groove_length, suction_groove_area, dead_volume,
         full_stroke_sines, zero_stroke_sine,
         leakage__piston_clearance,
         leakage__piston_length, leakage__piston_eccentricity, swashplate__cradle_load_friction,
         swashplate__cradle_velocity_scale, swashplate__tan_max_angle, fluid__bulk_modulus,
         fluid__air_fraction, fluid__polytropic_index, fluid__atmospheric_pressure,
         fluid__vapour_pressure):
    """Port flows [m³/s] (into the bank from the outlet and inlet junctions), the moment on
    the swashplate [N m] (the pistons' pressure, their bores' drag on the tilt and the
    cradle friction their load makes: half the pistons at outlet pressure, half at the
    inlet's), and the geometric flow and the lost flow (pre-compression and filling
    loss) as signals; ``x_swash`` is the
    swash angle [rad], ``f_swash`` its rate [rad/s], ``f_rotation`` the shaft speed [rad/s]."""
    dp = e_outlet - e_inlet
    rev = f_rotation / (2.0 * math.pi)
    disp = displacement(x_swash, count, piston_diameter, pitch_radius)
    q_geo = disp * rev
    strain = compression_strain(e_inlet, e_outlet, fluid__bulk_modulus, fluid__air_fraction,
                                fluid__polytropic_index, fluid__atmospheric_pressure, fluid__vapour_pressure)
    q_pre = precompression_flow(x_swash, rev, strain, count, piston_diameter, pitch_radius,
                                dead_volume, swashplate__tan_max_angle)
    q_pre += count * rev * unfilled_volume(0.5 * disp / count, f_rotation, e_inlet + fluid__atmospheric_pressure,
                                           fluid__vapour_pressure, rho, port_area, port_discharge_coefficient,
                                           port_transition_pressure, port_ramp, decompression_angle,
                                           suction_groove_length, suction_groove_area)
    m_swash = swash_moment(x_swash, dp, count, piston_diameter, pitch_radius, full_stroke_sines,
                           zero_stroke_sine, swashplate__tan_max_angle)
    c2 = math.cos(x_swash) ** 2
    per_speed = piston_drag_per_speed(piston_diameter, leakage__piston_clearance, leakage__piston_length,
                                      leakage__piston_eccentricity, mu)
    m_tilt_drag = -0.5 * count * per_speed * pitch_radius ** 2 * f_swash / (c2 * c2)
    area = 0.25 * math.pi * piston_diameter * piston_diameter
    load = 0.5 * count * area * (e_outlet + e_inlet - 2.0 * e_case)
    m_cradle = -cradle_friction(f_swash, swashplate__cradle_load_friction * abs(load), 0.0,
                                swashplate__cradle_velocity_scale)
    q_net = q_geo - q_pre
    return -q_net, q_net, m_swash + m_tilt_drag + m_cradle, q_geo, q_pre


@jit
def torque(e_outlet, e_inlet, f_rotation, x_swash, mu, mu_sensitivity, count, piston_diameter,
           pitch_radius, leakage__piston_clearance, leakage__piston_length,
           leakage__piston_eccentricity, leakage__slipper_film, leakage__slipper_pocket_radius,
           leakage__slipper_outer_radius, fluid__thermal_conductivity):
    """Load torque [N m] on the barrel turning at ``f_rotation`` [rad/s]: the pistons'
    pressure torque and the drag of their bores' and slippers' films."""
    disp = displacement(x_swash, count, piston_diameter, pitch_radius)
    arm = pitch_radius * math.tan(x_swash) / math.sqrt(2.0)  # RMS piston speed per unit shaft speed
    piston_drag = piston_drag_force(f_rotation * arm, piston_diameter, leakage__piston_clearance,
                                    leakage__piston_length, leakage__piston_eccentricity, mu,
                                    mu_sensitivity, fluid__thermal_conductivity)
    drag = count * (piston_drag * arm + slipper_drag_torque(
        f_rotation, pitch_radius, leakage__slipper_film, leakage__slipper_pocket_radius,
        leakage__slipper_outer_radius, mu, mu_sensitivity, fluid__thermal_conductivity))
    return -(e_outlet - e_inlet) * disp / (2.0 * math.pi) - drag
