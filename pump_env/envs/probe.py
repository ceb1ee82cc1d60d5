"""``PumpHealth/Probe-v0``: active diagnosis on a ground test.

The seed paper's test bench as an environment: a pump on the ground, its shaft at the
rated speed, the oil warmed to a drawn temperature, one fault present from the start (or
none), and an agent that drives the loading valve to find out which. What each probe
reveals, and why, is in ``docs/probe.md``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from dynamics.layout import G
from faults import CLASS_NAMES

from ..sampler import SamplerConfig
from ..scenarios import Scenario, from_dict
from ..sensors import MONITOR_CHANNELS, SensorSuite
from .core import PumpBatch
from .monitor import DECISION_DT, check_seed, reset_options, resolve_scenario

#: The loading-valve openings the agent may command (1 fully open: the rated load; 0 shut:
#: dead head), action k < len(OPENINGS) commanding OPENINGS[k].
OPENINGS = (1.0, 0.6, 0.35, 0.2, 0.1, 0.05, 0.02, 0.0)
#: The verdicts, action len(OPENINGS) + k declaring VERDICTS[k]: the classes of
#: :data:`faults.CLASS_NAMES` (healthy first), so that a verdict's index is its class label.
VERDICTS = CLASS_NAMES
#: Time the valve takes to move to a commanded opening [s] (a linear ramp).
VALVE_TRAVEL = 0.02
#: The longest test [s]: reaching it without a verdict is a wrong one.
TEST_TIME = 20.0
#: Price of test time, per second (the bench, its crew and the fuel of a ground run).
TEST_COST = 0.01
#: Price of a decision step in which the relief valve opened: a pressure excursion past the
#: pump's limits (the relief cracks at 230 bar) that a ground test must not provoke.
EXCURSION_COST = 0.05
#: Relief flow above which a window counts as an excursion [m³/s] (0.06 L/min).
RELIEF_FLOW = 1e-6
#: The drawn faults (:class:`pump_env.sampler.SamplerConfig` fields): every class, cradle
#: friction included (its hysteresis is what a sweep up and down shows), severities from
#: incipient (0.15, below Diagnose's 0.3) to full, jams of every make-up (pure stiction,
#: pure obstruction, both), oil warmed to 20 .. 80 °C; a sixth of the pumps are healthy.
GROUND_TEST = SamplerConfig(duration=TEST_TIME, p_healthy=1.0 / 6.0, severity_range=(0.15, 1.0),
                            fault_weights={"jamming": 1.0, "erosion": 1.0, "slipper-wear": 0.5,
                                           "piston-wear": 0.5, "cradle-friction": 1.0, "sensor": 1.0})
TEMPERATURE_RANGE = (20.0, 80.0)


def ground_test(seed: int) -> Scenario:
    """The ground test of ``seed``: the valve open (the env moves it), the oil at a drawn
    temperature, and :data:`GROUND_TEST`'s fault present from t = 0 to the end (a jam is
    one episode the whole test long: a contaminated spool stays contaminated on the bench)."""
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng([int(seed), 0x9B0E])
    faults = [] if rng.random() < GROUND_TEST.p_healthy else GROUND_TEST.draw_fault(rng, onset=0.0)
    for fault in faults:
        for episode in fault.get("episodes", []):
            episode["duration"] = TEST_TIME
    return from_dict({
        "name": f"ground-test-{seed}", "description": f"ground test, seed {seed}",
        "duration": TEST_TIME, "output_rate": 1000.0,
        "load_opening": {"kind": "constant", "value": OPENINGS[0]},
        "oil_temperature": {"kind": "constant", "value": round(float(rng.uniform(*TEMPERATURE_RANGE)), 3)},
        "faults": faults, "noise_seed": int(rng.integers(2**62)),
        "sensors": {"channels": list(MONITOR_CHANNELS), "sample_rate": 1000.0},
    })


class ProbeEnv(gym.Env):
    """Drive the loading valve of a pump on a ground test, then say what is wrong with it.

    ## Description
    A pump on the test bench (the seed paper's set-up): shaft at the rated speed, oil
    warmed to 20 .. 80 °C, one fault present from the start or none (:func:`ground_test`:
    every fault class, cradle friction included, severities from incipient to full, jams
    of pure stiction, pure obstruction or both). Every 0.1 s the agent sees the last 0.1 s
    of sensor readings and either moves the loading valve or ends the test with a verdict.
    A passive monitor cannot see a pure-stiction jam at a steady load (the spool need not
    move); a load step makes it stick and slip. Erosion shows in the static
    characteristic at part flow, leakage in the case drain under pressure, cradle
    friction as hysteresis between a sweep down and up (``docs/probe.md``).

    ## Action Space
    ``Discrete(14)``: k = 0..7 commands the valve opening ``OPENINGS[k]`` (1.0, 0.6, 0.35,
    0.2, 0.1, 0.05, 0.02, 0.0), reached over 20 ms; k = 8..13 declares ``VERDICTS[k − 8]``
    (healthy, jamming, erosion, internal-leakage, cradle-friction, sensor) and ends the
    test.

    ## Observation Space
    ``Box(-b, b, (100, 7), float32)``: the window's 100 readings of the five monitor
    channels (as Diagnose's, scaled by their nominal values, or SI with
    ``obs_mode="physical"``), then two columns: the valve opening commanded and the test
    time elapsed over its 20 s limit.

    ## Rewards
    Each valve step costs 0.001 (0.01 per second of test, ``TEST_COST``) and 0.05 more
    if the relief valve opened in its window (``EXCURSION_COST``: the test drove the pump
    past its limits). A verdict earns +1 if it names the class present, −1 if not;
    reaching 20 s without one earns −1.

    ## Cost
    ``info["cost"]`` is 1 for a step in which the relief valve opened, else 0 (it is also
    priced in the reward).

    ## Starting State
    The pump at its steady state with the valve open, then its first 0.1 s read.

    ## Episode End
    Terminated by a verdict, at 20 s of test (the elapsed time is observed, so the limit
    is part of the task), or by a solver failure (``info["solver_ok"]`` False, reward 0).

    ## Arguments
    ``obs_mode`` ("scaled" or "physical"). ``reset(options={"scenario": ...})`` runs a
    given ground test (a :class:`pump_env.scenarios.Scenario`, a dict or a built-in name)
    instead of a drawn one; its load is the valve's, so its ``load_opening`` only sets
    where the valve starts.

    ## Vectorized environment
    Gymnasium's ``SyncVectorEnv`` (``gym.make_vec(..., vectorization_mode="sync")``).

    ## Version History
    * v0: first release.
    """

    metadata = {"render_modes": []}

    def __init__(self, render_mode: str | None = None, obs_mode: str = "scaled"):
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r}: Probe-v0 renders nothing (allowed None)")
        if obs_mode not in ("scaled", "physical"):
            raise ValueError(f"obs_mode {obs_mode!r}: allowed 'scaled' or 'physical'")
        self.render_mode = None
        self.sensors = SensorSuite(MONITOR_CHANNELS)
        self.batch = PumpBatch(1, DECISION_DT, self.sensors, physical=obs_mode == "physical")
        self.window = int(round(DECISION_DT * 1000.0))
        self.batch.m = self.window
        lo, hi = self.sensors.bounds(self.batch.physical)
        shape = (self.window, len(lo))
        low = np.concatenate([np.broadcast_to(lo, shape), np.zeros((self.window, 2))], axis=1)
        high = np.concatenate([np.broadcast_to(hi, shape), np.ones((self.window, 2))], axis=1)
        self.observation_space = gym.spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(len(OPENINGS) + len(VERDICTS))
        self._valve = self.batch.layout.input_names.index("load_circuit.opening")
        self._done = True

    def reset(self, *, seed=None, options=None):
        seed = check_seed(seed)
        options = reset_options(options)
        super().reset(seed=seed)
        scenario = options.get("scenario")
        scenario = ground_test(int(self.np_random.integers(2**62))) if scenario is None else resolve_scenario(scenario)
        b = self.batch
        b.load(0, scenario)
        b._fit_tables(2)
        self._opening = float(scenario.load_opening.build()(0.0))
        self._done = False
        obs = self._observe(b.advance(np.ones(1, dtype=bool))[0])
        return obs, self._info(0.0)

    def step(self, action):
        if self._done:
            raise RuntimeError("step() called after the episode ended; call reset()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        b, action = self.batch, int(action)
        if action >= len(OPENINGS):  # a verdict ends the test, judged by the class present
            self._done = True
            right = action - len(OPENINGS) == int(b.labels()["fault_class"][0])
            return self._observe(self._last), 1.0 if right else -1.0, True, False, self._info(0.0)
        self._command(OPENINGS[action])
        obs = self._observe(b.advance(np.ones(1, dtype=bool))[0])
        if not b.solver_ok[0]:
            self._done = True
            return obs, 0.0, True, False, self._info(0.0)
        excursion = float(b.last_signals[0, :, G.q_relief].max() > RELIEF_FLOW)
        reward = -TEST_COST * DECISION_DT - EXCURSION_COST * excursion
        self._done = bool(b.at_end()[0])
        if self._done:
            reward -= 1.0  # no verdict within the test's time
        return obs, reward, self._done, False, self._info(excursion)

    def _command(self, opening: float) -> None:
        """The valve from where it stands now to ``opening`` over :data:`VALVE_TRAVEL`."""
        b, c = self.batch, self._valve
        now = b.k[0] / b.rate[0]
        b.in_t[0, c, :] = now + VALVE_TRAVEL
        b.in_t[0, c, 0] = now
        b.in_v[0, c, :] = opening
        b.in_v[0, c, 0] = self._opening
        b.in_n[0, c] = 2
        self._opening = opening

    def _observe(self, window: np.ndarray) -> np.ndarray:
        """The sensor window with the commanded opening and the elapsed test time."""
        self._last = window
        b = self.batch
        extra = np.broadcast_to([self._opening, min(1.0, b.k[0] / b.rate[0] / TEST_TIME)], (self.window, 2))
        return np.concatenate([window, extra], axis=1).astype(np.float32)

    def _info(self, cost: float) -> dict:
        b = self.batch
        return {"fault_class": int(b.labels()["fault_class"][0]), "t": float(b.k[0] / b.rate[0]),
                "opening": self._opening, "cost": cost, "solver_ok": bool(b.solver_ok[0])}
