"""Create each monitoring environment, run a random policy for one episode, plot it.

    python examples/random_policy.py [--out FOLDER] [--seed N]   # writes FOLDER/random_<task>.png
"""

import argparse
import pathlib

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pump_env  # noqa: E402,F401  (registers PumpHealth/*)


def episode(env_id: str, seed: int, sampler=None):
    """One episode of a mostly-quiet random policy: (readings (T, C) SI, return, last info, steps)."""
    env = gym.make(env_id, obs_mode="physical", **({"sampler": sampler} if sampler else {}))
    obs, info = env.reset(seed=seed)
    windows, done, total = [obs], False, 0.0
    while not done:
        action = 0 if env.np_random.random() < 0.99 else env.action_space.sample()
        obs, reward, terminated, truncated, info = env.step(action)
        windows.append(obs)
        total += reward
        done = terminated or truncated
    return np.concatenate(windows), total, info, len(windows) - 1


def main(argv=None, sampler=None) -> list[pathlib.Path]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="pump-env-examples", help="folder for the figures (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0, help="episode seed (default: %(default)s)")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for env_id in ("PumpHealth/Detect-v3", "PumpHealth/Diagnose-v3"):
        data, total, info, steps = episode(env_id, args.seed, sampler)
        t = np.arange(len(data)) / 1000.0
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 4))
        axes[0].plot(t, data[:, 0] / 1e5), axes[0].set_ylabel("p_out [bar]")
        axes[1].plot(t, data[:, 1] / 1e5), axes[1].set_ylabel("p_case [bar]")
        axes[1].set_xlabel("time [s]")
        fig.suptitle(f"{env_id}: return {total:.2f}, fault class {info['fault_class']}")
        path = out / f"random_{env_id.split('/')[1].split('-')[0].lower()}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        print(env_id, "return", round(total, 3), "steps", steps, "->", path)
        paths.append(path)
    return paths


if __name__ == "__main__":
    main()
