"""Orifice flow with a laminar branch near zero pressure drop, and rounded metering edges.

Turbulent orifice law Q = Cd·A·sign(Δp)·sqrt(2|Δp|/ρ) (Merritt, *Hydraulic Control
Systems*, 1967, ch. 3), regularised as Q = Cd·A·sqrt(2/ρ)·Δp/(Δp² + p_cr²)^(1/4): it tends
to the turbulent law for |Δp| >> p_cr and is linear (laminar) with a finite slope at
Δp = 0. The critical pressure p_cr is the drop at which the turbulent law would give the
transition Reynolds number Re_cr on the hydraulic diameter D_h, the same construction
Simscape's hydraulic orifice blocks document.
"""

from __future__ import annotations

import math

from .._jit import jit


@jit
def critical_pressure(re_cr: float, mu: float, rho: float, cd: float, d_h: float) -> float:
    """Pressure drop [Pa] at which an orifice of hydraulic diameter ``d_h`` [m] reaches
    Reynolds number ``re_cr`` under the turbulent law."""
    u = re_cr * mu / (cd * rho * d_h)
    return 0.5 * rho * u * u


@jit
def orifice_flow(cd: float, area: float, dp: float, rho: float, p_cr: float) -> float:
    """Volume flow [m^3/s] through an orifice of ``area`` [m^2] under ``dp`` [Pa]."""
    return cd * area * math.sqrt(2.0 / rho) * dp / math.sqrt(math.sqrt(dp * dp + p_cr * p_cr))


@jit
def rounded_edge_gap(opening: float, clearance: float, radius: float) -> float:
    """Flow gap [m] of a metering edge rounded to ``radius`` [m] with radial ``clearance`` [m].

    ``opening`` [m] is the axial edge travel past the zero-lap position (negative = overlap).
    The edge is an arc of ``radius``; the narrowest section from the arc to the opposite
    corner is sqrt((x + r)² + (c + r)²) − r for x > −r and the plain clearance c beyond
   .
    """
    if opening > -radius:
        a = opening + radius
        b = clearance + radius
        return math.sqrt(a * a + b * b) - radius
    return clearance


@jit
def metering_edge_flow(opening: float, width: float, clearance: float, radius: float,
                       dp: float, cd: float, re_cr: float, rho: float, mu: float) -> float:
    """Flow [m^3/s] through one rounded metering edge of ``width`` [m] under ``dp`` [Pa].

    In overlap the laminar resistance 12·μ·l/(w·c³) of the land that is left acts in
    series with the edge. The rounding eats into the land: the gap reaches the plain
    clearance only at x = −r, so the land length is l = max(0, −x − r), not the whole
    overlap |x| (a worn edge with r larger than the lap has no land at all). Edge and land
    are combined as series conductances at the same pressure drop, which is exact in either
    limit and smooth in between; both are continuous at x = −r, where l = 0 and the gap is c.
    """
    gap = rounded_edge_gap(opening, clearance, radius)
    area = width * gap
    q = orifice_flow(cd, area, dp, rho, critical_pressure(re_cr, mu, rho, cd, 2.0 * gap))
    land = -opening - radius
    if land > 0.0:
        q_land = width * clearance ** 3 / (12.0 * mu * land) * abs(dp)
        if q_land > 0.0:
            q = q / (1.0 + abs(q) / q_land)
    return q


@jit
def flow_force(q: float, opening: float, width: float, clearance: float, radius: float,
               cd: float, rho: float, jet_cosine: float) -> float:
    """Steady flow force magnitude [N] of the jet through a metering edge.

    Momentum flux of the vena contracta projected on the spool axis, ρ·Q²·cos(θ)/(Cd·A),
    which equals the textbook 2·Cd·A·Δp·cos θ in the turbulent regime (Merritt 1967,
    on spool-valve flow forces), with ``jet_cosine`` = cos θ of the jet angle θ. It always
    pulls toward closing the edge that produces it.
    """
    area = width * rounded_edge_gap(opening, clearance, radius)
    return rho * q * q * jet_cosine / (cd * area)


@jit
def notched_edge(opening: float, width: float, notch_width: float, notch_length: float,
                 clearance: float, radius: float, dp: float, cd: float, re_cr: float, rho: float,
                 mu: float, jet_cosine: float):
    """Flow [m^3/s] and steady flow-force magnitude [N] of a metering edge with notches.

    Metering notches of total ``notch_width`` [m] cut ``notch_length`` [m] into the land
    open first; the full-``width`` annulus opens ``notch_length`` later. They are two
    rounded edges in parallel under the same drop, both eroded to ``radius``. The notch
    gives a fine flow gain near the operating point, the annulus a large flow area for
    fast strokes (the usual two-stage metering of compensator spools).
    """
    q = metering_edge_flow(opening - notch_length, width, clearance, radius, dp, cd, re_cr, rho, mu)
    force = flow_force(q, opening - notch_length, width, clearance, radius, cd, rho, jet_cosine)
    if notch_width > 0.0:
        q_notch = metering_edge_flow(opening, notch_width, clearance, radius, dp, cd, re_cr, rho, mu)
        force += flow_force(q_notch, opening, notch_width, clearance, radius, cd, rho, jet_cosine)
        q += q_notch
    return q, force
