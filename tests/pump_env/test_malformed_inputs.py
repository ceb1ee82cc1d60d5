"""The malformed-input audit: one table of bad inputs a user can hand pump-env.

The rule under test: every bad input is a clear error — ``ValueError`` (or
:class:`pump_env.scenarios.ScenarioError`), or ``SystemExit`` with a one-line ``pump-env``
message from the CLI — that names the offending field and, where there is one, its
allowed range. Never a raw traceback from numpy, pydantic, h5py, yaml or torch, never a
hang, never silently accepted.

Each row is ``(make, error type, regex of the message)``; ``make(d)`` gets a folder of
prepared files (:func:`files`). A few rows expect ``TypeError``: Python's own "unexpected
keyword argument 'NAME'" for an unknown keyword, which names the field, and the
project's explicit type check of ``options["scenario"]``.
"""

from __future__ import annotations

import json
import re
import signal
import zipfile
from contextlib import contextmanager

import gymnasium as gym
import numpy as np
import pydantic
import pytest

import pump_env  # noqa: F401  (registers the env ids)
from pump_env import scenarios
from pump_env.benchmark import runner
from pump_env.envs.replay import FORMAT
from pump_env.scenarios import ScenarioError

SE = ScenarioError
DETECT, DIAGNOSE, MAINTAIN = "PumpHealth/Detect-v3", "PumpHealth/Diagnose-v3", "PumpHealth/Maintain-v2"
#: Packages whose exceptions must never reach the user unwrapped.
FOREIGN = {"numpy", "h5py", "yaml", "pydantic", "pydantic_core", "json", "torch", "zipfile", "skops",
           "pickle", "_pickle"}
#: Longest a row may take before it counts as a hang [s].
DEADLINE = 60


# ---------------------------------------------------------------------------- helpers


def sc(**fields):
    """A scenario mapping of 1 s (the given fields replace the defaults) through from_dict."""
    return lambda d: scenarios.from_dict({"duration": 1.0, **fields})


def fault(**entry):
    return sc(faults=[entry])


def opening(**signal_spec):
    return sc(load_opening=signal_spec)


def load_text(name: str, content: bytes | str):
    def make(d):
        path = d / name
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        return scenarios.load(path)
    return make


def sampler(**fields):
    def make(d):
        from pump_env.sampler import SamplerConfig

        return SamplerConfig(**fields)
    return make


def env(env_id=DETECT, **kwargs):
    return lambda d: gym.make(env_id, **kwargs)


def vec(env_id=DETECT, num_envs=2, **kwargs):
    return lambda d: gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


def _ready(e):
    e.reset(seed=0)
    return e


def reset(env_id=DETECT, seed=None, options=None, **kwargs):
    if env_id != MAINTAIN:
        kwargs.setdefault("sampler", {"duration": 1.0})
    return lambda d: gym.make(env_id, **kwargs).reset(seed=seed, options=options)


def step(action, env_id=DETECT):
    kwargs = {} if env_id == MAINTAIN else {"sampler": {"duration": 1.0}}
    return lambda d: _ready(gym.make(env_id, **kwargs)).step(action)


def vreset(seed=None, options=None):
    return lambda d: vec(sampler={"duration": 1.0})(d).reset(seed=seed, options=options)


def vstep(actions):
    return lambda d: _ready(vec(sampler={"duration": 1.0})(d)).step(actions)


def agent(spec: str, env_id=DETECT):
    def make(d):
        from pump_env.benchmark.agents import load_agent

        return load_agent(spec.format(d=d), env_id)
    return make


def arrays(suite="detect-v2", split="quick", path="x.h5", **kwargs):
    def make(d):
        from pump_env.datasets import load_arrays

        return load_arrays(suite, split, path=d / path, progress=False, **kwargs)
    return make


def suite(name, split=None):
    def make(d):
        from pump_env.benchmark.suites import suite as get_suite

        s = get_suite(name)
        return s if split is None else s.split(split)
    return make


def cli(*argv):
    def make(d):
        from pump_env.cli import main

        return main([a.format(d=d) for a in argv])
    return make


def _malformed_skops(path):
    """A skops file of allowed types only whose dtype node holds an int where its array
    goes: skops's loader fails inside the trusted type's construction."""
    import json

    import skops.io as sio

    good = path.with_name("good.skops")
    sio.dump({"detect": 1, "diagnose": 2, "coef": np.dtype("float64")}, good)
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(path, "w") as out:
        schema = json.loads(src.read("schema.json"))
        schema["content"]["coef"]["content"] = {"__class__": "int", "__module__": "builtins", "__loader__": "JsonNode",
                                                "content": "5", "is_json": True, "__id__": 1}
        for name in src.namelist():
            out.writestr(name, json.dumps(schema) if name == "schema.json" else src.read(name))


@pytest.fixture
def files(tmp_path):
    """A folder of prepared bad files (and a stop agent, whose first act ends a run that
    should have been refused before it started)."""
    import h5py

    d = tmp_path
    (d / "stop.py").write_text("class Stop:\n    def act(self, obs, info):\n"
                               "        raise RuntimeError('the run started: the bad option was accepted')\n"
                               "def make(env_id):\n    return Stop()\n")
    (d / "syntax.py").write_text("def make(:\n")
    (d / "garbage.bin").write_bytes(b"garbage, not a model")
    (d / "corrupt.h5").write_bytes(b"not an HDF5 file at all")
    with h5py.File(d / "empty.h5", "w"):
        pass
    with h5py.File(d / "group.h5", "w") as f:
        f.create_group("quick")
    with h5py.File(d / "no-columns.h5", "w") as f:  # today's format, no arrays
        f.create_group("quick").attrs["format"] = FORMAT
    with zipfile.ZipFile(d / "no_policy.zip", "w") as z:
        z.writestr("data", "{}")
    with zipfile.ZipFile(d / "bad_policy.zip", "w") as z:
        z.writestr("policy.pth", b"garbage")
    _malformed_skops(d / "bad_dtype.skops")
    (d / "bad.yaml").write_text("base: rated\nduration: -2\n")
    (d / "afile").write_text("a file, not a folder")
    (d / "adir").mkdir()
    return d


@contextmanager
def deadline(seconds: int):
    def hang(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s: a hang")

    old = signal.signal(signal.SIGALRM, hang)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# ---------------------------------------------------------------------------- the table

ROWS = [
    # --- scenario mappings (pump_env.scenarios.from_dict) --------------------------------
    pytest.param(lambda d: scenarios.from_dict([1, 2]), SE, "top level must be a mapping", id="scenario-top-level-list"),
    pytest.param(lambda d: scenarios.from_dict({}), SE, "field 'duration': Field required", id="scenario-duration-missing"),
    pytest.param(sc(base="../../../../../../../../tmp/evil"), SE, r"unknown built-in scenario '\.\./.*evil'; built-ins: ",
                 id="scenario-base-outside-the-built-ins"),
    pytest.param(sc(duration=-1.0), SE, "field 'duration': Input should be greater than 0", id="duration-negative"),
    pytest.param(sc(duration=float("nan")), SE, "field 'duration': Input should be a finite number", id="duration-nan"),
    pytest.param(sc(duration=True), SE, "field 'duration'", id="duration-bool"),
    pytest.param(sc(output_rate=0.5), SE, "field 'output_rate': Input should be greater than or equal to 1", id="output_rate-below-1"),
    pytest.param(sc(duration=36000, output_rate=1e6), SE, r"output samples: at most 1e\+07", id="duration-x-output_rate-too-many-samples"),
    pytest.param(sc(fidelity="pistons"), SE, "field 'fidelity': Input should be 'mean', 'piston' or 'ripple'", id="fidelity-unknown"),
    pytest.param(sc(fidelity="piston", parameters={"piston_bank.count": 4.0}), SE,
                 r"'piston_bank.count' = 4.0: piston fidelity allows 5 \.\. 13", id="fidelity-piston-count"),
    pytest.param(sc(faults=[{"kind": "slipper-wear", "piston": 2, "severity": 0.5}]), SE,
                 "'piston' \\(one piston's wear\\) needs fidelity: piston", id="fault-piston-at-mean-fidelity"),
    pytest.param(sc(noise_seed=-1), SE, "field 'noise_seed': Input should be greater than or equal to 0", id="noise_seed-negative"),
    pytest.param(sc(parameters={"compensator.nope": 1.0}), SE, "field 'parameters': unknown parameter 'compensator.nope'", id="parameters-unknown-name"),
    pytest.param(sc(parameters={"leakage.slipper.film": 1.0}), SE,
                 r"field 'parameters': parameter 'leakage.slipper.film' = 1.0 is out of range: allowed 1e-06 \.\. 0.0001 m",
                 id="parameters-out-of-range"),
    pytest.param(sc(parameters={"leakage.slipper.film": "thick"}), SE,
                 "field 'parameters.leakage.slipper.film': Input should be a valid number", id="parameters-non-number"),
    pytest.param(sc(oil_temperature={"kind": "constant", "value": 150.0}), SE,
                 r"field 'oil_temperature': signal spans 150 \.\. 150 degC; allowed -40 \.\. 135 degC", id="oil_temperature-above-135"),
    pytest.param(sc(oil_temperature={"kind": "ramp", "start": 0, "end": 1, "before": -50, "after": 20}), SE,
                 r"field 'oil_temperature': .*allowed -40 \.\. 135 degC", id="oil_temperature-below-minus-40"),
    pytest.param(sc(speed={"kind": "constant", "value": 2000.0}), SE, r"field 'speed': .*allowed 0 \.\. 1500 rad/s", id="speed-above-1500"),
    pytest.param(opening(kind="constant", value=1.5), SE, r"field 'load_opening': .*allowed 0 \.\. 1", id="load_opening-above-1"),
    pytest.param(opening(kind="zigzag"), SE, "field 'load_opening': .*does not match any of the expected tags", id="signal-unknown-kind"),
    pytest.param(opening(kind="constant"), SE, "field 'load_opening.value': Field required", id="constant-missing-value"),
    pytest.param(opening(kind="step", before=1.0, after=0.5), SE, "field 'load_opening.at': Field required", id="step-missing-at"),
    pytest.param(opening(kind="window", start=0.1, duration=0.0, value=0.5), SE,
                 "field 'load_opening.duration': Input should be greater than 0", id="window-zero-duration"),
    pytest.param(opening(kind="ramp", start=0.5, end=0.2, before=1.0, after=0.5), SE,
                 r"field 'load_opening': ramp end \(0.2\) must not precede start \(0.5\)", id="ramp-end-before-start"),
    pytest.param(opening(kind="steps", initial=1.0, steps=[[0.5, 0.2], [0.3, 1.0]]), SE,
                 "field 'load_opening.steps': step times must increase strictly", id="steps-decreasing-times"),
    pytest.param(opening(kind="steps", initial=1.0, steps=[[0.1]]), SE, r"field 'load_opening\.steps\.0", id="steps-point-without-value"),
    pytest.param(opening(kind="piecewise", points=[[0.0, 1.0], [0.5, 0.2], [0.3, 0.4]]), SE,
                 "field 'load_opening.points': point times must not decrease", id="piecewise-decreasing-times"),
    pytest.param(opening(kind="sweep-and-pulse", high=1.0), SE, "field 'load_opening.sweep_time': Field required", id="sweep-missing-sweep_time"),
    pytest.param(opening(kind="sweep-and-pulse", sweep_time=0.5, pulse_period=0.2, pulse_width=0.5), SE,
                 r"pulse_width \(0.5 s\) must be shorter than pulse_period \(0.2 s\)", id="sweep-width-not-shorter-than-period"),
    pytest.param(sc(duration=36000.0, load_opening={"kind": "sweep-and-pulse", "sweep_time": 1.0, "pulse_period": 1e-12,
                                                    "pulse_width": 5e-13, "pulse_start": 36000.0, "pulse_end": 36000.0}),
                 SE, r"pulse_period \(1e-12 s\) is below the time resolution at pulse_end \(36000 s\)",
                 id="sweep-period-below-time-resolution"),
    pytest.param(sc(faults=[{"kind": "slipper-wear", "onset": 0.1, "severity": 0.5}] * 257), SE,
                 "field 'faults': List should have at most 256 items", id="scenario-too-many-faults"),
    pytest.param(sc(modulations=[{"parameter": "leakage.slipper.film", "signal": {"kind": "constant", "value": 0.0}}]
                    * 257), SE, "field 'modulations': List should have at most 256 items",
                 id="scenario-too-many-modulations"),
    pytest.param(opening(kind="sweep-and-pulse", sweep_time=0.5, pulse_start=0.8, pulse_end=0.2), SE,
                 "pulse_end", id="sweep-pulse_end-before-pulse_start"),
    pytest.param(sc(durration=1.0), SE, "field 'durration': Extra inputs are not permitted", id="extra-top-level-key"),
    pytest.param(sc(modulations=[{"parameter": "piston_bank.count", "signal": {"kind": "constant", "value": 1}}]), SE,
                 "field 'modulations.0.parameter': 'piston_bank.count' is not a modulable parameter; allowed:", id="modulation-not-modulable"),
    pytest.param(sc(modulations=[{"parameter": "compensator.friction.breakaway",
                                  "signal": {"kind": "window", "start": 0.1, "duration": 0.1, "value": 900}}]), SE,
                 r"modulation of 'compensator.friction.breakaway' takes it to .* allowed 0 \.\. 500 N", id="modulation-out-of-range"),
    pytest.param(lambda d: scenarios.from_dict({"base": "nope", "duration": 1}), SE,
                 "unknown built-in scenario 'nope'; built-ins: ", id="base-unknown"),
    pytest.param(sc(sensors={"channels": ["nope"]}), SE, r"field 'sensors.channels': unknown sensor channel\(s\) \['nope'\]; allowed:", id="sensors-unknown-channel"),
    pytest.param(sc(sensors={"channels": ["p_out"], "sample_rate": 0}), SE,
                 "field 'sensors.sample_rate': Input should be greater than 0", id="sensors-sample_rate-zero"),
    # --- fault entries -----------------------------------------------------------------
    pytest.param(fault(kind="rust", severity=0.5), SE, "field 'faults.0.kind': unknown fault kind 'rust' is not allowed; allowed: jamming",
                 id="fault-unknown-kind"),
    pytest.param(fault(kind="jamming", severity=-0.5), SE,
                 r"field 'faults.0': jamming: severity -0.5 out of range 0 \.\. 12.5 \(value 0 \.\. 500 N\)", id="fault-severity-negative"),
    pytest.param(fault(kind="jamming", severity=13.0), SE, r"field 'faults.0': jamming: severity 13 out of range 0 \.\. 12.5",
                 id="fault-severity-above-kind-max"),
    pytest.param(fault(kind="slipper-wear", severity=0.5, value=10e-6), SE,
                 r"field 'faults.0': give exactly one of 'severity' \(0 \.\. ", id="fault-severity-and-value"),
    pytest.param(fault(kind="jamming", severity=0.5, episodes=[{"start": 0.1, "duration": 0.1, "severity": 0.5}]), SE,
                 "field 'faults.0': give 'episodes' or a severity/value, not both", id="fault-episodes-and-severity"),
    pytest.param(fault(kind="sensor-bias", magnitude=1e5), SE, "field 'faults.0': sensor-bias needs 'sensor'", id="sensor-fault-without-sensor"),
    pytest.param(fault(kind="sensor-bias", sensor="p_nope", magnitude=1e5), SE,
                 "field 'faults.0.sensor': sensor 'p_nope' is not allowed; allowed: ", id="sensor-fault-unknown-signal"),
    pytest.param(fault(kind="sensor-drift", sensor="p_out", severity=0.5), SE,
                 "field 'faults.0': sensor faults take 'magnitude', not severity or value", id="sensor-fault-with-severity"),
    pytest.param(fault(kind="erosion", severity=1.0, edge="left"), SE,
                 "field 'faults.0.edge': edge 'left' is not allowed; allowed: all, supply, feed, return", id="erosion-unknown-edge"),
    pytest.param(fault(kind="erosion", onset=5.0, severity=0.5), SE,
                 r"faults.0: onset 5 s is not before the end of the scenario \(1 s\)", id="fault-onset-after-end"),
    pytest.param(fault(kind="slipper-wear", severity=0.5, onset=0.1, duration=0.2, ramp=0.5), SE,
                 "a ramped fault's duration must exceed its ramp time", id="fault-ramp-longer-than-duration"),
    pytest.param(fault(kind="jamming", severity=0.5, sensor="p_out"), SE, "field 'faults.0.*sensor", id="physical-fault-with-sensor"),
    # --- scenario files (pump_env.scenarios.load) ----------------------------------------
    pytest.param(load_text("empty.yaml", ""), SE, "top level must be a mapping", id="file-empty"),
    pytest.param(load_text("list.yaml", "- 1\n- 2\n"), SE, "top level must be a mapping", id="file-list-not-mapping"),
    pytest.param(load_text("bad.yaml", "duration: [1, 2\n"), SE, r"bad.yaml: not valid YAML", id="file-invalid-yaml"),
    pytest.param(load_text("latin.yaml", b"\xff\xfe\x00duration: 1"), SE, "latin.yaml: not UTF-8 text", id="file-not-utf8"),
    pytest.param(load_text("base.yaml", "base: ../../etc/x\nduration: 1\n"), SE, "unknown built-in scenario '../../etc/x'", id="file-bad-base"),
    pytest.param(load_text("dup.yaml", "duration: 1\nduration: 2\n"), SE, "duplicate", id="file-duplicate-key"),
    pytest.param(lambda d: scenarios.load(d / "missing.yaml"), SE, "is neither a built-in scenario .* nor a scenario file", id="file-missing"),
    # --- SamplerConfig -------------------------------------------------------------------
    pytest.param(sampler(duration=0.5), ValueError, r"duration = 0.5 s: allowed 1 \.\. 3600 s", id="sampler-duration-below-1"),
    pytest.param(sampler(duration="60"), ValueError, "duration", id="sampler-duration-string"),
    pytest.param(sampler(output_rate=0), ValueError, "output_rate", id="sampler-output_rate-zero"),
    pytest.param(sampler(families=("nope",)), ValueError, r"families \['nope'\]: give one or more of basic", id="sampler-families-unknown"),
    pytest.param(sampler(p_healthy=1.5), ValueError, r"p_healthy = 1.5: allowed 0 \.\. 1", id="sampler-p_healthy-above-1"),
    pytest.param(sampler(fault_weights={"jamming": -1.0, "erosion": 1.0}), ValueError, "each weight must be finite and >= 0",
                 id="sampler-fault_weights-negative"),
    pytest.param(sampler(severity_range=(0.8, 0.2)), ValueError, r"severity_range = \(0.8, 0.2\): need 0 <= low <= high <= 1",
                 id="sampler-severity_range-reversed"),
    pytest.param(sampler(severity_range=(0.3,)), ValueError, "severity_range", id="sampler-severity_range-one-value"),
    pytest.param(sampler(onset_fraction=0.0), ValueError, r"onset_fraction = 0.0: allowed \(0, 1\]", id="sampler-onset_fraction-zero"),
    pytest.param(sampler(jam_rate=-1.0), ValueError, "jam_rate", id="sampler-jam_rate-negative"),
    pytest.param(sampler(jam_median_duration=0.0), ValueError, "jam_median_duration", id="sampler-jam_median_duration-zero"),
    pytest.param(sampler(jam_transient_share=2.0), ValueError, r"jam_transient_share = 2.0: allowed 0 \.\. 1", id="sampler-jam_transient_share-2"),
    pytest.param(sampler(sensor_channels=("nope",)), ValueError, r"sensor_channels \['nope'\]: give one or more of", id="sampler-sensor_channels-unknown"),
    pytest.param(sampler(temperature_range=(-50.0, 60.0)), ValueError, r"temperature_range = \(-50.0, 60.0\) degC: need -40 <= low <= high <= 135",
                 id="sampler-temperature_range-below-minus-40"),
    pytest.param(sampler(steady_temperature_range=(20.0, 140.0)), ValueError,
                 r"steady_temperature_range = \(20.0, 140.0\) degC: need -40 <= low <= high <= 135",
                 id="sampler-steady_temperature_range-above-135"),
    # --- environment kwargs (gym.make) ---------------------------------------------------
    pytest.param(env(channels=["nope"]), ValueError, r"unknown sensor channel\(s\) \['nope'\]; available: p_out", id="env-channels-unknown"),
    pytest.param(env(channels=[]), ValueError, r"(?<!sensor_)channels \[\]", id="env-channels-empty"),
    pytest.param(env(sample_rate=0), ValueError, "sample_rate 0 Hz: must be a positive divisor of the output rate", id="env-sample_rate-zero"),
    pytest.param(env(sample_rate=300), ValueError, r"sample_rate 300 Hz: must divide the output rate \(1000 Hz\)", id="env-sample_rate-not-a-divisor"),
    pytest.param(env(sample_rate="fast"), ValueError, "sample_rate", id="env-sample_rate-string"),
    pytest.param(env(obs_mode="raw"), ValueError, "obs_mode 'raw': allowed 'scaled' or 'physical'", id="env-obs_mode-unknown"),
    pytest.param(env(fidelity="pistons"), ValueError, "fidelity 'pistons': allowed 'mean'", id="env-fidelity-unknown"),
    pytest.param(env(MAINTAIN, fidelity="piston", pistons=4), ValueError, r"pistons 4: allowed 5 \.\. 13",
                 id="maintain-pistons-out-of-range"),
    pytest.param(env(sampler="basic"), ValueError, "sampler", id="env-sampler-string"),
    pytest.param(env(MAINTAIN, channels=["p_out"]), ValueError, "Maintain needs at least 4", id="maintain-too-few-channels"),
    pytest.param(env(MAINTAIN, config={"max_flights": 0}), ValueError, "max_flights must be >= 1", id="maintain-max_flights-zero"),
    pytest.param(env(MAINTAIN, config={"inspect_cost": -1.0}), ValueError, "inspect_cost", id="maintain-inspect_cost-negative"),
    pytest.param(env(MAINTAIN, config={"pressure_band": (200e5, 100e5)}), ValueError, "pressure_band", id="maintain-pressure_band-reversed"),
    # --- episodes=PATH (replay from a dataset file) --------------------------------------
    pytest.param(lambda d: gym.make(DETECT, episodes=str(d / "missing.h5")), ValueError, "episodes: no dataset file .*missing.h5",
                 id="episodes-missing-file"),
    pytest.param(lambda d: gym.make(DETECT, episodes=str(d / "corrupt.h5")), ValueError, "episodes: .*corrupt.h5", id="episodes-corrupt-file"),
    pytest.param(lambda d: gym.make(DETECT, episodes=str(d / "group.h5")), ValueError, f"is dataset format 1; replay needs format {FORMAT}",
                 id="episodes-old-format"),
    pytest.param(lambda d: gym.make(DETECT, episodes=str(d / "no-columns.h5")), ValueError, "episodes: .*no-columns.h5: incomplete", id="episodes-missing-columns"),
    # --- reset seeds and options ----------------------------------------------------------
    pytest.param(reset(seed=-1), ValueError, "seed", id="reset-seed-negative"),
    pytest.param(reset(options={"scenario": 42}), TypeError, r"options\['scenario'\] must be a Scenario, a dict, or a file path",
                 id="reset-scenario-wrong-type"),
    pytest.param(reset(options={"scenario": {"base": "rated", "output_rate": 500}}), ValueError, "output_rate.*1000",
                 id="reset-scenario-output_rate-500"),
    pytest.param(reset(options={"scenario": {"base": "rated", "sensors": {"channels": ["p_out"]}}}), ValueError,
                 r"scenario 'rated' was recorded with sensors .* this environment reads", id="reset-scenario-other-sensors"),
    pytest.param(reset(options={"scnario": {"base": "rated"}}), ValueError, "scnario", id="reset-options-unknown-key"),
    pytest.param(reset(options=["scenario"]), ValueError, "options", id="reset-options-not-a-dict"),
    pytest.param(reset(MAINTAIN, options={"scenario": {}}), ValueError, "life_seed", id="maintain-reset-scenario-without-life_seed"),
    pytest.param(reset(MAINTAIN, options={"scenario": {"life_seed": -1}}), ValueError, "life_seed", id="maintain-reset-life_seed-negative"),
    # --- actions (scalar env) ---------------------------------------------------------------
    pytest.param(step(2), ValueError, r"action 2 is not in Discrete\(2\)", id="step-action-out-of-range"),
    pytest.param(step("1"), ValueError, r"action '1' is not in Discrete\(2\)", id="step-action-string"),
    pytest.param(step(np.array([0, 1])), ValueError, r"action array\(\[0, 1\]\) is not in Discrete\(2\)", id="step-action-wrong-shape"),
    pytest.param(step(3, MAINTAIN), ValueError, r"action 3 is not in Discrete\(3\)", id="maintain-step-action-out-of-range"),
    # --- vector envs (gym.make_vec, vector_entry_point) --------------------------------------
    pytest.param(vec(num_envs=0), ValueError, r"num_envs = 0: allowed 1 \.\. 65536", id="vec-num_envs-zero"),
    pytest.param(vec(num_envs="two"), ValueError, "num_envs", id="vec-num_envs-string"),
    pytest.param(vreset(seed=-1), ValueError, "seeds must be non-negative integers", id="vec-reset-seed-negative"),
    pytest.param(vreset(seed=[0, 1, 2]), ValueError, "seed list has 3 entries for 2 sub-envs", id="vec-reset-seed-list-too-long"),
    pytest.param(vreset(seed=1.5), ValueError, "seed", id="vec-reset-seed-fraction"),
    pytest.param(vreset(options={"reset_mask": [True]}), ValueError, "reset_mask", id="vec-reset-mask-wrong-length"),
    pytest.param(vstep(np.array([0.99, 1.99])), ValueError, "actions must be whole numbers in 0 .. 1", id="vec-step-fractional-actions"),
    pytest.param(lambda d: vec(sampler={"duration": 1.0})(d).step(np.zeros(2, dtype=np.int64)), RuntimeError,
                 r"step\(\) called before reset\(\)", id="vec-step-before-reset"),
    # --- datasets (pump_env.datasets.load_arrays) ----------------------------------------------
    pytest.param(arrays(path="corrupt.h5"), ValueError, "corrupt.h5", id="load_arrays-corrupt-file"),
    pytest.param(arrays(path="empty.h5"), ValueError, r"empty.h5 has no split 'quick'; splits: \[\]", id="load_arrays-foreign-file"),
    pytest.param(arrays(path="adir"), ValueError, "adir.*folder", id="load_arrays-path-is-a-folder"),
    pytest.param(arrays(suite="nope"), ValueError, "unknown suite 'nope'; suites: detect-v2", id="load_arrays-unknown-suite"),
    pytest.param(arrays(limit=0), ValueError, "limit = 0: must be >= 1", id="load_arrays-limit-zero"),
    # --- suites ---------------------------------------------------------------------------
    pytest.param(suite("nope"), ValueError, "unknown suite 'nope'; suites: detect-v2, diagnose-v2, maintain-v2", id="suite-unknown"),
    pytest.param(suite("detect-v0"), ValueError, "suite 'detect-v0' was retired .* use 'detect-v2'", id="suite-retired-v0"),
    pytest.param(suite("diagnose-v2", "healthy-hours"), ValueError, "suite 'diagnose-v2' has no split 'healthy-hours'; splits: ",
                 id="suite-unknown-split"),
    # --- agents (pump_env.benchmark.agents.load_agent) -----------------------------------------
    pytest.param(agent("nope"), ValueError, "unknown agent 'nope': available are ", id="agent-unknown-name"),
    pytest.param(agent("math:pi"), ValueError, "math:pi", id="agent-not-callable"),
    pytest.param(agent("json:dumps"), ValueError, "agent 'json:dumps': its factory returned str, which has no act", id="agent-without-act"),
    pytest.param(agent("{d}/missing.py:make"), ValueError, "cannot load agent .*missing.py:make': no file", id="agent-missing-file"),
    pytest.param(agent("cnn={d}/garbage.bin", DIAGNOSE), ValueError, "cnn checkpoint .*garbage.bin': not a pump-env CNN checkpoint",
                 id="agent-cnn-corrupt-file"),
    pytest.param(agent("features={d}/garbage.bin"), ValueError, "features model .*garbage.bin': not a skops file", id="agent-features-corrupt-file"),
    pytest.param(agent("features={d}/bad_dtype.skops"), ValueError,
                 r"features model .*bad_dtype.skops': its contents do not build a model \(AttributeError",
                 id="agent-features-malformed-node"),
    pytest.param(agent("ppo={d}/bad_policy.zip"), ValueError, "ppo model .*bad_policy.zip': policy.pth holds more than tensors",
                 id="agent-ppo-corrupt-policy"),
    pytest.param(agent("alarm-at", DIAGNOSE), ValueError, "alarm-at is a Detect baseline", id="agent-detect-baseline-on-diagnose"),
    pytest.param(agent("never=5"), ValueError, "never", id="agent-argument-to-argless-agent"),
    pytest.param(agent("fixed-interval=soon", MAINTAIN), ValueError, "fixed-interval", id="agent-fixed-interval-not-a-number"),
    pytest.param(agent("condition-based", DETECT), ValueError, "Maintain", id="agent-maintain-baseline-on-detect"),
    # --- the command line (pump_env.cli.main) ---------------------------------------------
    pytest.param(cli("nope"), SystemExit, "argument command: invalid choice: 'nope'", id="cli-unknown-subcommand"),
    pytest.param(cli("simulate", "{d}/missing.yaml"), SystemExit, "missing.yaml' is neither a built-in scenario", id="cli-simulate-missing-file"),
    pytest.param(cli("simulate", "{d}/bad.yaml"), SystemExit, "field 'duration': Input should be greater than 0", id="cli-simulate-invalid-scenario"),
    pytest.param(cli("simulate", "rated", "--fidelity", "pistons"), SystemExit, "argument --fidelity: invalid choice",
                 id="cli-simulate-fidelity-unknown"),
    pytest.param(cli("simulate", "rated", "--out", "{d}/no/x.npz"), SystemExit, "folder of .*/no/x.npz does not exist",
                 id="cli-simulate-out-missing-folder"),
    pytest.param(cli("simulate", "rated", "--out", "{d}/adir"), SystemExit, "/adir($|[^.\\w])", id="cli-simulate-out-is-a-folder"),
    pytest.param(cli("dataset", "detect-v2", "--limit", "0", "--out", "{d}/x.h5"), SystemExit, "limit = 0: must be >= 1", id="cli-dataset-limit-zero"),
    pytest.param(cli("dataset", "detect-v2", "--limit", "-1", "--out", "{d}/x.h5"), SystemExit, "limit = -1: must be >= 1",
                 id="cli-dataset-limit-negative"),
    pytest.param(cli("train", "cnn", "--stride", "0", "--out", "{d}/x.pt"), SystemExit, "--stride = 0: must be >= 1",
                 id="cli-train-stride-zero"),
    pytest.param(cli("train", "ppo", "--timesteps", "-5", "--out", "{d}/x.zip"), SystemExit,
                 "--timesteps = -5: must be >= 1", id="cli-train-timesteps-negative"),
    pytest.param(cli("dataset", "detect-v2", "--workers", "0", "--out", "{d}/x.h5"), SystemExit, "workers = 0: must be >= 1",
                 id="cli-dataset-workers-zero"),
    pytest.param(cli("dataset", "detect-v2", "--out", "{d}/adir"), SystemExit, "adir is a folder: give the dataset file's name",
                 id="cli-dataset-out-is-a-folder"),
    pytest.param(cli("dataset", "detect-v2", "--format", "csv", "--out", "{d}/x.h5"), SystemExit, "argument --format: invalid choice: 'csv'",
                 id="cli-dataset-format-unknown"),
    pytest.param(cli("dataset", "nope", "--out", "{d}/x.h5"), SystemExit, "unknown suite 'nope'", id="cli-dataset-unknown-suite"),
    pytest.param(cli("evaluate", "nope", "--suite", "detect-v2"), SystemExit, "unknown agent 'nope'", id="cli-evaluate-unknown-agent"),
    pytest.param(lambda d: runner.evaluate("never", "detect-v2", "quick", backend="ray", workers=0), ValueError,
                 r"workers = 0: give a whole number >= 1", id="evaluate-workers-zero"),
    pytest.param(cli("evaluate", "{d}/stop.py:make", "--suite", "detect-v2", "--num-envs", "0"), SystemExit, "num.envs",
                 id="cli-evaluate-num-envs-zero"),
    pytest.param(cli("evaluate", "never", "--suite", "detect-v2", "--episodes", "{d}/corrupt.h5"), SystemExit, "corrupt.h5",
                 id="cli-evaluate-episodes-corrupt-file"),
    pytest.param(cli("evaluate", "math:pi", "--suite", "detect-v2"), SystemExit, "math:pi", id="cli-evaluate-agent-not-callable"),
    pytest.param(cli("train", "nope", "--out", "{d}/x.pt"), SystemExit, "no trainer 'nope'; installed: cnn, features, ppo", id="cli-train-unknown-agent"),
    pytest.param(cli("train", "cnn", "--data", "{d}/empty.h5", "--out", "{d}/x.pt"), SystemExit, "no split 'train'",
                 id="cli-train-data-foreign-file"),
    pytest.param(cli("figures", "--out", "{d}/afile"), SystemExit, "pump-env figures: File exists: .*afile", id="cli-figures-out-is-a-file"),
]


# ---------------------------------------------------------------------------- the test


def _message(err: BaseException, capsys) -> str:
    if isinstance(err, SystemExit):
        if isinstance(err.code, str):
            return err.code
        assert err.code == 2, f"exit status {err.code!r} without a message"
        stderr = capsys.readouterr().err.strip()
        assert "error:" in stderr.splitlines()[-1], stderr
        return stderr.splitlines()[-1]  # argparse: the usage, then one error line
    return str(err)


def _assert_clear(err: BaseException, text: str) -> None:
    assert type(err).__module__.split(".")[0] not in FOREIGN, f"raw {type(err).__module__}.{type(err).__name__}"
    assert not isinstance(err, pydantic.ValidationError), "raw pydantic ValidationError"
    assert not isinstance(err, json.JSONDecodeError), "raw JSONDecodeError"
    for leak in ("Traceback", "validation error for", "errors.pydantic.dev"):
        assert leak not in text, f"internals in the message: {text!r}"
    if isinstance(err, SystemExit) and isinstance(err.code, str):
        assert text.startswith("pump-env"), text
        assert len(text.strip().splitlines()) == 1, f"not one line: {text!r}"


@pytest.mark.parametrize("make, error, pattern", ROWS)
def test_malformed_input_is_a_clear_error(make, error, pattern, files, capsys):
    with deadline(DEADLINE), pytest.raises(error) as caught:
        make(files)
    text = _message(caught.value, capsys)
    assert re.search(pattern, text), f"message {text!r} does not match {pattern!r}"
    _assert_clear(caught.value, text)


def test_the_table_is_the_audit_of_record():
    ids = [row.id for row in ROWS]
    assert len(ids) == len(set(ids)), "row ids must be unique"
    assert len(ROWS) >= 140  # the README says "at least 140"
