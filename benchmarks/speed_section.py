"""The README's speed section, written from the committed benchmark results.

``python benchmarks/speed_section.py`` prints the section from ``benchmarks/results/
dynamics.json`` and ``envs.json`` and, with ``--write``, puts it into the README between
``<!-- speed -->`` and ``<!-- /speed -->``; a test checks that the README holds exactly
what this function makes of the committed files, so no speed claim outlives its data.
"""

from __future__ import annotations

import argparse
import json
import pathlib

HERE = pathlib.Path(__file__).parent
README = HERE.parent / "README.md"
START, END = "<!-- speed -->", "<!-- /speed -->"


def _native(envs: dict, n: int, threads: int) -> float:
    return next(r["steps_per_s"] for r in envs["native"] if r["num_envs"] == n and r["threads"] == threads)


def _sync(envs: dict, n: int) -> float:
    return next(r["steps_per_s"] for r in envs["sync"] if r["num_envs"] == n)


def section(dynamics: dict, envs: dict) -> str:
    """The Markdown of the speed section for these results."""
    sc = dynamics["scenarios"]
    rtf = {k: f"{v['real_time_factor']:.0f}" for k, v in sc.items()}
    batch = {b["threads"]: f"{b['real_time_factor_aggregate']:.0f}" for b in dynamics["batch"]}
    base = dynamics.get("baseline")
    old = {k: f" | {v['real_time_factor']:.0f}" for k, v in base["scenarios"].items()} if base else {}
    lines = [
        f"Measured on a 2-core {dynamics['machine'] or 'x86_64'} machine, each table in one run (`python benchmarks/bench_dynamics.py`, `python benchmarks/bench_envs.py`; "
        f"results in `benchmarks/results/`), at model version {dynamics['model_version']}"
        + (f", the first table beside model {base['model_version']} in the same run (`--baseline`: the two "
           f"models alternating, each one-pump row the best of {dynamics['rounds']} runs of each)." if base else "."),
        "",
        "| one pump, one thread (t = 0 steady state included) | real-time factor"
        + (f" | model {base['model_version']} |" if base else " |"),
        "|---|---|" + ("---|" if base else ""),
    ]

    def row(label: str, name: str) -> str:
        return f"| {label} | {rtf[name]}{old.get(name, ' | –' if base else '')} |"

    lines += [row(f"`{name}`", name) for name in sc if not name.startswith("flight")]
    lines += [row(f"60 s flight episode, healthy (median of {sc['flight-healthy']['seeds']})", "flight-healthy"),
              row(f"60 s flight episode with jams (median of {sc['flight-jammed']['seeds']})", "flight-jammed"),
              "",
              "| batches, and the piston fidelity | real-time factor |",
              "|---|---|",
              f"| 64 jammed flights in one batch, 1 / 2 threads (aggregate) | {batch[1]} / {batch[2]} |",
              f"| piston fidelity ({dynamics['piston']['pistons']} pistons), `rated` (run-in included) | "
              f"{dynamics['piston']['rated']['real_time_factor']:.1f} |",
              f"| piston fidelity, 60 s healthy flight (median of {dynamics['piston']['flight-healthy']['seeds']}) | "
              f"{dynamics['piston']['flight-healthy']['real_time_factor']:.1f} |",
              "",
              f"The compiled integrator is {dynamics['reference']['speed_ratio_compiled_vs_reference']:.0f} times "
              "faster than scipy's Radau at rtol 1e-8 on `paper-jamming`.",
              "",
              *([f"The environment table was measured at model version {envs['model_version']}.", ""]
                if envs.get("model_version") != dynamics["model_version"] else []),
              f"| `{envs['env_id']}`, train-split episodes, {envs['policy']} | env steps/s |",
              "|---|---|",
              f"| scalar env (`gym.make`) | {envs['scalar_steps_per_s']:.0f} |"]
    for n in (1, 64, 256, 1024):
        lines.append(f"| native vector env, N = {n}, 1 / 2 threads | {_native(envs, n, 1):.0f} / {_native(envs, n, 2):.0f} |")
    for n in (1, 64, 256):
        lines.append(f"| gymnasium `SyncVectorEnv` of scalar envs, N = {n}, 1 thread | {_sync(envs, n):.0f} |")
    lines += [f"| replay of a recorded split (`episodes=PATH`), N = {envs['replay']['num_envs']} | "
              f"{envs['replay']['steps_per_s']:.0f} |",
              f"| the same replay, monitoring only (whole episodes, as a classifier's data pass) | "
              f"{envs['replay_monitoring']['steps_per_s']:.0f} |",
              f"| stable-baselines3 PPO `learn` (MlpPolicy, N = 16, 2 threads) | {envs['ppo_learn_steps_per_s']:.0f} |",
              "",
              f"A reset (scenario drawn and validated, t = 0 steady state by Newton continuation) takes "
              f"{envs['reset_us']:.0f} µs, of which the steady state {envs['steady_state_us']:.0f} µs."]
    return "\n".join(lines)


def load() -> tuple[dict, dict]:
    results = HERE / "results"
    return (json.loads((results / "dynamics.json").read_text()),
            json.loads((results / "envs.json").read_text()))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="replace the README's speed section")
    args = parser.parse_args(argv)
    text = section(*load())
    print(text)
    if args.write:
        readme = README.read_text()
        a, b = readme.index(START) + len(START), readme.index(END)
        tmp = README.with_suffix(".md.tmp")
        tmp.write_text(readme[:a] + "\n" + text + "\n" + readme[b:])
        tmp.replace(README)
        print(f"wrote {README}")


if __name__ == "__main__":
    main()
