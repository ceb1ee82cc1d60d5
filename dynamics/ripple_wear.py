"""Building ripple fidelity's one-worn-piston table (:class:`dynamics.ripple.WearTable`)
from the piston model, and the cache that keeps built tables on disk.

Each node of the wear grid is placed as a bank-table node is
(:func:`dynamics.ripple_build.node_settings`), but for the mean-value pump of the
equivalent gap (:func:`dynamics.ripple.equivalent_gap`); the piston run is of the pump
whose piston 1 alone is worn. Its deviation from that mean-value equilibrium, less the
bank table's ripple at the node, is fitted in shaft orders and divided by the cubic law's
growth (:func:`dynamics.ripple.wear_growth`).

How the growth scales the ripple was measured at piston fidelity (9 pistons, 175 bar,
0.2 rad, 50 °C): the outlet pressure's shaft-order line per unit growth stays within 3 %
from 2 to 40 µm of slipper or bore wear, the case drain's grows by half (bore) to twice
(slipper) from 10 to 40 µm, so the table holds the per-growth ripple at :data:`LEVELS`
and blends between them (:meth:`dynamics.ripple.WearTable.at`).
"""

from __future__ import annotations

import hashlib
import json
import pathlib

import numpy as np

from ._jit import sources_hash
from .blocks.shaft import RATED_SPEED
from .layout import MEAN_VALUE
from .ripple import (ORDERS, SIGNALS, VISCOSITY_SCALED, WEAR_GAPS, WEAR_VISCOSITY_POWER, RippleGrid, RippleTable,
                     WearTable, equivalent_gap, wear_growth)
from .ripple_build import cached, grid_coefficients, shaping, table_path

#: The wear levels [m] the table holds: the 2-40 µm of a worn slipper or bore.
LEVELS = (5e-6, 20e-6, 40e-6)
#: The wear table's grid: the bank table's envelope, coarser in pressure, swash and speed
#: (the shaft-order line, at the shaft's frequency, lies far below the outlet line's
#: modes, so it changes slowly with the speed), as dense in temperature and denser at the
#: cold end, where the viscosity scaling stops holding (:data:`dynamics.ripple.WEAR_VISCOSITY_POWER`).
WEAR_GRID = RippleGrid(
    pressures=tuple(p * 1e5 for p in (80.0, 145.0, 175.0, 240.0)),
    swash_angles=(0.04, 0.13, 0.23, 0.268, 0.3),
    speeds=tuple(f * RATED_SPEED for f in (0.9, 1.0, 1.1)),
    temperatures=(-40.0, -25.0, -10.0, 10.0, 35.0, 60.0, 90.0, 120.0),
)


def wear_orders(pistons: int) -> int:
    """Shaft orders the wear table keeps: up to the bank's second, 2·N."""
    return 2 * pistons


def base_gaps(pump: dict | None) -> tuple[float, ...]:
    """Each kind's unworn gap [m] (:data:`dynamics.ripple.WEAR_GAPS`) of the pump with
    parameter overrides ``pump``."""
    params = MEAN_VALUE.parameter_vector(pump)
    return tuple(float(params[MEAN_VALUE.parameter_names.index(g)]) for g in WEAR_GAPS.values())


def wear_key(table: RippleTable, grid: RippleGrid, pump: dict | None = None) -> str:
    """16 hex digits naming a wear table: the code of all of :mod:`dynamics` (an edit that
    changes a law, the build or how the mean-value pump sees a worn piston builds a new
    one), the bank table it is read against, the parameters that shape it, the grid, the
    levels, the orders and the signals."""
    what = [sources_hash(), table.key, table.pistons, shaping(pump), [list(a) for a in grid.axes()], list(LEVELS),
            wear_orders(table.pistons), list(WEAR_GAPS), list(SIGNALS), [WEAR_VISCOSITY_POWER[n] for n in SIGNALS]]
    return hashlib.sha256(json.dumps(what).encode()).hexdigest()[:16]


def _bank_in_shaft_orders(table: RippleTable, nodes: np.ndarray, viscosity: np.ndarray, orders: int) -> np.ndarray:
    """The bank table's deviation at ``nodes`` (n, 4) in shaft orders 1 .. ``orders``
    (bank order k is shaft order k·N), unscaled by the nodes' ``viscosity`` (n,)."""
    bank = table.at(*nodes.T)
    out = np.zeros((nodes.shape[0], len(SIGNALS), 2 * orders + 1))
    out[:, :, 0] = bank[:, :, 0]
    for k in range(1, min(ORDERS, orders // table.pistons) + 1):
        m = k * table.pistons
        out[:, :, 2 * m - 1:2 * m + 1] = bank[:, :, 2 * k - 1:2 * k + 1]
    for s, name in enumerate(SIGNALS):
        if name in VISCOSITY_SCALED:
            out[:, s] /= viscosity[:, None]
    return out


def build_wear_table(table: RippleTable, grid: RippleGrid = WEAR_GRID, pump: dict | None = None, workers: int = 1,
                     progress=None) -> WearTable:
    """The wear table on ``grid`` of the pump of ``table`` (its bank table) with parameter
    overrides ``pump``, by :func:`dynamics.ripple_build.grid_coefficients` (``workers``
    processes; ``progress`` told the nodes done): every kind at every level."""
    pistons, orders = table.pistons, wear_orders(table.pistons)
    gaps = base_gaps(pump)
    variants = []
    for (kind, gap), h in zip(WEAR_GAPS.items(), gaps):
        for w in LEVELS:
            variants.append(({**(pump or {}), gap: float(equivalent_gap(h, [w], pistons))},
                             {**(pump or {}), f"piston_1.{kind}": w}))
    results = grid_coefficients(grid, pistons, variants, harmonic=1, orders=orders, workers=workers,
                                progress=progress)
    shape = tuple(len(a) for a in grid.axes())
    coef = np.empty((len(WEAR_GAPS), len(LEVELS)) + shape + (len(SIGNALS), 2 * orders + 1))
    nodes = grid.nodes()
    for v, (deviation, viscosity) in enumerate(results):
        kind, level = divmod(v, len(LEVELS))
        mu = viscosity.reshape(-1)
        bank = _bank_in_shaft_orders(table, nodes, mu, orders)
        per_growth = (deviation.reshape(bank.shape) - bank) / wear_growth(gaps[kind], LEVELS[level], gaps[kind])
        for s, name in enumerate(SIGNALS):
            per_growth[:, s] *= mu[:, None] ** WEAR_VISCOSITY_POWER[name]
        coef[kind, level] = per_growth.reshape(shape + per_growth.shape[1:])
    return WearTable(grid, pistons, LEVELS, gaps, coef, wear_key(table, grid, pump))


#: Wear tables built or read in this process, by key.
_LOADED: dict[str, WearTable] = {}


def wear_path(key: str) -> pathlib.Path:
    """Where the wear table of ``key`` is kept: ``ripple/wear-KEY.npz`` under the cache
    folder (``PUMP_ENV_CACHE``, default ``~/.cache/pump-env``), beside the bank tables
    (:func:`dynamics.ripple_build.table_path`)."""
    return table_path(key).with_name(f"wear-{key}.npz")


def with_wear(table: RippleTable, pump: dict | None = None, grid: RippleGrid | None = None, workers: int = 1,
              progress: bool = True) -> RippleTable:
    """``table`` with its wear table (of the pump with parameter overrides ``pump`` on
    ``grid``, default :data:`WEAR_GRID`) attached: from this process, else from its file
    in the cache (:func:`wear_path`), else built (:func:`build_wear_table`, with a
    progress bar unless ``progress`` is False) and written there. Keyed by
    :func:`wear_key`, so it is never used stale."""
    grid = WEAR_GRID if grid is None else grid
    key = wear_key(table, grid, pump)
    if table.wear is not None and table.wear.key == key:
        return table
    if key not in _LOADED:
        runs = int(np.prod([len(a) for a in grid.axes()])) * len(WEAR_GAPS) * len(LEVELS)
        _LOADED[key] = cached(wear_path(key), key, WearTable.load,
                              lambda tick: build_wear_table(table, grid, pump, workers, tick),
                              runs, f"ripple wear table, {table.pistons} pistons", progress)
    table.wear = _LOADED[key]
    return table
