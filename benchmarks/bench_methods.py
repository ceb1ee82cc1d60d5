"""Which integration method is fastest at the accuracy target, measured side by side.

The production integrator (:mod:`dynamics.integrator`) is the second-order Rosenbrock
method of ``ode23s``. Its higher-order alternative here is Rodas4, the six-stage,
stiffly accurate, L-stable Rosenbrock method of order 4(3) of Hairer & Wanner (*Solving
Ordinary Differential Equations II*, §IV.7; the coefficient set of their ``rodas.f``),
written for this comparison with the same analytic Jacobian, LU and input handling. Both
run at several rtol on ``paper-jamming`` and on two 20 s jammed flights; the error is
the RMS outlet-pressure difference to Radau at rtol 1e-8 on a 10 ms grid (Rodas4 lands on
the grid: it has no continuous extension here), the cost the wall time of one run.

The accuracy target is 0.5 bar RMS on every case: the fastest method is the one with the
least wall time at the loosest rtol that meets it everywhere.

Usage: ``python benchmarks/bench_methods.py [--json PATH]`` (default
``benchmarks/results/methods.json``).
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import time

import numba
import numpy as np

from dynamics._jit import jit
from dynamics.compiled import compiled_model, tolerances
from dynamics.equilibrium import steady_states
from dynamics.integrator import advance_segments, inputs_at, next_breakpoint, varying_channels
from dynamics.layout import N_SIGNALS, N_STATES, parameter_vector
from dynamics.model import evaluate
from dynamics.model_jacobian import jacobian
from dynamics.reference import solve_reference
from dynamics.simulator import input_tables
from pump_env import scenarios
from pump_env.sampler import SamplerConfig

#: The production integrator's kernels, bound to the mean-value model.
_MEAN = compiled_model()
integrate, lu_factor, lu_solve = _MEAN.integrate, _MEAN.lu_factor, _MEAN.lu_solve

#: Rodas4 (Hairer & Wanner's rodas.f): stage times, the γ_i of the time derivative, the
#: diagonal γ, and the transformed coefficients a_ij (stage arguments) and c_ij (stage sums).
GAMMA = 0.25
C = np.array([0.0, 0.386, 0.21, 0.63, 1.0, 1.0])
D = np.array([0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0])
A = np.zeros((6, 6))
CC = np.zeros((6, 6))
A[1, :1] = [1.544]
A[2, :2] = [0.9466785280815826, 0.2557011698983284]
A[3, :3] = [3.314825187068521, 2.896124015972201, 0.9986419139977817]
A[4, :4] = [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.687886036105895]
A[5, :5] = [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.687886036105895, 1.0]
CC[1, :1] = [-5.6688]
CC[2, :2] = [-2.430093356833875, -0.2063599157091915]
CC[3, :3] = [-0.1073529058151375, -9.594562251023355, -20.47028614809616]
CC[4, :4] = [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.7089089320616]
CC[5, :5] = [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136, -6.058818238834054]
RTOLS = {"ode23s": (3e-4, 1e-4, 3e-5), "rodas4": (1e-3, 6e-4, 3e-4, 1e-4)}


@jit
def rodas4(y0, p, in_t, in_v, in_n, t_out, rtol, atol, out, stats):
    """Rodas4 from ``y0`` landing on every ``t_out`` (signals into ``out``); ``stats``
    receives accepted and rejected steps. Error estimate: the last stage (stiffly accurate)."""
    ns, nc, m = N_STATES, in_n.size, t_out.size
    y = y0.copy()
    f0, fj, fs, tdot, ytmp = np.empty(ns), np.empty(ns), np.empty(ns), np.zeros(ns), np.empty(ns)
    k = np.empty((6, ns))
    jac, w = np.empty((ns, ns)), np.empty((ns, ns))
    piv = np.zeros(ns, dtype=np.int64)
    u, us, slope, nosig = np.empty(nc), np.empty(nc), np.empty(nc), np.empty(0)
    seg = np.full(nc, -1, dtype=np.int64)
    varying = varying_channels(in_n)
    t = t_out[0]
    advance_segments(t, in_t, in_n, seg)
    inputs_at(t, in_t, in_v, in_n, seg, u, slope, np.arange(nc))
    evaluate(y, p, u, f0, out[0])
    k_out, t_break, h, n_acc, n_rej = 1, next_breakpoint(in_t, in_n, seg), 1e-5, 0, 0
    while k_out < m:
        t_stop = min(t_out[k_out], t_break)
        jacobian(y, p, u, f0, jac)
        dt = 1.49e-8 * max(abs(t), 1e-3)
        for c in range(nc):
            us[c] = u[c] + slope[c] * dt
        evaluate(y, p, us, fj, nosig)
        for i in range(ns):
            tdot[i] = (fj[i] - f0[i]) / dt
        rejected = False
        while True:
            last = h >= t_stop - t
            hs = t_stop - t if last else h
            for i in range(ns):
                for j in range(ns):
                    w[i, j] = -jac[i, j]
                w[i, i] += 1.0 / (hs * GAMMA)
            err = np.inf
            if lu_factor(w, piv):
                for s in range(6):
                    if s == 0:
                        fs[:] = f0
                    else:
                        for i in range(ns):
                            ytmp[i] = y[i]
                            for j in range(s):
                                ytmp[i] += A[s, j] * k[j, i]
                        inputs_at(t + C[s] * hs, in_t, in_v, in_n, seg, us, slope, varying)
                        evaluate(ytmp, p, us, fs, nosig)
                    for i in range(ns):
                        k[s, i] = fs[i] + D[s] * hs * tdot[i]
                        for j in range(s):
                            k[s, i] += CC[s, j] / hs * k[j, i]
                    lu_solve(w, piv, k[s])
                acc = 0.0
                for i in range(ns):
                    sc = atol[i] + rtol * max(abs(y[i]), abs(ytmp[i] + k[5, i]))
                    acc += (k[5, i] / sc) ** 2
                err = math.sqrt(acc / ns) if np.isfinite(acc) else np.inf
            if err <= 1.0:
                break
            n_rej += 1
            rejected = True
            h = 0.1 * hs if err == np.inf else hs * max(0.2, 0.9 * err ** -0.25)
        n_acc += 1
        for i in range(ns):
            y[i] = ytmp[i] + k[5, i]
        grow = 6.0 if err == 0.0 else min(6.0, max(0.2, 0.9 * err ** -0.25))
        h_next = hs * (min(grow, 1.0) if rejected else grow)
        t = t_stop if last else t + hs
        h = max(h, h_next) if last else h_next
        advance_segments(t, in_t, in_n, seg)
        t_break = next_breakpoint(in_t, in_n, seg)
        inputs_at(t, in_t, in_v, in_n, seg, u, slope, varying)
        if t == t_out[k_out]:
            evaluate(y, p, u, fj, out[k_out])
            k_out += 1
    stats[0], stats[1] = n_acc, n_rej


def _cases():
    flights = SamplerConfig(duration=20.0, families=("flight",), p_healthy=0.0,
                            fault_weights={"jamming": 1.0}, jam_rate=0.3)
    yield "paper-jamming", scenarios.builtin("paper-jamming").case()
    for seed in (0, 1):
        yield f"jammed flight {seed}", flights.sample(seed).case()


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default=str(pathlib.Path(__file__).parent / "results" / "methods.json"))
    args = parser.parse_args(argv)
    numba.set_num_threads(1)
    rows = []
    for name, case in _cases():
        case.output_rate = 100.0
        ref = solve_reference(case)
        p = parameter_vector(case.parameters)
        in_t, in_v, in_n = (a[0] for a in input_tables([case]))
        u0 = np.array([[s(0.0) for s in case.channel_signals()]])
        t_out = case.output_times()
        for method, rtols in RTOLS.items():
            for rtol in rtols:
                rt, atol = tolerances(rtol)
                y0 = steady_states(p[None], u0, rt, atol)[0]
                out, stats, y_end = np.empty((t_out.size, N_SIGNALS)), np.zeros(4, dtype=np.int64), np.empty_like(y0)

                def run():
                    if method == "ode23s":
                        integrate(y0, p, in_t, in_v, in_n, t_out, rt, atol, np.inf, 10**7, out, stats, y_end)
                    else:
                        rodas4(y0, p, in_t, in_v, in_n, t_out, rt, atol, out, stats)
                run()
                walls = []
                for _ in range(5):
                    t0 = time.perf_counter()
                    run()
                    walls.append(time.perf_counter() - t0)
                err = float(np.sqrt(np.mean((out[:, 1] - ref["p_out"]) ** 2)) / 1e5)
                steps = (stats[1], stats[2]) if method == "ode23s" else (stats[0], stats[1])
                rows.append({"case": name, "method": method, "rtol": rtol, "p_out_rms_bar": err,
                             "accepted": int(steps[0]), "rejected": int(steps[1]), "wall_ms": 1e3 * min(walls)})
                print(f"{name:18s} {method:7s} rtol {rtol:.0e}: {err:6.3f} bar RMS, "
                      f"{steps[0]} + {steps[1]} rejected steps, {1e3 * min(walls):6.1f} ms")
    best = {}
    for method, rtols in RTOLS.items():
        ok = [r for r in rtols if all(x["p_out_rms_bar"] <= 0.5 for x in rows
                                      if x["method"] == method and x["rtol"] == r)]
        if ok:
            loosest = max(ok)
            best[method] = {"rtol": loosest, "wall_ms": sum(x["wall_ms"] for x in rows
                                                            if x["method"] == method and x["rtol"] == loosest)}
    for method, b in best.items():
        print(f"{method}: loosest rtol meeting 0.5 bar on every case {b['rtol']:.0e}, "
              f"{b['wall_ms']:.1f} ms for all cases")
    result = {"rows": rows, "at_target": best}
    pathlib.Path(args.json).write_text(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()
