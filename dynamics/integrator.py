"""Compiled, batched, stiff integrator of the pump models.

Method: the L-stable second-order Rosenbrock (linearly implicit) method of Shampine &
Reichelt, *The MATLAB ODE Suite* (SIAM J. Sci. Comput. 18, 1997) — MATLAB's ``ode23s`` —
with its embedded third-order error estimate. Each step solves three linear systems with
one LU factorisation of W = I − h·d·J, d = 1/(2+√2), where J is the exact Jacobian of
the model at the step's start (generated from the model's source by
:mod:`dynamics.autodiff`) and T = ∂f/∂t comes from the slopes of the piecewise-linear
inputs. L-stability damps the fast modes (microsecond chamber and
contact time constants, the spool's stick band) at steps set by accuracy alone.

Why this method: at the accuracy target of :mod:`dynamics.reference`'s tests (outlet
pressure within 0.5 bar RMS of Radau at 1e-8) it is faster than the fourth-order Rodas4,
measured side by side by ``benchmarks/bench_methods.py`` (results in
``benchmarks/results/methods.json``): the jammed flights' error is set by when the spool
slips, not by truncation, so the higher order buys little there.

Step sizes follow the usual controller, h·min(5, max(0.2, 0.9·err^(−1/3))), except that a
step accepted right after a rejection does not grow (Hairer & Wanner, *Solving Ordinary
Differential Equations II*, §IV.8): at the model's kinks (friction stick band, metering
edge openings, contacts) the grown step would fail again. Measured on ``paper-jamming``
and a jammed flight: 30 % fewer rejected attempts, 6 % fewer in all, the same accuracy.

Steps never cross an input breakpoint: steps or kinks in the inputs fall on step
boundaries, where the inputs switch segment (right limit from then on). Output samples
inside a step come from the method's own second-order continuous extension,
y(t + s·h) = y + h·[s(1−s)·k1 + s(s−2d)·k2]/(1−2d) (Shampine & Reichelt 1997), so quiet
phases take steps much longer than the output interval.

Each pump of a batch is integrated on its own, with its own step sizes, by the same
compiled function: member i of a batch gives the same bits as the same pump alone. The
batch driver spreads members over threads with ``prange``.

The laws that read only parameters and input channels (the oil's properties at its
temperature: Walther's viscosity costs two powers and a logarithm) run once per change of
the channels they read, not at every evaluation: ``input_values`` writes their values into
``iv`` (``ivs`` for the stage inputs), and the right-hand side and Jacobian take them
(``evaluate_given``, ``jacobian_given``), with the same bits as when they ran inside.

This file is the one integrator of every model, a template: the kernels that step a
model read its names ``N_STATES``, ``P``, ``S`` (its layout), ``evaluate_given`` (its
right-hand side), ``input_values``, ``N_INPUT_VALUES`` and ``INPUT_LAW_CHANNELS`` (its
input laws), ``jacobian`` and ``jacobian_given``, which are left unbound here.
:mod:`dynamics.compiled` writes the file once per model with the model's imports ahead of it and runs those kernels
(:func:`dynamics.compiled.compiled_model`). The constants and the kernels of the input
tables (:func:`advance_segments`, :func:`next_breakpoint`, :func:`inputs_at`), which no
model's names enter, are used from here.
"""

import math

import numpy as np
from numba import prange

from dynamics._jit import jit, jit_parallel

#: Status codes written to ``stats[:, 0]``.
OK, STEP_COLLAPSE, TOO_MANY_STEPS, NON_FINITE, NON_PHYSICAL = 0, 1, 2, 3, 4
STATUS_TEXT = {OK: "ok", STEP_COLLAPSE: "step size collapsed", TOO_MANY_STEPS: "too many steps",
               NON_FINITE: "non-finite state",
               NON_PHYSICAL: "state left the physical domain (a pressure or the swash angle)"}
#: Columns of ``stats``: status, accepted steps, rejected steps, valid output rows.
N_STATS = 4
#: The physical domain of a state [Pa gauge, rad]: no pressure below full vacuum by more
#: than a margin or above 1000 bar (four times the relief setting), the swash within 0.1
#: rad of its stops. A state outside it is a model or parameter failure, never a result.
P_LOWEST, P_HIGHEST, SWASH_MARGIN = -1.5e5, 1e8, 0.1

_D = 1.0 / (2.0 + math.sqrt(2.0))
_E32 = 6.0 + math.sqrt(2.0)
_SQRT_EPS = math.sqrt(np.finfo(np.float64).eps)


@jit
def physical(y, p):
    """True if state ``y`` lies in the physical domain (:data:`P_LOWEST` ...)."""
    for k in (S.outlet_pressure, S.stroking_piston_pressure, S.compensator_annulus_pressure,
              S.case_pressure):
        if not (P_LOWEST <= y[k] <= P_HIGHEST):
            return False
    beta = y[S.swashplate_angle]
    return (p[P.swashplate_min_angle] - SWASH_MARGIN <= beta
            <= p[P.swashplate_max_angle] + SWASH_MARGIN)


@jit
def lu_factor(a, piv):
    """In-place LU factorisation with partial pivoting of the (N_STATES, N_STATES) ``a``;
    False if singular. The size is a compile-time constant, so the loops unroll (about
    10 % of a step, measured). A row whose entry in the pivot column is zero is left as it
    is, as the elimination would leave it (W = I − h·d·J is about two thirds zeros)."""
    n = N_STATES
    for k in range(n):
        imax = k
        amax = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > amax:
                amax = abs(a[i, k])
                imax = i
        if amax == 0.0 or not np.isfinite(amax):
            return False
        piv[k] = imax
        if imax != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[imax, j]
                a[imax, j] = tmp
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            if a[i, k] != 0.0:  # most of W is structurally zero: a row with none to take is skipped
                f = a[i, k] * inv
                a[i, k] = f
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]
    return True


@jit
def lu_solve(a, piv, b):
    """Solve in place with the factors of :func:`lu_factor`."""
    n = N_STATES
    for k in range(n):
        j = piv[k]
        if j != k:
            tmp = b[k]
            b[k] = b[j]
            b[j] = tmp
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= a[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


@jit
def advance_segments(t, in_t, in_n, seg):
    """Move each channel's segment index past every breakpoint at or before ``t``."""
    for c in range(in_n.size):
        while seg[c] + 1 < in_n[c] and in_t[c, seg[c] + 1] <= t:
            seg[c] += 1


@jit
def next_breakpoint(in_t, in_n, seg):
    """Earliest breakpoint after the current segments (inf if none)."""
    tb = np.inf
    for c in range(in_n.size):
        j = seg[c] + 1
        if j < in_n[c] and in_t[c, j] < tb:
            tb = in_t[c, j]
    return tb


@jit
def varying_channels(in_n):
    """The input channels with more than one breakpoint (the others hold their one value)."""
    return np.flatnonzero(in_n > 1)


@jit
def inputs_at(tau, in_t, in_v, in_n, seg, u, slope, channels):
    """Input values (and their time slopes) at ``tau`` on the current segments, written
    for the input ``channels`` (indices) only: all of them once, then
    :func:`varying_channels`."""
    for c in channels:
        j = seg[c]
        n = in_n[c]
        if j < 0:
            u[c] = in_v[c, 0]
            slope[c] = 0.0
        elif j >= n - 1:
            u[c] = in_v[c, n - 1]
            slope[c] = 0.0
        else:
            t0 = in_t[c, j]
            t1 = in_t[c, j + 1]
            if t1 > t0:
                slope[c] = (in_v[c, j + 1] - in_v[c, j]) / (t1 - t0)
                u[c] = in_v[c, j] + slope[c] * (tau - t0)
            else:
                slope[c] = 0.0
                u[c] = in_v[c, j + 1]


@jit
def integrate(y0, p, in_t, in_v, in_n, t_out, rtol, atol, h_max, max_steps, out, stats, y_end):
    """Integrate one pump from ``t_out[0]`` and record the signals at every ``t_out``.

    y0 (S,) initial state; p (P,) parameters; in_t, in_v (C, K) breakpoints and values of
    each input channel, in_n (C,) how many are used; t_out (M,) increasing output times;
    rtol scalar and atol (S,) tolerances; h_max largest step [s]; out (M, NSIG) receives
    the signals; stats (4,) receives status, accepted steps, rejected steps, valid rows;
    y_end (S,) receives the last state reached.
    """
    ns = N_STATES
    nc = in_n.size
    m = t_out.size
    y = y0.copy()
    ynew = np.empty(ns)
    f0 = np.empty(ns)
    f1 = np.empty(ns)
    f2 = np.empty(ns)
    fj = np.empty(ns)
    tdot = np.zeros(ns)
    k1 = np.empty(ns)
    k2 = np.empty(ns)
    k3 = np.empty(ns)
    ytmp = np.empty(ns)
    jac = np.empty((ns, ns))
    w = np.empty((ns, ns))
    piv = np.zeros(ns, dtype=np.int64)
    u = np.empty(nc)
    us = np.empty(nc)
    slope = np.empty(nc)
    nosig = np.empty(0)
    seg = np.full(nc, -1, dtype=np.int64)
    iv = np.empty(N_INPUT_VALUES)  # the input laws' values at u, and at us
    ivs = np.empty(N_INPUT_VALUES)

    every = np.arange(nc)
    varying = varying_channels(in_n)
    laws_vary = False  # do the input laws' channels change during the run?
    for c in INPUT_LAW_CHANNELS:
        if in_n[c] > 1:
            laws_vary = True
    t = t_out[0]
    advance_segments(t, in_t, in_n, seg)
    inputs_at(t, in_t, in_v, in_n, seg, u, slope, every)
    inputs_at(t, in_t, in_v, in_n, seg, us, slope, every)
    input_values(p, u, iv)
    input_values(p, us, ivs)
    evaluate_given(y, p, u, iv, f0, out[0])
    k_out = 1
    t_break = next_breakpoint(in_t, in_n, seg)
    h = min(h_max, 1e-5)
    n_acc = 0
    n_rej = 0
    status = OK
    while k_out < m:
        t_stop = t_out[m - 1]
        if t_break < t_stop:
            t_stop = t_break
        # Jacobian (analytic, generated) and time derivative at (t, y)
        jacobian_given(y, p, u, iv, fj, jac)
        moving = False
        for c in range(nc):
            if slope[c] != 0.0:
                moving = True
        if moving:
            dt = _SQRT_EPS * max(abs(t), 1e-3)
            for c in range(nc):
                us[c] = u[c] + slope[c] * dt
            if laws_vary:
                input_values(p, us, ivs)
            evaluate_given(y, p, us, ivs, fj, nosig)
            for i in range(ns):
                tdot[i] = (fj[i] - f0[i]) / dt
        else:
            for i in range(ns):
                tdot[i] = 0.0
        rejected = False  # a step that follows a rejection does not grow (at a kink, it would fail again)
        while True:
            span = t_stop - t
            last = h >= span
            hs = span if last else h
            for i in range(ns):
                for j in range(ns):
                    w[i, j] = -hs * _D * jac[i, j]
                w[i, i] += 1.0
            err = np.inf
            if lu_factor(w, piv):
                for i in range(ns):
                    k1[i] = f0[i] + hs * _D * tdot[i]
                lu_solve(w, piv, k1)
                for i in range(ns):
                    ytmp[i] = y[i] + 0.5 * hs * k1[i]
                inputs_at(t + 0.5 * hs, in_t, in_v, in_n, seg, us, slope, varying)
                if laws_vary:
                    input_values(p, us, ivs)
                evaluate_given(ytmp, p, us, ivs, f1, nosig)
                for i in range(ns):
                    k2[i] = f1[i] - k1[i]
                lu_solve(w, piv, k2)
                for i in range(ns):
                    k2[i] += k1[i]
                    ynew[i] = y[i] + hs * k2[i]
                inputs_at(t + hs, in_t, in_v, in_n, seg, us, slope, varying)
                if laws_vary:
                    input_values(p, us, ivs)
                evaluate_given(ynew, p, us, ivs, f2, nosig)
                for i in range(ns):
                    k3[i] = (f2[i] - _E32 * (k2[i] - f1[i]) - 2.0 * (k1[i] - f0[i])
                             + hs * _D * tdot[i])
                lu_solve(w, piv, k3)
                acc = 0.0
                for i in range(ns):
                    e = hs / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i])
                    sc = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
                    acc += (e / sc) ** 2
                err = math.sqrt(acc / ns)
                if not np.isfinite(err):
                    err = np.inf
            if err <= 1.0:
                break
            n_rej += 1
            rejected = True
            if err == np.inf:
                h = 0.1 * hs
            else:
                h = hs * max(0.1, 0.8 * err ** (-1.0 / 3.0))
            if h < 1e-14 * max(1.0, abs(t)):
                status = STEP_COLLAPSE
                break
        if status != OK:
            break
        n_acc += 1
        if n_acc + n_rej > max_steps:
            status = TOO_MANY_STEPS
            break
        factor = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err ** (-1.0 / 3.0)))
        if rejected:
            factor = min(factor, 1.0)
        h_prop = min(hs * factor, h_max)
        # output samples strictly inside the step, from the method's interpolant
        t_new = t_stop if last else t + hs
        while k_out < m and t_out[k_out] < t_new:
            s = (t_out[k_out] - t) / hs
            c1 = s * (1.0 - s) / (1.0 - 2.0 * _D)
            c2 = s * (s - 2.0 * _D) / (1.0 - 2.0 * _D)
            for i in range(ns):
                ytmp[i] = y[i] + hs * (c1 * k1[i] + c2 * k2[i])
            inputs_at(t_out[k_out], in_t, in_v, in_n, seg, us, slope, varying)
            if laws_vary:
                input_values(p, us, ivs)
            evaluate_given(ytmp, p, us, ivs, fj, out[k_out])
            k_out += 1
        for i in range(ns):
            y[i] = ynew[i]
        if last:
            t = t_stop
            h = max(h, h_prop) if h_prop < h_max else h_max
            advance_segments(t, in_t, in_n, seg)
            t_break = next_breakpoint(in_t, in_n, seg)
            inputs_at(t, in_t, in_v, in_n, seg, u, slope, varying)
            if laws_vary:
                input_values(p, u, iv)
            if t == t_out[k_out]:
                evaluate_given(y, p, u, iv, f0, out[k_out])
                k_out += 1
            else:
                evaluate_given(y, p, u, iv, f0, nosig)
        else:
            t = t + hs
            h = h_prop
            inputs_at(t, in_t, in_v, in_n, seg, u, slope, varying)
            if laws_vary:
                input_values(p, u, iv)
            for i in range(ns):
                f0[i] = f2[i]
        finite = True
        for i in range(ns):
            if not np.isfinite(y[i]):
                finite = False
        if not finite:
            status = NON_FINITE
            break
        if not physical(y, p):
            status = NON_PHYSICAL
            break
    for k in range(k_out, m):
        for g in range(out.shape[1]):
            out[k, g] = np.nan
    for i in range(ns):
        y_end[i] = y[i]
    stats[0] = status
    stats[1] = n_acc
    stats[2] = n_rej
    stats[3] = k_out


@jit_parallel
def integrate_batch(y0, p, in_t, in_v, in_n, t_out, rtol, atol, h_max, max_steps, out, stats,
                    y_end, active):
    """:func:`integrate` for every pump of a batch (leading axis), spread over threads.

    ``t_out`` is (N, M): each pump has its own output grid, so pumps at different times
    (sub-environments after a reset) advance together in one call. Members whose
    ``active`` flag is False are left untouched.
    """
    for i in prange(y0.shape[0]):
        if active[i]:
                integrate(y0[i], p[i], in_t[i], in_v[i], in_n[i], t_out[i], rtol, atol, h_max,
                      max_steps, out[i], stats[i], y_end[i])


@jit
def newton_steady_state(y, p, u, atol, iterations):
    """Polish ``y`` in place toward f(y) = 0 with constant inputs; returns the scaled residual."""
    ns = y.size
    f0 = np.empty(ns)
    step = np.empty(ns)
    jac = np.empty((ns, ns))
    piv = np.zeros(ns, dtype=np.int64)
    res = np.inf
    for _ in range(iterations):
        jacobian(y, p, u, f0, jac)
        if not lu_factor(jac, piv):
            return np.inf
        for i in range(ns):
            step[i] = -f0[i]
        lu_solve(jac, piv, step)
        res = 0.0
        for i in range(ns):
            y[i] += step[i]
            res = max(res, abs(step[i]) / (atol[i] * 1e3))
        if not np.isfinite(res):
            return np.inf
        if res < 1e-9:
            break
    return res


#: Newton has converged when its last step is below this, in units of 1000 x atol.
NEWTON_TOLERANCE = 1e-6
#: How many times a continuation may halve its step before it gives up.
CONTINUATION_HALVINGS = 8


@jit
def continue_steady_state(y, p_from, u_from, p_to, u_to, atol, max_halvings):
    """Follow an equilibrium from (``p_from``, ``u_from``), where ``y`` is one, to
    (``p_to``, ``u_to``) by natural-parameter continuation: parameters and inputs move
    along the straight line between the two, each point solved by Newton from the last.
    The first try is the whole way at once; a point where Newton fails is retried at half
    the distance (at most ``max_halvings`` times in all). ``y`` receives the equilibrium;
    returns Newton's last scaled step (``inf`` if the continuation gave up)."""
    p = p_from.copy()
    u = u_from.copy()
    good = y.copy()
    s = 0.0
    ds = 1.0
    halvings = 0
    while s < 1.0:
        s_try = min(1.0, s + ds)
        if s_try == 1.0:
            p[:] = p_to
            u[:] = u_to
        else:
            for i in range(p.size):
                p[i] = p_from[i] + s_try * (p_to[i] - p_from[i])
            for i in range(u.size):
                u[i] = u_from[i] + s_try * (u_to[i] - u_from[i])
        res = newton_steady_state(y, p, u, atol, 12)
        if res < NEWTON_TOLERANCE:
            s = s_try
            good[:] = y
            ds = min(2.0 * ds, 1.0)
        else:
            y[:] = good
            ds *= 0.5
            halvings += 1
            if halvings > max_halvings:
                return np.inf
    return newton_steady_state(y, p_to, u_to, atol, 30)


@jit_parallel
def continue_steady_states(y, p_from, u_from, p_to, u_to, atol, res):
    """:func:`continue_steady_state` for every member of a batch (``y``, ``p_to``, ``u_to``
    with a leading axis, all starting from the one equilibrium at ``p_from``, ``u_from``);
    ``res`` (N,) receives each member's last scaled Newton step."""
    for i in prange(y.shape[0]):
        res[i] = continue_steady_state(y[i], p_from, u_from, p_to[i], u_to[i], atol, CONTINUATION_HALVINGS)

