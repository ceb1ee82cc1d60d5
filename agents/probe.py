"""The fixed-sequence baseline of ``PumpHealth/Probe-v0``: one probe for every pump (a
load step like the jamming story's, then a slow sweep down and up like the seed paper's
Figure 14 signal), the readings summarised per hold, and a classifier trained on the
summaries of ground tests drawn from their own seed block.

:data:`SEQUENCE` holds the valve at each opening for a number of decision steps: open
(the steady rated load, where a stiction jam hides), a step to a tenth and back (where it
sticks), then every opening down to dead head and back up (the static characteristic
that erosion offsets, the case drain that leakage raises with pressure, the hysteresis of
cradle friction between the two ways). :func:`probe_features` summarises each hold; the
verdict is the classifier's (:func:`fit_classifier`, scikit-learn's histogram gradient
boosting). ``benchmarks/probe_baseline.py`` trains it, chooses its size on ``val`` and
scores it on ``test`` with intervals.
"""

from __future__ import annotations

import numpy as np

from pump_env.envs.probe import OPENINGS
from pump_env.sensors import MONITOR_CHANNELS

#: (valve action, decision steps held) of the probe: 9.5 s of test.
SEQUENCE = ((0, 5), (4, 10), (0, 10),
            *((k, 5) for k in range(1, len(OPENINGS))),
            *((k, 5) for k in range(len(OPENINGS) - 2, -1, -1)))
#: Rows of a hold's first readings that see the move's transient (0.3 s at 1 kHz).
TRANSIENT_ROWS = 300
#: Values in one hold's summary (:func:`hold_summary`): each monitor channel's steady
#: mean, then the outlet pressure's spread and its transient's mean, minimum and maximum.
SUMMARY_SIZE = len(MONITOR_CHANNELS) + 4


def actions() -> list[int]:
    """The probe's valve actions, one per decision step."""
    return [a for a, n in SEQUENCE for _ in range(n)]


def hold_summary(windows: np.ndarray) -> np.ndarray:
    """One hold's summary (:data:`SUMMARY_SIZE` values) from the observations its steps
    returned (steps, rows, columns; the last two columns, commanded opening and elapsed
    time, are the env's, not readings, and are left out): the mean of every sensor column
    over the hold's second half (its steady reading), and the outlet pressure's standard
    deviation over the hold and its mean, minimum and maximum over the first
    :data:`TRANSIENT_ROWS` readings (the move's response)."""
    windows = np.asarray(windows, dtype=np.float64)
    hold = windows[:, :, :-2].reshape(-1, windows.shape[2] - 2)
    first = hold[:TRANSIENT_ROWS, 0]
    return np.array([*hold[hold.shape[0] // 2:].mean(axis=0), hold[:, 0].std(), first.mean(), first.min(), first.max()])


def probe_features(windows: np.ndarray) -> np.ndarray:
    """A probe's summary (1-D): :func:`hold_summary` of each hold of :data:`SEQUENCE`.
    ``windows`` (steps, rows, columns) are the observations the sequence's steps returned."""
    windows = np.asarray(windows, dtype=np.float64)
    if windows.shape[0] != len(actions()):
        raise ValueError(f"windows: {windows.shape[0]} steps, the probe takes {len(actions())}")
    out, start = [], 0
    for _, n in SEQUENCE:
        out.append(hold_summary(windows[start:start + n]))
        start += n
    return np.concatenate(out)


def run_probe(env, seed: int | None = None, options=None) -> tuple[np.ndarray, dict]:
    """Run :data:`SEQUENCE` on ``env`` (a Probe-v0 env, reset here with ``seed`` and
    ``options``): the features and ``{"fault_class", "return", "excursions"}`` of the test
    so far (its verdict not yet given)."""
    _, info = env.reset(seed=seed, options=options)
    windows, total, excursions = [], 0.0, 0
    for a in actions():
        obs, reward, terminated, _, info = env.step(a)
        if terminated:
            raise RuntimeError(f"the probe ended early at t = {info['t']:.1f} s (solver failure?)")
        windows.append(obs)
        total += reward
        excursions += int(info["cost"] > 0)
    return probe_features(np.stack(windows)), {"fault_class": info["fault_class"], "return": total,
                                               "excursions": excursions}


def fit_classifier(features: np.ndarray, classes: np.ndarray, max_iter: int = 200, seed: int = 0):
    """scikit-learn's histogram gradient boosting on probe summaries (``max_iter`` boosting
    rounds, the one size chosen on ``val``), with balanced class weights."""
    from sklearn.ensemble import HistGradientBoostingClassifier

    model = HistGradientBoostingClassifier(max_iter=max_iter, class_weight="balanced", random_state=seed)
    return model.fit(features, classes)
