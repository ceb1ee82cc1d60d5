"""Flat layouts of the assembled pump for the compiled kernels.

Every parameter, state, input channel and output signal gets a fixed index. The index
tables are namedtuples (``P``, ``S``, ``U``, ``G``) whose field names are the dotted names
with dots replaced by underscores; numba reads them as compile-time constants.

Input channels are time signals: ``load_circuit.opening`` [1], ``shaft.speed`` [rad/s]
``fluid.temperature`` [°C] and ``inlet.pressure`` [Pa gauge] carry absolute values; every modulable parameter has a channel carrying an amount *added*
to that parameter (the paper's modulated elements), 0 when unmodulated.
"""

from __future__ import annotations

import functools
from collections import namedtuple

import numpy as np

from .blocks.shaft import RATED_SPEED
from .fluid import DEFAULT_TEMPERATURE, TEMPERATURE_RANGE
from .pump import PISTON_COUNTS, build_pump

#: The inlet pressures [Pa gauge] a scenario may set: from 0.95 bar below the reservoir
#: (near vacuum at sea level) to a 10 bar boost.
INLET_RANGE = (-0.95e5, 10.0e5)

#: Input channels: name -> (unit, low, high, default, description).
INPUT_SPECS = {
    "load_circuit.opening": ("1", 0.0, 1.0, 1.0, "loading valve opening, 0 closed .. 1 open"),
    "shaft.speed": ("rad/s", 0.0, 1500.0, RATED_SPEED, "shaft speed (rated 4600 rpm)"),
    "fluid.temperature": ("degC", *TEMPERATURE_RANGE, DEFAULT_TEMPERATURE,
                          "oil temperature (sets viscosity and density)"),
    "inlet.pressure": ("Pa", INLET_RANGE[0], INLET_RANGE[1], 0.0,
                       "pressure at the pump's suction port, gauge to the reservoir (default: the "
                       "reservoir's; the absolute pressure must stay above the oil's vapour pressure)"),
}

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
    "q_precompression": ("m^3/s", "pre-compression back-flow loss, outlet to inlet, with the "
                                   "filling loss of chambers that cavitate at a low inlet pressure"),
    "q_leakage": ("m^3/s", "internal leakage into the case (pistons, slippers, valve plate)"),
    "q_leak_suction": ("m^3/s", "the part of q_leakage from the suction side (negative: case to inlet)"),
    "q_pilot": ("m^3/s", "compensator supply-edge flow taken from the outlet"),
    "q_return": ("m^3/s", "compensator return-edge flow into the case"),
    "spool_friction": ("N", "friction force on the spool"),
    "breakaway_force": ("N", "breakaway force of the spool's contaminated contact (0: clean)"),
    "relief_lift": ("m", "relief valve poppet lift"),
    "viscosity": ("Pa s", "dynamic viscosity of the oil"),
    "p_in": ("Pa", "pump inlet (suction port) pressure (gauge)"),
}
SIGNAL_NAMES = tuple(SIGNAL_SPECS)


def input_default(name: str) -> float:
    """Input channel ``name``'s value when a case leaves it out: the input's nominal value
    (:data:`INPUT_SPECS`), or no modulation (0)."""
    return INPUT_SPECS[name][3] if name in INPUT_SPECS else 0.0


def _index(typename: str, names: tuple[str, ...]):
    fields = [n.replace(".", "_") for n in names]
    return namedtuple(typename, fields)(*range(len(fields)))


class Layout:
    """The flat vectors of one assembly: parameters (then the blocks' derived parameters,
    :class:`dynamics.bondgraph.Derived`), states, input channels (:data:`INPUT_SPECS`, then
    one per modulable parameter) and signals, each with its index table (``P``, ``S``,
    ``U``, ``G``: namedtuples of the dotted names with dots as underscores, which numba
    reads as compile-time constants)."""

    def __init__(self, assembly):
        self.assembly = assembly
        self.parameters = assembly.parameters()
        self.parameter_names = tuple(name for name, _ in self.parameters)
        self.parameter_specs = dict(self.parameters)
        self.states = assembly.states()
        self.state_names = tuple(name for name, _ in self.states)
        self.modulated = tuple(name for name, spec in self.parameters if spec.modulable)
        self.input_names = tuple(INPUT_SPECS) + self.modulated
        self.derived = assembly.derived()
        self.derived_names = tuple(name for name, _, _ in self.derived)
        for name, _, sources in self.derived:
            for source in sources:
                if source not in self.parameter_specs:
                    raise ValueError(f"derived parameter {name!r}: no parameter {source!r}")
                if self.parameter_specs[source].modulable:
                    raise ValueError(f"derived parameter {name!r}: {source!r} is modulable")
        self.P = _index("ParameterIndex", self.parameter_names + self.derived_names)
        self.S = _index("StateIndex", self.state_names)
        self.U = _index("InputIndex", self.input_names)
        self.G = G
        self.n_parameters = len(self.parameter_names) + len(self.derived_names)
        self.n_states = len(self.state_names)
        self.n_inputs = len(self.input_names)
        #: Typical magnitude of each state [SI], for error control and Jacobian increments.
        self.state_scales = np.array([spec.scale for _, spec in self.states], dtype=np.float64)
        self._defaults = self.with_derived(
            np.array([spec.default for _, spec in self.parameters], dtype=np.float64))

    def with_derived(self, vec: np.ndarray) -> np.ndarray:
        """``vec`` (the parameters, SI; derived slots ignored) with its derived slots
        computed from it: a new vector of length ``n_parameters``."""
        out = np.empty(self.n_parameters, dtype=np.float64)
        n = len(self.parameter_names)
        out[:n] = vec[:n]
        index = {name: k for k, name in enumerate(self.parameter_names)}
        for k, (_, derived, sources) in enumerate(self.derived):
            out[n + k] = derived.function(*(float(out[index[source]]) for source in sources))
        return out

    def default_inputs(self) -> np.ndarray:
        """Every input channel's :func:`input_default` (a fresh vector)."""
        return np.array([input_default(name) for name in self.input_names], dtype=np.float64)

    def default_parameters(self) -> np.ndarray:
        """The default parameter vector (SI), derived slots filled (a fresh copy)."""
        return self._defaults.copy()

    def parameter_vector(self, overrides: dict[str, float] | None = None) -> np.ndarray:
        """Default parameters with ``overrides`` (dotted name -> SI value) applied and checked.

        Raises ``ValueError`` naming the parameter and its allowed range for an unknown
        name or an out-of-range value.
        """
        vec = self.default_parameters()
        for name, value in (overrides or {}).items():
            if name not in self.parameter_specs:
                raise ValueError(f"unknown parameter {name!r}; see `pump-env architecture` for names")
            spec = self.parameter_specs[name]
            value = float(value)
            if not (np.isfinite(value) and spec.low <= value <= spec.high):
                raise ValueError(f"parameter {name!r} = {value!r} is out of range: allowed "
                                 f"{spec.low:g} .. {spec.high:g} {spec.unit}")
            vec[self.parameter_names.index(name)] = value
        if vec[self.P.piston_bank_count] != round(vec[self.P.piston_bank_count]):
            raise ValueError("parameter 'piston_bank.count' must be a whole number of pistons")
        return self.with_derived(vec) if overrides else vec


G = _index("SignalIndex", SIGNAL_NAMES)
N_SIGNALS = len(SIGNAL_NAMES)

#: The mean-value pump (:func:`dynamics.pump.build_pump`) and its layout; the module's
#: names below are this layout's.
PUMP = build_pump()
MEAN_VALUE = Layout(PUMP)
PARAMETERS = MEAN_VALUE.parameters
PARAMETER_NAMES = MEAN_VALUE.parameter_names
PARAMETER_SPECS = MEAN_VALUE.parameter_specs
STATES = MEAN_VALUE.states
STATE_NAMES = MEAN_VALUE.state_names
MODULATED = MEAN_VALUE.modulated
INPUT_NAMES = MEAN_VALUE.input_names
P, S, U = MEAN_VALUE.P, MEAN_VALUE.S, MEAN_VALUE.U
N_PARAMETERS = MEAN_VALUE.n_parameters
N_STATES = MEAN_VALUE.n_states
N_INPUTS = MEAN_VALUE.n_inputs
STATE_SCALES = MEAN_VALUE.state_scales
with_derived = MEAN_VALUE.with_derived
default_parameters = MEAN_VALUE.default_parameters
parameter_vector = MEAN_VALUE.parameter_vector


@functools.lru_cache(maxsize=None)
def piston_layout(pistons: int) -> Layout:
    """The layout of the ``pistons``-piston pump at piston fidelity
    (:func:`dynamics.pump.build_pump`)."""
    if pistons not in PISTON_COUNTS:
        raise ValueError(f"pistons = {pistons!r}: piston fidelity allows "
                         f"{PISTON_COUNTS.start} .. {PISTON_COUNTS.stop - 1} pistons")
    return Layout(build_pump(pistons))
