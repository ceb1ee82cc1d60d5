"""Mean-value piston bank: N pistons stroked by the swashplate, ported by the valve
plate, as one block of cycle averages (at piston fidelity each piston is its own block:
:mod:`dynamics.blocks.piston_chamber`).

Per piston the bond graph has a chamber C (volume modulated by stroke), a TF (piston
area) and MTFs to the shaft and the swashplate; at mean-value fidelity their cycle
averages are used"):

* geometric flow Q_geo = N·A_p·2R·tan β·n (n shaft speed in rev/s);
* pre-compression loss Q_c = N·n·V_BDC·(p_out − p_in)/E: each chamber's fluid at bottom
  dead centre is compressed to outlet pressure by back-flow from the outlet and expands
  back to the inlet, so it never reaches the circuit;
* mean pressure moment on the swashplate from the valve-plate timing offsets δ₁, δ₂,
  −N·A_p·R·Δp·(sin δ₁ + sin δ₂)/(2π·cos²β), tending to destroke for positive offsets;
* shaft torque Δp·V_geo/(2π), V_geo = N·A_p·2R·tan β.
"""

from __future__ import annotations

import math

from .._jit import jit
from ..bondgraph import Block, Domain, Law, Parameter, Port


def block(name: str = "piston_bank") -> Block:
    return Block(
        name=name,
        kind="PistonBank (mean-value)",
        content="N x (chamber C + TF area + MTF to shaft and swashplate), cycle-averaged",
        ports=(
            Port("rotation", Domain.ROTATION, "barrel rotation from the shaft"),
            Port("swash", Domain.ROTATION, "tilt moment on the swashplate"),
            Port("outlet", Domain.HYDRAULIC, "delivery kidney to the pump outlet"),
            Port("inlet", Domain.HYDRAULIC, "suction kidney from the reservoir"),
        ),
        parameters=(
            Parameter("count", 9.0, "1", 1.0, 15.0,
                      "number of pistons N; any integer, odd in practice"),
            Parameter("piston_diameter", 9.0e-3, "m", 2e-3, 40e-3, "kinematics of the default pump"),
            Parameter("pitch_radius", 20.0e-3, "m", 5e-3, 100e-3, "kinematics of the default pump"),
            Parameter("dead_volume", 0.35e-6, "m^3", 0.0, 2e-5,
                      "chamber volume at top dead centre (guess)"),
            Parameter("timing_offset_1", 0.105, "rad", -0.3, 0.3,
                      "valve-plate timing offset at TDC, 6 deg (guess; its destroking moment damps regulation)"),
            Parameter("timing_offset_2", 0.105, "rad", -0.3, 0.3,
                      "valve-plate timing offset at BDC, 6 deg (guess)"),
        ),
        laws=(Law(laws, ("q_outlet", "q_inlet", "e_swash", "e_rotation", "g_q_geometric",
                         "g_q_precompression")),),
    )


@jit
def displacement(beta: float, count: float, d_piston: float, radius: float) -> float:
    """Geometric displacement [m^3/rev] at swash angle ``beta`` [rad]."""
    area = 0.25 * math.pi * d_piston * d_piston
    return count * area * 2.0 * radius * math.tan(beta)


@jit
def precompression_flow(beta: float, rev_per_s: float, dp: float, e_eff: float, count: float,
                        d_piston: float, radius: float, v_dead: float) -> float:
    """Flow [m^3/s] lost to compressing each chamber's bottom-dead-centre volume."""
    area = 0.25 * math.pi * d_piston * d_piston
    v_bdc = v_dead + area * 2.0 * radius * math.tan(beta)
    return count * rev_per_s * v_bdc * dp / e_eff


@jit
def swash_moment(beta: float, dp: float, count: float, d_piston: float, radius: float,
                 delta1: float, delta2: float) -> float:
    """Mean pressure moment [N m] of the pistons on the swashplate (positive = stroking)."""
    area = 0.25 * math.pi * d_piston * d_piston
    c = math.cos(beta)
    return -count * area * radius * dp * (math.sin(delta1) + math.sin(delta2)) / (2.0 * math.pi * c * c)


@jit
def laws(e_outlet: float, e_inlet: float, k_outlet: float, f_rotation: float, x_swash: float,
         count: float, piston_diameter: float, pitch_radius: float, dead_volume: float,
         timing_offset_1: float, timing_offset_2: float):
    """Port flows [m³/s] (into the bank from the outlet and inlet junctions), the moment on
    the swashplate and the load torque on the barrel [N m], and the geometric and
    pre-compression flows as signals; ``x_swash`` is the swash angle [rad], ``f_rotation``
    the shaft speed [rad/s]."""
    dp = e_outlet - e_inlet
    rev = f_rotation / (2.0 * math.pi)
    disp = displacement(x_swash, count, piston_diameter, pitch_radius)
    q_geo = disp * rev
    q_pre = precompression_flow(x_swash, rev, dp, k_outlet, count, piston_diameter, pitch_radius,
                                dead_volume)
    m_swash = swash_moment(x_swash, dp, count, piston_diameter, pitch_radius, timing_offset_1,
                           timing_offset_2)
    q_net = q_geo - q_pre
    return -q_net, q_net, m_swash, -dp * disp / (2.0 * math.pi), q_geo, q_pre
