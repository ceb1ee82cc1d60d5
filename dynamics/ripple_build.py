"""Building ripple fidelity's table (:mod:`dynamics.ripple`) from the piston model:
placing each node, simulating it at both fidelities, fitting its bank orders, and the
cache that keeps built tables on disk.
"""

from __future__ import annotations

import hashlib
import json
import pathlib

import numpy as np

from . import signals as sg
from ._jit import CACHE_BASE, sources_hash
from .compiled import tolerances
from .equilibrium import NOT_CONVERGED, steady_states
from .fidelity import RUN_IN
from .layout import MEAN_VALUE, input_default
from .ripple import DEFAULT_GRID, ORDERS, SIGNALS, VISCOSITY_SCALED, RippleGrid, RippleTable, fit_orders
from .simulator import Case, simulate_batch

#: Output samples per pitch of a node's runs, and the whole revolutions fitted.
SAMPLES_PER_PITCH = 40
REVOLUTIONS = 2
#: A node's compensator set above its pressure by this much [Pa] puts its swash on the stop.
STOP_MARGIN = 20e5
#: Its relief valve's preload scaled by this, so that no node above the relief's cracking
#: pressure vents through it (a node is a steady state of the pump, not of its protection).
RELIEF_SCALE = 2.0


#: Parameters a node sets itself (:func:`node_settings`): a pump's own values of these do
#: not shape its table.
NODE_PARAMETERS = ("compensator.spring.preload", "load_circuit.valve.area", "relief.spring.preload")


def _nodes_at(nodes: np.ndarray, preload: np.ndarray, log_area: np.ndarray, pump: dict):
    """Mean-value (parameters, inputs) of ``nodes`` (n, 4) of the pump with parameter
    overrides ``pump``, with compensator preloads [N] and effective valve areas
    exp(log_area) [m²] (an area above the valve's own is given by enlarging the valve,
    the opening held at 1)."""
    lay = MEAN_VALUE
    n = nodes.shape[0]
    base = lay.parameter_vector(pump)
    valve = lay.parameter_specs["load_circuit.valve.area"].default
    params = np.repeat(base[None, :], n, axis=0)
    area = np.exp(log_area)
    params[:, lay.P.compensator_spring_preload] = preload
    params[:, lay.P.load_circuit_valve_area] = np.maximum(valve, area)
    params[:, lay.P.relief_spring_preload] = RELIEF_SCALE * lay.parameter_specs["relief.spring.preload"].default
    params = np.stack([lay.with_derived(p) for p in params])
    u = np.array([[input_default(name) for name in lay.input_names]] * n, dtype=np.float64)
    u[:, lay.U.load_circuit_opening] = area / np.maximum(valve, area)
    u[:, lay.U.shaft_speed] = nodes[:, 2]
    u[:, lay.U.fluid_temperature] = nodes[:, 3]
    return params, u


def _steady(nodes, preload, log_area, pump):
    """(outlet pressure [Pa], swash angle [rad]) of the mean-value equilibria, and how
    each was found."""
    lay = MEAN_VALUE
    params, u = _nodes_at(nodes, preload, log_area, pump)
    rtol, atol = tolerances()
    how = np.empty(nodes.shape[0], dtype=np.int64)
    y = steady_states(params, u, rtol, atol, how)
    return np.stack([y[:, lay.S.outlet_pressure], y[:, lay.S.swashplate_angle]], axis=1), how


def node_settings(nodes: np.ndarray, pump: dict | None = None, iterations: int = 60, tolerance: float = 1e-5):
    """The compensator spring preload [N] and effective loading-valve area [m²] that put
    the equilibrium of the mean-value pump (parameter overrides ``pump``) at each node's pressure and swash angle, and whether
    each node was reached (relative errors under ``tolerance``).

    A fixed-point iteration on the two loops' own gains: on the compensator's plateau the
    outlet pressure follows the preload over the sensing area, and the swash angle the
    flow the valve passes, near proportional to its area; the coupling between them is
    weak, so each unknown is corrected by its own error (Newton's method on the coupled
    pair overshoots where the swash nears its stop). A node's swash angle at or above the
    stop is met by a compensator set :data:`STOP_MARGIN` above the node's pressure, the
    area alone solving for the pressure (there p rises as the area's inverse square)."""
    lay = MEAN_VALUE
    nodes = np.asarray(nodes, dtype=np.float64)
    pump = pump or {}
    sensing = lay.parameter_vector(pump)[lay.P.compensator_sensing_area]
    high = lay.parameter_specs["compensator.spring.preload"].high
    stop = lay.parameter_specs["swashplate.max_angle"].default
    on_stop = nodes[:, 1] >= stop
    preload = np.clip((nodes[:, 0] + np.where(on_stop, STOP_MARGIN, 0.0)) * sensing - 0.1 * sensing * 1e7, 0.0, high)
    valve = lay.parameter_specs["load_circuit.valve.area"].default
    log_area = np.log(valve * np.clip(nodes[:, 1] / stop, 0.02, 1.0) * np.sqrt(160e5 / nodes[:, 0]))
    p_err, a_err = np.full(nodes.shape[0], np.inf), np.zeros(nodes.shape[0])
    how = np.zeros(nodes.shape[0], dtype=np.int64)
    active = np.ones(nodes.shape[0], dtype=bool)  # not yet within tolerance: iterated
    for _ in range(iterations):
        i = np.flatnonzero(active)
        got, how[i] = _steady(nodes[i], preload[i], log_area[i], pump)
        p_err[i] = got[:, 0] / nodes[i, 0] - 1.0
        a_err[i] = np.where(on_stop[i], 0.0, got[:, 1] / nodes[i, 1] - 1.0)
        active[i] = (np.abs(p_err[i]) >= tolerance) | (np.abs(a_err[i]) >= tolerance)
        if not active.any():
            break
        i = np.flatnonzero(active)
        preload[i] = np.where(on_stop[i], preload[i], np.clip(preload[i] - p_err[i] * nodes[i, 0] * sensing, 0.0, high))
        log_area[i] += np.clip(np.where(on_stop[i], 0.5 * p_err[i], -a_err[i]), -0.5, 0.5)
    return preload, np.exp(log_area), ~active & (how != NOT_CONVERGED)


def node_cases(nodes: np.ndarray, preload: np.ndarray, area: np.ndarray, pistons: int, piston: bool,
               pump: dict | None = None) -> list[Case]:
    """One held-input case per node at its :func:`node_settings`, of the ``pistons``
    pump with parameter overrides ``pump``, at piston fidelity (``piston``) or mean-value:
    :data:`REVOLUTIONS` revolutions of its speed, sampled :data:`SAMPLES_PER_PITCH` times
    a pitch."""
    lay = MEAN_VALUE
    valve = lay.parameter_specs["load_circuit.valve.area"].default
    relief = RELIEF_SCALE * lay.parameter_specs["relief.spring.preload"].default
    out = []
    for (_, _, speed, temp), pre, a in zip(nodes, preload, area):
        revolution = 2 * np.pi / speed
        rate = SAMPLES_PER_PITCH * pistons / revolution
        params = {**(pump or {}), "piston_bank.count": float(pistons), "compensator.spring.preload": float(pre),
                  "load_circuit.valve.area": float(max(valve, a)), "relief.spring.preload": relief}
        out.append(Case(duration=REVOLUTIONS * revolution, output_rate=rate, pistons=pistons if piston else None,
                        parameters=params,
                        inputs={"load_circuit.opening": sg.constant(float(a / max(valve, a))),
                                "shaft.speed": sg.constant(float(speed)),
                                "fluid.temperature": sg.constant(float(temp))}))
    return out


def node_coefficients(nodes: np.ndarray, pistons: int, pump: dict | None = None, piston_pump: dict | None = None,
                      harmonic: int | None = None, orders: int = ORDERS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per node: the coefficients (len(SIGNALS), 2·orders + 1) of the piston run's
    deviation from the mean-value equilibrium at the node's settings, whether the node was
    reached and both runs succeeded, and the oil's dynamic viscosity there [Pa s].

    The settings and the mean-value run are of the ``pistons`` pump with parameter
    overrides ``pump``; the piston run's overrides are ``piston_pump`` (default ``pump``:
    one worn piston's table, :mod:`dynamics.ripple_wear`, runs a pump whose pistons
    differ against the mean-value pump of their average). The orders are multiples of
    ``harmonic`` times the shaft's frequency (default ``pistons``: the bank's). Nodes of
    one speed are simulated as one batch."""
    nodes = np.asarray(nodes, dtype=np.float64)
    harmonic = pistons if harmonic is None else harmonic
    coef = np.full((nodes.shape[0], len(SIGNALS), 2 * orders + 1), np.nan)
    good = np.zeros(nodes.shape[0], dtype=bool)
    viscosity = np.full(nodes.shape[0], np.nan)
    for speed in np.unique(nodes[:, 2]):
        at_speed = np.flatnonzero(nodes[:, 2] == speed)
        mean_pump = {**(pump or {}), "piston_bank.count": float(pistons)}
        preload, area, reached = node_settings(nodes[at_speed], mean_pump)
        idx = at_speed[reached]  # an unreachable node is not simulated (it may be a dead-headed pump)
        settings = (nodes[idx], preload[reached], area[reached], pistons)
        piston = simulate_batch(node_cases(*settings, True, pump if piston_pump is None else piston_pump))
        mean = simulate_batch(node_cases(*settings, False, pump))
        for j, i in enumerate(idx):
            good[i] = piston[j].ok and mean[j].ok
            viscosity[i] = mean[j]["viscosity"][0]
            theta = speed * (RUN_IN + piston[j].t[:-1])  # whole revolutions: the last sample repeats the first
            for s, name in enumerate(SIGNALS):
                coef[i, s] = fit_orders(theta, piston[j][name][:-1] - mean[j][name][0], harmonic, orders)
    return coef, good, viscosity


def shaping(pump: dict | None) -> dict[str, float]:
    """The parameter overrides of ``pump`` that shape its table: all but the piston
    count (the table's own) and :data:`NODE_PARAMETERS`, by name."""
    return {k: float(v) for k, v in sorted((pump or {}).items())
            if k not in NODE_PARAMETERS and k != "piston_bank.count"}


def model_code() -> str:
    """16 hex digits over the code of every source of :mod:`dynamics` but
    :mod:`dynamics.ripple` (how a table is read shapes no table; its orders, signals and
    scaling are in the key themselves) and :mod:`dynamics.ripple_wear` (the wear table's
    build): :func:`dynamics._jit.sources_hash`, blind to comments and docstrings."""
    return sources_hash(exclude=("ripple.py", "ripple_wear.py"))


def table_key(pistons: int, grid: RippleGrid, pump: dict | None = None, code: str | None = None) -> str:
    """16 hex digits naming a table: the code that builds it (``code``, default
    :func:`model_code`: an edit that changes a law or the build builds a new table, one
    of a comment or docstring does not), the piston count, the parameters that shape it
    (:func:`shaping`), the grid, the orders and the signals."""
    what = [model_code() if code is None else code, pistons, shaping(pump), [list(a) for a in grid.axes()],
            ORDERS, list(SIGNALS), list(VISCOSITY_SCALED)]
    return hashlib.sha256(json.dumps(what).encode()).hexdigest()[:16]


def _speed_coefficients(args):
    """:func:`node_coefficients` of one speed's nodes (a worker's share of a build)."""
    return node_coefficients(*args)


def grid_coefficients(grid: RippleGrid, pistons: int, variants: list[tuple[dict | None, dict | None]],
                      harmonic: int | None = None, orders: int = ORDERS, workers: int = 1,
                      progress=None) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`node_coefficients` on every node of ``grid``, for each of ``variants`` (a
    ``pump`` and ``piston_pump`` pair of overrides), one speed of the grid at a time,
    ``workers`` processes side by side; ``progress`` (a callable taking a count of nodes
    done) is told after each speed. Per variant: the coefficients (grid's shape,
    len(SIGNALS), 2·orders + 1) and the viscosity [Pa s] (grid's shape). A node that could
    not be placed or simulated takes the values of the nearest good node along the swash
    axis (the only axis with unreachable nodes: a swash angle short of what the leakage
    alone draws)."""
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers = {workers!r}: give a whole number of processes, at least 1")
    shape = tuple(len(a) for a in grid.axes())
    nodes = grid.nodes()
    groups = [np.flatnonzero(nodes[:, 2] == w) for w in grid.speeds]
    jobs = [(nodes[g], pistons, pump, piston_pump, harmonic, orders) for pump, piston_pump in variants for g in groups]
    if workers == 1:
        results = map(_speed_coefficients, jobs)
    else:
        import concurrent.futures
        import multiprocessing

        pool = concurrent.futures.ProcessPoolExecutor(min(workers, len(jobs)), multiprocessing.get_context("spawn"))
        results = pool.map(_speed_coefficients, jobs)
    out = []
    try:
        for _ in variants:
            coef = np.empty((nodes.shape[0], len(SIGNALS), 2 * orders + 1))
            good = np.empty(nodes.shape[0], dtype=bool)
            viscosity = np.empty(nodes.shape[0])
            for g, (c, ok, mu) in zip(groups, results):
                coef[g], good[g], viscosity[g] = c, ok, mu
                if progress is not None:
                    progress(g.size)
            out.append(_fill_unreached(grid, coef.reshape(shape + coef.shape[1:]), viscosity.reshape(shape),
                                       good.reshape(shape)))
    finally:
        if workers > 1:
            pool.shutdown(cancel_futures=True)
    return out


def _fill_unreached(grid: RippleGrid, coef: np.ndarray, viscosity: np.ndarray, good: np.ndarray):
    """Each unreached node takes the values of the nearest reached one along the swash
    axis; a pressure none of whose swash nodes was reached (a pump too worn to hold it at
    that speed and temperature: a wear table's), those of the nearest pressure that has
    them."""
    shape = good.shape
    for k, m in np.ndindex(shape[2], shape[3]):
        rows = np.flatnonzero(good[:, :, k, m].any(axis=1))
        if not rows.size:
            raise RuntimeError(f"ripple grid: no node reached at {grid.speeds[k]:g} rad/s, "
                               f"{grid.temperatures[m]:g} °C")
        for i in range(shape[0]):
            src = rows[np.argmin(np.abs(rows - i))]
            ok = np.flatnonzero(good[src, :, k, m])
            for j in range(shape[1]):
                if src != i or not good[i, j, k, m]:
                    near = ok[np.argmin(np.abs(ok - j))]
                    coef[i, j, k, m], viscosity[i, j, k, m] = coef[src, near, k, m], viscosity[src, near, k, m]
    return coef, viscosity


def build_table(pistons: int, grid: RippleGrid = DEFAULT_GRID, pump: dict | None = None, workers: int = 1,
                progress=None) -> RippleTable:
    """The table of ``grid`` for the ``pistons`` pump with parameter overrides ``pump``,
    by :func:`grid_coefficients` (``workers`` processes; ``progress`` told the nodes
    done), the signals of :data:`VISCOSITY_SCALED` times the viscosity."""
    [(coef, viscosity)] = grid_coefficients(grid, pistons, [(pump, None)], workers=workers, progress=progress)
    for s, name in enumerate(SIGNALS):
        if name in VISCOSITY_SCALED:
            coef[..., s, :] *= viscosity[..., None]
    return RippleTable(grid, pistons, coef, table_key(pistons, grid, pump))


#: Tables built in this process, by key.
_LOADED: dict[str, RippleTable] = {}


def table_path(key: str) -> pathlib.Path:
    """Where the table of ``key`` is kept: ``ripple/KEY.npz`` under the cache folder
    (``PUMP_ENV_CACHE``, default ``~/.cache/pump-env``)."""
    return CACHE_BASE / "ripple" / f"{key}.npz"


def table_for(pistons: int, pump: dict | None = None, grid: RippleGrid | None = None, workers: int = 1,
              progress: bool = True) -> RippleTable:
    """The ripple table of the ``pistons`` pump with parameter overrides ``pump`` on
    ``grid`` (default :data:`DEFAULT_GRID`): from this process, else from its file in the
    cache (:func:`table_path`), else built (:func:`build_table`, with a progress bar
    unless ``progress`` is False) and written there. The key (:func:`table_key`) changes
    with anything that shapes the table, so a table is never used stale."""
    grid = DEFAULT_GRID if grid is None else grid
    key = table_key(pistons, grid, pump)
    if key not in _LOADED:
        nodes = int(np.prod([len(a) for a in grid.axes()]))
        _LOADED[key] = cached(table_path(key), key, RippleTable.load,
                              lambda tick: build_table(pistons, grid, pump, workers, tick),
                              nodes, f"ripple table, {pistons} pistons", progress)
    return _LOADED[key]


def cached(path: pathlib.Path, key: str, load, build, total: int, what: str, progress: bool):
    """A table (anything with ``key`` and ``save``) read from ``path`` by ``load``, else
    ``build(tick)`` (told each node done, ``total`` in all, on a progress bar labelled
    ``what`` unless ``progress`` is False) and written there; a file holding another
    key's table is refused."""
    if path.is_file():
        table = load(path)
        if table.key != key:
            raise ValueError(f"{path}: holds the table {table.key}, not {key}; delete the file to rebuild it")
        return table
    from tqdm.auto import tqdm

    with tqdm(total=total, desc=what, unit="node", disable=not progress) as bar:
        table = build(bar.update)
    path.parent.mkdir(parents=True, exist_ok=True)
    table.save(path)
    return table
