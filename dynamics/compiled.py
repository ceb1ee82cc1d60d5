"""The compiled model of either fidelity: its layout and kernels, made in one way.

:func:`compiled_model` ``()`` is the mean-value pump, whose right-hand side and Jacobian
are the committed :mod:`dynamics.model` and :mod:`dynamics.model_jacobian` (written by
``python -m dynamics.assemble``); ``compiled_model(N)`` resolves N pistons
(``build_pump(pistons=N)``, :mod:`dynamics.blocks.piston_chamber`), whose two modules are
written on demand the same way:

* ``pump_env_piston_N_model``: the right-hand side, written from the graph by
  :mod:`dynamics.assemble`;
* ``pump_env_piston_N_jacobian``: its exact Jacobian, written by :mod:`dynamics.autodiff`.

Either way the integrator's kernels are :mod:`dynamics.integrator`'s source written once
more with the model's imports ahead of it (:func:`integrator_source`), as
``pump_env_mean_value_integrator`` or ``pump_env_piston_N_integrator``: numba caches no
kernel that takes another kernel as an argument or closes over one (measured with numba
0.68: a closure over a compiled function misses the cache in every new process), so a
model is bound to the integrator by the imports of a module. The written modules are
kept in the kernel cache, in a folder named after the code of the :mod:`dynamics`
sources (:func:`dynamics._jit.sources_hash`), so an edited law never meets a stale file.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import pathlib
import sys
import tempfile

import numba
import numpy as np

from . import assemble, autodiff, integrator
from . import model as mean_model
from . import model_jacobian as mean_jacobian
from ._jit import sources_hash
from .integrator import CONTINUATION_HALVINGS
from .layout import MEAN_VALUE, Layout, piston_layout

#: Default relative tolerance of the compiled integrator at mean-value fidelity (the
#: absolute tolerance follows it, see :func:`tolerances`). The accuracy target it is chosen
#: for, checked by tests/dynamics/test_reference.py: outlet pressure within 0.5 bar RMS and
#: swash angle within 0.1 deg RMS of scipy's Radau at rtol 1e-8, on every built-in scenario
#: and on jammed flight episodes.
RTOL = 5e-4
#: Default relative tolerance at piston fidelity, where the kidneys' edges bound it
#: (:data:`dynamics.fidelity.MAX_RTOL`).
PISTON_RTOL = 1e-4


def default_rtol(layout: Layout = MEAN_VALUE) -> float:
    """The default relative tolerance of ``layout``'s fidelity: :data:`RTOL` at mean-value
    fidelity, :data:`PISTON_RTOL` at piston fidelity."""
    return RTOL if layout is MEAN_VALUE else PISTON_RTOL


def tolerances(rtol: float | None = None, layout: Layout = MEAN_VALUE):
    """The one tolerance policy: relative ``rtol`` (default: :func:`default_rtol`) and
    absolute ``rtol`` x each state's scale (:data:`dynamics.layout.STATE_SCALES`), so
    tightening rtol tightens both."""
    rtol = default_rtol(layout) if rtol is None else rtol
    return float(rtol), (rtol * layout.state_scales).astype(np.float64)


def integrator_source(layout: str, model: str, jacobian: str) -> str:
    """:mod:`dynamics.integrator`'s source bound to a model: ``N_STATES, P, S`` imported
    from module ``layout``; ``evaluate_given``, ``input_values``, ``N_INPUT_VALUES`` and
    ``INPUT_LAW_CHANNELS`` from module ``model``; ``jacobian`` and ``jacobian_given`` from
    module ``jacobian``, ahead of the template's text."""
    template = pathlib.Path(integrator.__file__).read_text(encoding="utf-8")
    return (f'"""Written by dynamics.compiled: dynamics/integrator.py bound to {model}."""\n\n'
            f"from {layout} import N_STATES, P, S\n"
            f"from {model} import INPUT_LAW_CHANNELS, N_INPUT_VALUES, evaluate_given, input_values\n"
            f"from {jacobian} import jacobian, jacobian_given\n\n{template}")


def _folder() -> pathlib.Path:
    """The written modules' folder, in the numba cache and named after the code of the
    :mod:`dynamics` sources (as the cache is, unless ``NUMBA_CACHE_DIR`` is set by hand)."""
    folder = pathlib.Path(numba.config.CACHE_DIR) / f"models-{sources_hash()}"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _written(path: pathlib.Path, make) -> pathlib.Path:
    """``path``, written from ``make()`` unless it holds what was written there: its folder
    is named after the sources' code, so an existing file is today's (a process does not
    generate it again) if its bytes match the SHA-256 recorded beside it when it was
    written (``path.sha256``); a file without its digest, or one changed since, is written
    again. Both are written atomically, through temporary files unique to this process, so
    writers of the same file never mix."""
    digest = path.with_name(path.name + ".sha256")
    if path.exists() and digest.exists() and \
            hashlib.sha256(path.read_bytes()).hexdigest() == digest.read_text().strip():
        return path
    text = make()
    _atomic_write(path, text)
    _atomic_write(digest, hashlib.sha256(text.encode()).hexdigest())
    return path


def _atomic_write(path: pathlib.Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _import(name: str, path: pathlib.Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _piston_modules(pistons: int, stem: str, folder: pathlib.Path):
    """The right-hand side and Jacobian modules of ``pistons`` pistons, written as
    ``folder/<stem>_model.py`` and ``folder/<stem>_jacobian.py``."""
    layout = piston_layout(pistons)
    layout_code = (f"from dynamics.layout import G, N_SIGNALS, piston_layout\n"
                   f"_LAYOUT = piston_layout({pistons})\n"
                   f"P, S, U = _LAYOUT.P, _LAYOUT.S, _LAYOUT.U\n"
                   f"N_STATES = _LAYOUT.n_states")
    header = (f'"""Written by dynamics.compiled from ``dynamics.pump.build_pump(pistons={pistons})``: '
              f'the piston-fidelity right-hand side (see :mod:`dynamics.assemble`)."""')
    model = _import(f"{stem}_model", _written(
        folder / f"{stem}_model.py", lambda: assemble.model_source(layout.assembly, layout_code, header)))
    jac = (f'"""Written by dynamics.compiled: the exact Jacobian of ``{stem}_model.evaluate_given`` '
           f'(:mod:`dynamics.autodiff`)."""\n\nimport math\n\nimport numpy as np\n\n'
           f'from dynamics._jit import jit\nfrom {stem}_model import N_INPUT_VALUES, input_values\n')
    jacobian = _import(f"{stem}_jacobian", _written(
        folder / f"{stem}_jacobian.py",
        lambda: jac + autodiff.jacobian_functions(model.evaluate_given, layout.n_states)))
    return model, jacobian


class CompiledModel:
    """The compiled kernels of one fidelity (``pistons``: None at mean-value fidelity, or
    the piston count): its ``layout``, right-hand side ``evaluate`` and ``jacobian``, and
    the integrator's kernels bound to them (:mod:`dynamics.integrator`: ``integrate``,
    ``physical``, ``newton_steady_state``, ``continue_steady_state``, ``lu_factor``,
    ``lu_solve``), with the batch drivers :meth:`integrate_batch` and
    :meth:`continue_steady_states`, which take a batch of one in the calling thread."""

    def __init__(self, pistons: int | None = None):
        self.pistons = pistons
        folder = _folder()
        if pistons is None:
            self.layout, stem, rhs, jac = MEAN_VALUE, "pump_env_mean_value", mean_model, mean_jacobian
            names = ("dynamics.layout", rhs.__name__, jac.__name__)
        else:
            self.layout = piston_layout(pistons)  # checks the count
            stem = f"pump_env_piston_{pistons}"
            rhs, jac = _piston_modules(pistons, stem, folder)
            names = (rhs.__name__, rhs.__name__, jac.__name__)  # the written model binds its layout
        kernels = _import(f"{stem}_integrator", _written(
            folder / f"{stem}_integrator.py", lambda: integrator_source(*names)))
        self.evaluate, self.jacobian = rhs.evaluate, jac.jacobian
        self.integrate, self.physical = kernels.integrate, kernels.physical
        self.newton_steady_state = kernels.newton_steady_state
        self.continue_steady_state = kernels.continue_steady_state
        self._continue_steady_states = kernels.continue_steady_states
        self.lu_factor, self.lu_solve = kernels.lu_factor, kernels.lu_solve
        self._integrate_batch = kernels.integrate_batch

    def integrate_batch(self, y0, p, in_t, in_v, in_n, t_out, rtol, atol, h_max, max_steps, out, stats,
                        y_end, active) -> None:
        """:func:`dynamics.integrator.integrate_batch`: every member of a batch (leading
        axis) integrated by ``integrate``, spread over threads; a batch of one in this
        thread, with no thread start-up (the same bits: the same function integrates it)."""
        if y0.shape[0] != 1:
            self._integrate_batch(y0, p, in_t, in_v, in_n, t_out, rtol, atol, h_max, max_steps, out, stats,
                                  y_end, active)
        elif active[0]:
            self.integrate(y0[0], p[0], in_t[0], in_v[0], in_n[0], t_out[0], rtol, atol, h_max, max_steps,
                           out[0], stats[0], y_end[0])

    def continue_steady_states(self, y, p_from, u_from, p_to, u_to, atol, res) -> None:
        """:func:`dynamics.integrator.continue_steady_states`: each member's equilibrium
        continued from one (``p_from``, ``u_from``), spread over threads; a batch of one
        in this thread (the same bits: the same function continues it)."""
        if y.shape[0] != 1:
            self._continue_steady_states(y, p_from, u_from, p_to, u_to, atol, res)
        else:
            res[0] = self.continue_steady_state(y[0], p_from, u_from, p_to[0], u_to[0], atol,
                                                CONTINUATION_HALVINGS)


@functools.lru_cache(maxsize=None)
def compiled_model(pistons: int | None = None) -> CompiledModel:
    """The compiled model at mean-value fidelity (``pistons`` None) or with ``pistons``
    pistons (5..13): written once per process and code, compiled once per machine and code."""
    return CompiledModel(pistons)
