"""Task rules shared by the scalar and vector environments, vectorised over sub-envs, and
the per-event scoring the benchmark metrics use, so that reward and metric agree.

Detect (v2 .. v4) — action 1 means "the alarm is up" this step, 0 "down". An alarm is *raised* at
a decision time when the action goes from 0 to 1 (holding it up raises nothing new). Each
fault event (:func:`fault_events`: a jam episode, a progressive fault from its onset, a
sensor fault) has a detection window [start, min(start + :data:`MAX_DELAY`, end +
:data:`GRACE`)). A raise inside the window of an event not yet detected detects it and
earns r·(1 − 0.9·delay / MAX_DELAY); a raise outside every event's [start, end + GRACE)
is a false alarm, −c; a raise inside that span but past the window (late, or a repeat)
earns 0. An event whose window closes undetected is a miss, −m, on the step it closes. An
event whose window would close after the episode's end is not scored (neither hit nor
miss). Alarms do not end the episode: a monitor keeps monitoring. The prices
(:class:`DetectPrices`): Detect-v2 and v3 pay r = c = m = 1 (:data:`V2_PRICES`); Detect-v4
takes them as arguments, its false alarm priced from the benchmark's aim by default
(:data:`FALSE_ALARM_COST`), and counts each false alarm in the step's ``cost`` as well, so
that constrained RL can hold a budget of them (:data:`FALSE_ALARM_BUDGET`).

Diagnose-v2 — action k >= 1 declares class k of :data:`faults.CLASS_NAMES` (jamming,
erosion, internal-leakage, cradle-friction, sensor) and ends the episode; 0 keeps
monitoring. A declaration at decision time t is judged against the faults present up to
t (:func:`class_up_to`: the lowest class among the fault groups whose first onset is at or
before t): +1 if it names that class, −1 if not (naming a fault before any has begun is
wrong). While a fault is present and undeclared each step costs :data:`DELAY_COST`, so
waiting is not free. Monitoring to the end is the healthy call: +1 if the episode had no
fault, −1 if it had one. At piston fidelity there is a sixth fault class,
one-piston leakage (:data:`faults.PISTON_CLASS_NAMES`): leakage whose wear events begun
so far are all on one and the same piston (:func:`faults.one_piston_until`) must be
declared as that, not as internal leakage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from faults import CLASS_NAMES, GROUP_CLASS, PISTON_CLASS_NAMES, class_up_to, episode_class, one_piston_until

MAX_DELAY = 5.0  # s: latest detection that counts, after a fault event's start
GRACE = 1.0  # s: after an event ends, a raise still belongs to it (not a false alarm)
DELAY_COST = 0.002  # per 0.1 s step with a fault present and undeclared (0.02 per second)
#: The benchmark's Detect aim (README, "Benchmark"): 90 % of fault events detected within
#: :data:`MAX_DELAY` at no more than 0.1 false alarms per flight hour.
AIM_DETECTION, AIM_FALSE_ALARMS_PER_HOUR = 0.9, 0.1
#: Scored fault events per flight hour of benchmark v3's training distribution (the
#: ``detect-v3`` suite's ``train`` split, drawn from its scenarios alone; a test derives it).
EVENTS_PER_HOUR = 110.0
#: Detect-v4's default price of a false alarm, from the aim: at the aim a monitor may let
#: 10 % of the events go (each a detection worth r = 1 turned into a miss costing m = 1)
#: and raise 0.1 false alarms per flight hour, so pricing the aim's two allowances alike,
#: c·0.1 = 0.1·λ·(r + m), gives c = λ·(r + m) with λ = :data:`EVENTS_PER_HOUR`: 220.
FALSE_ALARM_COST = round((1.0 - AIM_DETECTION) * EVENTS_PER_HOUR * (1.0 + 1.0) / AIM_FALSE_ALARMS_PER_HOUR, 6)
#: The aim's false-alarm allowance as a cost budget per flight hour: Detect-v4 counts one
#: cost per false alarm (``info["cost"]``), so an episode of ``duration`` seconds keeps
#: within the aim while its expected cost is at most ``FALSE_ALARM_BUDGET * duration / 3600``.
FALSE_ALARM_BUDGET = AIM_FALSE_ALARMS_PER_HOUR


@dataclass(frozen=True)
class DetectPrices:
    """Detect's prices: ``detection_reward`` r for a detection at zero delay (falling to
    0.1·r at :data:`MAX_DELAY`), ``false_alarm_cost`` c and ``miss_cost`` m, each a
    finite number >= 0 (rewards are r·(…), −c and −m)."""

    false_alarm_cost: float = FALSE_ALARM_COST
    miss_cost: float = 1.0
    detection_reward: float = 1.0

    def __post_init__(self):
        for name in ("false_alarm_cost", "miss_cost", "detection_reward"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ValueError(f"{name} {value!r}: give a number >= 0")
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} = {value!r}: must be a finite number >= 0")
            object.__setattr__(self, name, float(value))


#: Detect-v2's and v3's prices: +1 at best for a detection, −1 a false alarm, −1 a miss.
V2_PRICES = DetectPrices(false_alarm_cost=1.0, miss_cost=1.0, detection_reward=1.0)


def detection_reward(delay: np.ndarray, prices: DetectPrices = V2_PRICES) -> np.ndarray:
    """Reward of detecting an event ``delay`` [s] after its start (0 <= delay < MAX_DELAY)."""
    return prices.detection_reward * (1.0 - 0.9 * np.asarray(delay) / MAX_DELAY)


def fault_events(events, duration: float) -> np.ndarray:
    """(E, 3) array of (start, end, scored) of every fault event in an episode of
    ``duration`` [s]: one row per active interval of each :class:`faults.FaultEvent` that
    starts inside the episode; ``scored`` is 1 when its detection window closes by the end."""
    rows = []
    for ev in events:
        for a, b in ev.intervals():
            if a < duration:
                close = min(a + MAX_DELAY, b + GRACE)
                rows.append((a, b, 1.0 if close <= duration else 0.0))
    return np.array(sorted(rows), dtype=np.float64).reshape(-1, 3)


class DetectTask:
    """Detect's per-event bookkeeping for N sub-envs at ``prices`` (see the module
    docstring); after each step, :attr:`false_alarms` holds how many false alarms each
    sub-env raised in it."""

    n_actions = 2

    def __init__(self, n: int, piston_fidelity: bool = False, prices: DetectPrices = V2_PRICES):
        # an event is scored alike at either fidelity: ``piston_fidelity`` changes nothing
        self.prices = prices
        self.false_alarms = np.zeros(n)
        self.events = np.zeros((n, 0, 3))
        self.detected = np.zeros((n, 0), dtype=bool)
        self.closed = np.zeros((n, 0), dtype=bool)
        self.alarm_up = np.zeros(n, dtype=bool)

    def load(self, i: int, scenario, onsets: np.ndarray) -> None:
        ev = fault_events(scenario.fault_events(), scenario.duration)
        if ev.shape[0] > self.events.shape[1]:
            grow = ev.shape[0] - self.events.shape[1]
            pad = np.broadcast_to(np.array([np.inf, np.inf, 0.0]), (self.events.shape[0], grow, 3))
            self.events = np.concatenate([self.events, pad], axis=1)
            self.detected = np.pad(self.detected, ((0, 0), (0, grow)))
            self.closed = np.pad(self.closed, ((0, 0), (0, grow)))
        self.events[i] = (np.inf, np.inf, 0.0)  # padding: never starts, never scored
        self.events[i, :ev.shape[0]] = ev
        self.detected[i] = False
        self.closed[i] = False
        self.alarm_up[i] = False

    def step(self, actions, t_decision, t_after, active, at_end):
        """(reward, terminated) of this step; ``t_decision`` the time of the observation
        acted on, ``t_after`` the time reached by the step [s]."""
        start, end, scored = self.events[:, :, 0], self.events[:, :, 1], self.events[:, :, 2] > 0
        t = np.asarray(t_decision, dtype=np.float64)[:, None]
        up = (np.asarray(actions) == 1) & active
        raised = up & ~self.alarm_up
        self.alarm_up = np.where(active, up, self.alarm_up)
        close = np.minimum(start + MAX_DELAY, end + GRACE)
        open_ = (start <= t) & (t < close) & ~self.detected & ~self.closed
        hit = raised[:, None] & open_
        belongs = ((start <= t) & (t < end + GRACE)).any(axis=1)
        reward = np.where(scored & hit, detection_reward(np.where(hit, t - start, 0.0), self.prices), 0.0).sum(axis=1)
        self.false_alarms = (raised & ~belongs).astype(np.float64)
        reward -= self.prices.false_alarm_cost * self.false_alarms
        self.detected |= hit
        missed = active[:, None] & scored & ~self.detected & ~self.closed \
            & (close <= np.asarray(t_after, dtype=np.float64)[:, None])
        self.closed |= missed
        reward -= self.prices.miss_cost * missed.sum(axis=1)
        return reward, np.zeros_like(active)


class DiagnoseTask:
    """Diagnose-v2's rule for N sub-envs (see the module docstring); ``piston_fidelity``
    adds the one-piston leakage class."""

    n_actions = len(CLASS_NAMES)  # at mean-value fidelity

    def __init__(self, n: int, piston_fidelity: bool = False):
        if piston_fidelity:
            self.n_actions = len(PISTON_CLASS_NAMES)
        self.onsets = np.full((n, GROUP_CLASS.size), np.inf)
        self.episode_class = np.zeros(n, dtype=np.int64)
        self.one_until = np.full(n, -np.inf)

    def load(self, i: int, scenario, onsets: np.ndarray) -> None:
        events = scenario.fault_events()
        self.onsets[i] = onsets
        self.episode_class[i] = episode_class(events, scenario.duration)
        self.one_until[i] = one_piston_until(events)

    def step(self, actions, t_decision, t_after, active, at_end):
        actions = np.asarray(actions)
        declare = (actions >= 1) & active
        present = class_up_to(self.onsets, t_decision, self.one_until)
        reward = np.where(declare, np.where(actions == present, 1.0, -1.0),
                          np.where(present > 0, -DELAY_COST, 0.0))
        healthy_call = ~declare & at_end
        reward = np.where(healthy_call, reward + np.where(self.episode_class == 0, 1.0, -1.0), reward)
        return reward, declare


TASKS = {"detect": DetectTask, "diagnose": DiagnoseTask}
