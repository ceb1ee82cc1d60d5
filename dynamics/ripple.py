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
it), simulated at piston fidelity from its periodic state (built by
:mod:`dynamics.ripple_build`).

Synthesis (:func:`synthesise`) reads the table at the mean-value run's own pressure,
swash angle, speed and temperature (multilinear, clamped at the grid's edges) and adds
the series at the shaft angle integrated from the speed, θ(t) = ω(0)·RUN_IN + ∫ω dt,
the angle a piston-fidelity run has after its run-in (:data:`dynamics.fidelity.RUN_IN`,
from θ = 0 with the t = 0 inputs held). Jams and other fast transients follow the
mean-value model: the table knows periodic states only.

One worn piston (a slipper or bore worn on piston k alone) breaks the bank's symmetry:
its extra leakage comes once a revolution, so its ripple has lines at every order of
the shaft's frequency, not only at the bank's. The mean-value model sees the pump as N
alike pistons of the gap that leaks as much (:func:`equivalent_gap`, the films' cubic
law); a second table (:class:`WearTable`, built by :mod:`dynamics.ripple_wear`) holds
the shaft-order deviation of a pump whose piston 1 is worn, from that mean-value pump
plus the bank's ripple, per unit of the cubic law's growth ((h + w)³ − h³)/h³ (the
extra leakage, for a gap h worn by w), at a few wear levels. Synthesis scales it by the
run's growth, blends it between levels, and reads it at the worn piston's own angle,
θ + 2π(k − 1)/N (:mod:`dynamics.blocks.piston_chamber`'s phases).
"""

from __future__ import annotations

import dataclasses
import os
import pathlib

import numpy as np

from ._jit import jit
from .blocks.shaft import RATED_SPEED
from .fidelity import RUN_IN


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


#: The table is read at least this often [Hz] along a run (its coefficients blended
#: linearly in time between readings): an operating point moves little in a
#: revolution's sixth part, and the readings cost more than the sums.
READ_RATE = 2000.0


def stride(output_rate: float) -> int:
    """Output samples between the table's readings at ``output_rate`` [Hz] (:data:`READ_RATE`)."""
    return max(1, int(output_rate // READ_RATE))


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
#: around the compensator's plateau; swash angles from near dead-head to the stop, dense in
#: the last 20 mrad before it (where the swash's ripple begins to touch the stop and the
#: ripple changes fast with the angle: the rated point is there); speeds over the
#: governor's band and beyond; the oil's range, 25 °C apart.
DEFAULT_GRID = RippleGrid(
    pressures=tuple(p * 1e5 for p in (80.0, 120.0, 145.0, 160.0, 175.0, 200.0, 240.0)),
    swash_angles=(0.01, 0.04, 0.08, 0.13, 0.19, 0.23, 0.25, 0.26, 0.265, 0.268, 0.3),
    speeds=tuple(f * RATED_SPEED for f in (0.9, 0.98, 1.0, 1.02, 1.1)),
    temperatures=(-40.0, -15.0, 10.0, 35.0, 60.0, 85.0, 110.0, 135.0),
)


def fit_orders(theta: np.ndarray, deviation: np.ndarray, pistons: int, orders: int = ORDERS) -> np.ndarray:
    """Least-squares coefficients (2·orders + 1,) of ``deviation`` over shaft angles
    ``theta`` [rad]: c₀, then aₖ, bₖ of cos(kNθ), sin(kNθ) for k = 1 .. orders."""
    basis = np.empty((theta.size, 2 * orders + 1))
    basis[:, 0] = 1.0
    for k in range(1, orders + 1):
        basis[:, 2 * k - 1] = np.cos(k * pistons * theta)
        basis[:, 2 * k] = np.sin(k * pistons * theta)
    return np.linalg.lstsq(basis, deviation, rcond=None)[0]



@dataclasses.dataclass
class RippleTable:
    """Coefficients (pressures, swash angles, speeds, temperatures, len(SIGNALS),
    2·ORDERS + 1) of the piston model's deviation from the mean-value one on ``grid``, for
    a pump of ``pistons``; ``key`` names what built it
    (:func:`dynamics.ripple_build.table_key`)."""

    grid: RippleGrid
    pistons: int
    coefficients: np.ndarray
    key: str
    #: The one-worn-piston table of the same pump, where a run needs it (not in the file).
    wear: "WearTable | None" = dataclasses.field(default=None, compare=False, repr=False)

    def at(self, pressure, swash, speed, temperature) -> np.ndarray:
        """The coefficients (n, len(SIGNALS), 2·ORDERS + 1) at operating points (each
        (n,)): multilinear between the grid's nodes, clamped at its edges."""
        return _on_grid(self.grid, self.coefficients, pressure, swash, speed, temperature)

    def save(self, path) -> None:
        """Write the table as plain arrays (npz, no pickles) to exactly ``path``, atomically."""
        _save_arrays(path, self.grid, coefficients=self.coefficients, pistons=np.int64(self.pistons),
                     key=np.str_(self.key), orders=np.int64(ORDERS), signals=np.array(SIGNALS),
                     viscosity_scaled=np.array(VISCOSITY_SCALED))

    @classmethod
    def load(cls, path) -> "RippleTable":
        """A table written by :meth:`save`; refuses a file of other signals or orders."""
        with np.load(path, allow_pickle=False) as f:
            if int(f["orders"]) != ORDERS or tuple(str(s) for s in f["signals"]) != SIGNALS or \
                    tuple(str(s) for s in f["viscosity_scaled"]) != VISCOSITY_SCALED:
                raise ValueError(f"{path}: a ripple table of other signals or orders than this version's")
            grid = _grid_of(f)
            coef = np.array(f["coefficients"], dtype=np.float64)
            table = cls(grid, int(f["pistons"]), coef, str(f["key"]))
        expected = tuple(len(a) for a in grid.axes()) + (len(SIGNALS), 2 * ORDERS + 1)
        if coef.shape != expected or not np.all(np.isfinite(coef)):
            raise ValueError(f"{path}: coefficients of shape {coef.shape} (expected {expected}) or not finite")
        return table


_AXES = ("pressures", "swash_angles", "speeds", "temperatures")


def _on_grid(grid: RippleGrid, coefficients: np.ndarray, pressure, swash, speed, temperature) -> np.ndarray:
    """``coefficients`` (the grid's four axes, then any shape) at operating points (each
    (n,) or a scalar): multilinear between the nodes, clamped at the grid's edges."""
    points = np.stack(np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in
                                            (pressure, swash, speed, temperature))), axis=1)
    flat = coefficients.reshape(coefficients.shape[:4] + (-1,))
    out = np.empty((points.shape[0], flat.shape[4]))
    _interpolate(flat, *grid.axes(), points, out)
    return out.reshape((points.shape[0],) + coefficients.shape[4:])


def _save_arrays(path, grid: RippleGrid, **arrays) -> None:
    """``arrays`` and the axes of ``grid`` as an npz (no pickles) at exactly ``path``, atomically."""
    path = pathlib.Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npz")
    try:
        np.savez(tmp, **arrays, **dict(zip(_AXES, grid.axes())))
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _grid_of(f) -> RippleGrid:
    return RippleGrid(*(tuple(float(v) for v in f[n]) for n in _AXES))


#: Per-piston wear parameters (:data:`faults.kinds.PER_PISTON`'s), in the wear table's
#: order, and the gap of the pump each widens on its piston.
WEAR_GAPS = {"slipper_wear": "leakage.slipper.film", "bore_wear": "leakage.piston.clearance"}
#: The power of the oil's dynamic viscosity [Pa s] the wear table holds each signal's
#: one-piston ripple times (synthesis divides by the run's): the worn gap's extra leakage
#: goes as the viscosity's inverse (Poiseuille) and most ripples as that leakage; the case
#: drain's as its square (the case pressure's ripple, itself as the leakage, through the
#: drain's laminar resistance). Measured at piston fidelity (140 bar, 0.15 rad, 14 µm of
#: slipper wear) the scaled lines stay within 20 % from -25 to 35 °C where the unscaled
#: ones change 25- to 80-fold; below -25 °C they turn (at -40 °C the outlet pressure's is
#: twice the trend), hence the wear grid's cold nodes.
WEAR_VISCOSITY_POWER = {name: 2 if name == "q_case" else 1 for name in SIGNALS}


def equivalent_gap(base, worn, pistons: int):
    """The gap [m] of ``pistons`` alike pistons that leaks as much as pistons of gap
    ``base`` [m] of which some are worn by ``worn`` (a sequence, each [m]; arrays
    broadcast): the slipper's and the bore's laminar flows go as the gap cubed
    (:mod:`dynamics.blocks.leakage_gaps`), so N·h³ = Σₖ (h + wₖ)³."""
    base = np.asarray(base, dtype=np.float64)
    total = pistons * base ** 3
    for w in worn:
        total = total + (base + w) ** 3 - base ** 3
    return np.cbrt(total / pistons)


def wear_growth(base, wear, gap: float):
    """The cubic law's growth of one piston's leakage, ((h + w)³ − h³)/g³, for a gap
    ``base`` h worn by ``wear`` w, per the table pump's own gap ``gap`` g [m]."""
    return ((base + wear) ** 3 - base ** 3) / gap ** 3


@dataclasses.dataclass
class WearTable:
    """Coefficients (len(WEAR_GAPS), levels, pressures, swash angles, speeds,
    temperatures, len(SIGNALS), 2·M + 1) of one worn piston's ripple on ``grid`` (shaft
    orders 1 .. M): a pump of ``pistons`` whose piston 1's gap (``gaps``, its unworn
    value per kind [m]) is worn by each of ``levels`` [m], less the mean-value pump of
    the :func:`equivalent_gap` and the bank table's ripple, per unit of
    :func:`wear_growth`, each signal times the viscosity to its power in
    :data:`WEAR_VISCOSITY_POWER`; ``key`` names what built it (:func:`dynamics.ripple_wear.wear_key`)."""

    grid: RippleGrid
    pistons: int
    levels: tuple[float, ...]
    gaps: tuple[float, ...]
    coefficients: np.ndarray
    key: str

    @property
    def orders(self) -> int:
        return (self.coefficients.shape[-1] - 1) // 2

    def at(self, kind: int, wear, pressure, swash, speed, temperature) -> np.ndarray:
        """Per-growth coefficients (n, len(SIGNALS), 2·M + 1) of kind ``kind`` (an index
        of :data:`WEAR_GAPS`) at wears ``wear`` [m] and operating points (each (n,)):
        multilinear on the grid at each level, then linear in the growth
        (:func:`wear_growth`) between levels, held beyond the first and the last (the
        case drain's line per unit growth rises about linearly with the growth itself: at
        10 µm of slipper wear, blended between 5 and 20 µm, within 0.2 % where blending in
        the wear is 3 % off)."""
        at_levels = np.stack([_on_grid(self.grid, self.coefficients[kind, j], pressure, swash, speed, temperature)
                              for j in range(len(self.levels))], axis=0)
        if len(self.levels) == 1:
            return at_levels[0]
        gap = self.gaps[kind]
        wear = np.broadcast_to(np.asarray(wear, dtype=np.float64), at_levels.shape[1:2])
        levels, growth = wear_growth(gap, np.asarray(self.levels), gap), wear_growth(gap, wear, gap)
        j = np.clip(np.searchsorted(levels, growth) - 1, 0, levels.size - 2)
        frac = np.clip((growth - levels[j]) / (levels[j + 1] - levels[j]), 0.0, 1.0)[:, None, None]
        rows = np.arange(wear.size)
        return (1.0 - frac) * at_levels[j, rows] + frac * at_levels[j + 1, rows]

    def save(self, path) -> None:
        """Write the table as plain arrays (npz, no pickles) to exactly ``path``, atomically."""
        _save_arrays(path, self.grid, coefficients=self.coefficients, pistons=np.int64(self.pistons),
                     levels=np.array(self.levels), gaps=np.array(self.gaps), key=np.str_(self.key),
                     kinds=np.array(tuple(WEAR_GAPS)), signals=np.array(SIGNALS),
                     viscosity_power=np.array([WEAR_VISCOSITY_POWER[n] for n in SIGNALS]))

    @classmethod
    def load(cls, path) -> "WearTable":
        """A table written by :meth:`save`; refuses a file of other kinds, signals or scaling."""
        with np.load(path, allow_pickle=False) as f:
            if tuple(str(s) for s in f["kinds"]) != tuple(WEAR_GAPS) or \
                    tuple(str(s) for s in f["signals"]) != SIGNALS or \
                    [int(v) for v in f["viscosity_power"]] != [WEAR_VISCOSITY_POWER[n] for n in SIGNALS]:
                raise ValueError(f"{path}: a wear table of other kinds, signals or scaling than this version's")
            table = cls(_grid_of(f), int(f["pistons"]), tuple(float(v) for v in f["levels"]),
                        tuple(float(v) for v in f["gaps"]), np.array(f["coefficients"], dtype=np.float64),
                        str(f["key"]))
        coef = table.coefficients
        head = (len(WEAR_GAPS), len(table.levels)) + tuple(len(a) for a in table.grid.axes()) + (len(SIGNALS),)
        if coef.ndim != 8 or coef.shape[:7] != head or coef.shape[7] % 2 != 1 or not np.all(np.isfinite(coef)) \
                or len(table.gaps) != len(WEAR_GAPS):
            raise ValueError(f"{path}: coefficients of shape {coef.shape} (expected {head} + (2·M + 1,)) "
                             "or not finite")
        return table


@jit
def _interpolate(coef, p_axis, a_axis, w_axis, t_axis, points, out):
    """Multilinear interpolation of ``coef`` (the four axes, then M coefficients) at each
    row of ``points`` (n, 4), clamped at the axes' ends, into ``out`` (n, M)."""
    axes = (p_axis, a_axis, w_axis, t_axis)
    lo = np.empty(4, dtype=np.int64)
    frac = np.empty(4)
    idx = np.empty(4, dtype=np.int64)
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
        for m in range(out.shape[1]):
            out[r, m] = 0.0
        for corner in range(16):
            weight = 1.0
            for d in range(4):
                up = (corner >> d) & 1
                weight *= frac[d] if up else 1.0 - frac[d]
                idx[d] = lo[d] + up if axes[d].size > 1 else 0
            if weight != 0.0:
                for m in range(out.shape[1]):
                    out[r, m] += weight * coef[idx[0], idx[1], idx[2], idx[3], m]


@jit
def _series(coef, knots, theta, pistons, out):
    """Each sample's series c₀ + Σ aₖ cos(kNθ) + bₖ sin(kNθ) for every signal, into
    ``out`` (n, signals): ``theta`` (n,) [rad]; ``coef`` (knots, signals, 2·orders + 1)
    read at the ascending sample indices ``knots`` (the first 0, the last n − 1) and
    blended linearly between them."""
    orders = (coef.shape[2] - 1) // 2
    j = 0
    for r in range(theta.size):
        while j + 2 < knots.size and knots[j + 1] <= r:
            j += 1
        w = 0.0 if knots.size == 1 else (r - knots[j]) / (knots[j + 1] - knots[j])
        c1, s1 = np.cos(pistons * theta[r]), np.sin(pistons * theta[r])
        for s in range(coef.shape[1]):
            c, sn = c1, s1
            acc = (1.0 - w) * coef[j, s, 0] + (w * coef[j + 1, s, 0] if w != 0.0 else 0.0)
            for k in range(1, orders + 1):
                a = coef[j, s, 2 * k - 1]
                b = coef[j, s, 2 * k]
                if w != 0.0:
                    a += w * (coef[j + 1, s, 2 * k - 1] - a)
                    b += w * (coef[j + 1, s, 2 * k] - b)
                acc += a * c + b * sn
                c, sn = c * c1 - sn * s1, sn * c1 + c * s1
            out[r, s] = acc


def upsample(values: np.ndarray, every: int, n: int) -> np.ndarray:
    """``values`` sampled at indices 0, every, 2·every, ... and n − 1 of an n-sample grid
    with uniform spacing, interpolated linearly onto all n samples (``np.interp`` on that
    grid, blocks at a time)."""
    if every == 1:
        return np.asarray(values, dtype=np.float64).copy()
    full = (n - 1) // every  # whole blocks between the first knots; the tail ends at n − 1
    w = np.arange(every) / every
    out = np.empty(n)
    head = values[:full, None] + w[None, :] * (values[1:full + 1] - values[:full])[:, None]
    out[:full * every] = head.ravel()
    tail = n - full * every  # the samples from knot full·every to n − 1, both ends included
    out[full * every:] = np.interp(np.arange(tail), [0, tail - 1], values[full:full + 2]) if tail > 1 \
        else values[full]
    return out


def shaft_angle(t: np.ndarray, speed: np.ndarray, theta0: float | None = None) -> np.ndarray:
    """The shaft angle [rad] at times ``t`` [s] of a run whose shaft turns at ``speed``
    [rad/s] (trapezoidal integral), from ``theta0`` at ``t[0]``; by default the angle a
    piston-fidelity run has at t = 0, ω(0)·RUN_IN after its run-in from θ = 0."""
    steps = np.diff(t) * 0.5 * (speed[1:] + speed[:-1])
    start = speed[0] * RUN_IN if theta0 is None else theta0
    return start + np.concatenate([[0.0], np.cumsum(steps)])


def synthesise(table: RippleTable, t: np.ndarray, signals: dict[str, np.ndarray], every: int = 1,
               theta: np.ndarray | None = None, worn=()) -> dict:
    """``signals`` of a mean-value run on times ``t`` [s] (each (n,), SI; ``speed``,
    ``p_out``, ``swash_angle``, ``oil_temperature`` and ``viscosity`` among them) with the
    piston ripple of ``table`` added to each of :data:`SIGNALS`, at shaft angles ``theta``
    [rad] (default :func:`shaft_angle` of the run; a run synthesised window by window
    carries the angle on). The table is read every ``every`` samples and its coefficients
    interpolated linearly in time between (the operating point moves slowly against a
    revolution); the series is summed at every sample.

    ``worn`` lists worn pistons, each (piston k from 1, kind index of :data:`WEAR_GAPS`,
    its wear [m] and its gap before wear [m], both as signals of time): each adds its
    ripple from ``table.wear`` at its own angle."""
    if not (isinstance(every, (int, np.integer)) and every >= 1):
        raise ValueError(f"every = {every!r}: give a whole number of samples, at least 1")
    if worn and table.wear is None:
        raise ValueError("a worn piston at ripple fidelity needs the ripple table's wear table "
                         "(dynamics.ripple_wear.with_wear)")
    t = np.asarray(t, dtype=np.float64)
    knots = np.unique(np.append(np.arange(0, t.size, every), t.size - 1)).astype(np.int64)
    point = (signals["p_out"][knots], signals["swash_angle"][knots], signals["speed"][knots],
             signals["oil_temperature"][knots])
    coef = table.at(*point)
    ripple = np.empty((t.size, len(SIGNALS)))
    if theta is None:
        theta = shaft_angle(t, np.asarray(signals["speed"], dtype=np.float64))
    theta = np.asarray(theta, dtype=np.float64)
    _series(coef, knots, theta, float(table.pistons), ripple)
    worn_ripple = np.zeros((t.size, len(SIGNALS))) if worn else None
    each = np.empty((t.size, len(SIGNALS))) if worn else None
    for piston, kind, wear, base in worn:
        w, h = wear(t[knots]), base(t[knots])
        growth = wear_growth(h, w, table.wear.gaps[kind])
        wear_coef = table.wear.at(kind, w, *point) * growth[:, None, None]
        _series(wear_coef, knots, theta + 2 * np.pi * (piston - 1) / table.pistons, 1.0, each)
        worn_ripple += each
    out = dict(signals)
    viscosity = np.asarray(signals["viscosity"], dtype=np.float64)
    for s, name in enumerate(SIGNALS):
        scale = 1.0 / viscosity if name in VISCOSITY_SCALED else 1.0
        out[name] = np.asarray(signals[name], dtype=np.float64) + scale * ripple[:, s]
        if worn:
            out[name] = out[name] + worn_ripple[:, s] / viscosity ** WEAR_VISCOSITY_POWER[name]
    return out
