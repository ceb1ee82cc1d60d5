"""Fluid block: density, viscosity and effective bulk modulus of the hydraulic oil.

Defaults are MIL-PRF-83282 (the synthetic hydrocarbon of military aircraft hydraulics) at
60 °C: 813 kg/m³ and 8.2 cSt, so μ = ρ·ν = 6.65 mPa·s (pump-model.md). The effective
bulk modulus mixes the liquid with entrained air that compresses polytropically, the
usual two-phase model (see Gholizadeh, Burton & Schoenau, *Fluid bulk modulus: a
literature survey*, Int. J. Fluid Power 12(3), 2011): the air volume per unit liquid
volume is r = a₀/(1−a₀)·(p_atm/p_abs)^(1/n), and the mixture compliance is
1/E = (1/(1+r))/E_liquid + (r/(1+r))/(n·p_abs). Low absolute pressure makes the mixture
very soft, which keeps node pressures from crossing the vapour pressure, used as floor.
"""

from __future__ import annotations

from ._jit import jit
from .bondgraph import Block, Domain, Parameter, Port


def block(name: str = "fluid") -> Block:
    """The fluid block: a parameter source for every hydraulic block (no ports)."""
    return Block(
        name=name,
        kind="Fluid",
        content="fluid properties: density, viscosity, bulk modulus with entrained air",
        ports=(Port("properties", Domain.SIGNAL, "property source read by every hydraulic block"),),
        spare_ports=("properties",),
        parameters=(
            Parameter("density", 813.0, "kg/m^3", 600.0, 1100.0,
                      "MIL-PRF-83282 at 60 degC (pump-model.md)"),
            Parameter("viscosity", 6.65e-3, "Pa s", 1e-4, 1.0,
                      "8.2 cSt x 813 kg/m^3, MIL-PRF-83282 at 60 degC"),
            Parameter("bulk_modulus", 1.5e9, "Pa", 2e8, 3e9,
                      "liquid (air-free) tangent modulus, pump-model.md"),
            Parameter("air_fraction", 0.005, "1", 0.0, 0.2,
                      "entrained air volume fraction at atmospheric pressure (guess, pump-model.md)"),
            Parameter("polytropic_index", 1.4, "1", 1.0, 1.4,
                      "air compression law: 1 isothermal, 1.4 adiabatic (fast transients)"),
            Parameter("atmospheric_pressure", 101325.0, "Pa", 5e4, 1.2e5,
                      "absolute reservoir pressure; all model pressures are gauge to it"),
            Parameter("vapour_pressure", 2.0e3, "Pa", 1.0, 5e4,
                      "absolute floor used in the air law (order of the oil's vapour pressure)"),
        ),
    )


@jit
def bulk_modulus(p_gauge: float, e_liquid: float, air0: float, n_poly: float,
                 p_atm: float, p_vap: float) -> float:
    """Effective bulk modulus [Pa] of oil with entrained air at gauge pressure [Pa]."""
    p_abs = p_gauge + p_atm
    if p_abs < p_vap:
        p_abs = p_vap
    if air0 <= 0.0:
        return e_liquid
    r = air0 / (1.0 - air0) * (p_atm / p_abs) ** (1.0 / n_poly)
    compliance = (1.0 / (1.0 + r)) / e_liquid + (r / (1.0 + r)) / (n_poly * p_abs)
    return 1.0 / compliance
