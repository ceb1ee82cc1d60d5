"""Classical baselines for Detect and Diagnose: thresholds on window statistics.

The observation is a window of scaled readings (outlet pressure, case pressure, case
drain flow, shaft speed; 1 = nominal). A reading that stops moving (its noise vanishes),
drops to zero or jumps is a sensor fault; case drain far above nominal is internal wear;
a large outlet-pressure excursion is a jam.
"""

from __future__ import annotations

import numpy as np

from pump_env.envs import task_of

from ._args import number_arg
from .alarms import Persistence, episode_starts

P_OUT, P_CASE, Q_CASE, SPEED = range(4)  # the first four channels of every suite
JAMMING, LEAKAGE, SENSOR = 1, 3, 5  # classes of faults.CLASS_NAMES


class ThresholdDetector:
    """Alarm (Detect) or declare (Diagnose) when a window statistic crosses a threshold.

    ``pressure_band`` [scaled] around 1 for the outlet-pressure mean, ``drain_limit``
    [scaled] for the case drain mean, ``excursion`` [scaled] peak-to-peak outlet pressure,
    ``persistence`` windows in a row before acting (load transients pass, faults stay).
    Detect: the alarm is up while a verdict persists. Diagnose: it declares the first
    persisting verdict (monitoring to the end is its healthy call).
    """

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str, pressure_band: float = 0.1, drain_limit: float = 2.0,
                 excursion: float = 0.5, persistence: int = 5):
        if task_of(env_id) not in ("detect", "diagnose"):
            raise ValueError(f"threshold is a Detect or Diagnose baseline, not for {env_id}")
        self.diagnose = task_of(env_id) == "diagnose"
        self.pressure_band = number_arg(pressure_band, "threshold pressure band", "x nominal", above=True)
        self.drain_limit = drain_limit
        self.excursion = excursion
        self.persistence = persistence
        self._runs = Persistence()

    @staticmethod
    def implausible(obs: np.ndarray) -> np.ndarray:
        """Per sub-env: a reading no pump makes (outlet pressure, case pressure or speed
        frozen, at zero, or the speed 10 % off rated): a sensor fault."""
        mean = obs.mean(axis=1)
        frozen = (obs.std(axis=1)[:, [P_OUT, P_CASE, SPEED]] < 1e-6).any(axis=1)
        lost = (np.abs(mean[:, [P_OUT, P_CASE, SPEED]]) < 1e-3).any(axis=1)
        return frozen | lost | (np.abs(mean[:, SPEED] - 1.0) > 0.1)

    def classify(self, obs: np.ndarray) -> np.ndarray:
        """Class per sub-env: 0 healthy, 1 jamming, 3 internal leakage, 5 sensor."""
        mean = obs.mean(axis=1)
        sensor = self.implausible(obs)
        wear = mean[:, Q_CASE] > self.drain_limit
        jam = np.ptp(obs[:, :, P_OUT], axis=1) > self.excursion
        off = np.abs(mean[:, P_OUT] - 1.0) > self.pressure_band
        cls = np.zeros(obs.shape[0], dtype=np.int64)
        cls[off] = SENSOR
        cls[jam] = JAMMING
        cls[wear] = LEAKAGE
        cls[sensor] = SENSOR
        return cls

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        raw = self.classify(obs)
        run = self._runs.update(raw, raw > 0, episode_starts(info))
        cls = np.where(run >= self.persistence, raw, 0)
        if not self.diagnose:
            self.alarm_score = run / self.persistence  # the alarm: a verdict persisting >= 1
            return (cls > 0).astype(np.int64)
        return cls  # action k declares class k


class NeverAlarm:
    """Always keeps monitoring: the floor any detector must beat."""

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    def __init__(self, env_id: str):
        pass

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        return np.zeros(obs.shape[0], dtype=np.int64)


class CusumDetector:
    """Model-based detection: CUSUM on the residual between the measured case drain (and
    case pressure) and a healthy model of the pump (the paper's argument for physics
    models in monitoring).

    Two healthy models: ``cusum`` alone is an *oracle* row — the simulator's own steady
    state of a new pump at 60 degC over loading-valve openings 0..1, interpolated at each
    window's mean outlet pressure; ``cusum=MODEL.skops`` uses the healthy map identified
    from the healthy windows of the training split (:func:`agents.healthy_map.fit_healthy_map`,
    over outlet pressure, speed and oil temperature), stored in a features model file. The
    residuals, relative to nominal and divided by ``sigma``, feed one-sided CUSUMs
    g <- max(0, g + r - ``drift``) over quasi-steady windows (outlet pressure peak-to-peak
    under ``steady_ptp``, scaled; the oracle also needs the pressure inside its map's
    range); the alarm is up while either exceeds ``threshold``. Implausible readings
    (frozen, zero) raise it at once, as in :class:`ThresholdDetector`. Detect only.
    """

    #: Bumped whenever the agent's actions change (held by tests/behaviour.py).
    version = "1"

    _map = None

    def __init__(self, env_id: str, arg: str | None = None, sigma: float = 0.05, drift: float = 1.5,
                 threshold: float = 10.0, steady_ptp: float = 0.03, healthy=None):
        if task_of(env_id) != "detect":
            raise ValueError("the CUSUM detector is a Detect baseline")
        self.sigma, self.drift, self.threshold = sigma, drift, threshold
        self.steady_ptp = steady_ptp
        self._g = None
        self.coef = None
        self.healthy = healthy  # a subclass's own healthy model (its _residuals reads it)
        if healthy is None and arg is not None:
            from .features import load_model

            self.coef = np.asarray(load_model(arg)["coef"])
        elif healthy is None and CusumDetector._map is None:
            CusumDetector._map = _healthy_map()
        self.sensor_check = ThresholdDetector(env_id)

    def _residuals(self, mean: np.ndarray):
        """Scaled (N, 2) residuals of case drain and case pressure, and where the model holds."""
        from pump_env.sensors import CHANNELS

        if self.coef is not None:
            from .healthy_map import TEMP, map_basis

            expected = map_basis(mean[:, P_OUT], mean[:, SPEED], mean[:, TEMP]) @ self.coef
            return mean[:, [Q_CASE, P_CASE]] - expected, np.ones(mean.shape[0], dtype=bool)
        p_meas = mean[:, P_OUT] * CHANNELS["p_out"].nominal
        p_grid, q_grid, pc_grid = self._map
        order = np.argsort(p_grid)
        q_model = np.interp(p_meas, p_grid[order], q_grid[order]) / CHANNELS["q_case"].nominal
        pc_model = np.interp(p_meas, p_grid[order], pc_grid[order]) / CHANNELS["p_case"].nominal
        inside = (p_meas > p_grid.min() - 2e5) & (p_meas < p_grid.max() + 2e5)
        return np.stack([mean[:, Q_CASE] - q_model, mean[:, P_CASE] - pc_model], axis=1), inside

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        mean = obs.mean(axis=1)
        resid, inside = self._residuals(mean)
        if self._g is None or self._g.shape != resid.shape:
            self._g = np.zeros(resid.shape)
        self._g[episode_starts(info)] = 0.0
        r = resid / self.sigma
        steady = self._steady(obs, inside, episode_starts(info))
        self._g = np.where(steady[:, None], np.maximum(0.0, self._g + r - self.drift), self._g)
        implausible = self._implausible(obs)
        self.alarm_score = np.where(implausible, np.inf, self._g.max(axis=1) / self.threshold)
        return ((self._g > self.threshold).any(axis=1) | implausible).astype(np.int64)


    def _implausible(self, obs: np.ndarray) -> np.ndarray:
        """Where the alarm goes up at once: the threshold detector's sensor verdict (which
        also takes an outlet pressure 10 % off nominal for a sensor fault)."""
        return self.sensor_check.classify(obs) == SENSOR

    def _steady(self, obs: np.ndarray, inside: np.ndarray, starts: np.ndarray) -> np.ndarray:
        """Where the window counts: the model is static, so only quasi-steady windows
        (outlet pressure peak-to-peak under ``steady_ptp``) where the model holds."""
        return (np.ptp(obs[:, :, P_OUT], axis=1) < self.steady_ptp) & inside


def _healthy_map():
    """(p_out [Pa], q_case [m^3/s], p_case [Pa]) of a new pump at steady state, openings 0..1."""
    from dynamics import signals as sg
    from dynamics.simulator import Case, simulate_batch

    runs = simulate_batch([Case(duration=0.5, inputs={"load_circuit.opening": sg.constant(o)})
                           for o in np.linspace(0.0, 1.0, 11)])
    return tuple(np.array([r[k][-1] for r in runs]) for k in ("p_out", "q_case", "p_case"))
