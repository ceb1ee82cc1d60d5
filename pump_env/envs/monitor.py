"""The monitoring environments, Detect and Diagnose: shared episode logic and the scalar
Gymnasium classes. The vector classes are in :mod:`pump_env.vector`."""

from __future__ import annotations

import dataclasses
import pathlib

import gymnasium as gym
import numpy as np

from dynamics.layout import G
from faults import GROUPS, PISTON_CLASS_NAMES
from faults.kinds import PER_PISTON

from ..sampler import SamplerConfig
from ..scenarios import Scenario, from_dict, load
from ..scenarios.schema import SensorSpec
from ..sensors import CHANNELS, DEFAULT_CHANNELS, MONITOR_CHANNELS, SensorSuite, decimate
from . import tasks
from .core import PumpBatch, fidelity_pistons, row_info
from .replay import Recording

DECISION_DT = 0.1  # s
#: At piston fidelity, the share of drawn episodes with slipper or piston wear whose wear
#: is one piston's (:func:`one_piston_wear`).
ONE_PISTON_SHARE = 0.5
#: Flight-control supply minimum [Pa]: a window whose outlet pressure dips below it costs 1.
P_MIN = 140e5


def resolve_scenario(value) -> Scenario:
    """A scenario from ``options["scenario"]``: a Scenario, a mapping, or a file path/name."""
    if isinstance(value, Scenario):
        return value
    if isinstance(value, dict):
        return from_dict(value)
    if isinstance(value, (str, pathlib.Path)):
        return load(value)
    raise TypeError("options['scenario'] must be a Scenario, a dict, or a file path")


def reset_options(options, allowed=("scenario",)) -> dict:
    """A reset's ``options`` checked: a dict whose keys are among ``allowed`` ({} if None)."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ValueError(f"options must be a dict (keys {', '.join(map(repr, allowed))}), "
                         f"got {type(options).__name__}")
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(f"options {unknown}: unknown key(s); allowed: {', '.join(map(repr, allowed))}")
    return options


def check_seed(seed) -> int | None:
    """A scalar env's seed as a Python int (a numpy integer too: Gymnasium's seeding takes
    ints only), or None; a seed that is neither None nor a non-negative integer, a bool
    among them, is refused."""
    if seed is not None and (isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer))
                             or seed < 0):
        raise ValueError(f"seed {seed!r}: must be a non-negative integer (or None)")
    return None if seed is None else int(seed)


class Episodes:
    """N monitoring episodes stepped together (the scalar env is N = 1)."""

    simulated = True  # False: windows come from a recording (:class:`ReplayEpisodes`)

    def __init__(self, task: str, n: int, sampler: SamplerConfig | None, channels, obs_mode: str,
                 sample_rate: float | None = None, fidelity: str = "mean", pistons: int = 9,
                 prices: tasks.DetectPrices | None = None, tables: bool = True):
        if task not in tasks.TASKS:
            raise ValueError(f"task {task!r}: allowed {', '.join(tasks.TASKS)}")
        if obs_mode not in ("scaled", "physical"):
            raise ValueError(f"obs_mode {obs_mode!r}: allowed 'scaled' or 'physical'")
        self.task = task
        count = fidelity_pistons(fidelity, pistons)
        pistons = count if fidelity == "piston" else None
        #: Detect-v4's prices; None: Detect-v2/v3's rules, whose ``cost`` is the supply dip.
        self.prices = prices
        if prices is not None and task != "detect":
            raise ValueError(f"prices are Detect's; task {task!r} has none")
        resolved = count is not None  # pistons resolved or synthesised: the one-piston class exists
        self.rules = (tasks.DetectTask(n, resolved, prices) if prices is not None
                      else tasks.TASKS[task](n, piston_fidelity=resolved))
        self.n_actions = self.rules.n_actions
        if not len(channels):
            raise ValueError(f"channels []: give one or more of {', '.join(CHANNELS)}")
        self.sensors = SensorSuite(channels)
        sampler = sampler or SamplerConfig()
        read = tuple(c for c in sampler.sensor_channels if c in self.sensors.names)
        if read != tuple(sampler.sensor_channels):  # sensor faults only on what this env reads
            sampler = dataclasses.replace(sampler, sensor_channels=read or self.sensors.names)
        self.sampler = sampler
        self.fidelity = fidelity
        ripple = None
        if fidelity == "ripple" and tables:  # read from the cache, or built there on first use
            from dynamics.ripple_build import table_for
            from dynamics.ripple_wear import with_wear

            pump = {"piston_bank.count": float(count)}
            ripple = with_wear(table_for(count, pump), pump)  # draws wear one piston (one_piston_wear)
        self.batch = PumpBatch(n, DECISION_DT, self.sensors, physical=obs_mode == "physical", pistons=pistons,
                               ripple=ripple, ripple_pistons=count if fidelity == "ripple" else None)
        if sample_rate is not None and (isinstance(sample_rate, bool)
                                        or not isinstance(sample_rate, (int, float, np.integer, np.floating))):
            raise ValueError(f"sample_rate {sample_rate!r}: must be a number of Hz (or None: the output rate)")
        rate = self.sampler.output_rate if sample_rate is None else float(sample_rate)
        if not (np.isfinite(rate) and rate > 0):
            raise ValueError(f"sample_rate {sample_rate!r} Hz: must be a positive divisor of the output "
                             f"rate ({self.sampler.output_rate:g} Hz)")
        factor = self.sampler.output_rate / rate
        if not (rate > 0 and factor >= 1 and abs(factor - round(factor)) < 1e-9
                and abs(DECISION_DT * rate - round(DECISION_DT * rate)) < 1e-9):
            raise ValueError(f"sample_rate {sample_rate!r} Hz: must divide the output rate "
                             f"({self.sampler.output_rate:g} Hz) and give whole samples per "
                             f"{DECISION_DT} s step")
        self.factor = int(round(factor))
        self.sample_rate = rate
        self.window = int(round(DECISION_DT * rate))
        self.batch.m = self.window * self.factor
        self.rngs = [np.random.default_rng() for _ in range(n)]
        self.done = np.zeros(n, dtype=bool)
        self.low_supply = np.zeros(n)  # the last window's supply dip (Detect-v4's info["low_supply"])
        self.flat = False

    def spaces(self):
        lo, hi = self.sensors.bounds(self.batch.physical)
        shape = (self.window, len(lo))
        low, high = np.broadcast_to(lo, shape), np.broadcast_to(hi, shape)
        if self.flat:
            low, high = low.reshape(-1), high.reshape(-1)
        obs = gym.spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        return obs, gym.spaces.Discrete(self.n_actions)

    def shaped(self, obs: np.ndarray) -> np.ndarray:
        """Windows (N, window, C) as the observation space has them (flattened if ``flat``)."""
        return obs.reshape(obs.shape[0], -1) if self.flat else obs

    def reset_member(self, i: int, seed=None, scenario=None) -> Scenario:
        if seed is not None:
            self.rngs[i] = np.random.default_rng(seed)
        if scenario is None:
            scenario = self.draw(int(self.rngs[i].integers(2**62)))
        else:
            scenario = self.with_sensors(resolve_scenario(scenario))
        self.load(i, scenario)
        self.done[i] = False
        return scenario

    def draw(self, key: int) -> Scenario:
        """The sampler's scenario for ``key`` (the next draw of a member's random stream),
        read by this env's sensors, at this env's fidelity (where the wear of
        :data:`ONE_PISTON_SHARE` of the worn pumps is one piston's)."""
        scenario = self.sampler.sample(key)
        if self.batch.pistons is not None:
            scenario = one_piston_wear(at_piston_fidelity(scenario, self.batch.pistons), key)
        elif self.batch.ripple_pistons is not None:
            scenario = one_piston_wear(at_piston_fidelity(scenario, self.batch.ripple_pistons, "ripple"), key)
        return self.with_sensors(scenario)

    def with_sensors(self, scenario: Scenario) -> Scenario:
        """``scenario`` with this env's sensor spec (an error if it was recorded with others)."""
        mine = {"channels": list(self.sensors.names), "sample_rate": self.sample_rate}
        unread = sorted({f.sensor for f in scenario.faults if f.sensor} - set(self.sensors.names))
        if unread:
            raise ValueError(f"scenario {scenario.name!r} has sensor faults on {unread}, which this "
                             f"environment does not read (channels {list(self.sensors.names)})")
        if scenario.sensors is None:  # the rest is validated already: no second validation
            return scenario.model_copy(update={"sensors": SensorSpec(**mine)})
        if scenario.sensors.model_dump() != mine:
            raise ValueError(f"scenario {scenario.name!r} was recorded with sensors "
                             f"{scenario.sensors.model_dump()}; this environment reads {mine}")
        return scenario

    def autoreset_member(self, i: int) -> None:
        """A vector env's automatic reset of member ``i``: the next scenario of its stream."""
        self.reset_member(i)

    def load(self, i: int, scenario: Scenario) -> None:
        """Start member ``i`` on ``scenario`` (its t = 0 steady state, labels and task state)."""
        self.batch.load(i, scenario, simulate=self.simulated)
        self.rules.load(i, scenario, self.batch.lab_onset[i])
        self.low_supply[i] = 0.0

    def record(self, i: int) -> dict:
        """The serialisable record of sub-env ``i``'s episode (its scenario)."""
        return self.batch.scenarios[i].model_dump()

    def render_data(self, i: int):
        b = self.batch
        scenario = b.scenarios[i]
        return b.k[i] / b.rate[i], self.sample_rate, scenario.modulation_windows() if scenario else []

    def first_observation(self, members) -> np.ndarray:
        """The window before the first decision: the steady pump, sampled for 0.1 s."""
        active = np.zeros(self.batch.n, dtype=bool)
        active[members] = True
        return self.shaped(self.advance(active))

    def advance(self, active: np.ndarray) -> np.ndarray:
        """Simulate the ``active`` members one decision step; their observation windows."""
        return decimate(self.batch.advance(active), self.factor)

    def window_cost(self) -> np.ndarray:
        """1 where the outlet pressure dipped below :data:`P_MIN` in the last window."""
        return (self.batch.last_signals[:, :, G.p_out].min(axis=1) < P_MIN).astype(np.float64)

    def step(self, actions: np.ndarray, active: np.ndarray):
        b = self.batch
        t_decision = b.k / b.rate  # the end of the window the actions were chosen on
        obs = self.shaped(self.advance(active))
        at_end = b.at_end()
        reward, terminated = self.rules.step(actions, t_decision, b.k / b.rate, active, at_end)
        failed = ~b.solver_ok
        terminated = (terminated | failed) & active
        truncated = at_end & ~terminated & active
        reward = np.where(active & ~failed, reward, 0.0)
        self.low_supply = self.window_cost()
        cost = self.low_supply if self.prices is None else self.rules.false_alarms  # raised only by active members
        self.done |= terminated | truncated
        return obs, reward, terminated, truncated, cost

    def infos(self, cost: np.ndarray) -> dict[str, np.ndarray]:
        """Step labels of every sub-env as arrays. ``onset_time`` is −1 before onset (NaN in
        :mod:`faults.labels`): Gymnasium's env checker compares infos with ``allclose``,
        for which NaN never equals NaN. With :attr:`prices` (Detect-v4), ``cost`` counts
        false alarms and the supply dip is ``low_supply``."""
        lab = self.batch.labels()
        out = {**lab, "cost": cost.astype(np.float64), "solver_ok": self.batch.solver_ok.copy(),
               "clipped": self.batch.clipped.copy()}
        if self.prices is not None:
            out["low_supply"] = self.low_supply.astype(np.float64)
        return out

    def info(self, i: int, cost: np.ndarray) -> dict:
        """Sub-env ``i``'s step info with Python scalars (the scalar env's form)."""
        return row_info(self.infos(cost), i)


class ReplayEpisodes(Episodes):
    """Episodes read from a dataset file instead of simulated (``episodes=PATH``).

    Detect and Diagnose observations do not depend on the actions, so an episode recorded
    by ``pump-env dataset`` (:func:`pump_env.datasets.write_dataset`) replays exactly: the
    scenario is drawn as the live env draws it (same random stream), found in the file by
    its JSON, and its stored windows, solver flags, clip counts and window costs are
    served step by step; labels and rewards are computed from the scenario as live. A
    reset to a scenario the file does not hold is an error, except a vector env's
    automatic reset (after the recorded episode of that sub-env ended): the sub-env is then
    *exhausted*, its windows are zeros and every step ends it at once with
    ``solver_ok`` False and no reward, so a runner that ignores finished sub-envs (as
    :func:`pump_env.benchmark.runner.drive` does) replays a split exactly.
    """

    simulated = False

    def __init__(self, task: str, n: int, recording, prices: tasks.DetectPrices | None = None):
        # the episodes are drawn at the recording's fidelity, never simulated: no ripple tables
        super().__init__(task, n, recording.sampler, recording.channels, recording.obs_mode,
                         recording.sample_rate, recording.fidelity, prices=prices, tables=False)
        self.recording = recording
        self.row = np.zeros(n, dtype=np.int64)  # next stored window of each member
        self.end = np.zeros(n, dtype=np.int64)
        self.exhausted = np.zeros(n, dtype=bool)
        self._cost = np.zeros(n)
        self._drawn: dict[int, Scenario] = {}  # draws seen: a replayed split is drawn again and again

    def draw(self, key: int) -> Scenario:
        if key not in self._drawn:
            self._drawn[key] = super().draw(key)
        return self._drawn[key]

    def reset_member(self, i: int, seed=None, scenario=None) -> Scenario:
        scenario = super().reset_member(i, seed, scenario)
        self.row[i], self.end[i] = self.recording.rows_of(scenario)
        self.exhausted[i] = False
        return scenario

    def autoreset_member(self, i: int) -> None:
        try:
            self.reset_member(i)
        except ValueError:  # not recorded: nothing to serve after this sub-env's episode
            self.exhausted[i] = True
            self.row[i] = self.end[i] = 0

    def advance(self, active: np.ndarray) -> np.ndarray:
        rec, b = self.recording, self.batch
        obs = np.zeros((b.n, self.window, len(self.sensors.names)), dtype=np.float32)
        b.solver_ok &= ~self.exhausted
        members = np.flatnonzero(active & b.solver_ok)
        rows = self.row[members]
        if np.any(rows >= self.end[members]):
            raise RuntimeError("the recorded episode has no more windows")
        obs[members] = rec.obs[rows]
        b.clipped = np.zeros(b.n, dtype=np.int64)
        b.clipped[members] = rec.clipped[rows]
        b.solver_ok[members] = rec.solver_ok[rows]
        self._cost = np.zeros(b.n)
        self._cost[members] = rec.cost[rows]
        self.row[members] += 1
        b.k = np.where(active, b.k + b.m, b.k)
        b.step_index = np.where(active, b.step_index + 1, b.step_index)
        return obs

    def window_cost(self) -> np.ndarray:
        return self._cost.copy()


def at_piston_fidelity(scenario: Scenario, pistons: int, fidelity: str = "piston") -> Scenario:
    """``scenario`` (drawn at mean-value fidelity) run with its ``pistons`` resolved, at
    piston fidelity or (``fidelity="ripple"``) with their ripple synthesised."""
    data = scenario.model_dump(mode="json")
    data["fidelity"] = fidelity
    data["parameters"] = {**data["parameters"], "piston_bank.count": float(pistons)}
    return from_dict(data)


def one_piston_wear(scenario: Scenario, key: int) -> Scenario:
    """A piston- or ripple-fidelity ``scenario`` whose slipper- and piston-wear entries,
    with probability :data:`ONE_PISTON_SHARE` (drawn from ``key``), all wear one piston
    (the same gap growth on that piston alone), drawn uniformly from the pump's."""
    wear = [k for k, f in enumerate(scenario.faults) if f.kind in PER_PISTON]
    rng = np.random.default_rng([int(key), 0x1B5])
    if not wear or rng.random() >= ONE_PISTON_SHARE:
        return scenario
    data = scenario.model_dump(mode="json")
    piston = int(rng.integers(1, (scenario.pistons or scenario.ripple_pistons) + 1))
    for k in wear:
        data["faults"][k]["piston"] = piston
    return from_dict(data)


def monitor_episodes(task: str, n: int, sampler: SamplerConfig | dict | None = None,
                     channels=None, obs_mode: str = "scaled",
                     sample_rate: float | None = None, episodes=None, obs_shape: str = "window",
                     fidelity: str = "mean", pistons: int = 9,
                     default_channels=MONITOR_CHANNELS, prices: tasks.DetectPrices | None = None) -> Episodes:
    """Build the batched episodes of a monitoring task from the env keyword arguments
    (``channels`` None: ``default_channels``, the env version's; ``prices``: Detect-v4's);
    with ``episodes`` (a dataset file, optionally ``PATH::SPLIT``) they are replayed from it."""
    if obs_shape not in ("window", "flat"):
        raise ValueError(f"obs_shape {obs_shape!r}: allowed 'window' (samples x channels) or 'flat'")
    if episodes is not None:
        if sampler is not None or channels is not None or obs_mode != "scaled" \
                or sample_rate is not None or fidelity != "mean":
            raise ValueError("episodes=PATH replays the environment the file was recorded with: "
                             "do not pass sampler, channels, obs_mode, sample_rate or fidelity with it")
        out = ReplayEpisodes(task, n, Recording.open(episodes), prices)
    else:
        if isinstance(sampler, dict):
            sampler = SamplerConfig(**sampler)
        elif sampler is not None and not isinstance(sampler, SamplerConfig):
            raise ValueError(f"sampler {sampler!r}: give a SamplerConfig or a dict of its fields")
        channels = default_channels if channels is None else channels
        out = Episodes(task, n, sampler, tuple(channels), obs_mode, sample_rate, fidelity, pistons, prices)
    out.flat = obs_shape == "flat"
    return out


class PumpHealthEnv(gym.Env):
    """Scalar adapter over batched episodes at N = 1 (base of every PumpHealth env)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    task = "detect"
    #: The channels read when ``channels`` is not given (the env version's).
    default_channels = MONITOR_CHANNELS

    @classmethod
    def make_episodes(cls, n: int, **kwargs):
        return monitor_episodes(cls.task, n, default_channels=cls.default_channels, **kwargs)

    def __init__(self, render_mode: str | None = None, **kwargs):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: allowed None or 'rgb_array'")
        self._episodes = self.make_episodes(1, **kwargs)
        self.observation_space, self.action_space = self._episodes.spaces()
        self.render_mode = render_mode
        self._history: list[np.ndarray] = []
        self._args = dict(kwargs, render_mode=render_mode)

    def reset(self, *, seed=None, options=None):
        seed = check_seed(seed)
        options = reset_options(options)
        super().reset(seed=seed)
        if seed is not None or not hasattr(self, "_seeded"):
            self._episodes.rngs[0] = self.np_random
            self._seeded = True
        self._episodes.reset_member(0, scenario=options.get("scenario"))
        obs = self._episodes.first_observation([0])
        self._history = [self._rows(obs[0])]
        info = self._episodes.info(0, np.zeros(1))
        self._fault_class = info["fault_class"]
        info["scenario"] = self._episodes.record(0)
        return obs[0], info

    def step(self, action):
        if self._episodes.done[0]:
            raise RuntimeError("step() called after the episode ended; call reset()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        obs, reward, terminated, truncated, cost = self._episodes.step(
            np.array([int(action)]), np.array([True]))
        self._history = (self._history + [self._rows(obs[0])])[-50:]
        info = self._episodes.info(0, cost)
        self._fault_class = info["fault_class"]
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def _rows(self, obs: np.ndarray) -> np.ndarray:
        """One observation as rows of channels (a flat one unflattened), for rendering."""
        return obs.reshape(-1, len(self._episodes.sensors.names))

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from ..plotting import render_window

        t_end, rate, windows = self._episodes.render_data(0)
        title = f"t = {t_end:.1f} s, fault now: {PISTON_CLASS_NAMES[self._fault_class]} (fault windows shaded)"
        return render_window(np.concatenate(self._history), t_end, rate,
                             self._episodes.sensors.labels(self._episodes.batch.physical), windows, title)



class DetectEnv(PumpHealthEnv):
    """Raise an alarm when each fault event begins, without false alarms.

    ## Description
    A helicopter's engine-driven, pressure-compensated axial piston pump flies a sampled
    scenario (load cycle, possibly faults; :class:`pump_env.sampler.SamplerConfig`). Every
    0.1 s the agent sees the last 0.1 s of sensor readings and decides whether the alarm
    is up.

    ## Action Space
    ``Discrete(2)``: 0 alarm down, 1 alarm up. Going from 0 to 1 *raises* an alarm; the
    episode goes on either way.

    ## Observation Space
    ``Box(float32)`` of shape (100, C): 100 samples at 1 kHz of C channels (default outlet
    pressure, case pressure, case drain flow, shaft speed and oil temperature,
    :data:`pump_env.sensors.MONITOR_CHANNELS`, as the benchmark suites read), each divided by its nominal
    value (:data:`pump_env.sensors.CHANNELS`) and clipped to [-20, 20];
    ``obs_mode="physical"`` gives SI units instead.

    ## Rewards
    Per fault event (:mod:`pump_env.envs.tasks`; the benchmark's metric counts the same
    way, :func:`pump_env.benchmark.metrics.score_alarms`), at the env's prices: the first
    alarm raised within 5 s of its start (or 1 s after it ends, if sooner) detects it,
    ``detection_reward``·(1 − 0.9·delay / 5 s); an event left undetected when that window
    closes is a miss, −``miss_cost``; an alarm raised when no event is in progress (nor
    ended less than 1 s before) is a false alarm, −``false_alarm_cost``. Otherwise 0.

    | term | argument | default | why |
    |---|---|---|---|
    | detection at delay d | ``detection_reward`` r | 1 | r·(1 − 0.9·d / 5 s): earlier is worth more |
    | miss | ``miss_cost`` m | 1 | a fault event let go |
    | false alarm | ``false_alarm_cost`` c | 220 | the benchmark's aim prices it: see below |

    The default false-alarm price comes from the benchmark's aim, 90 % of events within
    5 s at no more than 0.1 false alarms per flight hour. At the aim a monitor may let 10 %
    of the events go, each a detection (+r) turned into a miss (−m), and may raise 0.1
    false alarms per flight hour. Pricing the two allowances alike, c·0.1 = 0.1·λ·(r + m),
    gives c = λ·(r + m) = 220, with λ = 110 scored events per flight hour in benchmark v3's
    training flights (:data:`pump_env.envs.tasks.EVENTS_PER_HOUR`, derived from the
    ``detect-v3`` train split by a test). Under Detect-v3's prices (c = 1) a policy that
    flickers gains more from early detections than its false alarms cost it.

    ## Cost
    ``info["cost"]`` is the number of false alarms raised at this step (0 or 1), in
    Safety-Gymnasium's convention (a cost apart from the reward, ≥ 0 per step), so that a
    constrained learner can hold a budget of them whatever ``false_alarm_cost`` is (0 puts
    them in the cost alone). The aim's budget is
    :data:`pump_env.envs.tasks.FALSE_ALARM_BUDGET` = 0.1 per flight hour: 0.1·duration /
    3600 s per episode, 0.00167 for a 60 s flight. The supply dip that ``cost`` meant in
    v3 (the outlet pressure under 140 bar in the window) is ``info["low_supply"]``.

    ## Starting State
    The pump at the steady state of the scenario's t = 0 inputs; the first observation is
    its first 0.1 s.

    ## Episode End
    Terminated by a solver failure (``info["solver_ok"]`` False); truncated at the end of
    the scenario (60 s by default). The env truncates itself, so its spec's
    ``max_episode_steps`` is None: the length follows the sampler's ``duration``.

    ## Arguments
    ``false_alarm_cost``, ``miss_cost``, ``detection_reward`` (the prices above, each a
    finite number >= 0), ``sampler`` (SamplerConfig or dict), ``channels`` (sensor names), ``obs_mode``
    (``"scaled"`` | ``"physical"``), ``sample_rate`` (Hz, a divisor of the 1 kHz output
    rate: readings are block-averaged down to it, which shortens the window),
    ``render_mode`` (``"rgb_array"``), ``fidelity`` (``"mean"``, the default, or
    ``"piston"``: every drawn scenario runs with its pistons resolved, ``pistons`` of them,
    default 9, and the wear of half the worn pumps is moved onto one piston
    (:func:`one_piston_wear`); a count other than 9 keeps the pistons' bore, so the
    displacement scales with it; much slower than mean-value fidelity, see
    ``benchmarks/bench_dynamics.py``; or ``"ripple"``: the mean-value model with the
    ripple of ``pistons`` pistons synthesised onto each window, :mod:`dynamics.ripple`,
    its tables read from the cache or built there when the env is made, which takes
    minutes; wear is moved onto one piston as at piston fidelity, its ripple from the
    table of one worn piston), ``obs_shape`` (``"window"``, the default, or
    ``"flat"``: the window as one vector of samples x channels, row by row), ``episodes`` (a dataset file written by ``pump-env
    dataset``, ``PATH`` or ``PATH::SPLIT``: replay its recorded episodes instead of
    simulating, bit for bit the same, see :class:`ReplayEpisodes`; the other arguments
    then come from the file).
    ``reset(seed=s)`` draws the scenario from s; ``reset(options={"scenario": x})``
    replays x (a Scenario, a dict or a file); ``info["scenario"]`` at reset holds it.
    Step info: ``fault_class``, ``fault_active``, ``severity``, ``onset_time`` (per group of
    :data:`faults.GROUPS`; −1 before onset), ``t``, ``cost`` (false alarms raised at this
    step), ``low_supply`` (1 when the outlet pressure dipped below 140 bar in the window),
    ``solver_ok``, ``clipped``.

    ## Vectorized environment
    ``gymnasium.make_vec("PumpHealth/Detect-v4", num_envs=N)`` steps all N pumps in one
    compiled call (:class:`pump_env.vector.DetectVectorEnv`); sub-env i seeded s + i equals
    this env seeded s + i bit for bit.

    ## Version History
    * v4: rewards priced like operations: ``false_alarm_cost``, ``miss_cost`` and
      ``detection_reward`` are arguments, a false alarm costs 220 by default (the aim's
      price, above; v3: 1), and ``info["cost"]`` counts false alarms (v3: the supply dip,
      now ``info["low_supply"]``). Observations and episodes as v3.
      ``PumpHealth/Detect-v3`` is still registered (:class:`DetectV3Env`), as benchmark v3
      scores it.
    * v3: benchmark v3: the oil temperature probe is a fifth default channel, as every
      monitoring suite reads it (rules and rewards as v2). ``PumpHealth/Detect-v2`` is
      still registered (:class:`DetectV2Env`: four default channels).
    * v2: benchmark v2: alarms no longer end the episode and are scored per fault event
      within a maximum delay; five fault classes in the labels (slipper and piston wear are
      one class, internal leakage); sampler v2 (governor speed in every load family,
      utility missions, jams on load transients, earlier onsets).
    * v1: second physics revision (no hunting of the healthy spool, fixed metering edges,
      relief poppet, case drain law, oil temperature); replay mode.
    * v0: first release.
    """

    task = "detect"

    @classmethod
    def make_episodes(cls, n: int, false_alarm_cost: float = tasks.FALSE_ALARM_COST, miss_cost: float = 1.0,
                      detection_reward: float = 1.0, **kwargs):
        prices = tasks.DetectPrices(false_alarm_cost, miss_cost, detection_reward)
        return monitor_episodes(cls.task, n, default_channels=cls.default_channels, prices=prices, **kwargs)


class DiagnoseEnv(PumpHealthEnv):
    """Keep monitoring, or declare which fault is present.

    ## Description
    As :class:`DetectEnv`, but the agent names the fault class.

    ## Action Space
    ``Discrete(6)``: 0 keep monitoring; k = 1..5 declare class k of
    :data:`faults.CLASS_NAMES` (jamming, erosion, internal-leakage, cradle-friction,
    sensor). There is no "healthy" declaration: monitoring to the end is the healthy call.
    At piston or ripple fidelity ``Discrete(7)``: k = 6 declares one-piston leakage
    (:data:`faults.PISTON_CLASS_NAMES`), the class of an episode whose slipper and piston
    wear is all on one piston; half the drawn worn pumps have it
    (:data:`ONE_PISTON_SHARE`), the others the uniform wear of internal leakage. Its
    signature is a line at the shaft frequency in the outlet pressure and case drain
    (76.7 Hz at 4600 rpm, under the 500 Hz Nyquist frequency of the 1 kHz windows); for the
    piston ripple itself (N·f, 690 Hz at 9 pistons) pass ``sampler={"output_rate":
    10000.0}`` and ``sample_rate=10000.0``: windows of 1000 samples.

    ## Observation Space
    As :class:`DetectEnv`.

    ## Rewards
    A declaration ends the episode, +1 if it names the fault present up to that moment,
    −1 if not (a fault named before any has begun is wrong); each step with a fault
    present and undeclared costs 0.002 (0.02 per second of delay). Reaching the end
    without a declaration: +1 if the episode had no fault, −1 if it had one
    (:mod:`pump_env.envs.tasks`).

    ## Cost
    ``info["cost"]`` is 1 when the outlet pressure dipped below 140 bar in the window (the
    flight-control supply minimum, :data:`P_MIN`), else 0; it is not in the reward.

    ## Starting State
    As :class:`DetectEnv`.

    ## Episode End
    Terminated by a declaration or a solver failure; truncated at the scenario's end.

    ## Arguments
    As :class:`DetectEnv`.

    ## Vectorized environment
    :class:`pump_env.vector.DiagnoseVectorEnv`, bit-identical per sub-env.

    ## Version History
    * v3: the oil temperature probe is a fifth default channel, as :class:`DetectEnv`
      (rules and rewards as v2; ``PumpHealth/Diagnose-v2``, :class:`DiagnoseV2Env`, is still
      registered).
    * v2: benchmark v2: a declaration is judged by the faults present when it is made, the
      delay is charged, no healthy declaration, five classes (sampler v2 as
      :class:`DetectEnv`).
    * v1: second physics revision, as :class:`DetectEnv`.
    * v0: first release.
    """

    task = "diagnose"


class DetectV3Env(DetectEnv):
    """``PumpHealth/Detect-v3``: :class:`DetectEnv` at v3's prices (+1 at best for a
    detection, −1 a miss, −1 a false alarm; :data:`pump_env.envs.tasks.V2_PRICES`, not
    arguments) with ``info["cost"]`` the supply dip; kept because benchmark v3's suites
    score it."""

    make_episodes = classmethod(PumpHealthEnv.make_episodes.__func__)


class DetectV2Env(DetectV3Env):
    """``PumpHealth/Detect-v2``: :class:`DetectV3Env` reading the four channels of
    :data:`pump_env.sensors.DEFAULT_CHANNELS` by default (no oil temperature), as v2 did;
    kept so that results recorded on v2 replay."""

    default_channels = DEFAULT_CHANNELS


class DiagnoseV2Env(DiagnoseEnv):
    """``PumpHealth/Diagnose-v2``: :class:`DiagnoseEnv` with v2's four default channels
    (see :class:`DetectV2Env`)."""

    default_channels = DEFAULT_CHANNELS


__all__ = ["DetectEnv", "DetectV2Env", "DetectV3Env", "DiagnoseEnv", "DiagnoseV2Env", "GROUPS"]
