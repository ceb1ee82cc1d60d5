"""End stops as stiff, damped, non-adhesive contacts.

Penalty contact: a spring of stiffness k on the penetration δ plus a damper whose
coefficient grows linearly with δ up to ``depth`` (so the force is continuous at first
touch, as in Hunt & Crossley 1975), and never pulls the body into the stop.
"""

from __future__ import annotations

from .._jit import jit


@jit
def end_stop_force(x: float, v: float, x_min: float, x_max: float, stiffness: float,
                   damping: float, depth: float) -> float:
    """Force [N] (or moment [N m] for rotation) pushing ``x`` back inside [x_min, x_max]."""
    if x > x_max:
        d = x - x_max
        f = -(stiffness * d + damping * min(d / depth, 1.0) * v)
        return f if f < 0.0 else 0.0
    if x < x_min:
        d = x_min - x
        f = stiffness * d - damping * min(d / depth, 1.0) * v
        return f if f > 0.0 else 0.0
    return 0.0
