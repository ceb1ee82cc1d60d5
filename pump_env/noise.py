"""Counter-based Gaussian noise: sample k of channel c of a run with seed s is a pure
function of (s, k, c).

A splitmix64 hash (Steele, Lea & Flood, *Fast splittable pseudorandom number generators*,
OOPSLA 2014) of the three integers gives two uniforms, and the Box–Muller transform turns
them into a standard normal. Because nothing is carried from one draw to the next, the
noise of a sub-environment is the same whether it runs alone or in a batch of 1024, and a
whole batch is drawn in one compiled loop.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange, uint64

from ._batch import SERIAL_MAX

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@njit(cache=True)
def _mix(z):
    z = (z ^ (z >> uint64(30))) * uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> uint64(27))) * uint64(0x94D049BB133111EB)
    return z ^ (z >> uint64(31))


@njit(cache=True)
def member_normals(seed, first, m, c, out):
    """out[k, j] = standard normal of (seed, first + k, j) for k < m, j < c (one run)."""
    s = _mix(uint64(seed) + _GOLDEN)
    for k in range(m):
        base = _mix(s ^ (uint64(first + k) * _GOLDEN))
        for j in range(c):
            a = _mix(base + uint64(2 * j + 1) * _GOLDEN)
            b = _mix(a ^ _GOLDEN)
            u1 = ((a >> uint64(11)) + uint64(1)) * (1.0 / 9007199254740993.0)
            u2 = (b >> uint64(11)) * (1.0 / 9007199254740992.0)
            out[k, j] = math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit(cache=True)
def _normals_serial(seeds, first, m, c, out):
    for i in range(seeds.shape[0]):
        member_normals(seeds[i], first[i], m, c, out[i])


@njit(cache=True, parallel=True)
def _normals_parallel(seeds, first, m, c, out):
    for i in prange(seeds.shape[0]):
        member_normals(seeds[i], first[i], m, c, out[i])


def normals(seeds, first, m, c, out):
    """out[i, k, j] = standard normal of (seeds[i], first[i] + k, j) for k < m, j < c
    (members spread over threads in a batch of more than :data:`SERIAL_MAX`: each draw is
    a pure function of its counters)."""
    kernel = _normals_serial if seeds.shape[0] <= SERIAL_MAX else _normals_parallel
    kernel(seeds, first, m, c, out)
