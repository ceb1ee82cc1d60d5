"""The healthy map: what a healthy pump's case drain and case pressure are at a measured
outlet pressure, shaft speed and oil temperature.

A least-squares fit over the healthy windows of a training split (:func:`fit_healthy_map`)
on regressors that carry the curvature of the oil's viscosity law (:func:`map_basis`).
The features baseline (:mod:`agents.features`) computes its residuals against it, and the
identified CUSUM (:class:`agents.detectors.CusumDetector` with a model file) reads the
coefficients a features model stores.
"""

from __future__ import annotations

import numpy as np

#: Channel indices of the monitoring suites' five readings (scaled by nominal).
P_OUT, P_CASE, Q_CASE, SPEED, TEMP = range(5)


def map_basis(p: np.ndarray, speed: np.ndarray, temp: np.ndarray) -> np.ndarray:
    """Regressors of the healthy map: outlet pressure, speed (scaled) and oil temperature
    (scaled by 60 degC), with the curvature a viscosity law needs."""
    t = temp
    return np.stack([np.ones_like(p), p, p * p, speed, t, t * t, t ** 3, p * t, speed * t, p * speed,
                     np.exp(-2.0 * t)], axis=-1)


def fit_healthy_map(obs, fault_class, episode) -> np.ndarray:
    """Least-squares coefficients (11, 2) of case drain and case pressure on
    :func:`map_basis`, from windows of episodes without any fault."""
    faulty = np.zeros(episode.max() + 1, dtype=bool)
    faulty[episode[fault_class > 0]] = True
    healthy = ~faulty[episode]
    mean = obs[healthy].mean(axis=1)
    basis = map_basis(mean[:, P_OUT], mean[:, SPEED], mean[:, TEMP])
    coef, *_ = np.linalg.lstsq(basis, mean[:, [Q_CASE, P_CASE]], rcond=None)
    return coef
