"""The batched core shared by every environment: N pumps, each with its own scenario,
advanced one decision step at a time by one compiled call.

The scalar environments are this core at N = 1, so sub-environment i of a vector env and
a scalar env given the same scenario compute the same bits.
"""

from __future__ import annotations

import numpy as np

from dynamics.compiled import compiled_model, tolerances
from dynamics.equilibrium import NOT_CONVERGED, steady_states
from dynamics.fidelity import RUN_IN, run_in
from dynamics.integrator import N_STATS
from dynamics.layout import N_SIGNALS, SIGNAL_NAMES
from dynamics.pump import PISTON_COUNTS
from dynamics.ripple import SIGNALS as RIPPLED
from dynamics.ripple import RippleTable, shaft_angle, synthesise
from dynamics.ripple import stride as ripple_stride
from dynamics.simulator import input_tables
from faults import GROUPS, first_onsets
from faults import labels as fault_labels

from ..noise import normals
from ..scenarios import Scenario
from ..sensors import SensorSuite


def row_info(arrays: dict[str, np.ndarray], i: int) -> dict:
    """Sub-env ``i``'s row of batched step infos, with Python scalars (the scalar env's form)."""
    row = {"fault_class": int(arrays["fault_class"][i]), "fault_active": arrays["fault_active"][i].copy(),
           "severity": arrays["severity"][i].copy(), "onset_time": arrays["onset_time"][i].copy(),
           "t": float(arrays["t"][i]), "cost": float(arrays["cost"][i]),
           "solver_ok": bool(arrays["solver_ok"][i]), "clipped": int(arrays["clipped"][i])}
    if "low_supply" in arrays:  # Detect-v4, whose cost counts false alarms
        row["low_supply"] = float(arrays["low_supply"][i])
    return row


def fidelity_pistons(fidelity: str, pistons, allowed=("mean", "piston", "ripple")) -> int | None:
    """The envs' ``fidelity`` (one of ``allowed``) and ``pistons`` arguments checked: the
    piston count at piston or ripple fidelity, None at mean-value fidelity."""
    if fidelity not in allowed:
        names = {"mean": "'mean' (cycle-averaged pistons)", "piston": "'piston'", "ripple": "'ripple'"}
        raise ValueError(f"fidelity {fidelity!r}: allowed " + ", ".join(names[f] for f in allowed[:-1])
                         + f" or {names[allowed[-1]]}")
    if fidelity == "mean":
        return None
    if isinstance(pistons, bool) or pistons not in PISTON_COUNTS:
        raise ValueError(f"pistons {pistons!r}: allowed {PISTON_COUNTS.start} .. {PISTON_COUNTS.stop - 1}")
    return int(pistons)


class PumpBatch:
    """N pumps with their scenarios, sensor readings and per-decision-step labels; with
    ``pistons`` = N, at piston fidelity (:mod:`dynamics.fidelity`); with ``ripple`` (a
    table, :func:`dynamics.ripple_build.table_for`), at ripple fidelity: the mean-value
    model with the table's piston ripple synthesised onto each window before the sensors
    read it, the shaft angle carried from window to window (:mod:`dynamics.ripple`)."""

    def __init__(self, n: int, decision_dt: float, sensors: SensorSuite, physical: bool = False,
                 pistons: int | None = None, ripple: RippleTable | None = None, ripple_pistons: int | None = None):
        if n < 1:
            raise ValueError("num_envs must be >= 1")
        self.n = n
        self.dt = float(decision_dt)
        self.sensors = sensors
        self.physical = physical
        if pistons is not None and ripple is not None:
            raise ValueError("a pump batch is at piston fidelity (pistons) or at ripple fidelity (ripple), not both")
        self.pistons = pistons
        self.ripple = ripple
        #: The piston count of ripple fidelity (the table's; a replay draws at it without one).
        self.ripple_pistons = ripple.pistons if ripple is not None else ripple_pistons
        if ripple is not None and ripple_pistons not in (None, ripple.pistons):
            raise ValueError(f"ripple_pistons = {ripple_pistons!r}: the ripple table is of {ripple.pistons} pistons")
        self.theta = np.zeros(n)  # shaft angle [rad] at each member's last sample (ripple fidelity)
        self.worn: list[list] = [[] for _ in range(n)]  # each member's worn pistons (ripple fidelity)
        self.rtol, self.atol = tolerances(layout=self.layout)
        self.params = np.zeros((n, self.layout.n_parameters))
        self.y = np.zeros((n, self.layout.n_states))
        self.in_t = np.zeros((n, self.layout.n_inputs, 1))
        self.in_v = np.zeros((n, self.layout.n_inputs, 1))
        self.in_n = np.ones((n, self.layout.n_inputs), dtype=np.int64)
        self.k = np.zeros(n, dtype=np.int64)  # sample index reached
        self.step_index = np.zeros(n, dtype=np.int64)
        self.rate = np.ones(n)
        self.total = np.ones(n, dtype=np.int64)
        self.seeds = np.zeros(n, dtype=np.int64)
        self.solver_ok = np.ones(n, dtype=bool)
        self.scenarios: list[Scenario | None] = [None] * n
        groups = len(GROUPS)
        self.lab_class = np.zeros((n, 1), dtype=np.int64)
        self.lab_active = np.zeros((n, 1, groups), dtype=bool)
        self.lab_severity = np.zeros((n, 1, groups))
        self.lab_onset = np.full((n, groups), np.inf)
        self._sensor_faults: list[list] = [[] for _ in range(n)]
        self._frozen: list[dict] = [{} for _ in range(n)]
        self.m = 0
        self._out = np.zeros((0, 0, N_SIGNALS))
        #: Integrator step budget per member and decision step; exhausting it is a solver failure.
        self.max_steps = 200000

    # the model's layout and kernels are looked up, not held, so the batch pickles
    @property
    def model(self):
        """The compiled model of these pumps' fidelity (:func:`dynamics.compiled.compiled_model`)."""
        return compiled_model(self.pistons)

    @property
    def layout(self):
        return self.model.layout

    def _fit_tables(self, k: int) -> None:
        if k > self.in_t.shape[2]:
            pad = k - self.in_t.shape[2]
            self.in_t = np.concatenate([self.in_t, np.repeat(self.in_t[:, :, -1:], pad, 2)], 2)
            self.in_v = np.concatenate([self.in_v, np.repeat(self.in_v[:, :, -1:], pad, 2)], 2)

    def load(self, i: int, scenario: Scenario, simulate: bool = True) -> None:
        """Start member ``i`` on ``scenario`` at its t = 0 steady state (``simulate=False``:
        clock and labels only, for an episode replayed from a recording)."""
        ripple = self.ripple_pistons
        if (scenario.pistons, scenario.ripple_pistons) != (self.pistons, ripple):
            def fidelity(n, r):
                return ("mean-value fidelity" if n is None and r is None else
                        f"piston fidelity with {n} pistons" if r is None else f"ripple fidelity with {r} pistons")
            raise ValueError(f"scenario {scenario.name!r} is at "
                             f"{fidelity(scenario.pistons, scenario.ripple_pistons)}; this environment "
                             f"runs at {fidelity(self.pistons, ripple)}")
        m = int(round(self.dt * scenario.output_rate))
        if abs(m - self.dt * scenario.output_rate) > 1e-9 or m < 1:
            raise ValueError(f"output_rate {scenario.output_rate} Hz must give a whole number of "
                             f"samples per {self.dt} s decision step")
        if self.m and m != self.m:
            raise ValueError(f"scenario {scenario.name!r}: output_rate {scenario.output_rate:g} Hz; this "
                             f"environment runs at {self.m / self.dt:g} Hz (all sub-environments share one)")
        self.m = m
        how = np.zeros(1, dtype=np.int64)
        if simulate:
            self._load_simulation(i, scenario.case(with_table=False), how)
        self.k[i] = 0
        self.step_index[i] = 0
        self.rate[i] = scenario.output_rate
        self.total[i] = int(round(scenario.duration * scenario.output_rate))
        self.seeds[i] = scenario.noise_seed
        self.solver_ok[i] = how[0] != NOT_CONVERGED
        self.scenarios[i] = scenario
        steps = int(np.ceil(self.total[i] / m))
        events = scenario.fault_events()
        lab = fault_labels(events, np.arange(steps + 1) * self.dt)
        if steps + 1 > self.lab_class.shape[1]:
            grow = steps + 1 - self.lab_class.shape[1]
            self.lab_class = np.pad(self.lab_class, ((0, 0), (0, grow)), mode="edge")
            self.lab_active = np.pad(self.lab_active, ((0, 0), (0, grow), (0, 0)), mode="edge")
            self.lab_severity = np.pad(self.lab_severity, ((0, 0), (0, grow), (0, 0)), mode="edge")
        for table, name in ((self.lab_class, "fault_class"), (self.lab_active, "active"),
                            (self.lab_severity, "severity")):
            table[i, :steps + 1] = lab[name]
            table[i, steps + 1:] = lab[name][-1]  # held past the end, as the last step has it
        self.lab_onset[i] = first_onsets(events)
        self._sensor_faults[i] = [e for e in events if not e.physical]
        self._frozen[i] = {}

    def _load_simulation(self, i: int, case, how: np.ndarray) -> None:
        """Member ``i``'s input tables, parameters and t = 0 steady state (``how`` receives
        how it was found, see :func:`dynamics.equilibrium.steady_states`)."""
        if self.ripple_pistons is not None and self.ripple is None:
            raise ValueError("this pump batch draws at ripple fidelity for a replay and has no ripple table: "
                             "it simulates nothing")
        t_tab, v_tab, n_tab = input_tables([case])
        self._fit_tables(t_tab.shape[2])
        kk = self.in_t.shape[2]
        pad_t = np.concatenate([t_tab[0], np.repeat(t_tab[0][:, -1:], kk - t_tab.shape[2], 1)], 1)
        pad_v = np.concatenate([v_tab[0], np.repeat(v_tab[0][:, -1:], kk - v_tab.shape[2], 1)], 1)
        self.in_t[i], self.in_v[i], self.in_n[i] = pad_t, pad_v, n_tab[0]
        self.params[i] = self.layout.parameter_vector(case.parameters)
        u0 = np.array([[s(0.0) for s in case.channel_signals()]])
        self.theta[i] = u0[0, self.layout.U.shaft_speed] * RUN_IN  # as a piston-fidelity run starts
        self.worn[i] = case.worn_pistons()
        if case.worn and self.ripple.wear is None:  # read from the cache, or built there on first use
            from dynamics.ripple_wear import with_wear

            with_wear(self.ripple, case.parameters)
        if self.pistons is None:
            self.y[i] = steady_states(self.params[i:i + 1], u0, self.rtol, self.atol, how)[0]
        else:
            self.y[i] = run_in(self.model, [case], self.params[i:i + 1], u0, self.rtol, self.atol, how)[0]

    def advance(self, active: np.ndarray) -> np.ndarray:
        """Advance the ``active`` members by one decision step; returns the (N, M, C)
        observation windows (rows of inactive members are zeros)."""
        m = self.m
        grid = (self.k[:, None] + np.arange(m + 1)[None, :]) / self.rate[:, None]
        if self._out.shape != (self.n, m + 1, N_SIGNALS):  # one buffer, reused every step
            self._out = np.zeros((self.n, m + 1, N_SIGNALS))
        out = self._out
        stats = np.zeros((self.n, N_STATS), dtype=np.int64)
        y_end = self.y.copy()
        run = active & self.solver_ok
        out[~run] = 0.0  # members not simulated this step read zeros, as documented
        # one member (the scalar env) is integrated with no thread launch, the same bits
        self.model.integrate_batch(self.y, self.params, self.in_t, self.in_v, self.in_n, grid, self.rtol,
                                   self.atol, np.inf, self.max_steps, out, stats, y_end, run)
        failed = run & (stats[:, 0] != 0)
        self.solver_ok &= ~failed
        if self.ripple is not None:
            self._add_ripple(grid, out, run & ~failed)
        self.y = np.where((run & ~failed)[:, None], y_end, self.y)
        noise = np.empty((self.n, m, len(self.sensors.names)))
        normals(self.seeds, self.k + 1, m, noise.shape[2], noise)
        faults = [f if run[i] else [] for i, f in enumerate(self._sensor_faults)]
        obs, self.clipped = self.sensors.read(grid[:, 1:], out, noise, faults, self._frozen,
                                              self.physical, first_row=1)
        obs[~run] = 0.0
        self.k = np.where(active, self.k + m, self.k)
        self.step_index = np.where(active, self.step_index + 1, self.step_index)
        self.last_signals = out[:, 1:]
        return obs

    def _add_ripple(self, grid: np.ndarray, out: np.ndarray, members: np.ndarray) -> None:
        """The table's ripple added to ``members``' windows in ``out`` (N, M + 1, signals)
        on times ``grid``; each member's shaft angle carried on to its window's end."""
        for i in np.flatnonzero(members):
            signals = {name: out[i, :, g] for g, name in enumerate(SIGNAL_NAMES)}
            theta = shaft_angle(grid[i], signals["speed"], self.theta[i])
            rippled = synthesise(self.ripple, grid[i], signals, ripple_stride(self.rate[i]), theta, self.worn[i])
            for name in RIPPLED:
                out[i, :, SIGNAL_NAMES.index(name)] = rippled[name]
            self.theta[i] = theta[-1]

    def labels(self) -> dict[str, np.ndarray]:
        """Labels of every member at its current decision time: ``fault_class`` (N,),
        ``fault_active``, ``severity``, ``onset_time`` (N, G; −1 before onset), ``t`` (N,)."""
        j = np.minimum(self.step_index, self.lab_class.shape[1] - 1)
        rows = np.arange(self.n)
        t = self.k / self.rate
        onset = np.where(t[:, None] >= self.lab_onset, self.lab_onset, -1.0)
        return {"fault_class": self.lab_class[rows, j], "fault_active": self.lab_active[rows, j],
                "severity": self.lab_severity[rows, j], "onset_time": onset, "t": t}

    def at_end(self) -> np.ndarray:
        return self.k >= self.total
