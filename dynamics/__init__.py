"""pump-env's pump simulator: a lumped-parameter, bond-graph-structured model of an
engine-driven, pressure-compensated axial piston pump, its compiled batched integrator
and a scipy reference solver for verification.

Public entry points: :func:`dynamics.pump.build_pump` (the assembly),
:class:`dynamics.simulator.Case`, :func:`dynamics.simulator.simulate` and
:func:`dynamics.simulator.simulate_batch`, :mod:`dynamics.signals`,
:mod:`dynamics.reference`.
"""

from . import _jit  # noqa: F401  (sets the numba cache folder before any kernel compiles)
