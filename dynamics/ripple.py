"""Ripple fidelity's table: the piston model's periodic deviation from the mean-value
model, tabulated over operating points and synthesised onto a mean-value run.

At a steady operating point the piston-resolved pump (:mod:`dynamics.fidelity`) settles
on a periodic state: each signal repeats every pitch 2π/N of the shaft angle θ (N
pistons, all alike), around a mean a little off the mean-value equilibrium of the same
inputs (the cycle average of the square-root port laws is not the law of the averages).
So, with s the mean-value equilibrium's signal,

    x(θ) − s = c₀ + Σₖ [aₖ cos(kNθ) + bₖ sin(kNθ)],   k = 1 .. :data:`ORDERS`,

fitted by least squares to the piston run over whole revolutions (:func:`fit_orders`).
Eight bank orders leave under 3 % of the ripple's RMS in every synthesised signal on the
points measured (four leave up to 26 % of the swash angle's at the stop): the valve
plate's transitions make the waveforms sharp.

The coefficients depend on the operating point: on the outlet pressure (the
pre-compression and port flows; at rated speed the outlet pressure's N·f line goes from
1.9 to 3.0 bar between 117 and 211 bar), the swash angle (the kinematic flow ripple), the
shaft speed (N·f against the outlet line's modes: at 0.8 of rated speed the same line is
four times larger) and the oil temperature (the films' leakage). The table
(:class:`RippleTable`) holds them on a grid of those four (:class:`RippleGrid`); each
node is a steady state of the mean-value pump placed at the node's pressure and swash
angle by the compensator's spring preload and the loading valve's area
(:func:`node_settings`: the ripple reaches the load through the outlet line, whose
impedance at N·f is far below the valve's resistance, so the valve's size barely shapes
it), simulated at piston fidelity from its periodic state (:func:`build_table`).

Synthesis (:func:`synthesise`) reads the table at the mean-value run's own pressure,
swash angle, speed and temperature (multilinear, clamped at the grid's edges) and adds
the series at the shaft angle integrated from the speed, θ(t) = ω(0)·RUN_IN + ∫ω dt,
the angle a piston-fidelity run has after its run-in (:data:`dynamics.fidelity.RUN_IN`,
from θ = 0 with the t = 0 inputs held). Jams and other fast transients follow the
mean-value model: the table knows periodic states only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import pathlib

import numpy as np

from . import signals as sg
from ._jit import CACHE_BASE, jit, sources_hash
from .blocks.shaft import RATED_SPEED
from .compiled import tolerances
from .equilibrium import NOT_CONVERGED, steady_states
from .fidelity import RUN_IN
from .layout import MEAN_VALUE, input_default
from .simulator import Case, simulate_batch

#: Bank orders kept (harmonics of N·f).
ORDERS = 8
#: Signals given the piston ripple: the sensors' (outlet and case pressure, case drain),
#: the laboratory's (swash angle, spool position, control pressure), delivered flow and
#: shaft torque. The others stay the mean-value model's.
SIGNALS = ("p_out", "p_case", "q_case", "q_out", "torque", "swash_angle", "x_spool", "p_control")
#: Signals whose ripple the table holds times the oil's dynamic viscosity [Pa s] (and
#: synthesis divides by the run's): the case drain's flow passes the drain's laminar
#: resistance, so its ripple goes as the case pressure's over the viscosity, which varies
#: sixfold between 0 and 40 °C; scaled, it interpolates between temperature nodes as the
#: case pressure's does (unscaled, 45 % of the ripple's RMS was left between nodes 40 °C
#: apart; scaled, 21 %).
VISCOSITY_SCALED = ("q_case",)
#: Output samples per pitch of a node's piston run, and whole revolutions fitted.
SAMPLES_PER_PITCH = 40
REVOLUTIONS = 2
#: A node's compensator set above its pressure by this much [Pa] puts its swash on the stop.
STOP_MARGIN = 20e5
#: Its relief valve's preload scaled by this, so that no node above the relief's cracking
#: pressure vents through it (a node is a steady state of the pump, not of its protection).
RELIEF_SCALE = 2.0


@dataclasses.dataclass(frozen=True)
class RippleGrid:
    """The table's axes: outlet pressures [Pa], swash angles [rad] (a value at or above
    the swash stop means a node on the stop), shaft speeds [rad/s], oil temperatures [°C];
    each ascending."""

    pressures: tuple[float, ...]
    swash_angles: tuple[float, ...]
    speeds: tuple[float, ...]
    temperatures: tuple[float, ...]

    def __post_init__(self):
        for name in ("pressures", "swash_angles", "speeds", "temperatures"):
            axis = np.asarray(getattr(self, name), dtype=np.float64)
            if axis.ndim != 1 or axis.size < 1 or not np.all(np.isfinite(axis)) or np.any(np.diff(axis) <= 0):
                raise ValueError(f"ripple grid {name} = {getattr(self, name)!r}: give finite values, ascending")

    def axes(self) -> tuple[np.ndarray, ...]:
        return tuple(np.asarray(getattr(self, n), dtype=np.float64)
                     for n in ("pressures", "swash_angles", "speeds", "temperatures"))

    def nodes(self) -> np.ndarray:
        """Every node's (pressure, swash angle, speed, temperature), (n, 4), in C order."""
        return np.stack([g.ravel() for g in np.meshgrid(*self.axes(), indexing="ij")], axis=1)


#: The default grid: pressures from 80 bar to above the relief's cracking pressure, denser
#: around the compensator's plateau; swash angles from near dead-head to the stop; speeds
#: over the governor's band and beyond; the oil's range.
DEFAULT_GRID = RippleGrid(
    pressures=tuple(p * 1e5 for p in (80.0, 120.0, 145.0, 160.0, 175.0, 200.0, 240.0)),
    swash_angles=(0.01, 0.04, 0.08, 0.13, 0.19, 0.25, 0.3),
    speeds=tuple(f * RATED_SPEED for f in (0.9, 0.96, 0.98, 1.0, 1.02, 1.04, 1.1)),
    temperatures=(-40.0, -20.0, 0.0, 20.0, 40.0, 60.0, 80.0, 100.0, 120.0),
)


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


def fit_orders(theta: np.ndarray, deviation: np.ndarray, pistons: int, orders: int = ORDERS) -> np.ndarray:
    """Least-squares coefficients (2·orders + 1,) of ``deviation`` over shaft angles
    ``theta`` [rad]: c₀, then aₖ, bₖ of cos(kNθ), sin(kNθ) for k = 1 .. orders."""
    basis = np.empty((theta.size, 2 * orders + 1))
    basis[:, 0] = 1.0
    for k in range(1, orders + 1):
        basis[:, 2 * k - 1] = np.cos(k * pistons * theta)
        basis[:, 2 * k] = np.sin(k * pistons * theta)
    return np.linalg.lstsq(basis, deviation, rcond=None)[0]


def node_coefficients(nodes: np.ndarray, pistons: int, pump: dict | None = None,
                      progress=None) -> tuple[np.ndarray, np.ndarray]:
    """Per node: the coefficients (len(SIGNALS), 2·ORDERS + 1) of the piston run's
    deviation from the mean-value equilibrium at the node's settings (the ``pistons``
    pump with parameter overrides ``pump``), and whether the node
    was reached and both runs succeeded. Nodes of one speed are simulated as one batch;
    ``progress`` (a callable taking a count of nodes done) is told after each batch."""
    nodes = np.asarray(nodes, dtype=np.float64)
    coef = np.full((nodes.shape[0], len(SIGNALS), 2 * ORDERS + 1), np.nan)
    good = np.zeros(nodes.shape[0], dtype=bool)
    for speed in np.unique(nodes[:, 2]):
        at_speed = np.flatnonzero(nodes[:, 2] == speed)
        mean_pump = {**(pump or {}), "piston_bank.count": float(pistons)}
        preload, area, reached = node_settings(nodes[at_speed], mean_pump)
        idx = at_speed[reached]  # an unreachable node is not simulated (it may be a dead-headed pump)
        settings = (nodes[idx], preload[reached], area[reached], pistons)
        piston = simulate_batch(node_cases(*settings, True, pump))
        mean = simulate_batch(node_cases(*settings, False, pump))
        for j, i in enumerate(idx):
            good[i] = piston[j].ok and mean[j].ok
            theta = speed * (RUN_IN + piston[j].t[:-1])  # whole revolutions: the last sample repeats the first
            for s, name in enumerate(SIGNALS):
                equilibrium = mean[j][name][0]
                coef[i, s] = fit_orders(theta, piston[j][name][:-1] - equilibrium, pistons)
                if name in VISCOSITY_SCALED:
                    coef[i, s] *= mean[j]["viscosity"][0]
        if progress is not None:
            progress(at_speed.size)
    return coef, good


@dataclasses.dataclass
class RippleTable:
    """Coefficients (pressures, swash angles, speeds, temperatures, len(SIGNALS),
    2·ORDERS + 1) of the piston model's deviation from the mean-value one on ``grid``, for
    a pump of ``pistons``; ``key`` names what built it (:func:`table_key`)."""

    grid: RippleGrid
    pistons: int
    coefficients: np.ndarray
    key: str

    def at(self, pressure, swash, speed, temperature) -> np.ndarray:
        """The coefficients (n, len(SIGNALS), 2·ORDERS + 1) at operating points (each
        (n,)): multilinear between the grid's nodes, clamped at its edges."""
        points = np.stack(np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in
                                                (pressure, swash, speed, temperature))), axis=1)
        out = np.empty((points.shape[0],) + self.coefficients.shape[4:])
        _interpolate(self.coefficients, *self.grid.axes(), points, out)
        return out

    def save(self, path) -> None:
        """Write the table as plain arrays (npz, no pickles) to exactly ``path``, atomically."""
        path = pathlib.Path(path)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npz")
        try:
            np.savez(tmp, coefficients=self.coefficients, pistons=np.int64(self.pistons), key=np.str_(self.key),
                     orders=np.int64(ORDERS), signals=np.array(SIGNALS),
                     viscosity_scaled=np.array(VISCOSITY_SCALED), **dict(zip(
                         ("pressures", "swash_angles", "speeds", "temperatures"), self.grid.axes())))
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)

    @classmethod
    def load(cls, path) -> "RippleTable":
        """A table written by :meth:`save`; refuses a file of other signals or orders."""
        with np.load(path, allow_pickle=False) as f:
            if int(f["orders"]) != ORDERS or tuple(str(s) for s in f["signals"]) != SIGNALS or \
                    tuple(str(s) for s in f["viscosity_scaled"]) != VISCOSITY_SCALED:
                raise ValueError(f"{path}: a ripple table of other signals or orders than this version's")
            grid = RippleGrid(*(tuple(float(v) for v in f[n])
                                for n in ("pressures", "swash_angles", "speeds", "temperatures")))
            coef = np.array(f["coefficients"], dtype=np.float64)
            table = cls(grid, int(f["pistons"]), coef, str(f["key"]))
        expected = tuple(len(a) for a in grid.axes()) + (len(SIGNALS), 2 * ORDERS + 1)
        if coef.shape != expected or not np.all(np.isfinite(coef)):
            raise ValueError(f"{path}: coefficients of shape {coef.shape} (expected {expected}) or not finite")
        return table


def shaping(pump: dict | None) -> dict[str, float]:
    """The parameter overrides of ``pump`` that shape its table: all but the piston
    count (the table's own) and :data:`NODE_PARAMETERS`, by name."""
    return {k: float(v) for k, v in sorted((pump or {}).items())
            if k not in NODE_PARAMETERS and k != "piston_bank.count"}


def table_key(pistons: int, grid: RippleGrid, pump: dict | None = None, code: str | None = None) -> str:
    """16 hex digits naming a table: the code of :mod:`dynamics` (``code``, default
    :func:`dynamics._jit.sources_hash`, as the compiled kernels are keyed: an edit that
    changes any law builds a new table, one of a comment or docstring does not), the
    piston count, the parameters that shape it (:func:`shaping`), the grid, the orders
    and the signals."""
    what = [sources_hash() if code is None else code, pistons, shaping(pump), [list(a) for a in grid.axes()],
            ORDERS, list(SIGNALS), list(VISCOSITY_SCALED)]
    return hashlib.sha256(json.dumps(what).encode()).hexdigest()[:16]


def _speed_coefficients(args):
    """:func:`node_coefficients` of one speed's nodes (a worker's share of a build)."""
    nodes, pistons, pump = args
    return node_coefficients(nodes, pistons, pump)


def build_table(pistons: int, grid: RippleGrid = DEFAULT_GRID, pump: dict | None = None, workers: int = 1,
                progress=None) -> RippleTable:
    """The table of ``grid`` for the ``pistons`` pump with parameter overrides ``pump``,
    by :func:`node_coefficients`, one speed of the grid at a time, ``workers`` processes
    side by side; ``progress`` (a callable taking a count of nodes done) is told after
    each speed. A node that could not be placed or simulated takes the coefficients of the
    nearest good node along the swash axis (the only axis with unreachable nodes: a swash
    angle short of what the leakage alone draws)."""
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers = {workers!r}: give a whole number of processes, at least 1")
    shape = tuple(len(a) for a in grid.axes())
    nodes = grid.nodes()
    groups = [np.flatnonzero(nodes[:, 2] == w) for w in grid.speeds]
    jobs = [(nodes[g], pistons, pump) for g in groups]
    coef = np.empty((nodes.shape[0], len(SIGNALS), 2 * ORDERS + 1))
    good = np.empty(nodes.shape[0], dtype=bool)
    if workers == 1:
        results = map(_speed_coefficients, jobs)
    else:
        import concurrent.futures
        import multiprocessing

        pool = concurrent.futures.ProcessPoolExecutor(min(workers, len(jobs)), multiprocessing.get_context("spawn"))
        results = pool.map(_speed_coefficients, jobs)
    try:
        for g, (c, ok) in zip(groups, results):
            coef[g], good[g] = c, ok
            if progress is not None:
                progress(g.size)
    finally:
        if workers > 1:
            pool.shutdown(cancel_futures=True)
    coef = coef.reshape(shape + coef.shape[1:])
    good = good.reshape(shape)
    for i, k, m in np.ndindex(shape[0], shape[2], shape[3]):
        row = good[i, :, k, m]
        if not row.any():
            raise RuntimeError(f"ripple grid: no swash node reached at {grid.pressures[i] / 1e5:g} bar, "
                               f"{grid.speeds[k]:g} rad/s, {grid.temperatures[m]:g} °C")
        ok = np.flatnonzero(row)
        for j in np.flatnonzero(~row):
            coef[i, j, k, m] = coef[i, ok[np.argmin(np.abs(ok - j))], k, m]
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
    if key in _LOADED:
        return _LOADED[key]
    path = table_path(key)
    if path.is_file():
        table = RippleTable.load(path)
        if table.key != key:
            raise ValueError(f"{path}: holds the table {table.key}, not {key}; delete the file to rebuild it")
    else:
        from tqdm.auto import tqdm

        nodes = int(np.prod([len(a) for a in grid.axes()]))
        with tqdm(total=nodes, desc=f"ripple table, {pistons} pistons", unit="node", disable=not progress) as bar:
            table = build_table(pistons, grid, pump, workers, bar.update)
        path.parent.mkdir(parents=True, exist_ok=True)
        table.save(path)
    _LOADED[key] = table
    return table


@jit
def _interpolate(coef, p_axis, a_axis, w_axis, t_axis, points, out):
    """Multilinear interpolation of ``coef`` (the four axes, then the coefficients) at each
    row of ``points`` (n, 4), clamped at the axes' ends, into ``out`` (n, ...)."""
    axes = (p_axis, a_axis, w_axis, t_axis)
    lo = np.empty(4, dtype=np.int64)
    frac = np.empty(4)
    for r in range(points.shape[0]):
        for d in range(4):
            axis = axes[d]
            x = min(max(points[r, d], axis[0]), axis[-1])
            j = 0
            while j + 2 < axis.size and axis[j + 1] <= x:
                j += 1
            if axis.size == 1:
                lo[d], frac[d] = 0, 0.0
            else:
                lo[d], frac[d] = j, (x - axis[j]) / (axis[j + 1] - axis[j])
        out[r] = 0.0
        for corner in range(16):
            weight = 1.0
            idx = np.empty(4, dtype=np.int64)
            for d in range(4):
                up = (corner >> d) & 1
                weight *= frac[d] if up else 1.0 - frac[d]
                idx[d] = lo[d] + up if axes[d].size > 1 else 0
            if weight != 0.0:
                out[r] += weight * coef[idx[0], idx[1], idx[2], idx[3]]


@jit
def _series(coef, theta, pistons, out):
    """Each row's series c₀ + Σ aₖ cos(kNθ) + bₖ sin(kNθ) for every signal: ``coef`` (n,
    signals, 2·orders + 1), ``theta`` (n,) [rad], into ``out`` (n, signals)."""
    orders = (coef.shape[2] - 1) // 2
    for r in range(coef.shape[0]):
        c1, s1 = np.cos(pistons * theta[r]), np.sin(pistons * theta[r])
        for s in range(coef.shape[1]):
            c, sn = c1, s1
            acc = coef[r, s, 0]
            for k in range(1, orders + 1):
                acc += coef[r, s, 2 * k - 1] * c + coef[r, s, 2 * k] * sn
                c, sn = c * c1 - sn * s1, sn * c1 + c * s1
            out[r, s] = acc


def shaft_angle(t: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """The shaft angle [rad] at times ``t`` [s] of a run whose shaft turns at ``speed``
    [rad/s] (trapezoidal integral), from the angle a piston-fidelity run has at t = 0:
    ω(0)·RUN_IN after its run-in from θ = 0."""
    steps = np.diff(t) * 0.5 * (speed[1:] + speed[:-1])
    return speed[0] * RUN_IN + np.concatenate([[0.0], np.cumsum(steps)])


def synthesise(table: RippleTable, t: np.ndarray, signals: dict[str, np.ndarray], stride: int = 1) -> dict:
    """``signals`` of a mean-value run on times ``t`` [s] (each (n,), SI; ``speed``,
    ``p_out``, ``swash_angle``, ``oil_temperature`` and ``viscosity`` among them) with the piston ripple
    of ``table`` added to each of :data:`SIGNALS`. The table is read every ``stride``
    samples and its coefficients interpolated linearly in time between (the operating
    point moves slowly against a revolution); the series is summed at every sample."""
    if stride < 1:
        raise ValueError(f"stride = {stride!r}: give a whole number of samples, at least 1")
    t = np.asarray(t, dtype=np.float64)
    knots = np.unique(np.append(np.arange(0, t.size, stride), t.size - 1))
    coef = table.at(signals["p_out"][knots], signals["swash_angle"][knots], signals["speed"][knots],
                    signals["oil_temperature"][knots])
    if knots.size < t.size:
        flat = coef.reshape(knots.size, -1)
        coef = np.stack([np.interp(np.arange(t.size), knots, flat[:, c]) for c in range(flat.shape[1])],
                        axis=1).reshape((t.size,) + coef.shape[1:])
    ripple = np.empty((t.size, len(SIGNALS)))
    _series(coef, shaft_angle(t, np.asarray(signals["speed"], dtype=np.float64)), float(table.pistons), ripple)
    out = dict(signals)
    for s, name in enumerate(SIGNALS):
        scale = 1.0 / np.asarray(signals["viscosity"], dtype=np.float64) if name in VISCOSITY_SCALED else 1.0
        out[name] = np.asarray(signals[name], dtype=np.float64) + scale * ripple[:, s]
    return out
