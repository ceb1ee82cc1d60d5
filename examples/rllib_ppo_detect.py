"""Train RLlib PPO on Detect with two env runners, on a local Ray instance or a cluster.

    python examples/rllib_ppo_detect.py [--iterations N] [--split train] [--address ADDR]

Each env runner steps its own copy of ``PumpHealth/Detect-v3`` on the suite split's
sampler (`pump_env.distributed.register_rllib_envs` registers the ids with Ray Tune; the
window is flattened for RLlib's default encoder). Prints the mean episode return of each
training iteration. Needs ``pip install 'pump-env[distributed]'``.
"""

import argparse


def main(argv=None) -> list[float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=10, help="training iterations (default: %(default)s)")
    parser.add_argument("--split", default="train", help="detect-v2 split to train on (default: %(default)s)")
    parser.add_argument("--batch", type=int, default=4000, help="env steps per iteration (default: %(default)s)")
    parser.add_argument("--address", default=None, help="Ray cluster to join (default: start one here)")
    parser.add_argument("--num-cpus", type=int, default=2,
                        help="CPUs of the local Ray instance, one per env runner; the learner runs in "
                             "this process (default: %(default)s)")
    args = parser.parse_args(argv)
    if args.iterations < 1 or args.batch < 2:
        parser.error("--iterations must be >= 1 and --batch >= 2")

    from ray.rllib.algorithms.ppo import PPOConfig

    from pump_env.benchmark.suites import suite
    from pump_env.distributed import connect, register_rllib_envs

    connect(args.address, args.num_cpus)
    register_rllib_envs()
    env_config = suite("detect-v2").split(args.split).env_kwargs()
    config = (PPOConfig()
              .environment("PumpHealth/Detect-v3", env_config=env_config)
              .env_runners(num_env_runners=2, rollout_fragment_length="auto", sample_timeout_s=600)
              .training(train_batch_size=args.batch, minibatch_size=min(128, args.batch), num_epochs=2)
              .debugging(seed=0))
    algo = config.build_algo()
    returns = []
    try:
        for k in range(args.iterations):
            result = algo.train()
            runners = result.get("env_runners", {})
            ret = runners.get("episode_return_mean", float("nan"))
            steps = runners.get("num_env_steps_sampled_lifetime", 0)
            print(f"iteration {k + 1}: {steps} env steps, mean episode return {ret:.2f}", flush=True)
            returns.append(float(ret))
    finally:
        algo.stop()
    return returns


if __name__ == "__main__":
    main()
