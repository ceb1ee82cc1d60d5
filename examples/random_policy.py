"""Create each environment, run a random policy for one episode, plot it.

    python examples/random_policy.py        # writes random_<task>.png
"""

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pump_env  # noqa: E402,F401  (registers PumpHealth/*)

for env_id in ("PumpHealth/Detect-v2", "PumpHealth/Diagnose-v2"):
    env = gym.make(env_id, obs_mode="physical")
    obs, info = env.reset(seed=0)
    windows, done, total = [obs], False, 0.0
    while not done:
        action = 0 if env.np_random.random() < 0.99 else env.action_space.sample()
        obs, reward, terminated, truncated, info = env.step(action)
        windows.append(obs)
        total += reward
        done = terminated or truncated
    data = np.concatenate(windows)
    t = np.arange(len(data)) / 1000.0
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 4))
    axes[0].plot(t, data[:, 0] / 1e5), axes[0].set_ylabel("p_out [bar]")
    axes[1].plot(t, data[:, 1] / 1e5), axes[1].set_ylabel("p_case [bar]")
    axes[1].set_xlabel("time [s]")
    fig.suptitle(f"{env_id}: return {total:.2f}, fault class {info['fault_class']}")
    fig.savefig(f"random_{env_id.split('/')[1].split('-')[0].lower()}.png", dpi=100)
    print(env_id, "return", round(total, 3), "steps", len(windows) - 1)
