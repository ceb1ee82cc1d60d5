"""Piston fidelity: the pump with every piston resolved, written and compiled on demand.

``build_pump(pistons=N)`` (:mod:`dynamics.pump`) is the piston-resolved assembly: one
chamber block per piston, the shaft angle a state, the valve plate's kidneys and relief
grooves resolved (:mod:`dynamics.blocks.piston_chamber`). :func:`piston_model` turns it into
compiled kernels the way the mean-value model is made, in three written modules kept in
the kernel cache (keyed, like the numba cache, by the hash of the :mod:`dynamics` sources):

* ``piston_N_model``: the right-hand side, written from the graph by :mod:`dynamics.assemble`;
* ``piston_N_jacobian``: its exact Jacobian, written by :mod:`dynamics.autodiff`;
* ``piston_N_integrator``: :mod:`dynamics.integrator` bound to them. numba does not cache
  a kernel that takes another kernel as an argument, so the integrator's own source is
  imported once more against the piston model's names instead; there is one integrator.

:func:`simulate_batch` runs piston-fidelity cases (``Case.pistons`` = N). A run starts
from the mean-value equilibrium of its t = 0 inputs, with each chamber at the pressure of
the kidney it faces, run in for :data:`RUN_IN` seconds with those inputs held, so t = 0
is on the periodic steady state (the piston ripple), not on a start-up transient.
"""

from __future__ import annotations

import functools
import importlib.util
import inspect
import os
import pathlib
import sys
import tempfile

import numba
import numpy as np

from . import assemble, autodiff, integrator
from ._jit import sources_hash
from .layout import MEAN_VALUE, N_SIGNALS, Layout
from .pump import PISTON_COUNTS, build_pump

#: Seconds each run is run in with its t = 0 inputs held (30 revolutions at rated speed).
RUN_IN = 0.4
#: The loosest relative tolerance piston fidelity accepts. Looser, the chamber pressures
#: ring at the kidneys' edges and the results go wrong, not just slow (measured with 9
#: pistons on ``paper-jamming-healthy``: the mean delivered flow 7 % low at 4e-4 and 34 %
#: high at 1e-3, with 2 and 9 times the steps; within 0.3 % of the default's at 2e-4).
#: Why: a chamber open to a kidney is a microsecond mode behind the port's square-root
#: law, whose slope changes by orders of magnitude across zero drop. A step a few times
#: that long puts the linearly implicit method's middle stage on the other side of zero
#: drop, and the step's map then has spurious fixed points tens of bar off the kidney's
#: pressure, which the embedded error estimate (of the same linearisation) does not see.
#: Measured by stepping the model's own kernels by hand at rtol 1e-3 (``rated``): a
#: chamber held 24 bar above the outlet for milliseconds, its middle stage 1.5 bar below
#: it, the step's change nearly zero, the error estimate under the tolerance.
MAX_RTOL = 2e-4

_INTEGRATOR_IMPORTS = ("from ._jit import jit, jit_parallel\n"
                       "from .layout import N_SIGNALS, N_STATES, P, S\n"
                       "from .model import evaluate\n"
                       "from .model_jacobian import jacobian\n")


def _check(pistons: int) -> None:
    if pistons not in PISTON_COUNTS:
        raise ValueError(f"pistons = {pistons!r}: piston fidelity allows "
                         f"{PISTON_COUNTS.start} .. {PISTON_COUNTS.stop - 1} pistons")


@functools.lru_cache(maxsize=None)
def piston_layout(pistons: int) -> Layout:
    """The flat layout of the ``pistons``-piston pump at piston fidelity."""
    _check(pistons)
    return Layout(build_pump(pistons))


def _folder() -> pathlib.Path:
    """The written modules' folder, named after the hash of the :mod:`dynamics` sources
    (also where ``NUMBA_CACHE_DIR`` is set by hand), so an edited law never meets a stale
    file or kernel."""
    folder = pathlib.Path(numba.config.CACHE_DIR) / f"piston-models-{sources_hash()}"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _written(path: pathlib.Path, make) -> pathlib.Path:
    """``path``, written from ``make()`` unless it exists: its folder is named after the
    sources' hash, so an existing file is today's (a process does not generate it again).
    Written atomically, through a temporary file unique to this process, so writers of
    the same file never mix."""
    if path.exists():
        return path
    text = make()
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def _import(name: str, path: pathlib.Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


class PistonModel:
    """The compiled kernels of one piston count: ``layout``, ``evaluate``, ``jacobian`` and
    the integrator module (``integrator.integrate_batch`` ...)."""

    def __init__(self, pistons: int):
        self.pistons = pistons
        self.layout = piston_layout(pistons)  # checks the count
        folder = _folder()
        stem = f"pump_env_piston_{pistons}"
        layout_code = (f"from dynamics.fidelity import piston_layout\n"
                       f"from dynamics.layout import G, N_SIGNALS\n"
                       f"_LAYOUT = piston_layout({pistons})\n"
                       f"P, S, U = _LAYOUT.P, _LAYOUT.S, _LAYOUT.U\n"
                       f"N_STATES = _LAYOUT.n_states")
        header = (f'"""Written by dynamics.fidelity from ``dynamics.pump.build_pump(pistons={pistons})``: '
                  f'the piston-fidelity right-hand side (see :mod:`dynamics.assemble`)."""')
        model = _import(f"{stem}_model", _written(
            folder / f"{stem}_model.py",
            lambda: assemble.model_source(self.layout.assembly, layout_code, header)))
        jac = (f'"""Written by dynamics.fidelity: the exact Jacobian of ``{stem}_model.evaluate`` '
               f'(:mod:`dynamics.autodiff`)."""\n\nimport math\n\nfrom dynamics._jit import jit\n\n\n@jit\n')
        jacobian = _import(f"{stem}_jacobian", _written(
            folder / f"{stem}_jacobian.py",
            lambda: jac + autodiff.Generator(model.evaluate, self.layout.n_states).generate()))
        self.integrator = _import(f"{stem}_integrator", _written(
            folder / f"{stem}_integrator.py", lambda: _integrator_source(stem)))
        self.evaluate = model.evaluate
        self.jacobian = jacobian.jacobian


def _integrator_source(stem: str) -> str:
    """:mod:`dynamics.integrator`'s source importing the model ``stem`` instead."""
    source = inspect.getsource(integrator)
    if _INTEGRATOR_IMPORTS not in source:
        raise RuntimeError("dynamics.integrator's imports changed: update dynamics.fidelity")
    return source.replace(_INTEGRATOR_IMPORTS, (
        "from dynamics._jit import jit, jit_parallel\n"
        f"from {stem}_model import N_SIGNALS, N_STATES, P, S, evaluate\n"
        f"from {stem}_jacobian import jacobian\n"))


@functools.lru_cache(maxsize=None)
def piston_model(pistons: int) -> PistonModel:
    """The compiled piston-fidelity model of ``pistons`` pistons (written once per process
    and sources; compiled once per machine and sources)."""
    return PistonModel(pistons)


def initial_states(model: PistonModel, params: np.ndarray, mean_states: np.ndarray) -> np.ndarray:
    """Piston-fidelity states (N, S) from mean-value equilibria ``mean_states``: shared
    states copied by name, shaft angle 0, each chamber at the pressure of the kidney
    it faces (the outlet's on the delivery half, the reservoir's, 0, on the suction half)."""
    lay = model.layout
    y = np.zeros((mean_states.shape[0], lay.n_states))
    for name in lay.state_names:
        if name in MEAN_VALUE.state_names:
            y[:, lay.state_names.index(name)] = mean_states[:, MEAN_VALUE.state_names.index(name)]
    for k in range(1, model.pistons + 1):
        phase = params[:, lay.parameter_names.index(f"piston_{k}.phase")]
        delivering = np.mod(phase, 2 * np.pi) > np.pi
        y[:, lay.state_names.index(f"piston_{k}.pressure")] = np.where(
            delivering, y[:, lay.state_names.index("outlet.pressure")], 0.0)
    return y


def run_in(model: PistonModel, cases, params: np.ndarray, u0: np.ndarray, rtol: float,
           atol: np.ndarray, how: np.ndarray) -> np.ndarray:
    """The t = 0 states (N, S) of piston-fidelity ``cases``: their mean-value equilibria
    (:func:`dynamics.simulator.steady_states`; ``how`` receives how each was found),
    spread over the chambers (:func:`initial_states`), then run for :data:`RUN_IN`
    seconds with the t = 0 inputs held. A member whose run-in fails is marked
    ``NOT_CONVERGED`` in ``how``, as one whose equilibrium was not found. Refuses an
    ``rtol`` above :data:`MAX_RTOL` before anything runs."""
    from .simulator import N_STATS, NOT_CONVERGED, steady_states, tolerances

    if not rtol <= MAX_RTOL:
        raise ValueError(f"rtol = {rtol:g}: piston fidelity allows rtol up to {MAX_RTOL:g} (looser, the "
                         "chamber pressures ring at the kidneys' edges and the flows come out wrong)")

    lay = model.layout
    p_mean = np.stack([MEAN_VALUE.parameter_vector(
        {**{k: v for k, v in c.parameters.items() if k in MEAN_VALUE.parameter_specs},
         "piston_bank.count": float(model.pistons)}) for c in cases])
    u_mean = u0[:, [lay.input_names.index(name) for name in MEAN_VALUE.input_names]]
    y = initial_states(model, params, steady_states(p_mean, u_mean, rtol, tolerances(rtol)[1], how))
    n, nc = u0.shape
    held_t = np.zeros((n, nc, 1))
    held_n = np.ones((n, nc), dtype=np.int64)
    out = np.empty((n, 2, N_SIGNALS))
    stats = np.zeros((n, N_STATS), dtype=np.int64)
    y_run = np.empty_like(y)
    grid = np.repeat(np.array([[0.0, RUN_IN]]), n, axis=0)
    model.integrator.integrate_batch(y, params, held_t, u0[:, :, None].copy(), held_n, grid, rtol,
                                     atol, np.inf, 10**7, out, stats, y_run, np.ones(n, dtype=np.bool_))
    how[stats[:, 0] != 0] = NOT_CONVERGED
    return y_run
