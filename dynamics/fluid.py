"""Fluid block: density, viscosity and effective bulk modulus of the hydraulic oil, with
the oil temperature as an input.

The oil is MIL-PRF-83282, the synthetic hydrocarbon (PAO) of military aircraft hydraulics.

* **Viscosity** follows Walther's equation, the form of ASTM D341 (*Standard Practice for
  Viscosity-Temperature Equations for Liquid Petroleum or Hydrocarbon Products*):
  log₁₀ log₁₀(ν + 0.7) = A − B·log₁₀ T, with ν in mm²/s (cSt) and T in kelvin. A and B
  are fitted through two points, typical of qualified fluids: 14.5 mm²/s at 40 °C and
  3.6 mm²/s at 100 °C (MIL-PRF-83282D, table I, requires at least 14.0 and 3.45, and at
  most 2200 at −40 °C). The fit gives 8.18 mm²/s at 60 °C, the default operating
  temperature, and about 2400 mm²/s at −40 °C: below 0 °C it is an extrapolation that
  slightly overstates the specification's cold limit.
* **Density** falls linearly with temperature, ρ = ρ₆₀·(1 − α·(T − 60 °C)), from
  813 kg/m³ at 60 °C with the cubic expansion coefficient α ≈ 7e-4 1/K typical of
  hydrocarbon hydraulic fluids (about 0.07 %/°C).
* **Bulk modulus**: the liquid's modulus is held at its 60 °C value (no temperature law
  is used: none with a source for this fluid is in hand); the effective modulus mixes the
  liquid with entrained air that compresses polytropically, the usual two-phase model
  (Gholizadeh, Burton & Schoenau, *Fluid bulk modulus: a literature survey*, Int. J.
  Fluid Power 12(3), 2011): the air volume per unit liquid volume is
  r = a₀/(1−a₀)·(p_atm/p_abs)^(1/n), and the mixture compliance is
  1/E = (1/(1+r))/E_liquid + (r/(1+r))/(n·p_abs) (absolute pressure floored at the
  vapour pressure in the air law).
* **Cavitation**: near the vapour pressure the oil flashes. The model is barotropic
  (homogeneous equilibrium, the usual form of lumped hydraulic simulators): vapour per
  unit liquid v = exp((p_vap − p_abs)/w) in a narrow band w, which adds v/w to the
  mixture's compliance, so the modulus collapses and a chamber whose inflow cannot keep
  up with its growth fills with vapour at nearly the vapour pressure instead of
  reaching vacuum (:func:`mixture`). Free air only: the release of
  dissolved air (gaseous cavitation) is slower than a piston's stroke (seconds, against
  the 7 ms of a suction stroke at rated speed; Gholizadeh et al., section 4) and is
  left out.

* **Thermal conductivity** about 0.13 W/(m K), typical of PAO and mineral hydraulic
  oils near room temperature; with the viscosity's temperature sensitivity
  a = −d ln μ/dT (from Walther's line) it sets how much a sheared film heats and thins
  (:mod:`dynamics.laws.shear`).

The temperature arrives as the input channel ``fluid.temperature`` [°C] (the scenario's
``oil_temperature`` signal); every viscous law of the model (leakage gaps, laminar
orifice branches, metering lands, spool film, drain filter) reads μ = ρ·ν at that
temperature.
"""

from __future__ import annotations

import math

from ._jit import jit
from .bondgraph import Block, Derived, Domain, Law, Parameter, Port

#: Default oil temperature [°C] and the range a scenario may set.
DEFAULT_TEMPERATURE = 60.0
TEMPERATURE_RANGE = (-40.0, 135.0)
_KELVIN = 273.15
_T40, _T100 = 40.0 + _KELVIN, 100.0 + _KELVIN
#: Width [Pa] of the barotropic vapour band (:func:`vapour_share`): a regularisation of
#: the phase change, which happens at one pressure. 0.02 bar: narrow against the
#: pressures the model resolves, and about the chambers' absolute error tolerance
#: (0.1 bar at rtol 1e-4, :mod:`dynamics.blocks.piston_chamber`) over the band's depth,
#: so the step control follows a chamber into it (a tenth of it let a chamber run far
#: below vacuum within one accepted step, and stay there).
CAVITATION_BAND = 2000.0


def block(name: str = "fluid") -> Block:
    """The fluid block: a parameter source for every hydraulic block."""
    return Block(
        name=name,
        kind="Fluid",
        content="fluid properties vs temperature: density, viscosity (Walther), bulk "
                "modulus with entrained air",
        ports=(Port("properties", Domain.SIGNAL, "property source read by every hydraulic block"),
               Port("temperature", Domain.SIGNAL, "oil temperature [degC] (input fluid.temperature)")),
        spare_ports=("properties",),
        laws=(Law(properties, ("rho", "mu", "mu_sensitivity", "g_oil_temperature", "g_viscosity")),
              Law(node_bulk_modulus, ("k",), junction=True)),
        derived=(Derived("walther_40", "1", _walther, ("viscosity_40",),
                         "log10 log10 of the 40 degC viscosity in cSt + 0.7: Walther's line at 40 degC"),
                 Derived("walther_slope", "1", walther_slope, ("viscosity_40", "viscosity_100"),
                         "slope of Walther's line against log10 T")),
        parameters=(
            Parameter("density", 813.0, "kg/m^3", 600.0, 1100.0,
                      "density at 60 degC, MIL-PRF-83282 typical"),
            Parameter("expansion", 7.0e-4, "1/K", 0.0, 2e-3,
                      "cubic thermal expansion coefficient (typical of hydrocarbon fluids)"),
            Parameter("viscosity_40", 14.5e-6, "m^2/s", 1e-6, 1e-3,
                      "kinematic viscosity at 40 degC, 14.5 cSt (MIL-PRF-83282D: >= 14.0)"),
            Parameter("viscosity_100", 3.6e-6, "m^2/s", 5e-7, 1e-4,
                      "kinematic viscosity at 100 degC, 3.6 cSt (MIL-PRF-83282D: >= 3.45)"),
            Parameter("bulk_modulus", 1.5e9, "Pa", 2e8, 3e9,
                      "liquid (air-free) tangent modulus at 60 degC, held at all temperatures"),
            Parameter("air_fraction", 0.005, "1", 0.0, 0.2,
                      "entrained air volume fraction at atmospheric pressure (guess)"),
            Parameter("polytropic_index", 1.4, "1", 1.0, 1.4,
                      "air compression law: 1 isothermal, 1.4 adiabatic (fast transients)"),
            Parameter("atmospheric_pressure", 101325.0, "Pa", 5e4, 1.2e5,
                      "absolute reservoir pressure; all model pressures are gauge to it"),
            Parameter("thermal_conductivity", 0.13, "W/(m K)", 0.05, 0.5,
                      "thermal conductivity of the oil (typical of PAO hydraulic fluids)"),
            Parameter("vapour_pressure", 2.0e3, "Pa", 1.0, 5e4,
                      "absolute pressure at which cavitating oil holds as much vapour as liquid (the "
                      "barotropic band's centre; order of the oil's vapour pressure, guess); also "
                      "the floor of the air law"),
        ),
    )


@jit
def _walther(nu):
    """log₁₀ log₁₀(ν + 0.7) of a kinematic viscosity ν [m²/s]."""
    return math.log10(math.log10(nu * 1e6 + 0.7))


@jit
def walther_slope(nu_40: float, nu_100: float) -> float:
    """The slope against log₁₀ T of Walther's line through ``nu_40`` at 40 °C and ``nu_100``
    at 100 °C [m²/s]."""
    return (_walther(nu_40) - _walther(nu_100)) / (math.log10(_T100) - math.log10(_T40))


@jit
def walther_line(nu_40: float, nu_100: float) -> tuple[float, float]:
    """Walther's line through ``nu_40`` at 40 °C and ``nu_100`` at 100 °C [m²/s]: its value
    at 40 °C and its slope against log₁₀ T (the fluid block's derived parameters: computed
    once per parameter vector)."""
    return _walther(nu_40), walther_slope(nu_40, nu_100)


@jit
def viscosity_on_line(temperature_c: float, z40: float, slope: float) -> float:
    """Kinematic viscosity [m²/s] at ``temperature_c`` [°C] on the Walther line (``z40``,
    ``slope``) of :func:`walther_line`."""
    z = z40 - slope * (math.log10(temperature_c + _KELVIN) - math.log10(_T40))
    return (10.0 ** (10.0 ** z) - 0.7) * 1e-6


@jit
def viscosity_sensitivity(temperature_c: float, nu: float, slope: float) -> float:
    """−d ln ν/dT [1/K] on the Walther line of ``slope`` where it gives ``nu`` [m²/s] at
    ``temperature_c`` [°C]: with z = log log(ν + 0.7) = A − B·log T,
    dν/dT = −B·log₁₀(ν + 0.7)·(ν + 0.7)·ln 10 / T (ν in mm²/s)."""
    n = nu * 1e6
    return slope * math.log10(n + 0.7) * (n + 0.7) * math.log(10.0) / ((temperature_c + _KELVIN) * n)


@jit
def kinematic_viscosity(temperature_c: float, nu_40: float, nu_100: float) -> float:
    """Kinematic viscosity [m²/s] at ``temperature_c`` [°C] by Walther's equation through
    ``nu_40`` at 40 °C and ``nu_100`` at 100 °C [m²/s]."""
    z40, slope = walther_line(nu_40, nu_100)
    return viscosity_on_line(temperature_c, z40, slope)


@jit
def density_at(temperature_c: float, rho_60: float, expansion: float) -> float:
    """Density [kg/m³] at ``temperature_c`` [°C]."""
    return rho_60 * (1.0 - expansion * (temperature_c - 60.0))


@jit
def vapour_share(p_abs: float, p_vap: float) -> float:
    """Vapour volume per unit liquid volume [1] of cavitating oil at absolute pressure
    ``p_abs`` [Pa]: exp((p_vap − p_abs)/w), the barotropic band of :data:`CAVITATION_BAND`
    w around the vapour pressure ``p_vap`` [Pa] (as much vapour as liquid at p_vap, a
    millionth 14 w above it, zero from 40 w above); the exponent is capped so that a trial
    state far below vacuum stays finite."""
    x = (p_vap - p_abs) / CAVITATION_BAND
    if x < -40.0:  # 0.8 bar above p_vap: below 1e-17, nothing a sum of volumes can hold
        return 0.0
    return math.exp(min(x, 40.0))


@jit
def mixture(p_gauge: float, e_liquid: float, air0: float, n_poly: float, p_atm: float,
            p_vap: float) -> tuple[float, float]:
    """The oil at gauge pressure ``p_gauge`` [Pa]: its effective bulk modulus [Pa] with
    entrained air and, near the vapour pressure ``p_vap``, the vapour of
    :func:`vapour_share`, and the swell [1] of oil flowing in.

    * Modulus: per unit liquid the mixture holds 1 of liquid, r of air and v of vapour,
      and its compliance is (1/E_liquid + r/(n·p_abs) + v/w)/(1 + r + v), w the band
      (dv/dp = −v/w). So the modulus collapses as the pressure nears p_vap, and the mass
      balance of a chamber whose inflow cannot follow its growth turns the missing volume
      into vapour at nearly constant pressure (the filling loss) instead of pulling the
      pressure below vacuum; the vapour condenses again as the chamber is compressed.
    * Swell: the volume a unit volume of inflowing oil takes up there against what the
      node's mixture would, 1 + v/(1 + r). The inflow brings liquid and its entrained air
      but no vapour, so it fills a cavitating volume faster than its own volume of mixture
      would (1 while the node holds no vapour)."""
    p_abs = p_gauge + p_atm
    v = vapour_share(p_abs, p_vap)
    p_air = max(p_abs, p_vap)
    r = air0 / (1.0 - air0) * (p_atm / p_air) ** (1.0 / n_poly)
    share = 1.0 + r + v
    compliance = (1.0 / share) / e_liquid + (r / share) / (n_poly * p_air) + (v / share) / CAVITATION_BAND
    return 1.0 / compliance, 1.0 + v / (1.0 + r)


@jit
def effective_bulk_modulus(p_gauge: float, e_liquid: float, air0: float, n_poly: float,
                           p_atm: float, p_vap: float) -> float:
    """Effective bulk modulus [Pa] of the oil at gauge pressure ``p_gauge`` [Pa]
    (:func:`mixture`)."""
    modulus, _ = mixture(p_gauge, e_liquid, air0, n_poly, p_atm, p_vap)
    return modulus


@jit
def compression_strain(p_low: float, p_high: float, e_liquid: float, air0: float, n_poly: float,
                       p_atm: float, p_vap: float) -> float:
    """Relative shrinkage 1 − v(p_high)/v(p_low) [1] of the specific volume of oil with
    entrained air, compressed from gauge ``p_low`` to ``p_high`` [Pa]: the volume of oil at
    ``p_high`` it takes to bring a closed volume of it from one to the other. The mixture
    of :func:`effective_bulk_modulus` holds, per unit liquid volume, 1 − p/E_liquid of
    liquid and r₀·(p_atm/p_abs)^(1/n) of air (r₀ = a₀/(1 − a₀), absolute pressures floored
    at the vapour pressure), so the shrinkage is
    (Δp/E_liquid + r₀·((p_atm/p_low)^(1/n) − (p_atm/p_high)^(1/n)))/(1 + r(p_low)) to first
    order in p/E_liquid. From atmospheric pressure to 160 bar the 0.5 % of air adds 0.48 %
    to the liquid's 1.07 %."""
    lo = max(p_low + p_atm, p_vap)
    hi = max(p_high + p_atm, p_vap)
    r0 = air0 / (1.0 - air0)
    air = r0 * ((p_atm / lo) ** (1.0 / n_poly) - (p_atm / hi) ** (1.0 / n_poly))
    return ((hi - lo) / e_liquid + air) / (1.0 + r0 * (p_atm / lo) ** (1.0 / n_poly))


@jit
def properties(s_temperature: float, density: float, expansion: float, walther_40: float,
               walther_slope: float) -> tuple[float, float, float, float, float]:
    """The medium's law: density [kg/m³], dynamic viscosity [Pa·s] and its temperature
    sensitivity −d ln μ/dT [1/K] at the oil temperature ``s_temperature`` [°C], and the
    temperature and viscosity as signals."""
    rho = density_at(s_temperature, density, expansion)
    nu = viscosity_on_line(s_temperature, walther_40, walther_slope)
    mu = rho * nu
    sensitivity = (viscosity_sensitivity(s_temperature, nu, walther_slope)
                   + expansion / (1.0 - expansion * (s_temperature - 60.0)))
    return rho, mu, sensitivity, s_temperature, mu


@jit
def node_bulk_modulus(pressure: float, bulk_modulus: float, air_fraction: float,
                      polytropic_index: float, atmospheric_pressure: float,
                      vapour_pressure: float) -> float:
    """The medium's law at one 0-junction: effective bulk modulus [Pa] at its gauge
    ``pressure`` [Pa]."""
    return effective_bulk_modulus(pressure, bulk_modulus, air_fraction, polytropic_index,
                                  atmospheric_pressure, vapour_pressure)
