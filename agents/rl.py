"""stable-baselines3 PPO policies for Detect and Diagnose, trained through the batched
adapter (:class:`pump_env.sb3.PumpVecEnv`), and their agent for the evaluation runner.

A model is saved as SB3's zip (``PPO.save``); ``ppo=MODEL.zip`` names it to
``pump-env evaluate``. The policy is SB3's ``MlpPolicy`` on the flattened window, or,
trained with ``--features MODEL.skops``, on the standardised engineered features of
:mod:`agents.features` followed by that features model's class probabilities for the task
(Detect: healthy / fault now; Diagnose: the class present so far): the classifier is the
evidence, and PPO learns the decision, when to raise the alarm or to declare, from the
env's reward. The healthy map, the standardisation and the features model's file name and
SHA-256 are saved beside the zip as ``MODEL.zip.features.npz`` (plain arrays, read back
without pickle); the agent finds the features model by that name, beside the zip or as
given, and refuses a file whose digest differs.

Loading never unpickles: SB3's own ``PPO.load`` rebuilds cloudpickled fields of the zip
(spaces, schedules, the policy class), so a crafted model file could run code. The agent
here reads only the policy weights (``policy.pth``, with ``torch.load(weights_only=True)``,
which refuses anything but tensors) and rebuilds the ``MlpPolicy`` from the task's action
space and the width of the first layer; a zip whose weights do not fit that policy is
refused with a clear error.

Trained with ``--evidence`` (saved in the sidecar), the policy also sees how sure the
features classifier is and for how long (:class:`Evidence`), and on Diagnose its actions
are only *wait* or *declare*, the declared class being the classifier's most probable
fault: PPO then learns the stopping rule over the classifier, which is the decision the
env's reward prices, instead of the classifier's job as well.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from pump_env.envs import task_of
from pump_env.versions import file_sha256

from .alarms import episode_starts

#: Largest ``policy.pth`` a PPO model zip may inflate to [bytes] (the committed policies'
#: weights are under 1 MiB; an MlpPolicy over a 10 kHz window, a few tens).
MAX_POLICY_BYTES = 256 * 2**20

#: :class:`Evidence`'s scales: log-odds are clipped to ±LOG_ODDS_CLIP (nats) and run
#: lengths to RUN_CAP decision steps (2 s), each then divided by its bound.
LOG_ODDS_CLIP, RUN_CAP = 10.0, 20


class Evidence:
    """How sure a features classifier is of a fault, and for how long, per sub-env: the
    policy's extra inputs under ``--evidence``. Probabilities near 1 are where alarm rules
    decide (benchmark v3's features rule raises at 0.995), and an MLP reading p itself sees
    0.99 and 0.999 as nearly the same input; the log-odds of a fault, log(Σ p_fault /
    p_healthy), spread them apart. Two run lengths give the persistence a rule would count:
    decision steps in a row with a fault more probable than not, and with the same fault
    class leading and more probable than healthy. :attr:`leader` is the most probable fault
    class (the env's class number) at the last update, what a Diagnose declaration names."""

    width = 3

    def __init__(self, classes):
        classes = np.asarray(classes)
        self.healthy = int(np.flatnonzero(classes == 0)[0])
        self.faults = np.flatnonzero(classes > 0)
        self.fault_classes = classes[self.faults].astype(np.int64)
        self.leader = np.zeros(0, dtype=np.int64)
        self.sure = np.zeros(0)
        self.led = np.zeros(0)

    def snapshot(self):
        """The run state, to :meth:`restore` after a look-ahead update."""
        return self.leader.copy(), self.sure.copy(), self.led.copy()

    def restore(self, saved) -> None:
        self.leader, self.sure, self.led = saved

    def update(self, p: np.ndarray, first: np.ndarray) -> np.ndarray:
        """The evidence columns (N, :attr:`width`) for this step's probabilities ``p`` (N,
        classes); ``first`` marks sub-envs whose episode starts here (their runs restart)."""
        if self.leader.size != p.shape[0]:
            self.leader, self.sure, self.led = (np.zeros(p.shape[0], dtype=np.int64), np.zeros(p.shape[0]),
                                                np.zeros(p.shape[0]))
        fault_p = p[:, self.faults]
        fault, healthy = fault_p.sum(axis=1), p[:, self.healthy]
        leader = self.fault_classes[fault_p.argmax(axis=1)]
        keep = ~np.asarray(first, dtype=bool)
        self.sure = np.where(fault > healthy, np.where(keep, self.sure, 0.0) + 1.0, 0.0)
        ahead = fault_p.max(axis=1) > healthy
        self.led = np.where(ahead, np.where(keep & (leader == self.leader), self.led, 0.0) + 1.0, 0.0)
        self.leader = leader
        tiny = np.finfo(np.float64).tiny
        log_odds = np.log(np.maximum(fault, tiny)) - np.log(np.maximum(healthy, tiny))
        return np.stack([np.clip(log_odds, -LOG_ODDS_CLIP, LOG_ODDS_CLIP) / LOG_ODDS_CLIP,
                         np.minimum(self.sure, RUN_CAP) / RUN_CAP, np.minimum(self.led, RUN_CAP) / RUN_CAP], axis=1)

    def declarations(self, actions: np.ndarray) -> np.ndarray:
        """Diagnose's env actions for the policy's wait (0) / declare (1): the leading fault."""
        return np.where(np.asarray(actions) == 1, self.leader, 0).astype(np.int64)


def fast_classifier(clf):
    """``clf`` compiled (:class:`agents.tree_kernel.CompiledClassifier`, the same
    probabilities to 1e-12) where it is a gradient-boosting model or a
    :class:`agents.features.SeedEnsemble` of them, else itself."""
    from sklearn.ensemble import HistGradientBoostingClassifier

    from .features import SeedEnsemble
    from .tree_kernel import CompiledClassifier

    if isinstance(clf, SeedEnsemble):
        return SeedEnsemble([fast_classifier(m) for m in clf.members])
    if isinstance(clf, HistGradientBoostingClassifier):
        return CompiledClassifier(clf)
    return clf


def belief_observation(state, clf, mean, std, obs: np.ndarray, first: np.ndarray, alarm=None,
                       evidence: Evidence | None = None) -> np.ndarray:
    """The policy's input for a step's windows ``obs`` (N, samples, 5): the engineered
    features of ``state`` standardised by ``mean``/``std``, then ``clf``'s class
    probabilities for them, then (with ``evidence``) its :class:`Evidence` columns, then
    (Detect) whether the agent's ``alarm`` is up (``first`` marks sub-envs whose episode
    starts here). Detect pays for *raising* an alarm, so the alarm's state is part of what
    the policy acts on: without it, it cannot tell holding the alarm from raising it
    again, and flickers."""
    from .features import one_thread

    f = state.update(obs.astype(np.float64), first)
    with one_thread():
        p = clf.predict_proba(f)
    parts = [(f - mean) / std, p] + ([evidence.update(p, first)] if evidence is not None else []) \
        + ([np.where(first, 0.0, alarm)[:, None]] if alarm is not None else [])
    return np.concatenate(parts, axis=1).astype(np.float32)


def feature_env(venv, coef: np.ndarray, clf, running: bool, alarm: bool, warmup: int = 256,
                false_alarm_cost: float = 0.0, evidence: bool = False):
    """``venv`` (an SB3 VecEnv of Detect or Diagnose windows) seen through
    :func:`belief_observation`: the engineered features of
    :class:`agents.features.FeatureState` (``running`` extremes for Diagnose, leaky for
    Detect), standardised by their mean and standard deviation over a ``warmup``-step
    monitoring rollout (recorded in the wrapper as ``mean`` and ``std``, to be saved beside
    the model), the classifier ``clf``'s probabilities and, with ``alarm`` (Detect), the
    alarm's state after the previous action. ``false_alarm_cost`` (Detect, training only)
    is taken from the reward of every alarm raised while no fault is present: Detect-v3
    prices a false alarm like a miss, and on the jam-dense training episodes a raise pays
    often enough that the policy learns to flicker; the benchmark's rules are untouched.
    With ``evidence`` the observation has :class:`Evidence`'s columns too (recorded as
    ``evidence``), and Diagnose's actions become wait (0) / declare the leading fault (1)."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import VecEnvWrapper

    from .features import N_FEATURES, FeatureState

    class FeatureVecEnv(VecEnvWrapper):
        def __init__(self):
            width = N_FEATURES + len(clf.classes_) + int(alarm) + (Evidence.width if evidence else 0)
            space = gym.spaces.Box(-np.inf, np.inf, (width,), np.float32)
            self.evidence = Evidence(clf.classes_) if evidence else None
            stopping = evidence and not alarm  # Diagnose: the policy decides when, the classifier what
            super().__init__(venv, observation_space=space,
                             action_space=gym.spaces.Discrete(2) if stopping else venv.action_space)
            self.declares = self.evidence.declarations if stopping else None
            self.state = FeatureState(coef, running)
            self.mean, self.std = np.zeros(N_FEATURES), np.ones(N_FEATURES)
            rows = [self.state.update(venv.reset().astype(np.float64), np.ones(venv.num_envs, bool))]
            for _ in range(warmup):
                venv.step_async(np.zeros(venv.num_envs, dtype=np.int64))
                obs, _, done, _ = venv.step_wait()
                rows.append(self.state.update(obs.astype(np.float64), done))
            rows = np.concatenate(rows)
            self.mean, self.std = rows.mean(axis=0), np.maximum(rows.std(axis=0), 1e-6)
            self.alarm = np.zeros(venv.num_envs) if alarm else None
            self.first = np.ones(venv.num_envs, dtype=bool)
            self.raised = np.zeros(venv.num_envs, dtype=bool)

        def _observe(self, obs, first):
            return belief_observation(self.state, clf, self.mean, self.std, obs, first, self.alarm, self.evidence)

        def step_async(self, actions):
            if self.declares is not None:
                actions = self.declares(actions)
            if self.alarm is not None:
                up = np.asarray(actions) == 1
                self.raised = up & ((self.alarm == 0) | self.first)
                self.alarm = up.astype(np.float64)
            self.venv.step_async(actions)

        def reset(self):
            return self._observe(self.venv.reset(), np.ones(self.num_envs, dtype=bool))

        def step_wait(self):
            obs, reward, done, infos = self.venv.step_wait()
            if false_alarm_cost:
                healthy = np.array([info["fault_class"] == 0 for info in infos])
                reward = reward - false_alarm_cost * (self.raised & healthy)
            self.first = done
            for i in np.flatnonzero(done):  # the last window of the ended episode, as features
                saved = self.state.snapshot(), None if self.evidence is None else self.evidence.snapshot()
                term = obs.copy()
                term[i] = infos[i]["terminal_observation"]
                infos[i]["terminal_observation"] = self._observe(term, np.zeros(self.num_envs, dtype=bool))[i]
                self.state.restore(saved[0])
                if self.evidence is not None:
                    self.evidence.restore(saved[1])
            return self._observe(obs, done), reward, done, infos

    return FeatureVecEnv()


class CostMultiplier:
    """The Lagrange multiplier of a false-alarm budget, PPO-Lagrangian's (Ray, Achiam &
    Amodei, *Benchmarking Safe Exploration in Deep Reinforcement Learning*, OpenAI 2019):
    the constrained problem, the most return with at most ``budget`` false alarms per
    flight hour, is sought as a saddle point of return − λ·(cost rate − budget). The
    policy learns from (r − λ·cost) / (1 + λ) (:meth:`shaped`; the scaling is that of
    Ray et al.'s implementation, which keeps the reward's scale bounded as λ grows: SB3's
    PPO clips the norm of the whole gradient, and a value loss grown with λ would starve
    the policy's share of it). After each rollout λ follows the error e = rate − budget,
    the rate being the false alarms per flight hour (Detect-v4's ``info["cost"]`` over its
    0.1 s steps): the integral I ← max(0, I + ``lr``·e) of each rollout's own error
    (gradient ascent on λ), and λ = max(0, I + ``kp``·ē), ē the error of the last
    ``window`` rollouts together, the proportional term
    of Stooke, Achiam & Abbeel's PID Lagrangian (*Responsive Safety in Reinforcement
    Learning by PID Lagrangian Methods*, ICML 2020), which follows the rate up and down at
    once, where the integral alone, climbed on an untrained policy's thousands of false
    alarms per flight hour, comes down only by ``lr``·budget a quiet rollout. The window is
    what lets a budget be measured at all: one false alarm in a rollout of 16 × 128 steps
    is 17.5 per flight hour. ``max_error`` clips the error the integral takes from one
    rollout, an anti-windup against that early climb. λ is in reward units per false alarm,
    ``lr`` and ``kp`` in reward units per (false alarm per flight hour); with the defaults
    (``kp`` 0, ``window`` 1, no clip) it is Ray
    et al.'s integral alone, and ``lr`` 0.01 moves λ by about 70 after a rollout of an
    untrained policy (thousands of false alarms per flight hour), toward Detect-v4's price
    of the aim, 220, within a few rollouts. :attr:`history` keeps (rate, λ) of every
    rollout, the rate over its window."""

    def __init__(self, budget: float, lr: float = 0.01, initial: float = 0.0, kp: float = 0.0,
                 window: int = 1, max_error: float = float("inf")):
        for name, value, low in (("cost budget", budget, 0.0), ("multiplier lr", lr, 0.0),
                                 ("initial multiplier", initial, 0.0), ("multiplier kp", kp, 0.0)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) \
                    or value < low:
                raise ValueError(f"{name} {value!r}: give a finite number >= {low:g}")
        if isinstance(window, bool) or not isinstance(window, int) or not 1 <= window <= 10_000:
            raise ValueError(f"multiplier window {window!r}: give a whole number of rollouts, 1 .. 10000")
        if isinstance(max_error, bool) or not isinstance(max_error, (int, float)) or not max_error > 0:
            raise ValueError(f"multiplier max error {max_error!r}: give a number > 0 (false alarms per flight hour)")
        self.budget, self.lr, self.kp, self.window = float(budget), float(lr), float(kp), window
        self.max_error = float(max_error)
        self.value = self.integral = float(initial)
        self.history: list[tuple[float, float]] = []
        self._cost, self._steps = 0.0, 0
        self._recent: deque[tuple[float, int]] = deque(maxlen=window)  # (false alarms, steps) a rollout

    def shaped(self, reward: np.ndarray, cost: np.ndarray) -> np.ndarray:
        """The reward PPO learns from this step, counting ``cost`` toward the next update."""
        self._cost += float(np.sum(cost))
        self._steps += int(np.size(cost))
        return (reward - self.value * np.asarray(cost, dtype=np.float64)) / (1.0 + self.value)

    def update(self) -> float:
        """λ after the rollout just ended (unchanged if it had no steps)."""
        from pump_env.envs.monitor import DECISION_DT

        if self._steps:
            hours = DECISION_DT / 3600.0
            self._recent.append((self._cost, self._steps))
            cost, steps = (sum(x) for x in zip(*self._recent))
            windowed = cost / (steps * hours) - self.budget
            error = min(self._cost / (self._steps * hours) - self.budget, self.max_error)
            self.integral = max(0.0, self.integral + self.lr * error)
            self.value = max(0.0, self.integral + self.kp * windowed)
            self.history.append((windowed + self.budget, self.value))
        self._cost, self._steps = 0.0, 0
        return self.value


def lagrangian_env(venv, multiplier: CostMultiplier):
    """``venv`` (an SB3 VecEnv of Detect-v4, whose ``info["cost"]`` counts false alarms)
    with each reward less ``multiplier``'s λ times the step's cost, over 1 + λ."""
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class LagrangianVecEnv(VecEnvWrapper):
        def reset(self):
            return self.venv.reset()

        def step_wait(self):
            obs, reward, done, infos = self.venv.step_wait()
            cost = np.array([info["cost"] for info in infos], dtype=np.float64)
            return obs, multiplier.shaped(reward, cost).astype(reward.dtype), done, infos

    return LagrangianVecEnv(venv)


def train_ppo(env_id: str, env_kwargs: dict, timesteps: int, num_envs: int = 8, seed: int = 0,
              out=None, progress: bool = True, features=None, false_alarm_cost: float = 0.0,
              multiplier: CostMultiplier | None = None, n_steps: int | None = None, batch_size: int = 256,
              n_epochs: int = 10, evidence: bool = False, gamma: float = 0.99):
    """Train PPO on ``env_id``; saves to ``out`` if given and returns the model. With
    ``features`` (a features model file, for its healthy map) the policy sees the
    standardised engineered features and that model's class probabilities instead of the
    raw window, and the healthy map, the standardisation and the features model's name and
    digest are saved beside the model as ``OUT.features.npz``. ``false_alarm_cost`` (Detect
    on features): see :func:`feature_env`. ``multiplier`` (Detect-v4, whose cost counts
    false alarms): constrained PPO, the reward less λ·cost with λ adapted after every
    rollout against its budget (:class:`CostMultiplier`; its history is kept on it).
    ``n_steps`` (per sub-env and rollout; default 2048 over the sub-envs), ``batch_size``
    and ``n_epochs`` are PPO's (``benchmarks/bench_ppo.py`` times them), and so is the
    discount ``gamma`` (SB3's default 0.99 looks about 100 decisions, 10 s, ahead: Diagnose's
    healthy call pays at the end of a 600-step episode, 0.99^600 = 0.002 of its worth at
    the start, where 0.999 keeps 0.55). ``evidence`` (with
    ``features``): :class:`Evidence` in the observation and, on Diagnose, the stopping
    rule's two actions (:func:`feature_env`); the classifier runs compiled
    (:func:`fast_classifier`), as the agent then runs it."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    from pump_env.envs import env_id as current_id
    from pump_env.sb3 import PumpVecEnv

    if multiplier is not None and env_id != current_id("detect"):
        raise ValueError(f"a false-alarm budget needs {current_id('detect')}, whose info['cost'] counts "
                         f"false alarms (got {env_id})")

    class _Bar(BaseCallback):
        def _on_training_start(self):
            self.bar = tqdm(total=timesteps, desc=f"training ppo on {env_id}", unit="step", disable=not progress)

        def _on_step(self):
            self.bar.update(self.training_env.num_envs)
            return True

        def _on_rollout_end(self):
            if multiplier is not None:
                multiplier.update()
                self.bar.set_postfix(multiplier=f"{multiplier.value:.3g}", rate=f"{multiplier.history[-1][0]:.3g}")

        def _on_training_end(self):
            self.bar.close()

    venv = PumpVecEnv(env_id, num_envs=num_envs, seed=seed, **env_kwargs)
    if features is not None:
        from .features import load_model

        fmodel = load_model(features)
        coef = np.asarray(fmodel["coef"])
        task = task_of(env_id)
        clf = fast_classifier(fmodel[task]) if evidence else fmodel[task]
        venv = feature_env(venv, coef, clf, running=task == "diagnose", alarm=task == "detect",
                           false_alarm_cost=false_alarm_cost, evidence=evidence)
    elif false_alarm_cost:
        raise ValueError("false_alarm_cost shapes the reward of PPO on features for Detect: give features")
    elif evidence:
        raise ValueError("evidence is the features classifier's: give features")
    if multiplier is not None:
        venv = lagrangian_env(venv, multiplier)
    model = PPO("MlpPolicy", venv, n_steps=n_steps or default_n_steps(num_envs), batch_size=batch_size,
                n_epochs=n_epochs, gamma=gamma, seed=seed, device="cpu", verbose=0)
    model.learn(total_timesteps=timesteps, callback=_Bar())
    if out is not None:
        import os
        import pathlib

        side = sidecar(out)
        if features is not None:
            side_tmp = side.with_name(f".{side.name}.{os.getpid()}.tmp.npz")
            np.savez(side_tmp, coef=coef, mean=venv.mean, std=venv.std,  # a wrapper passes them on
                     features_model=np.str_(pathlib.Path(features).name), features_sha256=np.str_(file_sha256(features)),
                     **({"evidence": np.int64(1)} if evidence else {}))
            os.replace(side_tmp, side)
        else:
            side.unlink(missing_ok=True)
        save_model(model, out)
    return model


def save_model(model, out) -> None:
    """``model`` (an SB3 algorithm) saved as its zip to exactly ``out`` (SB3 itself would
    add ``.zip``), atomically."""
    import io
    import os
    import pathlib

    buffer = io.BytesIO()
    model.save(buffer)
    out = pathlib.Path(out)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    tmp.write_bytes(buffer.getvalue())
    os.replace(tmp, out)


def _features_model_of(zip_path, name: str, digest: str):
    """The features model a PPO-on-features zip was trained with: ``name`` beside the zip
    (or as a path), refused unless its SHA-256 is ``digest``."""
    import pathlib

    from .features import load_model

    zip_path = pathlib.Path(zip_path)
    for path in (zip_path.with_name(name), pathlib.Path(name)):
        if path.is_file():
            if file_sha256(path) != digest:
                raise ValueError(f"ppo model {str(zip_path)!r} was trained with another {name!r} "
                                 f"(SHA-256 {digest[:12]}..., found {file_sha256(path)[:12]}...)")
            return load_model(path)
    raise ValueError(f"ppo model {str(zip_path)!r} needs its features model {name!r} beside it")


def sidecar(path):
    """The features file saved beside a PPO model trained on engineered features."""
    import pathlib

    path = pathlib.Path(path)
    return path.with_name(path.name + ".features.npz")


class PpoAgent:
    """Runner agent around a saved PPO model (deterministic actions), loaded safely (see
    the module docstring) for the env ``env_id``."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str, path: str):
        self.task = task_of(env_id)
        self.features = None
        self.alarm = None  # Detect on features: the alarm's state after the last action
        self.evidence = None  # trained with evidence: its run state; on Diagnose it names the class
        side = sidecar(path)
        if side.is_file():  # trained on engineered features: compute them the same way
            from .features import FeatureState

            with np.load(side, allow_pickle=False) as f:
                if "features_sha256" not in f:
                    raise ValueError(f"ppo model {str(path)!r}: its features sidecar predates the class "
                                     f"probabilities in the observation; train it again")
                self.mean, self.std = f["mean"], f["std"]
                self.features = FeatureState(f["coef"], running=self.task == "diagnose")
                self.clf = _features_model_of(path, str(f["features_model"]),
                                              str(f["features_sha256"]))[self.task]
                if "evidence" in f:
                    self.clf = fast_classifier(self.clf)
                    self.evidence = Evidence(self.clf.classes_)
            if self.task == "detect":
                self.alarm = np.zeros(0)
        stopping = self.evidence is not None and self.task == "diagnose"
        self.policy = load_policy(path, env_id, n_actions=2 if stopping else None)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        if self.features is not None:
            first = episode_starts(info)
            if self.alarm is not None and self.alarm.size != obs.shape[0]:
                self.alarm = np.zeros(obs.shape[0])
            x = belief_observation(self.features, self.clf, self.mean, self.std, obs, first, self.alarm,
                                   self.evidence)
        else:
            x = obs.reshape(obs.shape[0], -1)
        actions, _ = self.policy.predict(x.astype(np.float32), deterministic=True)
        actions = np.asarray(actions, dtype=np.int64)
        if self.task == "detect":  # the statistic its alarm thresholds at 1/2: the policy's odds of "up"
            import torch

            with torch.no_grad():
                dist = self.policy.get_distribution(self.policy.obs_to_tensor(x.astype(np.float32))[0])
            self.alarm_score = dist.distribution.probs[:, 1].cpu().numpy().astype(np.float64)
        if self.alarm is not None:
            self.alarm = (actions == 1).astype(np.float64)
        if self.evidence is not None and self.task == "diagnose":
            actions = self.evidence.declarations(actions)
        return actions


def default_n_steps(num_envs: int) -> int:
    """Steps per sub-env and rollout when none are given: 2048 over the sub-envs, at least 16."""
    return max(16, 2048 // num_envs)


def ppo_recipe(num_envs: int = 8, n_steps: int | None = None, batch_size: int = 256, n_epochs: int = 10) -> dict:
    """:func:`train_ppo`'s recipe arguments, checked: sub-envs 1 .. 256, steps per sub-env
    and rollout 2 .. 8192 (default 2048 over the sub-envs), a minibatch of 2 up to the
    rollout's size, 1 .. 100 epochs. ``benchmarks/bench_ppo.py`` times recipes side by side
    (``results/ppo-speed.json``); the larger minibatches and rollouts there train several
    times faster than the default, and what they change in what PPO learns is not measured."""
    def check(name, value, low, high, what=None):
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise ValueError(f"--{name} {value!r}: allowed {low} .. {what or high}")

    check("num-envs", num_envs, 1, 256)
    n_steps = default_n_steps(num_envs) if n_steps is None else n_steps
    check("n-steps", n_steps, 2, 8192)
    check("batch-size", batch_size, 2, num_envs * n_steps, f"{num_envs * n_steps} (num-envs x n-steps)")
    check("n-epochs", n_epochs, 1, 100)
    return {"num_envs": num_envs, "n_steps": n_steps, "batch_size": batch_size, "n_epochs": n_epochs}


def train_command(args) -> str:
    """``pump-env train ppo``: train on the suite's split, save to ``--out``; the line to print."""
    from pump_env.benchmark.suites import suite as get_suite

    s = get_suite(args.suite)
    split = s.split(args.split)
    cost = getattr(args, "false_alarm_cost", 0.0)
    if cost and task_of(s.env_id) != "detect":
        raise ValueError("--false-alarm-cost is for Detect suites")
    if not (np.isfinite(cost) and 0.0 <= cost <= 100.0):
        raise ValueError(f"--false-alarm-cost {cost!r}: allowed 0 .. 100 (reward units)")
    budget = getattr(args, "cost_budget", None)
    env_id, kwargs, multiplier = s.env_id, split.env_kwargs(), None
    if budget is not None:
        from pump_env.envs import env_id as current_id

        if task_of(s.env_id) != "detect" or cost:
            raise ValueError("--cost-budget is for Detect suites, without --false-alarm-cost")
        if not (np.isfinite(budget) and 0.0 < budget <= 100.0):
            raise ValueError(f"--cost-budget {budget!r}: allowed (0, 100] false alarms per flight hour")
        # the suite's episodes on the current Detect, whose cost counts false alarms, priced in the cost alone
        env_id, kwargs = current_id("detect"), {**kwargs, "false_alarm_cost": 0.0}
        multiplier = CostMultiplier(budget, getattr(args, "multiplier_lr", 0.01), kp=getattr(args, "multiplier_kp", 0.0),
                                    window=getattr(args, "multiplier_window", 1),
                                    max_error=getattr(args, "multiplier_max_error", float("inf")))
    evidence = getattr(args, "evidence", False)
    if evidence and not args.features:
        raise ValueError("--evidence is the features classifier's: give --features MODEL.skops")
    gamma = getattr(args, "gamma", 0.99)
    if not (np.isfinite(gamma) and 0.9 <= gamma < 1.0):
        raise ValueError(f"--gamma {gamma!r}: allowed [0.9, 1) (PPO's discount per decision step)")
    recipe = ppo_recipe(getattr(args, "num_envs", 8), getattr(args, "n_steps", None),
                        getattr(args, "batch_size", 256), getattr(args, "n_epochs", 10))
    train_ppo(env_id, kwargs, args.timesteps, seed=args.seed, out=args.out, features=args.features,
              false_alarm_cost=cost, multiplier=multiplier, evidence=evidence, gamma=gamma, **recipe)
    held = "" if multiplier is None else (f"; false alarms held to {budget:g} per flight hour, final multiplier "
                                          f"{multiplier.value:.3g} after {len(multiplier.history)} rollouts")
    return (f"wrote {args.out} (PPO on {args.suite} [{s.version_hash()}] {args.split}{held}); score it "
            f"with: pump-env evaluate ppo={args.out} --suite {args.suite} --split test")


def load_policy(path, env_id: str, n_actions: int | None = None):
    """The ``MlpPolicy`` of an SB3 PPO zip for ``env_id``, from its weights alone: the
    observation is the flattened window, its length read from the first layer's weights;
    ``n_actions`` (a wrapper's own action space, such as Diagnose's stopping rule) instead
    of the task's."""
    import io
    import pathlib
    import zipfile

    import gymnasium as gym
    import torch
    from stable_baselines3.common.policies import ActorCriticPolicy

    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"ppo model {str(path)!r}: no such file")
    try:
        with zipfile.ZipFile(path) as archive:
            size = archive.getinfo("policy.pth").file_size
            if size > MAX_POLICY_BYTES:  # the size its header declares, checked before inflating it
                raise ValueError(f"ppo model {str(path)!r}: policy.pth inflates to {size / 2**20:.0f} MiB; "
                                 f"at most {MAX_POLICY_BYTES / 2**20:.0f} MiB allowed")
            with archive.open("policy.pth") as member:
                weights = member.read(MAX_POLICY_BYTES + 1)  # a header that lies is caught here
            if len(weights) > MAX_POLICY_BYTES:
                raise ValueError(f"ppo model {str(path)!r}: policy.pth inflates past its declared size; "
                                 f"at most {MAX_POLICY_BYTES / 2**20:.0f} MiB allowed")
    except (zipfile.BadZipFile, KeyError, OSError) as err:
        raise ValueError(f"ppo model {str(path)!r}: not an SB3 model zip with policy.pth ({err})") from None
    try:
        state = torch.load(io.BytesIO(weights), map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises UnpicklingError and others for what it refuses
        raise ValueError(f"ppo model {str(path)!r}: policy.pth holds more than tensors; "
                         f"refused ({type(err).__name__})") from None
    from faults import PISTON_CLASS_NAMES
    from pump_env.envs.tasks import TASKS

    first = state.get("mlp_extractor.policy_net.0.weight") if isinstance(state, dict) else None
    if first is None or first.ndim != 2:
        raise ValueError(f"ppo model {str(path)!r}: no MlpPolicy weights in policy.pth")
    task = task_of(env_id)
    # Diagnose at piston fidelity has the one-piston class too (faults.PISTON_CLASS_NAMES)
    allowed = {"maintain": (3,), "diagnose": (TASKS["diagnose"].n_actions, len(PISTON_CLASS_NAMES))}.get(
        task, (TASKS[task].n_actions,))
    if n_actions is not None:
        allowed = (n_actions,)
    head = state.get("action_net.weight")
    n_actions = int(head.shape[0]) if head is not None and int(head.shape[0]) in allowed else allowed[0]
    policy = ActorCriticPolicy(gym.spaces.Box(-np.inf, np.inf, (int(first.shape[1]),), np.float32),
                               gym.spaces.Discrete(n_actions), lr_schedule=lambda _: 0.0)
    try:
        policy.load_state_dict(state, strict=True)
    except (RuntimeError, TypeError, AttributeError) as err:
        raise ValueError(f"ppo model {str(path)!r} does not fit the MlpPolicy of {env_id}: {err}") from None
    policy.set_training_mode(False)
    return policy
