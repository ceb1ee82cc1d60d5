"""The monitoring environments at piston fidelity: they step the piston-resolved pump,
replay their own records bit for bit, and refuse scenarios of the other fidelity."""

import gymnasium as gym
import numpy as np
import pytest

import pump_env  # noqa: F401  (registers the ids)

SAMPLER = {"duration": 1.0, "p_healthy": 1.0}


def test_detect_at_piston_fidelity_steps_replays_and_refuses_the_other_fidelity():
    env = gym.make("PumpHealth/Detect-v2", fidelity="piston", sampler=SAMPLER, channels=("p_out", "p_case", "q_case", "speed"),
                   obs_mode="physical")
    obs, info = env.reset(seed=3)
    record = info["scenario"]
    assert record["fidelity"] == "piston" and record["parameters"]["piston_bank.count"] == 9
    windows = [obs]
    for _ in range(3):
        obs, _, terminated, truncated, info = env.step(0)
        assert info["solver_ok"] and not terminated
        windows.append(obs)
    replay, _ = env.reset(options={"scenario": record})
    again = [replay] + [env.step(0)[0] for _ in range(3)]
    np.testing.assert_array_equal(np.concatenate(again), np.concatenate(windows))
    mean_env = gym.make("PumpHealth/Detect-v2", sampler=SAMPLER, obs_mode="physical")
    with pytest.raises(ValueError, match="is at piston fidelity with 9 pistons; this environment runs at "
                                         "mean-value fidelity"):
        mean_env.reset(options={"scenario": record})
    # the same flight at mean-value fidelity reads the same pressures on average
    twin = {**record, "fidelity": "mean",
            "parameters": {k: v for k, v in record["parameters"].items() if k != "piston_bank.count"}}
    mean_obs = [mean_env.reset(options={"scenario": twin})[0]] + [mean_env.step(0)[0] for _ in range(3)]
    p_piston, p_mean = np.concatenate(windows)[:, 0], np.concatenate(mean_obs)[:, 0]
    assert abs(p_piston.mean() - p_mean.mean()) < 1.5e5
    assert np.std(p_piston - p_mean) > 0.02e5  # and the piston ripple on top


def test_vector_env_at_piston_fidelity_matches_its_scalar_env():
    vec = gym.make_vec("PumpHealth/Diagnose-v2", num_envs=2, vectorization_mode="vector_entry_point",
                       fidelity="piston", pistons=7, sampler=SAMPLER)
    obs, info = vec.reset(seed=11)
    first = info["scenario"][1]
    assert first["parameters"]["piston_bank.count"] == 7
    scalar = gym.make("PumpHealth/Diagnose-v2", fidelity="piston", pistons=7, sampler=SAMPLER)
    alone, _ = scalar.reset(options={"scenario": first})
    np.testing.assert_array_equal(alone, obs[1])


def test_bad_fidelity_arguments_are_named():
    with pytest.raises(ValueError, match="fidelity 'pistons': allowed 'mean'"):
        gym.make("PumpHealth/Detect-v2", fidelity="pistons")
    with pytest.raises(ValueError, match=r"pistons 4: allowed 5 \.\. 13"):
        gym.make("PumpHealth/Detect-v2", fidelity="piston", pistons=4)


def _p_out_line(scenario_faults, seconds=1.0):
    """Amplitude [Pa] at the shaft frequency of the outlet-pressure readings a Diagnose env
    at piston fidelity gives over ``seconds``, read at 10 kHz with the transducer's noise."""
    sampler = {"duration": 2.0, "output_rate": 10_000.0, "p_healthy": 1.0}
    env = gym.make("PumpHealth/Diagnose-v2", fidelity="piston", sampler=sampler, obs_mode="physical")
    scenario = {"duration": 2.0, "output_rate": 10_000.0, "fidelity": "piston", "faults": scenario_faults,
                "parameters": {"piston_bank.count": 9.0}}
    obs, _ = env.reset(options={"scenario": scenario})
    rows = [obs] + [env.step(0)[0] for _ in range(int(seconds / 0.1) - 1)]
    p = np.concatenate(rows)[:, 0].astype(np.float64)
    assert p.size == int(seconds * 10_000)
    spectrum = np.abs(np.fft.rfft(p - p.mean())) * 2 / p.size
    freq = np.fft.rfftfreq(p.size, 1e-4)
    return spectrum[np.argmin(np.abs(freq - 4600 / 60))]


def test_a_10_khz_pressure_channel_tells_one_worn_slipper_from_uniform_wear():
    """Piston-fidelity observations at 10 kHz (sampler output_rate 10 kHz): one worn slipper
    puts a line at the shaft frequency in the outlet-pressure readings, well above the
    transducer's noise; the same wear spread over the nine slippers does not."""
    one = _p_out_line([{"kind": "slipper-wear", "piston": 1, "severity": 1.0}])
    uniform = _p_out_line([{"kind": "slipper-wear", "severity": 1.0 / 9}])
    assert one > 0.02e5  # Pa
    assert one > 10 * uniform
