"""The reference detector: model-based residuals with its nuisances estimated from the
sensors (benchmark v3, issue 35 item 6)."""

import json

import numpy as np
import pytest

from agents import reference
from agents.reference import ModelReference, ReferenceDetector
from pump_env.envs import env_id
from pump_env.sensors import CHANNELS
from tests.helpers import ROOT

DOC = " ".join((ROOT / "docs" / "benchmark.md").read_text().split())
NOMINAL = {c: CHANNELS[c].nominal for c in ("p_out", "p_case", "q_case", "speed", "oil_temperature")}


def _window_mean(opening, temperature, speed, parameters=None):
    """The five scaled readings, noise-free, of a pump settled at these inputs."""
    from dynamics import signals as sg
    from dynamics.layout import RATED_SPEED
    from dynamics.simulator import Case, simulate

    run = simulate(Case(duration=3.0, parameters=parameters or {},
                        inputs={"load_circuit.opening": sg.constant(opening), "fluid.temperature": sg.constant(temperature),
                                "shaft.speed": sg.constant(speed * RATED_SPEED)}))
    last = {k: run[k][-1] for k in ("p_out", "p_case", "q_case", "speed")}
    return np.array([[last["p_out"] / NOMINAL["p_out"], last["p_case"] / NOMINAL["p_case"],
                      last["q_case"] / NOMINAL["q_case"], last["speed"] / NOMINAL["speed"],
                      temperature / NOMINAL["oil_temperature"]]])


@pytest.mark.parametrize("opening, temperature, speed", [(0.6, 37.0, 0.99), (0.15, -22.5, 1.013), (1.0, 104.0, 0.985)])
def test_a_healthy_pump_off_the_grid_reads_within_its_residual_scale(opening, temperature, speed):
    """Between the table's grid lines (temperature, speed and a load the outlet pressure
    must name) the model's healthy reading is met within a third of each residual scale,
    so the residuals measure faults, not the table."""
    agent = ReferenceDetector(env_id("detect"))
    r, _ = agent._residuals(_window_mean(opening, temperature, speed))
    assert np.all(r[0] < 0.34), r


def test_worn_slippers_and_a_blocked_edge_stand_far_out_of_the_residuals():
    agent = ReferenceDetector(env_id("detect"))
    worn, _ = agent._residuals(_window_mean(0.7, 50.0, 1.0, {"leakage.slipper.film": 10e-6}))
    assert round(worn[0, 0]) == 13 and worn[0, 1] > 2  # case drain and case pressure, in units of SIGMA
    assert "worn slippers 13 scales out" in DOC
    blocked, _ = agent._residuals(_window_mean(1.0, 60.0, 1.0, {"compensator.edge_supply.obstruction": 0.6}))
    assert blocked[0, 2] > 5  # above any healthy steady outlet pressure at that temperature


def test_the_table_is_the_models_steady_state_and_reads_back_at_its_nodes():
    ref = ModelReference()
    table = ref.table
    assert table.shape == (len(reference.SPEEDS), len(reference.TEMPERATURES), len(reference.OPENINGS), 3)
    k = reference.TEMPERATURES.index(60.0)
    slice_ = table[1, k]
    assert np.all(np.diff(slice_[:, 0]) < 0)  # the outlet pressure falls as the valve opens: it names the load
    assert slice_[-1, 0] * NOMINAL["p_out"] == pytest.approx(160e5, abs=0.05e5)  # the rated point
    q, pc, dead = ref.expected(slice_[4:5, 0], np.array([1.0]), np.array([60.0]))
    assert q[0] == pytest.approx(slice_[4, 1]) and pc[0] == pytest.approx(slice_[4, 2])
    assert dead[0] == pytest.approx(slice_[0, 0])


def test_the_threshold_is_the_one_calibrated_on_val_for_todays_model():
    """Calibrated on today's model, or on a model version whose leaderboard rows, the
    reference's with them, are pending a re-run (``benchmarks/leaderboard.py`` ``PENDING``:
    the re-run calibrates again)."""
    from pump_env.benchmark.suites import suite
    from pump_env.versions import MODEL_VERSION
    from tests.helpers import load_script

    pending = load_script("benchmarks/leaderboard.py").PENDING
    cal = json.loads((ROOT / "benchmarks" / "results" / "reference-calibration.json").read_text())
    assert cal["model_version"] in (MODEL_VERSION, *pending) and cal["suite_hash"] == suite("detect-v3").version_hash()
    assert cal["agent_version"] == ReferenceDetector.version
    assert reference.THRESHOLD == pytest.approx(cal["threshold"], rel=1e-9)
    assert cal["val_false_alarms_per_flight_hour"] <= cal["aim"] == 0.1
    # docs/benchmark.md quotes the calibration
    curve = cal["val_curve"]
    looser = max((d, f) for d, f in zip(curve["event_detection_rate"], curve["false_alarms_per_flight_hour"]) if f <= 2.0)
    assert (f"detects {100 * cal['val_event_detection_rate']:.0f} % of val's events at no false alarm in "
            f"{cal['val_healthy_flight_hours']:.1f} healthy hours ({100 * looser[0]:.0f} % at {looser[1]:.1f} per "
            "flight hour)") in DOC


def test_the_reference_is_a_detect_agent_on_the_five_channels():
    with pytest.raises(ValueError, match="Detect baseline"):
        ReferenceDetector(env_id("diagnose"))
    with pytest.raises(ValueError, match="five channels"):
        ReferenceDetector(env_id("detect"))._residuals(np.ones((1, 4)))
