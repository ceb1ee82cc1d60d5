"""The physics report: the quantities the pump model is judged by, measured in one run.

Prints a summary and writes JSON (default ``benchmarks/results/physics.json``), every
quantity SI in the file and in engineering units on screen (bar, L/min, Hz, °C):

* the rated point at 60 °C (outlet pressure, delivered flow, case drain);
* the jam's two components (``jams``), each alone and together: at the steady rated load,
  the outlet pressure a jam adds (25 N of stiction alone; half and all of the supply edge
  blocked alone); on the paper's load cycle, the peak its jam reaches with the obstruction
  ``paper-jamming`` gives it and without;
* at every flow (:mod:`dynamics.linear`), the regulation loop's mode and the stroking
  piston's (the control chamber's oil column against the swash inertia): frequency, damping;
* overall efficiency (hydraulic power out over shaft power in) and the shaft power at
  rated, half flow and dead head, in oil at -20, 60 and 100 °C;
* at piston fidelity (9 pistons), at rated: the outlet pressure's ripple peak-to-peak
  over its mean and its lines at N·f, 2N·f, 3N·f; the control pressure's and the swash
  angle's peak-to-peak;
* the two fidelities on every built-in scenario: the RMS and largest difference of the
  outlet pressure averaged over each shaft revolution (on ``low-inlet`` also the lost flow
  and the outlet pressure on the swash's stop);
* the mean-value filling loss at the rated load by inlet pressure (``filling``);
* look-alikes, what a monitor could take for a fault: the spool's motion when a jam
  switches off, the relief valve opening on a healthy closure in cold oil, and the rated
  point in hot oil beside full slipper wear and a low inlet pressure (outlet pressure, the
  swash's stroke margin, the case drain).

Speed is ``benchmarks/bench_dynamics.py``'s. Usage: ``python benchmarks/physics_report.py
[--json PATH] [--no-piston]`` (about two minutes on one core with the kernels compiled).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib

import numpy as np

from dynamics.layout import MEAN_VALUE, RATED_SPEED
from dynamics.linear import control_mode, equilibrium, jacobian, operating_point
from dynamics.simulator import simulate
from faults.kinds import PHYSICAL
from pump_env import scenarios

#: Piston count of the piston-fidelity measurements (the default pump's).
PISTONS = 9
#: Output rate of the piston-fidelity runs [Hz]: about 22 samples per pumping period at rated.
PISTON_RATE = 50_000.0
#: Loading-valve openings at which the regulation mode is reported (1 is the rated load).
OPENINGS = (1.0, 0.9, 0.7, 0.5, 0.3, 0.15, 0.05, 0.0)
#: Oil temperatures [°C] and loading-valve openings (rated, about half flow, dead head) of
#: the efficiency table.
TEMPERATURES = (-20.0, 60.0, 100.0)
EFFICIENCY_OPENINGS = {"rated": 1.0, "half flow": 0.5, "dead head": 0.0}


def revolution_means(t: np.ndarray, x: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Means of ``x`` over consecutive whole periods of ``period`` [s] from ``t[0]`` (a
    last partial period left out): (each period's mid time [s], its mean)."""
    n = int(np.floor((t[-1] - t[0]) / period + 1e-9))
    index = np.minimum(np.floor((t - t[0]) / period + 1e-9).astype(np.int64), n)  # a sample on an edge opens the next
    counts = np.bincount(index, minlength=n + 1)[:n]
    sums = np.bincount(index, weights=x, minlength=n + 1)[:n]
    return t[0] + (np.arange(n) + 0.5) * period, sums / counts


def ripple(x: np.ndarray, rate: float, fundamental: float, harmonics: int = 3) -> dict:
    """Of a periodic signal ``x`` sampled at ``rate`` [Hz]: peak-to-peak, mean and the
    amplitudes (half peak-to-peak of each sine) of its lines at k x ``fundamental`` [Hz],
    k = 1 .. ``harmonics``, from a Hann-windowed spectrum of the whole record (each line
    read as the largest bin within 3 bins of its frequency)."""
    window = np.hanning(x.size)
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * window)) * 2.0 / window.sum()
    freq = np.fft.rfftfreq(x.size, 1.0 / rate)
    lines = []
    for k in range(1, harmonics + 1):
        near = np.abs(freq - k * fundamental) <= 3 * (freq[1] - freq[0])
        lines.append(float(spectrum[near].max()) if near.any() else float("nan"))
    return {"peak_to_peak": float(np.ptp(x)), "mean": float(x.mean()), "lines": lines}


def powers(run, start: float) -> tuple[float, float]:
    """Mean hydraulic power at the outlet port and mechanical power at the shaft [W] of a
    run's steady part (t >= ``start`` [s]); overall efficiency is their ratio."""
    keep = run.t >= start
    return (float(np.mean(run["p_out"][keep] * run["q_out"][keep])),
            float(np.mean(run["torque"][keep] * run["speed"][keep])))


def _scenario(base: str, **fields):
    return scenarios.from_dict({"base": base, **fields})


def rated_point() -> dict:
    run = simulate(scenarios.builtin("rated").case())
    return {"outlet_pressure_pa": float(run["p_out"][-1]), "delivered_flow_m3s": float(run["q_out"][-1]),
            "case_drain_m3s": float(run["q_case"][-1])}


def jams() -> dict:
    """A jam's two components: steady offsets at the rated load, peaks on the paper's cycle."""
    def jam(value, obstruction):
        return {"kind": "jamming", "onset": 0.5, "duration": 1.5, "value": value, "obstruction": obstruction}

    healthy = simulate(_scenario("rated", duration=2.0).case())
    out = {}
    for label, fault in (("stiction 25 N alone", jam(25.0, 0.0)), ("obstruction 0.5 alone", jam(0.0, 0.5)),
                         ("obstruction 1.0 alone", jam(0.0, 1.0))):
        steady = simulate(_scenario("rated", duration=2.0, faults=[fault]).case())
        out[label] = {"steady_offset_pa": float(steady["p_out"][-1] - healthy["p_out"][-1])}
    paper = next(f.event() for f in scenarios.builtin("paper-jamming").faults if f.kind == "jamming")
    force = PHYSICAL["jamming"].delta(paper.severity)
    for label, obstruction in ((f"paper's jam ({force:g} N, {100 * paper.obstruction:g} % blocked)", paper.obstruction),
                               (f"paper's {force:g} N, stiction alone", 0.0)):
        cycle = simulate(_scenario("paper-jamming", faults=[{"kind": "jamming", "onset": paper.onset,
                                                             "duration": paper.duration, "value": force,
                                                             "obstruction": obstruction}]).case())
        out[label] = {"cycle_peak_pa": float(cycle["p_out"].max())}
    out["healthy cycle"] = {"cycle_peak_pa": float(simulate(scenarios.builtin("paper-jamming-healthy").case())["p_out"].max())}
    return out


def open_time(run) -> float:
    """Seconds the relief valve passes flow (more than 1e-3 L/min) in a run."""
    return float(np.count_nonzero(run["q_relief"] > 1e-3 / 6e4) / run.t.size * (run.t[-1] - run.t[0]))


def reversals(x: np.ndarray, band: float = 0.0) -> int:
    """How often a signal's direction of change reverses, counting a reversal only once the
    signal has come back more than ``band`` from its last extreme (0: every reversal)."""
    if band <= 0.0:
        step = np.sign(np.diff(x))
        step = step[step != 0]
        return int(np.count_nonzero(step[1:] != step[:-1]))
    count, direction, extreme = 0, 0, float(x[0])
    for v in map(float, x):
        if direction >= 0 and v < extreme - band or direction <= 0 and v > extreme + band:
            count += direction != 0
            direction = 1 if v > extreme else -1
            extreme = v
        elif direction >= 0 and v > extreme or direction <= 0 and v < extreme:
            extreme = v
    return count


#: Spool travel [m] a reversal must exceed to count in the jam-release look-alike (3 % of
#: the 0.3 mm stroke: chatter, not the film-level ripple of a spool held on its stop).
SPOOL_BAND = 10e-6


def look_alikes() -> dict:
    """Healthy conditions and model behaviours that a monitor could take for a fault:
    the spool's motion when a jam clears (paper-jamming, from the start of its release to
    0.1 s after its end: reversals, the spool's travel and the control pressure);
    the relief valve opening on a healthy closure (paper-jamming-healthy) in cold oil; and
    the outlet pressure, the swash angle's margin to its stop and the case drain at the
    rated load in hot oil, beside full slipper wear at 60 °C and a low inlet pressure."""
    jam = simulate(_scenario("paper-jamming", output_rate=100_000.0).case())
    event = next(f.event() for f in scenarios.builtin("paper-jamming").faults if f.kind == "jamming")
    end = event.onset + event.duration
    after = (jam.t >= end - event.release_time) & (jam.t < end + 0.1)
    x = jam["x_spool"][after]
    stroke = MEAN_VALUE.parameter_specs["compensator.spool.stroke"].default
    out = {"jam release": {"release_s": event.release_time, "spool_reversals": reversals(x, SPOOL_BAND),
                           "both_stops": bool(x.max() > 0.9 * stroke and x.min() < -0.9 * stroke),
                           "spool_range_m": [float(x.min()), float(x.max())],
                           "control_pressure_range_pa": [float(jam["p_control"][after].min()),
                                                         float(jam["p_control"][after].max())]}}
    for temperature in (60.0, -10.0, -20.0, -40.0):
        run = simulate(_scenario("paper-jamming-healthy", output_rate=10_000.0,
                                 oil_temperature={"kind": "constant", "value": temperature}).case())
        out[f"healthy closure at {temperature:g} degC"] = {"relief_open_s": open_time(run),
                                                           "peak_pressure_pa": float(run["p_out"].max())}
    max_angle = MEAN_VALUE.parameter_specs["swashplate.max_angle"].default
    for label, fields in (("healthy at 60 degC", {}),
                          ("hot oil 120 degC", {"oil_temperature": {"kind": "constant", "value": 120.0}}),
                          ("full slipper wear at 60 degC", {"faults": [{"kind": "slipper-wear", "onset": 0.0,
                                                                        "severity": 1.0}]}),
                          ("inlet 0.6 bar below the reservoir",
                           {"inlet_pressure": {"kind": "constant", "value": -0.6e5}})):
        run = simulate(_scenario("rated", **fields).case())
        out[f"rated, {label}"] = {"outlet_pressure_pa": float(run["p_out"][-1]),
                                 "stroke_margin": float(1.0 - run["swash_angle"][-1] / max_angle),
                                 "case_drain_m3s": float(run["q_case"][-1])}
    return out


#: Inlet pressures [Pa gauge] of the filling-loss sweep at the rated load.
INLETS = (0.0, -0.4e5, -0.45e5, -0.5e5, -0.55e5, -0.6e5, -0.7e5, -0.8e5)


def filling() -> dict:
    """The mean-value bank's lost flow (pre-compression and filling loss) at the rated
    load per inlet pressure of :data:`INLETS`, and the outlet pressure there."""
    out = {}
    for p_in in INLETS:
        run = simulate(_scenario("rated", inlet_pressure={"kind": "constant", "value": p_in}).case())
        out[f"{p_in:g}"] = {"lost_flow_m3s": float(run["q_precompression"][-1]),
                           "outlet_pressure_pa": float(run["p_out"][-1])}
    return out


def modes() -> list[dict]:
    """The regulation mode and the stroking piston's mode (:func:`dynamics.linear.control_mode`)
    at every opening of :data:`OPENINGS`."""
    out = []
    for opening in OPENINGS:
        point = operating_point(opening)
        control = control_mode(jacobian(*equilibrium(opening)))
        out.append({"opening": opening, "delivered_flow_m3s": point.delivered_flow,
                    "outlet_pressure_pa": point.outlet_pressure, "frequency_hz": point.frequency,
                    "damping_ratio": point.damping,
                    "control_frequency_hz": abs(control) / (2 * np.pi) if control else float("nan"),
                    "control_damping_ratio": -control.real / abs(control) if control else float("nan")})
    return out


def efficiencies() -> dict:
    """Hydraulic and shaft power and overall efficiency per oil temperature and load
    (steady, after 0.5 s)."""
    out = {}
    for temperature in TEMPERATURES:
        for load, opening in EFFICIENCY_OPENINGS.items():
            run = simulate(_scenario("rated", oil_temperature={"kind": "constant", "value": temperature},
                                     load_opening={"kind": "constant", "value": opening}).case())
            hydraulic, shaft = powers(run, 0.5)
            out[f"{temperature:g} degC, {load}"] = {"hydraulic_power_w": hydraulic, "shaft_power_w": shaft,
                                                   "efficiency": hydraulic / shaft}
    return out


def piston_ripple() -> dict:
    """Ripple at piston fidelity at the rated point: the last 0.2 s (46 revolutions)."""
    run = simulate(_scenario("rated", duration=0.4, output_rate=PISTON_RATE, fidelity="piston").case())
    keep = run.t >= run.t[-1] - 0.2
    pumping = PISTONS * RATED_SPEED / (2 * np.pi)
    return {"pistons": PISTONS, "pumping_frequency_hz": pumping,
            "p_out": ripple(run["p_out"][keep], PISTON_RATE, pumping),
            "p_control": ripple(run["p_control"][keep], PISTON_RATE, pumping),
            "swash_angle": ripple(run["swash_angle"][keep], PISTON_RATE, pumping)}


def fidelities() -> dict:
    """Per built-in scenario: RMS and largest difference [Pa] between the fidelities'
    outlet pressures averaged over each revolution at rated speed."""
    out = {}
    period = 2 * np.pi / RATED_SPEED
    for name in scenarios.builtin_names():
        base = scenarios.builtin(name)
        mean = simulate(_scenario(name, output_rate=PISTON_RATE).case())
        piston = simulate(_scenario(name, output_rate=PISTON_RATE, fidelity="piston").case())
        _, a = revolution_means(mean.t, mean["p_out"], period)
        _, b = revolution_means(piston.t, piston["p_out"], period)
        out[name] = {"duration_s": base.duration, "rms_difference_pa": float(np.sqrt(np.mean((a - b) ** 2))),
                     "max_difference_pa": float(np.abs(a - b).max()), "solver": [mean.status, piston.status]}
        if name == "low-inlet":  # the last 0.15 s, on the stop at the lowest inlet pressure
            hold = [run.t > base.duration - 0.15 for run in (mean, piston)]
            out[name]["lost_flow_m3s"] = [float(run["q_precompression"][w].mean()) for run, w in zip((mean, piston), hold)]
            out[name]["outlet_pressure_pa"] = [float(run["p_out"][w].mean()) for run, w in zip((mean, piston), hold)]
    return out


def measure(piston: bool = True) -> dict:
    from pump_env.versions import MODEL_VERSION

    result = {"model_version": MODEL_VERSION, "rated_point": rated_point(), "jams": jams(), "modes": modes(),
              "efficiency": efficiencies(), "look_alikes": look_alikes(), "filling": filling()}
    if piston:
        result["piston_ripple"] = piston_ripple()
        result["fidelities"] = fidelities()
    return result


def summary(r: dict) -> list[str]:
    """The report in engineering units, one line each."""
    bar, lpm = 1e-5, 6e4
    rp = r["rated_point"]
    lines = [f"model version {r['model_version']}",
             f"rated point at 60 degC: {rp['outlet_pressure_pa'] * bar:.2f} bar, "
             f"{rp['delivered_flow_m3s'] * lpm:.3f} L/min delivered, {rp['case_drain_m3s'] * lpm:.3f} L/min case drain"]
    for label, j in r["jams"].items():
        if "steady_offset_pa" in j:
            lines.append(f"jam, {label}: at the steady rated load {j['steady_offset_pa'] * bar:+.2f} bar")
        else:
            lines.append(f"{label} on the paper's cycle: peak {j['cycle_peak_pa'] * bar:.1f} bar")
    for m in r["modes"]:
        lines.append(f"mode at opening {m['opening']:.2f} ({m['delivered_flow_m3s'] * lpm:5.2f} L/min, "
                     f"{m['outlet_pressure_pa'] * bar:6.2f} bar): regulation {m['frequency_hz']:5.1f} Hz, "
                     f"zeta {m['damping_ratio']:.3f}; stroking piston {m['control_frequency_hz']:6.0f} Hz, "
                     f"zeta {m['control_damping_ratio']:.3f}")
    for key, e in r["efficiency"].items():
        lines.append(f"overall efficiency, {key}: {round(e['efficiency'], 3) + 0.0:.3f} ({e['shaft_power_w'] / 1e3:.2f} kW "
                     "at the shaft)")
    la = r["look_alikes"]
    rel = la["jam release"]
    lines.append(f"jam release on paper-jamming ({rel['release_s'] * 1e3:.0f} ms, to 0.1 s after): "
                 f"{rel['spool_reversals']} spool reversals over 10 um, spool {rel['spool_range_m'][0] * 1e3:+.3f} .. "
                 f"{rel['spool_range_m'][1] * 1e3:+.3f} mm (stops at +/-0.3{', both touched' if rel['both_stops'] else ''}), "
                 "control pressure "
                 f"{rel['control_pressure_range_pa'][0] * bar:.1f} .. {rel['control_pressure_range_pa'][1] * bar:.1f} bar")
    for key, v in la.items():
        if key.startswith("healthy closure"):
            lines.append(f"{key}: relief open {v['relief_open_s'] * 1e3:.0f} ms, peak {v['peak_pressure_pa'] * bar:.1f} bar")
        elif key.startswith("rated, "):
            lines.append(f"{key}: {v['outlet_pressure_pa'] * bar:.2f} bar, stroke margin {100 * v['stroke_margin']:.1f} %, "
                         f"case drain {v['case_drain_m3s'] * lpm:.3f} L/min")
    healthy_loss = r["filling"]["0"]["lost_flow_m3s"]
    lines.append("lost flow at the rated load beyond the reservoir's (mean-value: the entrained air's larger "
                 "pre-compression, then the filling loss), by inlet pressure: "
                 + ", ".join(f"{float(k) * bar:+.2f} bar {(v['lost_flow_m3s'] - healthy_loss) * lpm:.2f} L/min "
                             f"({v['outlet_pressure_pa'] * bar:.1f} bar)" for k, v in r["filling"].items()))
    if "piston_ripple" in r:
        pr = r["piston_ripple"]
        po, pc, sw = pr["p_out"], pr["p_control"], pr["swash_angle"]
        lines.append(f"piston fidelity at rated ({pr['pistons']} pistons, N f = {pr['pumping_frequency_hz']:.0f} Hz): "
                     f"p_out ripple {po['peak_to_peak'] * bar:.2f} bar peak-to-peak "
                     f"({100 * po['peak_to_peak'] / po['mean']:.2f} % of {po['mean'] * bar:.1f} bar), lines at "
                     f"N f, 2N f, 3N f " + ", ".join(f"{a * bar:.3f}" for a in po["lines"]) + " bar; "
                     f"p_control {pc['peak_to_peak'] * bar:.1f} bar peak-to-peak on {pc['mean'] * bar:.1f} bar; "
                     f"swash {np.degrees(sw['peak_to_peak']):.3f} deg peak-to-peak")
        for name, f in r["fidelities"].items():
            lines.append(f"fidelities on {name}: per-revolution mean outlet pressure {f['rms_difference_pa'] * bar:.2f} "
                         f"bar RMS apart, at most {f['max_difference_pa'] * bar:.2f} bar")
            if "lost_flow_m3s" in f:
                (qm, qp), (pm, pp) = f["lost_flow_m3s"], f["outlet_pressure_pa"]
                lines.append(f"fidelities on {name}, on the stop: lost flow {qm * lpm:.1f} (mean-value) and {qp * lpm:.1f} "
                             f"L/min (piston), outlet {pm * bar:.1f} and {pp * bar:.1f} bar, {(pm - pp) * bar:.1f} bar apart")
    return lines


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default=str(pathlib.Path(__file__).parent / "results" / "physics.json"))
    parser.add_argument("--no-piston", action="store_true", help="leave out the piston-fidelity measurements")
    args = parser.parse_args(argv)
    result = measure(piston=not args.no_piston)
    path = pathlib.Path(args.json)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    os.replace(tmp, path)
    print("\n".join(summary(result)))
    print(f"wrote {path}")
    return result


if __name__ == "__main__":
    main()
