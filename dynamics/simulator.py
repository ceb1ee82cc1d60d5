"""Run the compiled pump model: cases in, trajectories out.

A :class:`Case` is what the dynamics layer needs to know about one run: duration, output
rate, the input signals (loading valve opening, shaft speed), the parameter modulations
(signals added to modulable parameters) and parameter overrides. Scenarios and faults,
higher up, compile to cases. Every run starts from the steady state of its inputs at
t = 0 (a jam's stiction released, so the equilibrium is unique).
"""

from __future__ import annotations

import os
import pathlib
from dataclasses import dataclass, field

import numpy as np

from . import signals as sg
from .compiled import compiled_model, tolerances
from .equilibrium import NOT_CONVERGED, steady_states
from .fidelity import run_in
from .integrator import N_STATS, STATUS_TEXT
from .layout import INPUT_SPECS, MEAN_VALUE, N_SIGNALS, SIGNAL_NAMES, Layout, input_default, piston_layout
from .ripple import WEAR_GAPS, RippleTable, equivalent_gap, synthesise, upsample
from .ripple import stride as ripple_stride

#: Most output samples one run may have (memory: every signal at every sample).
MAX_SAMPLES = 1e7
#: A trajectory's status when its t = 0 state is not an equilibrium (it is still integrated
#: from the settled state; only degenerate inputs, a stopped shaft in cold oil, get here).
NO_STEADY_STATE = "no physical steady state at t = 0 (Newton did not converge to one)"


def check_input(name: str, sig: sg.Signal) -> None:
    """Raise ``ValueError`` unless ``sig`` stays within input channel ``name``'s range."""
    if name not in INPUT_SPECS:
        raise ValueError(f"unknown input {name!r}; inputs are {sorted(INPUT_SPECS)}")
    unit, low, high, _, _ = INPUT_SPECS[name]
    if sig.low < low or sig.high > high:
        raise ValueError(f"signal spans {sig.low:g} .. {sig.high:g} {unit}; "
                         f"allowed {low:g} .. {high:g} {unit}")


def _channel_default(name: str) -> sg.Signal:
    """Input channel ``name``'s signal when a case leaves it out (:func:`dynamics.layout.input_default`)."""
    return sg.constant(input_default(name))


@dataclass
class Case:
    """One simulation run (SI units): of the mean-value model, with ``pistons`` = N
    (5..13) at piston fidelity (:mod:`dynamics.fidelity`), or with ``ripple`` (a ripple
    table of N pistons, :func:`dynamics.ripple_build.table_for`) at ripple fidelity: the
    mean-value model of the N-piston pump with the table's piston ripple synthesised
    onto its signals (:mod:`dynamics.ripple`). ``worn`` gives pistons worn alone at ripple
    fidelity, ``piston_K.slipper_wear`` or ``piston_K.bore_wear`` to the gap added [m]
    (at piston fidelity these are modulations): the mean-value model runs with the
    equivalent gap and the table's wear table adds their ripple."""

    duration: float
    output_rate: float = 1000.0
    inputs: dict[str, sg.Signal] = field(default_factory=dict)
    modulations: dict[str, sg.Signal] = field(default_factory=dict)
    parameters: dict[str, float] = field(default_factory=dict)
    pistons: int | None = None
    ripple: RippleTable | None = None
    worn: dict[str, sg.Signal] = field(default_factory=dict)

    def layout(self) -> Layout:
        """The flat layout of this case's model."""
        return MEAN_VALUE if self.pistons is None else piston_layout(self.pistons)

    def validate(self) -> None:
        """Raise ``ValueError`` naming the bad field and its allowed range."""
        layout = self.layout()
        if not (np.isfinite(self.duration) and 0.0 < self.duration <= 36000.0):
            raise ValueError(f"duration = {self.duration!r} s is out of range: allowed 0 < duration <= 36000 s")
        if not (np.isfinite(self.output_rate) and 1.0 <= self.output_rate <= 1e6):
            raise ValueError(f"output_rate = {self.output_rate!r} Hz is out of range: allowed 1 .. 1e6 Hz")
        if self.duration * self.output_rate > MAX_SAMPLES:
            raise ValueError(f"duration x output_rate = {self.duration * self.output_rate:.3g} output samples: "
                             f"at most {MAX_SAMPLES:.0e} (about {MAX_SAMPLES * 8 * N_SIGNALS / 2**30:.0f} GiB of "
                             "signals); lower output_rate or split the run")
        for name, sig in self.inputs.items():
            check_input(name, sig)
        if self.ripple is not None:
            if self.pistons is not None:
                raise ValueError("a case is at piston fidelity (pistons) or at ripple fidelity (ripple), not both")
            if not isinstance(self.ripple, RippleTable):
                raise ValueError(f"ripple = {self.ripple!r}: give a ripple table (dynamics.ripple_build.table_for)")
            if self.parameters.get("piston_bank.count", 9) != self.ripple.pistons:
                raise ValueError(f"parameter 'piston_bank.count' = {self.parameters.get('piston_bank.count', 9)!r}: "
                                 f"this case synthesises the ripple of {self.ripple.pistons} pistons (Case.ripple)")
        count = self.parameters.get("piston_bank.count")
        if self.pistons is not None and count is not None and count != self.pistons:
            raise ValueError(f"parameter 'piston_bank.count' = {count!r}: this case resolves {self.pistons} "
                             "pistons (Case.pistons); a scenario's count is set with fidelity: piston "
                             "and piston_bank.count together")
        params = layout.parameter_vector(self.parameters)
        inlet = self.inputs.get("inlet.pressure")
        if inlet is not None:
            floor = params[layout.P.fluid_vapour_pressure] - params[layout.P.fluid_atmospheric_pressure]
            if inlet.low <= floor:
                raise ValueError(f"inlet pressure falls to {inlet.low:g} Pa gauge, at or below the oil's "
                                 f"vapour pressure ({floor:g} Pa gauge with fluid.atmospheric_pressure = "
                                 f"{params[layout.P.fluid_atmospheric_pressure]:g} Pa): allowed above it")
        if self.worn:
            self._validate_worn()
        for name, sig in self.mean_modulations().items():
            if name not in layout.modulated:
                raise ValueError(f"parameter {name!r} cannot be modulated; modulable: {list(layout.modulated)}")
            spec = layout.parameter_specs[name]
            base = self.parameters.get(name, spec.default)
            if base + sig.low < spec.low or base + sig.high > spec.high:
                raise ValueError(
                    f"modulation of {name!r} takes it to {base + sig.low:g} .. {base + sig.high:g} "
                    f"{spec.unit}: allowed {spec.low:g} .. {spec.high:g} {spec.unit}")

    def _validate_worn(self) -> None:
        if self.pistons is not None:
            raise ValueError("worn: at piston fidelity one piston's wear is a modulation of piston_K.slipper_wear "
                             "or piston_K.bore_wear, not a worn piston")
        count = int(self.parameters.get("piston_bank.count", 9))
        specs = piston_layout(count).parameter_specs
        for name, sig in self.worn.items():
            if name not in specs or name.split(".")[-1] not in WEAR_GAPS:
                raise ValueError(f"worn {name!r}: give piston_K.slipper_wear or piston_K.bore_wear, "
                                 f"K in 1 .. {count} (the pump's piston count)")
            spec = specs[name]
            if sig.low < spec.low or sig.high > spec.high:
                raise ValueError(f"worn {name!r} spans {sig.low:g} .. {sig.high:g} m: allowed "
                                 f"{spec.low:g} .. {spec.high:g} m")

    #: Pieces each span between breakpoints is cut into where a worn piston's equivalent
    #: gap is a signal: the cube root of a cubic growth is not linear (a 40 µm ramp of one
    #: slipper in nine, followed at its ends alone, leaks a third too much midway; in 32
    #: pieces, under 0.5 % too much).
    EQUIVALENT_PIECES = 32

    def _gap_signals(self) -> dict[str, tuple[float, sg.Signal, list[tuple[int, sg.Signal]]]]:
        """Per worn gap parameter: its value [m], its unworn value as a signal of time (the
        parameter and its modulation) and the (piston, wear) of each piston worn beyond it."""
        out = {}
        for name, sig in sorted(self.worn.items()):
            piston, kind = name.split(".")
            gap = WEAR_GAPS[kind]
            if gap not in out:
                value = self.parameters.get(gap, MEAN_VALUE.parameter_specs[gap].default)
                mod = self.modulations.get(gap, sg.constant(0.0))
                out[gap] = (value, sg.Signal(mod.times, tuple(value + v for v in mod.values)), [])
            out[gap][2].append((int(piston.removeprefix("piston_")), sig))
        return out

    def mean_modulations(self) -> dict[str, sg.Signal]:
        """The modulations the mean-value model runs with: ``modulations``, each gap with
        worn pistons widened to their :func:`dynamics.ripple.equivalent_gap`."""
        if not self.worn:
            return self.modulations
        out = dict(self.modulations)
        count = int(self.parameters.get("piston_bank.count", 9))
        for gap, (h, base, worn) in self._gap_signals().items():
            out[gap] = sg.combine([base] + [w for _, w in worn],
                                  lambda b, *ws: equivalent_gap(b, ws, count) - h, self.EQUIVALENT_PIECES)
        return out

    def worn_pistons(self) -> list[tuple[int, int, sg.Signal, sg.Signal]]:
        """(piston, kind index of :data:`dynamics.ripple.WEAR_GAPS`, wear, unworn gap) of
        each worn piston, for :func:`dynamics.ripple.synthesise`."""
        kinds = list(WEAR_GAPS.values())
        return [(piston, kinds.index(gap), wear, base)
                for gap, (_, base, worn) in self._gap_signals().items() for piston, wear in worn]

    def channel_signals(self) -> list[sg.Signal]:
        """One signal per input channel of the layout (:data:`dynamics.layout.INPUT_NAMES`
        at mean-value fidelity)."""
        given = {**self.mean_modulations(), **self.inputs}
        return [given[name] if name in given else _channel_default(name)
                for name in self.layout().input_names]

    def output_times(self) -> np.ndarray:
        n = int(round(self.duration * self.output_rate))
        return np.arange(n + 1, dtype=np.float64) / self.output_rate


@dataclass
class Trajectory:
    """Signals of one run on its output grid: ``t`` [s] and one SI array per signal."""

    t: np.ndarray
    signals: dict[str, np.ndarray]
    status: str
    steps: int
    rejected: int
    n_valid: int

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        return self.signals[name]

    def save_npz(self, path, **extra) -> None:
        """Write ``t``, every signal and any ``extra`` arrays as plain arrays (no pickles) to exactly ``path``
        (npz format whatever its suffix), atomically: a temporary file beside it, renamed
        only once complete, so a failed write leaves no half file and no older file lost."""
        path = pathlib.Path(path)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npz")
        try:
            np.savez_compressed(tmp, t=self.t, **self.signals, **extra)
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)


def input_tables(cases: list[Case]):
    """Pack every case's channel signals into the kernel's (N, C, K) breakpoint arrays."""
    chans = [c.channel_signals() for c in cases]
    k = max(len(s.times) for ch in chans for s in ch)
    n, nc = len(cases), len(chans[0])
    in_t = np.zeros((n, nc, k))
    in_v = np.zeros((n, nc, k))
    in_n = np.zeros((n, nc), dtype=np.int64)
    for i, ch in enumerate(chans):
        for c, s in enumerate(ch):
            m = len(s.times)
            in_t[i, c, :m] = s.times
            in_v[i, c, :m] = s.values
            in_t[i, c, m:] = s.times[-1]
            in_v[i, c, m:] = s.values[-1]
            in_n[i, c] = m
    return in_t, in_v, in_n


def simulate_batch(cases: list[Case], rtol: float | None = None,
                   max_steps: int | None = None) -> list[Trajectory]:
    """Simulate cases that share a duration and output rate in one compiled call, at
    relative tolerance ``rtol`` (default: the fidelity's, :func:`dynamics.compiled.default_rtol`)."""
    if not cases:
        return []
    for c in cases:
        c.validate()
    t_out = cases[0].output_times()
    if any(c.duration != cases[0].duration or c.output_rate != cases[0].output_rate for c in cases):
        raise ValueError("a batch shares one duration and output rate")
    if any(c.pistons != cases[0].pistons or (c.ripple is None) != (cases[0].ripple is None) for c in cases):
        raise ValueError("a batch shares one fidelity (Case.pistons, Case.ripple)")
    layout = cases[0].layout()
    rtol_, atol = tolerances(rtol, layout)
    params = np.stack([layout.parameter_vector(c.parameters) for c in cases])
    in_t, in_v, in_n = input_tables(cases)
    u0 = np.array([[s(0.0) for s in c.channel_signals()] for c in cases], dtype=np.float64)
    how = np.empty(len(cases), dtype=np.int64)
    steps = max_steps if max_steps is not None else int(2e5 + 2e5 * cases[0].duration)
    model = compiled_model(cases[0].pistons)
    if model.pistons is None:
        y0 = steady_states(params, u0, rtol_, atol, how)
    else:
        y0 = run_in(model, cases, params, u0, rtol_, atol, how)
    # at ripple fidelity the mean-value model is sampled at the table's reading rate and its
    # signals interpolated linearly onto the output times: each output sample costs a
    # right-hand side, which at 50 kHz is most of a mean-value run's time
    every = ripple_stride(cases[0].output_rate) if cases[0].ripple is not None else 1
    t_model = t_out if every == 1 else t_out[np.unique(np.append(np.arange(0, t_out.size, every), t_out.size - 1))]
    out = np.empty((len(cases), t_model.size, N_SIGNALS))
    stats = np.zeros((len(cases), N_STATS), dtype=np.int64)
    y_end = np.empty_like(y0)
    grid = np.repeat(t_model[None, :], len(cases), axis=0)
    model.integrate_batch(y0, params, in_t, in_v, in_n, grid, rtol_, atol, np.inf, steps, out, stats,
                          y_end, np.ones(len(cases), dtype=np.bool_))
    if every == 1:
        runs = [{n: out[i, :, g].copy() for g, n in enumerate(SIGNAL_NAMES)} for i in range(len(cases))]
    else:
        runs = [{n: upsample(out[i, :, g], every, t_out.size) for g, n in enumerate(SIGNAL_NAMES)}
                for i in range(len(cases))]
    if cases[0].ripple is not None:
        runs = [synthesise(c.ripple, t_out, run, every, worn=c.worn_pistons()) for c, run in zip(cases, runs)]
    return [
        Trajectory(t=t_out.copy(), signals=runs[i],
                   status=NO_STEADY_STATE if how[i] == NOT_CONVERGED else STATUS_TEXT[int(stats[i, 0])],
                   steps=int(stats[i, 1]),
                   rejected=int(stats[i, 2]), n_valid=int(stats[i, 3]))
        for i in range(len(cases))
    ]


def simulate(case: Case, **kwargs) -> Trajectory:
    """Simulate one case (the batch path with one member, so the bits match a batch)."""
    return simulate_batch([case], **kwargs)[0]
