"""Trigonometric functions of fixed angles, as compiled kernels for the blocks' derived
parameters (:class:`dynamics.bondgraph.Derived`): a law that reads sin, cos or tan of an
angle that is a parameter reads the value computed once per parameter vector by these
kernels, the same bits it computed at every call before.
"""

from __future__ import annotations

import math

from .._jit import jit


@jit
def sine(angle: float) -> float:
    """sin ``angle`` [rad]."""
    return math.sin(angle)


@jit
def cosine(angle: float) -> float:
    """cos ``angle`` [rad]."""
    return math.cos(angle)


@jit
def tangent(angle: float) -> float:
    """tan ``angle`` [rad]."""
    return math.tan(angle)


@jit
def sine_sum(angle_1: float, angle_2: float) -> float:
    """sin ``angle_1`` + sin ``angle_2`` [rad]."""
    return math.sin(angle_1) + math.sin(angle_2)
