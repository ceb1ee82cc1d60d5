"""Flat layouts of the assembled pump for the compiled kernels.

Every parameter, state, input channel and output signal gets a fixed index. The index
tables are namedtuples (``P``, ``S``, ``U``, ``G``) whose field names are the dotted names
with dots replaced by underscores; numba reads them as compile-time constants.

Input channels are time signals: ``load_circuit.opening`` [1], ``shaft.speed`` [rad/s]
and ``fluid.temperature`` [°C] carry absolute values; every modulable parameter has a channel carrying an amount *added*
to that parameter (the paper's modulated elements), 0 when unmodulated.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from .blocks.shaft import RATED_SPEED
from .fluid import DEFAULT_TEMPERATURE, TEMPERATURE_RANGE, walther_line
from .pump import build_pump

PUMP = build_pump()

PARAMETERS = PUMP.parameters()
PARAMETER_NAMES = tuple(name for name, _ in PARAMETERS)
PARAMETER_SPECS = dict(PARAMETERS)
STATES = PUMP.states()
STATE_NAMES = tuple(name for name, _ in STATES)
MODULATED = tuple(name for name, spec in PARAMETERS if spec.modulable)

#: Input channels: name -> (unit, low, high, default, description).
INPUT_SPECS = {
    "load_circuit.opening": ("1", 0.0, 1.0, 1.0, "loading valve opening, 0 closed .. 1 open"),
    "shaft.speed": ("rad/s", 0.0, 1500.0, RATED_SPEED, "shaft speed (rated 4600 rpm)"),
    "fluid.temperature": ("degC", *TEMPERATURE_RANGE, DEFAULT_TEMPERATURE,
                          "oil temperature (sets viscosity and density)"),
}
INPUT_NAMES = tuple(INPUT_SPECS) + MODULATED

#: Output signals, SI: name -> (unit, description). The first ones are the public signal contract.
SIGNAL_SPECS = {
    "speed": ("rad/s", "shaft speed"),
    "p_out": ("Pa", "pump discharge pressure (gauge)"),
    "p_control": ("Pa", "stroking-piston chamber pressure"),
    "p_case": ("Pa", "case pressure"),
    "x_spool": ("m", "compensator spool position, positive toward destroking"),
    "v_spool": ("m/s", "compensator spool velocity"),
    "swash_angle": ("rad", "swashplate angle"),
    "q_out": ("m^3/s", "flow delivered to the circuit at the pump outlet port"),
    "q_load": ("m^3/s", "flow through the loading valve"),
    "q_relief": ("m^3/s", "flow through the relief valve"),
    "q_case": ("m^3/s", "case drain flow to the reservoir"),
    "torque": ("N m", "shaft torque"),
    "load_opening": ("1", "loading valve opening"),
    "oil_temperature": ("degC", "oil temperature"),
    "p_annulus": ("Pa", "compensator annular chamber pressure"),
    "swash_rate": ("rad/s", "swashplate tilt rate"),
    "q_geometric": ("m^3/s", "geometric flow of the piston bank"),
    "q_precompression": ("m^3/s", "pre-compression back-flow loss, outlet to inlet"),
    "q_leakage": ("m^3/s", "internal leakage into the case (pistons, slippers, valve plate)"),
    "q_leak_suction": ("m^3/s", "the part of q_leakage from the suction side (negative: case to inlet)"),
    "q_pilot": ("m^3/s", "compensator supply-edge flow taken from the outlet"),
    "q_return": ("m^3/s", "compensator return-edge flow into the case"),
    "spool_friction": ("N", "friction force on the spool"),
    "breakaway_force": ("N", "breakaway force of the spool's contaminated contact (0: clean)"),
    "relief_lift": ("m", "relief valve poppet lift"),
    "viscosity": ("Pa s", "dynamic viscosity of the oil"),
}
SIGNAL_NAMES = tuple(SIGNAL_SPECS)


def _index(typename: str, names: tuple[str, ...]):
    fields = [n.replace(".", "_") for n in names]
    return namedtuple(typename, fields)(*range(len(fields)))


#: Derived parameters: functions of the parameters alone, stored after them in every
#: parameter vector (filled by :func:`with_derived`), so that the right-hand side does not
#: recompute them at every call: the oil's Walther line (:func:`dynamics.fluid.walther_line`).
DERIVED = ("fluid.walther_40", "fluid.walther_slope")

P = _index("ParameterIndex", PARAMETER_NAMES + DERIVED)
S = _index("StateIndex", STATE_NAMES)
U = _index("InputIndex", INPUT_NAMES)
G = _index("SignalIndex", SIGNAL_NAMES)

N_PARAMETERS = len(PARAMETER_NAMES) + len(DERIVED)
N_STATES = len(STATE_NAMES)
N_INPUTS = len(INPUT_NAMES)
N_SIGNALS = len(SIGNAL_NAMES)

#: Typical magnitude of each state [SI], for error control and Jacobian increments.
STATE_SCALES = np.array([spec.scale for _, spec in STATES], dtype=np.float64)


def with_derived(vec: np.ndarray) -> np.ndarray:
    """``vec`` (the parameters, SI; derived slots ignored) with its :data:`DERIVED` slots
    computed from it: a new vector of length :data:`N_PARAMETERS`."""
    out = np.empty(N_PARAMETERS, dtype=np.float64)
    out[:len(PARAMETER_NAMES)] = vec[:len(PARAMETER_NAMES)]
    out[P.fluid_walther_40], out[P.fluid_walther_slope] = walther_line(
        out[P.fluid_viscosity_40], out[P.fluid_viscosity_100])
    return out


_DEFAULTS = with_derived(np.array([spec.default for _, spec in PARAMETERS], dtype=np.float64))


def default_parameters() -> np.ndarray:
    """The default parameter vector (SI), derived slots filled (a fresh copy)."""
    return _DEFAULTS.copy()


def parameter_vector(overrides: dict[str, float] | None = None) -> np.ndarray:
    """Default parameters with ``overrides`` (dotted name -> SI value) applied and checked.

    Raises ``ValueError`` naming the parameter and its allowed range for an unknown name
    or an out-of-range value.
    """
    vec = default_parameters()
    for name, value in (overrides or {}).items():
        if name not in PARAMETER_SPECS:
            raise ValueError(f"unknown parameter {name!r}; see `pump-env architecture` for names")
        spec = PARAMETER_SPECS[name]
        value = float(value)
        if not (np.isfinite(value) and spec.low <= value <= spec.high):
            raise ValueError(f"parameter {name!r} = {value!r} is out of range: allowed "
                             f"{spec.low:g} .. {spec.high:g} {spec.unit}")
        vec[PARAMETER_NAMES.index(name)] = value
    if vec[P.piston_bank_count] != round(vec[P.piston_bank_count]):
        raise ValueError("parameter 'piston_bank.count' must be a whole number of pistons")
    return with_derived(vec) if overrides else vec
