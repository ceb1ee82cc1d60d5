"""Maintain-v2: over the pump's service life, choose each flight to continue, inspect or
replace.

Each step is one flight of :data:`FLIGHT_HOURS`: slipper wear, piston wear and edge
erosion grow by seeded gamma processes (:class:`faults.GammaDegradation`), and after the
flight the monitoring system runs a 1 s built-in test (BIT: valve open, closed 0.3 s,
open) at the pump's current degradation; its readings, block-averaged to 100 Hz, are the
observation. A service life is one seed (``life_seed``); the k-th pump fitted in it
(k = 0 the first, k = 1 after the first replacement, ...) degrades along
:func:`pump_seed` (life_seed, k), so a recorded life replays exactly, replacements included.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from dynamics.layout import G
from faults import GROUPS, PHYSICAL, GammaDegradation

from ..scenarios import from_dict
from ..sensors import DEFAULT_CHANNELS, SensorSuite, decimate
from .core import PumpBatch, fidelity_pistons, row_info
from .monitor import PumpHealthEnv, at_piston_fidelity

FLIGHT_HOURS = 2.0
BIT_DURATION = 1.0  # s
BIT_RATE = 1000.0  # Hz
DECIMATION = 10
#: The BIT load: open 0.5 s (steady checks on [0.3, 0.5) s), closed 0.3 s, open again.
BIT_LOAD = {"kind": "steps", "initial": 1.0, "steps": [[0.5, 0.0], [0.8, 1.0]]}
WEAR_KINDS = ("slipper-wear", "piston-wear", "erosion")


def pump_seed(life_seed: int, k: int) -> int:
    """Seed of the wear processes of the ``k``-th pump fitted in the life ``life_seed``."""
    return int(np.random.default_rng([int(life_seed), int(k), 0x9A3F]).integers(2**62))


@dataclass(frozen=True)
class MaintainConfig:
    """Costs [flight units], failure limits (SI) and wear processes of Maintain-v2."""

    max_flights: int = 500
    inspect_cost: float = 1.0
    replace_cost: float = 20.0
    failure_cost: float = 100.0
    case_drain_limit: float = 1.5e-3 / 60.0  # m^3/s at the BIT's steady rated check
    pressure_band: tuple[float, float] = (150e5, 172e5)  # Pa, BIT steady regulation
    wear_rates: dict = field(default_factory=lambda: {
        "slipper-wear": 1.2e-3, "piston-wear": 8e-4, "erosion": 1.5e-3})  # severity per hour
    rate_cv: float = 0.4
    shape_per_hour: float = 0.2

    def __post_init__(self) -> None:
        if self.max_flights < 1:
            raise ValueError("max_flights must be >= 1")
        if set(self.wear_rates) - set(WEAR_KINDS):
            raise ValueError(f"wear_rates: kinds allowed {', '.join(WEAR_KINDS)}")
        for name in ("inspect_cost", "replace_cost", "failure_cost"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} = {getattr(self, name)!r}: costs must be >= 0")
        lo, hi = self.pressure_band
        if not 0 < lo < hi:
            raise ValueError(f"pressure_band = {self.pressure_band!r} Pa: need 0 < low < high")


class MaintainEpisodes:
    """N pumps' service lives stepped flight by flight (the scalar env is N = 1)."""

    def __init__(self, n: int, config: MaintainConfig | dict | None = None, channels=DEFAULT_CHANNELS,
                 obs_mode: str = "scaled", fidelity: str = "mean", pistons: int = 9):
        if isinstance(config, dict):
            config = MaintainConfig(**config)
        if obs_mode not in ("scaled", "physical"):
            raise ValueError(f"obs_mode {obs_mode!r}: allowed 'scaled' or 'physical'")
        self.config = config or MaintainConfig()
        if len(tuple(channels)) < len(WEAR_KINDS) + 1:
            raise ValueError(f"channels {list(channels)}: Maintain needs at least {len(WEAR_KINDS) + 1}, "
                             f"since its last observation row carries the {len(WEAR_KINDS)} wear "
                             "severities an inspection reveals and a flag")
        self.sensors = SensorSuite(tuple(channels))
        self.pistons = fidelity_pistons(fidelity, pistons, allowed=("mean", "piston"))
        self.batch = PumpBatch(n, BIT_DURATION, self.sensors, physical=obs_mode == "physical",
                               pistons=self.pistons)
        self.processes = {k: GammaDegradation(k, r, self.config.rate_cv, self.config.shape_per_hour)
                          for k, r in self.config.wear_rates.items()}
        self.n = n
        self.rngs = [np.random.default_rng() for _ in range(n)]
        self.life_seed = np.zeros(n, dtype=np.int64)
        self.pumps_fitted = np.zeros(n, dtype=np.int64)  # replacements so far in the life
        self.pump_seed = np.zeros(n, dtype=np.int64)
        self.age = np.zeros(n)
        self.flights = np.zeros(n, dtype=np.int64)
        self.inspected = np.zeros(n, dtype=bool)
        self.severity = np.zeros((n, len(GROUPS)))
        self.done = np.zeros(n, dtype=bool)
        self.failed = np.zeros(n, dtype=bool)

    def spaces(self):
        lo, hi = self.sensors.bounds(self.batch.physical)
        rows = int(BIT_DURATION * BIT_RATE) // DECIMATION
        low = np.vstack([np.broadcast_to(lo, (rows, lo.size)), np.zeros((1, lo.size))])
        high = np.vstack([np.broadcast_to(hi, (rows, hi.size)), np.full((1, hi.size), self.sensors.bound)])
        return (gym.spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32),
                gym.spaces.Discrete(3))

    def autoreset_member(self, i: int) -> None:
        """A vector env's automatic reset of member ``i``: the next life of its stream."""
        self.reset_member(i)

    def reset_member(self, i: int, seed=None, scenario=None) -> None:
        if seed is not None:
            self.rngs[i] = np.random.default_rng(seed)
        if scenario is not None:  # replay a recorded service life
            seed_of_life = scenario.get("life_seed") if isinstance(scenario, dict) else None
            if isinstance(seed_of_life, bool) or not isinstance(seed_of_life, (int, np.integer)) \
                    or not 0 <= seed_of_life < 2**63:
                raise ValueError(f"scenario {scenario!r}: a Maintain scenario is a service-life record "
                                 "{'life_seed': an integer 0 .. 2**63 - 1} (info['scenario'] of a reset)")
            if scenario.get("pistons") != self.pistons:
                raise ValueError(f"scenario {scenario!r}: a service life recorded with pistons = "
                                 f"{scenario.get('pistons')!r} (None: mean-value fidelity); this environment "
                                 f"runs pistons = {self.pistons!r}")
            self.life_seed[i] = int(seed_of_life)
        else:
            self.life_seed[i] = int(self.rngs[i].integers(2**62))
        self.pumps_fitted[i] = 0
        self.pump_seed[i] = pump_seed(self.life_seed[i], 0)
        self.age[i] = 0.0
        self.flights[i] = 0
        self.done[i] = False
        self.failed[i] = False
        self.inspected[i] = False

    def record(self, i: int) -> dict:
        return {"life_seed": int(self.life_seed[i]), "config": dataclasses.asdict(self.config),
                "pistons": self.pistons}

    def _run_bit(self, members: np.ndarray) -> np.ndarray:
        for i in np.flatnonzero(members):
            faults = []
            for k, proc in self.processes.items():
                level = float(proc.level(int(self.pump_seed[i]), [self.age[i]])[0])
                level = min(level, PHYSICAL[k].max_severity)
                self.severity[i, GROUPS.index(k)] = level
                if level > 0:
                    faults.append({"kind": k, "onset": 0.0, "severity": level})
            bit = from_dict({
                "name": f"bit-{self.pump_seed[i]}-{self.flights[i]}", "duration": BIT_DURATION,
                "output_rate": BIT_RATE, "load_opening": BIT_LOAD, "faults": faults,
                "noise_seed": (int(self.pump_seed[i]) * 1_000_003 + int(self.flights[i])) % 2**62})
            self.batch.load(i, bit if self.pistons is None else at_piston_fidelity(bit, self.pistons))
        window = decimate(self.batch.advance(members), DECIMATION)
        n, m, c = window.shape
        obs = np.zeros((n, m + 1, c), dtype=np.float32)
        obs[:, :-1] = window
        shown = members & self.inspected
        obs[shown, -1, :3] = np.clip(self.severity[shown][:, [GROUPS.index(k) for k in WEAR_KINDS]],
                                     0.0, self.sensors.bound)
        obs[shown, -1, 3:] = 1.0
        sig = self.batch.last_signals
        steady = slice(int(0.3 * BIT_RATE), int(0.5 * BIT_RATE))
        q_case = sig[:, steady, G.q_case].mean(axis=1)
        p_out = sig[:, steady, G.p_out].mean(axis=1)
        lo, hi = self.config.pressure_band
        self.failed = members & ((q_case > self.config.case_drain_limit) | (p_out < lo) | (p_out > hi)
                                 | ~self.batch.solver_ok)
        return obs

    def first_observation(self, members) -> np.ndarray:
        active = np.zeros(self.n, dtype=bool)
        active[members] = True
        self.inspected[active] = False
        return self._run_bit(active)

    def step(self, actions: np.ndarray, active: np.ndarray):
        cfg = self.config
        replace = active & (actions == 2)
        cost = np.where(replace, cfg.replace_cost, 0.0) + np.where(active & (actions == 1), cfg.inspect_cost, 0.0)
        for i in np.flatnonzero(replace):
            self.pumps_fitted[i] += 1
            self.pump_seed[i] = pump_seed(self.life_seed[i], self.pumps_fitted[i])
            self.age[i] = 0.0
        self.inspected = active & (actions == 1)
        self.age = np.where(active, self.age + FLIGHT_HOURS, self.age)
        self.flights = np.where(active, self.flights + 1, self.flights)
        obs = self._run_bit(active)
        cost = cost + np.where(self.failed, cfg.failure_cost, 0.0)
        terminated = self.failed & active
        truncated = active & ~terminated & (self.flights >= cfg.max_flights)
        self.done |= terminated | truncated
        return obs, -cost, terminated, truncated, cost

    def infos(self, cost: np.ndarray) -> dict[str, np.ndarray]:
        """``fault_class`` is the most worn component's class once its severity passes 0.5."""
        worst = self.severity.argmax(axis=1)
        labels = np.array([PHYSICAL[g].label if g in PHYSICAL else 0 for g in GROUPS])
        cls = np.where(self.severity.max(axis=1) > 0.5, labels[worst], 0).astype(np.int64)
        return {"fault_class": cls, "fault_active": self.severity > 0.0, "severity": self.severity.copy(),
                "onset_time": np.where(self.severity > 0.0, 0.0, -1.0), "t": self.age * 3600.0,
                "cost": cost.astype(np.float64), "solver_ok": self.batch.solver_ok.copy(),
                "clipped": self.batch.clipped.copy()}

    def info(self, i: int, cost: np.ndarray) -> dict:
        return row_info(self.infos(cost), i)

    def render_data(self, i: int):
        return BIT_DURATION, BIT_RATE / DECIMATION, []


class MaintainEnv(PumpHealthEnv):
    """Over the pump's service life, choose each flight whether to continue, inspect or replace.

    ## Description
    One episode is one pump's service life (:class:`MaintainConfig`): slipper wear, piston
    wear and edge erosion grow flight by flight (2 h each) along seeded gamma processes.
    After each flight a 1 s built-in test runs at the current degradation.

    ## Action Space
    ``Discrete(3)``: 0 continue, 1 inspect (costs ``inspect_cost``; the next observation's
    last row reveals the true wear severities), 2 replace (costs ``replace_cost``; a new pump).

    ## Observation Space
    ``Box(float32)`` of shape (101, C): the BIT readings block-averaged to 100 Hz (scaled
    as in :class:`pump_env.envs.monitor.DetectEnv`), then a row holding the slipper, piston
    and erosion severities and a flag 1 after an inspection (zeros otherwise).

    ## Rewards
    Minus the flight's cost: inspection, replacement, and ``failure_cost`` when the BIT
    finds the pump failed (case drain above ``case_drain_limit`` or regulation outside
    ``pressure_band``), which grounds the aircraft. The prices are ``config``'s:
    ``inspect_cost`` 1, ``replace_cost`` 20, ``failure_cost`` 100 by default.

    ## Cost
    ``info["cost"]`` is the flight's cost, the reward's negative (the prices above).

    ## Starting State
    A new pump (age 0 h); the first observation is its first BIT.

    ## Episode End
    Terminated by a failure (or a solver failure); truncated after ``max_flights``.

    ## Arguments
    ``config`` (MaintainConfig or dict), ``channels``, ``obs_mode``, ``render_mode``,
    ``fidelity`` and ``pistons`` (as :class:`pump_env.envs.monitor.DetectEnv`: at
    ``"piston"`` every BIT runs with its pistons resolved, after a 0.4 s run-in; the wear
    stays uniform over the pistons; ``"ripple"`` is refused: the built-in test runs at
    ``"mean"`` or ``"piston"``).
    ``reset(options={"scenario": info["scenario"]})`` replays a recorded service life
    (``{"life_seed": ...}``), its replacement pumps included.

    ## Vectorized environment
    :class:`pump_env.vector.MaintainVectorEnv`, bit-identical per sub-env.

    ## Version History
    * v2: a replacement pump's wear follows :func:`pump_seed` of the life's seed and the
      replacement's index, so ``reset(options={"scenario": info["scenario"]})`` replays a
      whole life (v1 drew replacements from the env's generator: replays diverged);
      the scenario record holds ``life_seed``.
    * v1: second physics revision, as :class:`pump_env.envs.monitor.DetectEnv`.
    * v0: first release.
    """

    task = "maintain"

    def _rows(self, obs: np.ndarray) -> np.ndarray:
        """The BIT readings of one observation, without its inspection row."""
        return obs[:-1]

    @classmethod
    def make_episodes(cls, n: int, **kwargs):
        return MaintainEpisodes(n, **kwargs)
