"""The serial kernels of small batches compute the same bits as the threaded ones."""

import numpy as np

from pump_env import noise, sensors
from pump_env._batch import SERIAL_MAX


def test_serial_and_threaded_kernels_agree_bit_for_bit():
    rng = np.random.default_rng(0)
    n, m, c = SERIAL_MAX + 3, 50, 4
    seeds, first = rng.integers(0, 2**62, n), rng.integers(0, 10**6, n)
    draws = [np.empty((n, m, c)) for _ in range(2)]
    noise._normals_serial(seeds, first, m, c, draws[0])
    noise._normals_parallel(seeds, first, m, c, draws[1])
    assert np.array_equal(*draws)
    signals = rng.normal(0.0, 3.0, (n, m + 1, 6))
    signals[0, 3, 2] = np.nan  # read as 0
    index, sigma, quantum = np.array([2, 0, 5, 1]), np.full(c, 0.1), np.full(c, 0.01)
    raw = [np.empty((n, m, c)) for _ in range(2)]
    sensors._quantised_serial(signals, 1, index, draws[0], sigma, quantum, raw[0])
    sensors._quantised_parallel(signals, 1, index, draws[0], sigma, quantum, raw[1])
    assert np.array_equal(*raw)
    raw[0][1, 4, 3] = np.nan  # a dropped-out reading
    for physical in (False, True):
        out = [np.empty((n, m, c), dtype=np.float32) for _ in range(2)]
        clipped = [np.empty(n, dtype=np.int64) for _ in range(2)]
        sensors._scaled_serial(raw[0], np.ones(c), 2.0, physical, out[0], clipped[0])
        sensors._scaled_parallel(raw[0], np.ones(c), 2.0, physical, out[1], clipped[1])
        assert np.array_equal(*out) and np.array_equal(*clipped) and clipped[0].sum() > 0
