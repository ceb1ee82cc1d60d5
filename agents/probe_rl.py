"""A learned probe for ``PumpHealth/Probe-v0``: PPO chooses where to move the loading
valve and when to stop, a classifier of everything probed so far gives the verdict.

The policy acts in holds: one action holds the valve at an opening of
:data:`pump_env.envs.probe.OPENINGS` for :data:`HOLD_STEPS` decision steps (0.5 s), or
stops the test with the classifier's verdict. What the test has shown is kept as a
*belief* (:class:`ProbeBelief`): for each opening and the side it was approached from
(from above, as the valve closes, or from below, as it opens: cradle friction shows as
the difference), the summary of the latest hold there (:func:`agents.probe.hold_summary`),
unvisited slots missing. The verdict classifier (:func:`fit_verdict_classifier`,
histogram gradient boosting, which takes missing values as they are) is trained on the
beliefs of random probes' every prefix, so it can judge a test stopped anywhere; its
class probabilities are part of what the policy sees, so PPO learns the probing and the
stopping (the env's own prices: test time, relief excursions, a wrong verdict) rather
than the classification. ``benchmarks/probe_rl.py`` trains it, chooses on ``val`` and
scores it on ``test`` beside the fixed sequence of :mod:`agents.probe`.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from pump_env.envs.probe import DECISION_DT, OPENINGS, TEST_TIME, VERDICTS

from .probe import SUMMARY_SIZE, hold_summary

#: Decision steps per hold (0.5 s of test).
HOLD_STEPS = 5
#: Belief slots: (opening index, approach), approach 0 from above (or the start, or the
#: same opening held again), 1 from below; dead head (the last) cannot be approached from below.
SLOTS = [(k, side) for k in range(len(OPENINGS)) for side in (0, 1) if (k, side) != (len(OPENINGS) - 1, 1)]
#: Length of a belief vector: every slot's summary.
BELIEF_SIZE = len(SLOTS) * SUMMARY_SIZE
#: The action that stops the test with the classifier's verdict.
STOP = len(OPENINGS)
#: Holds that fit in a test after its first window: an action once they are spent stops
#: the test (a verdict, never the time limit's wrong one).
MAX_HOLDS = int(round(TEST_TIME / DECISION_DT) - 1) // HOLD_STEPS
#: Holds of a random probe (:func:`random_holds`) at most: 6 s of test.
RANDOM_HOLDS = 12


class ProbeBelief:
    """What a probe has shown so far: per slot (:data:`SLOTS`) the summary of its latest
    hold (NaN while unvisited), the opening commanded last, and the excursions seen."""

    def __init__(self):
        self.values = np.full((len(SLOTS), SUMMARY_SIZE), np.nan)
        self.opening = 0  # index: a test starts with the valve open
        self.holds = 0

    def add(self, action: int, windows: np.ndarray) -> None:
        """Record a hold at opening index ``action`` from its observations ``windows``
        (steps, rows, columns: the env's, its last two columns not readings)."""
        side = 1 if OPENINGS[action] > OPENINGS[self.opening] else 0
        self.values[SLOTS.index((action, side))] = hold_summary(np.asarray(windows, dtype=np.float64))
        self.opening = action
        self.holds += 1

    def vector(self) -> np.ndarray:
        """The belief as one row (NaN where unvisited), for the verdict classifier."""
        return self.values.reshape(-1).copy()


def random_holds(rng: np.random.Generator) -> list[int]:
    """A random probe: 1 .. :data:`RANDOM_HOLDS` holds at openings drawn uniformly."""
    return [int(a) for a in rng.integers(len(OPENINGS), size=int(rng.integers(1, RANDOM_HOLDS + 1)))]


def hold(env, action: int) -> tuple[np.ndarray, float, dict, bool]:
    """Hold ``env`` (a Probe-v0 env) at opening index ``action`` for :data:`HOLD_STEPS`
    steps: the windows, the reward summed, the last step's info with its ``cost`` summed
    over the hold, and whether the test ended."""
    windows, reward, cost = [], 0.0, 0.0
    for _ in range(HOLD_STEPS):
        obs, r, terminated, truncated, info = env.step(action)
        windows.append(obs)
        reward += float(r)
        cost += float(info["cost"])
        if terminated or truncated:
            break
    return np.stack(windows), reward, {**info, "cost": cost}, bool(terminated or truncated)


def belief_prefixes(env, seed: int, options=None) -> tuple[np.ndarray, int]:
    """Run a random probe (:func:`random_holds`, drawn from ``seed``) on ``env``: the
    belief after each of its holds (one row each) and the test's class."""
    env.reset(seed=seed, options=options)
    belief, rows = ProbeBelief(), []
    for action in random_holds(np.random.default_rng([seed, 0x5EED])):
        windows, _, info, ended = hold(env, action)
        belief.add(action, windows)
        rows.append(belief.vector())
        if ended:
            break
    return np.stack(rows), int(info["fault_class"])  # every step's info names the class present


def fit_verdict_classifier(beliefs: np.ndarray, classes: np.ndarray, max_iter: int = 200, seed: int = 0):
    """Histogram gradient boosting on belief rows (missing slots as NaN), balanced class
    weights, ``max_iter`` boosting rounds."""
    from sklearn.ensemble import HistGradientBoostingClassifier

    model = HistGradientBoostingClassifier(max_iter=max_iter, class_weight="balanced", random_state=seed)
    return model.fit(beliefs, classes)


class ProbeHoldEnv(gym.Env):
    """Probe-v0 in holds, for PPO: ``Discrete(9)``, k < 8 holds opening ``OPENINGS[k]`` for
    :data:`HOLD_STEPS` steps, 8 stops with the verdict of ``classifier`` on the belief
    (as does any action once :data:`MAX_HOLDS` are spent).
    Observation: the belief (missing slots 0), which slots are filled, the classifier's
    class probabilities, the opening held last (one-hot) and the test time used over its
    limit. Rewards and ``info["cost"]`` are the env's, summed over the hold. ``seeds``:
    the ground-test seeds episodes are drawn from (uniformly, by the reset's seed).
    ``classifier``: anything with ``predict_proba`` (the fitted one, compiled by
    :class:`agents.tree_kernel.CompiledClassifier` for speed)."""

    metadata = {"render_modes": []}

    def __init__(self, classifier, seeds: range):
        from pump_env.envs import env_id

        self.env = gym.make(env_id("probe")).unwrapped
        self.classifier = classifier
        self.seeds = seeds
        size = BELIEF_SIZE + len(SLOTS) + len(VERDICTS) + len(OPENINGS) + 1
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (size,), np.float32)
        self.action_space = gym.spaces.Discrete(len(OPENINGS) + 1)

    def _observe(self, refresh: bool = True) -> np.ndarray:
        """The observation of the belief; ``refresh``: the classifier's probabilities
        computed for it first."""
        values = self.belief.vector()
        filled = ~np.isnan(self.belief.values[:, 0])
        if refresh:
            self.p = self.classifier.predict_proba(values[None, :])[0]
        last = np.zeros(len(OPENINGS))
        last[self.belief.opening] = 1.0
        t = (1 + self.belief.holds * HOLD_STEPS) * DECISION_DT / TEST_TIME
        return np.concatenate([np.nan_to_num(values), filled, self.p, last, [t]]).astype(np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        from pump_env.envs.probe import ground_test

        options = dict(options or {})
        if "scenario" not in options:
            options["scenario"] = ground_test(int(self.seeds[int(self.np_random.integers(len(self.seeds)))]))
        first, info = self.env.reset(seed=int(self.np_random.integers(2**31)), options=options)
        self.windows = first[None]
        self.belief = ProbeBelief()
        return self._observe(), info

    def step(self, action):
        action = STOP if self.belief.holds >= MAX_HOLDS else int(action)
        if action == STOP:
            verdict = int(np.argmax(self.p))
            _, reward, _, _, info = self.env.step(len(OPENINGS) + verdict)
            return self._observe(refresh=False), float(reward), True, False, {**info, "verdict": verdict}
        windows, reward, info, ended = hold(self.env, action)
        self.windows = windows  # the hold's observations, for whoever draws the test
        self.belief.add(action, windows)
        return self._observe(), reward, ended, False, info

