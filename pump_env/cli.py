"""The ``pump-env`` command line.

Subcommands: ``demo`` (the main job), ``simulate``, ``scenarios``, ``figures``,
``architecture``, ``evaluate``, ``dataset``, ``train``.
Every subcommand has ``--help``. Output summaries convert SI to bar and L/min, labelled.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

LPM = 6e4  # m^3/s -> L/min
BAR = 1e-5  # Pa -> bar


def _fail(err: Exception) -> SystemExit:
    """The exit of a refused input: its message on one line (the lines after the first, such
    as a scenario's bad fields, joined with '; ')."""
    lines = [line.strip() for line in str(err).splitlines() if line.strip()] or [type(err).__name__]
    return SystemExit(f"pump-env: {lines[0]} {'; '.join(lines[1:])}".rstrip())


def _out_file(target, flag: str) -> None:
    """Refuse an output path whose folder is missing or that names a folder, before any work."""
    if target is None:
        return
    path = pathlib.Path(target)
    if path.is_dir():
        raise SystemExit(f"pump-env: {flag} {target} is a folder; give a file name")
    if not path.parent.exists():
        raise SystemExit(f"pump-env: folder of {target} does not exist")


def _scenario(source: str):
    from .scenarios import ScenarioError, load

    try:
        return load(source)
    except ScenarioError as err:
        raise _fail(err) from None


def _panels_for(scenario):
    """The plot's panels: the load sweep's, the inlet's where the inlet pressure moves or
    is not the reservoir's, else the paper's figure-13 four."""
    from .plotting import INLET_PANELS, PAPER_PANELS, SWEEP_PANELS

    if scenario.load_opening.kind == "sweep-and-pulse":
        return SWEEP_PANELS
    inlet = scenario.inlet_pressure.build()
    return INLET_PANELS if inlet.low != 0.0 or inlet.high != 0.0 else PAPER_PANELS


def _relief_openings(traj, threshold: float = 1e-7) -> list[tuple[float, float]]:
    """Time spans [s] in which the relief valve passes more than ``threshold`` m^3/s."""
    from dynamics.signals import active_spans

    return active_spans(traj.t, traj["q_relief"] > threshold)


def summary(traj, name: str) -> str:
    """A few lines on a run, in bar and L/min."""
    p = traj["p_out"] * BAR
    lines = [f"{name}: {traj.status}, {traj.t[-1]:.2f} s simulated, {traj.steps} steps",
             f"  discharge pressure  min {np.nanmin(p):7.2f}  max {np.nanmax(p):7.2f}  final {p[-1]:7.2f} bar",
             f"  delivered flow      final {traj['q_out'][-1] * LPM:7.3f} L/min, case drain final "
             f"{traj['q_case'][-1] * LPM:6.3f} L/min"]
    spans = _relief_openings(traj)
    if spans:
        lines.append("  relief valve open   " + ", ".join(f"{a:.3f}-{b:.3f} s" for a, b in spans))
    else:
        lines.append("  relief valve        never opened")
    return "\n".join(lines)


def cmd_scenarios(args) -> int:
    from .scenarios import builtin, builtin_names

    for name in builtin_names():
        print(f"{name:24s} {builtin(name).description}")
    return 0


def cmd_simulate(args) -> int:
    from dynamics.simulator import simulate

    from .plotting import plot_trajectory

    scenario = _scenario(args.scenario)
    if args.fidelity is not None and args.fidelity != scenario.fidelity:
        from .scenarios import ScenarioError, from_dict

        try:
            scenario = from_dict({**scenario.model_dump(mode="json"), "fidelity": args.fidelity})
        except ScenarioError as err:
            raise _fail(err) from None
    _out_file(args.out, "--out")
    _out_file(args.plot, "--plot")
    t0 = time.perf_counter()
    traj = simulate(scenario.case())
    wall = time.perf_counter() - t0
    print(summary(traj, scenario.name))
    print(f"  wall time {wall:.2f} s")
    if args.readings and not args.out:
        raise SystemExit("pump-env: --readings needs --out")
    if args.out:
        extra = sensor_readings(scenario, traj) if args.readings else {}
        traj.save_npz(args.out, **extra)
        print(f"wrote {args.out} (t and {len(traj.signals)} signals" + (
            f", {len(extra) - 1} sensor readings" if extra else "") + ", SI units, .npz format)")
    if args.plot:
        plot_trajectory(traj, args.plot, title=f"{scenario.name}: {scenario.description}",
                        windows=scenario.modulation_windows(), panels=_panels_for(scenario))
        print(f"wrote {args.plot}")
    return 0 if traj.ok else 1


def sensor_readings(scenario, traj) -> dict:
    """What a monitoring env's sensors read of ``traj`` (physical units): ``t_reading`` and
    ``reading_<channel>``, with the same noise, quantisation, sensor faults and block
    averaging as :class:`pump_env.envs.monitor.DetectEnv` in ``obs_mode="physical"``."""
    from dynamics.layout import SIGNAL_NAMES

    from .noise import member_normals
    from .sensors import DEFAULT_CHANNELS, SensorSuite, decimate

    spec = scenario.sensors
    sensors = SensorSuite(tuple(spec.channels) if spec else DEFAULT_CHANNELS)
    rate = spec.sample_rate if spec and spec.sample_rate else scenario.output_rate
    factor = int(round(scenario.output_rate / rate))
    t = traj.t[1:]
    n = (t.size // factor) * factor
    signals = np.stack([traj.signals[name] for name in SIGNAL_NAMES], axis=1)[1:n + 1]
    noise = np.empty((1, n, len(sensors.names)))
    member_normals(scenario.noise_seed, 1, n, len(sensors.names), noise[0])
    faults = [e for e in scenario.fault_events() if not e.physical]
    readings, _ = sensors.read(t[None, :n], signals[None], noise,
                               [faults], [{}], physical=True)
    readings = decimate(readings, factor)[0]
    out = {"t_reading": t[:n].reshape(-1, factor)[:, -1]}
    out.update({f"reading_{name}": readings[:, j].astype(np.float64) for j, name in enumerate(sensors.names)})
    return out


def cmd_architecture(args) -> int:
    from dynamics.pump import build_pump

    _out_file(args.plot, "--plot")
    try:
        pump = build_pump(args.pistons)
    except ValueError as err:
        raise SystemExit(f"pump-env: --pistons: {err}") from None
    print(pump.describe())
    if args.plot:
        from .plotting import plot_architecture

        plot_architecture(pump, args.plot)
        print(f"wrote {args.plot}")
    return 0


def cmd_ripple_table(args) -> int:
    from dynamics.pump import PISTON_COUNTS
    from dynamics.ripple import DEFAULT_GRID
    from dynamics.ripple_build import table_for, table_key, table_path

    if args.pistons not in PISTON_COUNTS:
        raise SystemExit(f"pump-env: --pistons = {args.pistons}: allowed {PISTON_COUNTS.start} .. "
                         f"{PISTON_COUNTS.stop - 1}")
    if args.workers < 1:
        raise SystemExit(f"pump-env: --workers = {args.workers}: allowed 1 or more")
    path = table_path(table_key(args.pistons, DEFAULT_GRID))
    cached = path.is_file()
    t0 = time.perf_counter()
    table = table_for(args.pistons, workers=args.workers)
    nodes = table.coefficients.shape[:4]
    print(f"ripple table {table.key} ({args.pistons} pistons, {'x'.join(map(str, nodes))} nodes): {path}, "
          + ("cached" if cached else f"built in {time.perf_counter() - t0:.0f} s on {args.workers} workers"))
    if args.wear:
        from dynamics.ripple_wear import WEAR_GRID, wear_key, wear_path, with_wear

        path = wear_path(wear_key(table, WEAR_GRID))
        cached = path.is_file()
        t0 = time.perf_counter()
        wear = with_wear(table, workers=args.workers).wear
        runs = wear.coefficients.shape[:6]
        print(f"wear table {wear.key} ({' x '.join(map(str, runs))} kinds, levels and nodes): {path}, "
              + ("cached" if cached else f"built in {time.perf_counter() - t0:.0f} s on {args.workers} workers"))
    return 0


def _metrics_line(metrics: dict, intervals: dict | None = None) -> str:
    """The headline numbers, each with its 95 % interval [low, high] where ``intervals`` has one."""
    keys = ("event_detection_rate", "false_alarms_per_flight_hour", "median_detection_delay_s",
            "balanced_accuracy", "macro_f1", "mean_time_to_diagnosis_s", "cost_per_flight_hour",
            "unscheduled_failures_per_1000_fh", "mean_useful_life_thrown_away_h")
    intervals = intervals or {}
    return ", ".join(f"{k} {metrics[k]:.3g}" + (f" [{intervals[k]['low']:.3g}, {intervals[k]['high']:.3g}]"
                                               if k in intervals else "")
                     for k in keys if k in metrics)


def _backend_arguments(p, workers_help: str) -> None:
    """--backend, --address and --workers of the commands that can run on Ray."""
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local: this machine; ray: Ray tasks (pip install 'pump-env[distributed]'), the "
                        "same result")
    p.add_argument("--address", default=None, help="ray: join the cluster at this address (auto, "
                                                   "HOST:6379, ray://HOST:10001) instead of starting one here")
    p.add_argument("--workers", type=int, default=1, help=workers_help)


def _check_backend(args) -> None:
    """--address only with --backend ray."""
    if args.address is not None and args.backend != "ray":
        raise ValueError("--address joins a Ray cluster: give it with --backend ray")


def cmd_evaluate(args) -> int:
    import json

    from .benchmark.runner import evaluate

    _out_file(args.json, "--json")
    try:
        if args.workers < 1:
            raise ValueError(f"workers = {args.workers}: must be >= 1")
        _check_backend(args)
        result = evaluate(args.agent, args.suite, args.split, num_envs=args.num_envs, episodes=args.episodes,
                          backend=args.backend, address=args.address, workers=args.workers,
                          fresh=args.fresh, nonce=args.nonce)
    except ValueError as err:
        raise _fail(err) from None
    drawn = f", a fresh draw, nonce {args.nonce}" if args.fresh is not None else ""
    curve = result.get("operating_curve")
    auc = f"; partial AUC up to 1 false alarm/FH {curve['partial_auc']:.3g}" if curve else ""
    print(f"{args.agent} on {args.suite}/{args.split} (suite {result['suite_hash']}, "
          f"{result['episodes']} episodes{drawn}): {_metrics_line(result['metrics'], result['intervals'])}"
          f" (95 % intervals){auc}")
    if args.json:
        tmp = pathlib.Path(str(args.json) + ".tmp")
        tmp.write_text(json.dumps(result, indent=1, default=float))
        tmp.replace(args.json)
        print(f"wrote {args.json}")
    return 0


def cmd_dataset(args) -> int:
    try:
        if args.format == "minari":
            from .minari_export import record_minari

            if args.workers != 1 or args.backend != "local":
                raise ValueError("--workers and --backend apply to --format hdf5; Minari episodes are "
                                 "recorded in one batched vector env")
            path = record_minari(args.suite, args.split, args.out, agent_name=args.agent, limit=args.limit)
            print(f"wrote {path}; load it with MINARI_DATASETS_PATH={args.out} and "
                  f"minari.load_dataset({path.relative_to(args.out).as_posix()!r})")
            return 0
        from .datasets import write_dataset

        if args.agent is not None:
            raise ValueError("--agent applies to --format minari; HDF5 windows are recorded while "
                             "only monitoring")
        _check_backend(args)
        path = write_dataset(args.suite, args.split, args.out, workers=args.workers, limit=args.limit,
                             backend=args.backend, address=args.address)
    except ValueError as err:
        raise _fail(err) from None
    print(f"wrote {path}")
    return 0


def cmd_train(args) -> int:
    """Train with the trainer registered under the agent's name (entry points of the group
    ``pump_env.trainers``: the CLI does not import the baselines' package itself)."""
    import importlib.metadata

    _out_file(args.out, "--out")
    for flag in ("epochs", "stride", "timesteps", "detect_seeds"):
        if getattr(args, flag) < 1:
            raise SystemExit(f"pump-env: --{flag.replace('_', '-')} = {getattr(args, flag)}: must be >= 1")
    if args.retimed < 0:
        raise SystemExit(f"pump-env: --retimed = {args.retimed}: must be >= 0 episodes")
    trainers = {ep.name: ep for ep in importlib.metadata.entry_points(group="pump_env.trainers")}
    if args.agent not in trainers:
        raise SystemExit(f"pump-env: no trainer {args.agent!r}; installed: {', '.join(sorted(trainers))}")
    try:
        print(trainers[args.agent].load()(args))
    except (ValueError, KeyError) as err:
        raise _fail(err) from None
    return 0


def cmd_figures(args) -> int:
    from .figures import all_figures

    for path in all_figures(args.out, piston=args.fidelity == "piston"):
        print(f"wrote {path}")
    return 0


def cmd_demo(args) -> int:
    from tqdm import tqdm

    from dynamics.simulator import simulate_batch

    from .figures import all_figures
    from .scenarios import builtin, builtin_names

    out = pathlib.Path(args.out)
    steps = tqdm(total=2, desc="pump-env demo", unit="stage")
    steps.set_postfix_str("simulating the built-in scenarios")
    names = builtin_names()
    by_length: dict[tuple, list[str]] = {}
    for name in names:
        sc = builtin(name)
        by_length.setdefault((sc.duration, sc.output_rate), []).append(name)
    results = {}
    for group in by_length.values():
        for name, traj in zip(group, simulate_batch([builtin(n).case() for n in group])):
            results[name] = traj
    steps.update()
    steps.set_postfix_str("drawing the paper's figures 13-15")
    figures = all_figures(out)
    steps.update()
    steps.close()
    rated = results["rated"]
    print("\nRated point (seed paper: 4600 rpm, 160 bar, 27.17 L/min delivered, 0.63 L/min case drain)")
    print(f"  discharge pressure {rated['p_out'][-1] * BAR:8.2f} bar      (reference 160.00)")
    print(f"  delivered flow     {rated['q_out'][-1] * LPM:8.3f} L/min    (reference 27.170)")
    print(f"  case drain         {rated['q_case'][-1] * LPM:8.3f} L/min    (reference 0.630)")
    print(f"  shaft speed        {rated['speed'][-1] * 60 / (2 * np.pi):8.1f} rpm")
    print()
    for name in names:
        if name != "rated":
            print(summary(results[name], name))
    print("\nfigures: " + ", ".join(str(f) for f in figures))
    if not args.no_baselines:
        from .benchmark.runner import evaluate
        from .benchmark.suites import suite

        print("\nLeaderboard, quick splits (`pump-env evaluate AGENT --suite S --split quick`):")
        for agent, suite_name in (("never", "detect-v2"), ("threshold", "detect-v2"), ("cusum", "detect-v2"),
                                  ("threshold", "diagnose-v2"), ("run-to-failure", "maintain-v2"),
                                  ("condition-based", "maintain-v2"), ("predictive", "maintain-v2")):
            result = evaluate(agent, suite_name, "quick", progress=False)
            print(f"  {suite_name} [{suite(suite_name).version_hash()}] {agent:16s} "
                  f"{_metrics_line(result['metrics'], result['intervals'])}")
        print("[low, high]: 95 % intervals; a quick split's 16 episodes tell little apart. Test-split "
              "scores of every baseline, learned ones included: the README's leaderboard "
              "(python benchmarks/leaderboard.py reproduces it).")
    return 0


#: The ``--split`` help of the commands that take a suite split.
SPLITS_HELP = ("train, val, test or quick; on a v3 suite also its shift splits unseen-load, cold-start, "
               "hot-oil, incipient, overlapping, short-jams; on a v2 suite test-severity and healthy-hours "
               "(detect) (default: %(default)s)")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(prog="pump-env", description="pump-env: a hydraulic pump health "
                                     "simulator, its environments, benchmark and baselines")
    parser.add_argument("--version", action="version", version=f"pump-env {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("demo", help="the main job: run the built-in scenarios, redraw the paper's "
                                    "figures, print the rated point and fault results")
    p.add_argument("--out", default="pump-env-demo", help="folder for the figures (default: %(default)s)")
    p.add_argument("--no-baselines", action="store_true", help="skip the baseline leaderboard")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("evaluate", help="score an agent on a benchmark suite split (metrics as JSON)")
    p.add_argument("agent", help="an installed agent by name (never, threshold, cusum, reference, alarm-at[=T], "
                                 "declare-at-once, declare-at-end[=T], run-to-failure, fixed-interval, "
                                 "condition-based, predictive), a trained one (features=MODEL.skops, "
                                 "cnn=MODEL.pt, ppo=MODEL.zip), or module:callable / file.py:callable "
                                 "(imported and run: only code you trust)")
    p.add_argument("--suite", required=True, help="detect-v3, diagnose-v3 (benchmark v3), diagnose-pistons-v3 "
                                                  "(v3 at ripple fidelity, with the one-piston class), "
                                                  "detect-v2, diagnose-v2 or maintain-v2")
    p.add_argument("--split", default="quick", help=SPLITS_HELP)
    p.add_argument("--num-envs", type=int, default=8, help="sub-envs stepped together (default: %(default)s)")
    p.add_argument("--json", metavar="FILE", help="write the suite hash, metrics and per-episode records")
    p.add_argument("--episodes", metavar="FILE.h5[::SPLIT]",
                   help="Detect/Diagnose: replay the split from a dataset file (pump-env dataset) instead of "
                        "simulating it; the same result, much faster for many agents")
    p.add_argument("--fresh", type=int, metavar="N",
                   help="score N episodes of a fresh sample of the split's distribution instead of its fixed "
                        "seeds (the seed block --nonce names, disjoint from every fixed split)")
    p.add_argument("--nonce", type=int, default=0, metavar="K",
                   help="which fresh draw (0 .. 10^9 - 1; default: %(default)s); the same nonce, the same episodes")
    _backend_arguments(p, "CPUs of the local Ray instance (--backend ray without --address)")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("train", help="train a baseline (features: gradient boosting on window features; "
                                     "cnn: 1-D CNN classifier; ppo: SB3 PPO policy)")
    p.add_argument("agent", help="what to train: features, cnn, ppo (or another installed trainer)")
    p.add_argument("--suite", default="diagnose-v2", help="suite of the training data (default: %(default)s)")
    p.add_argument("--split", default="train", help="split to train on (default: %(default)s)")
    p.add_argument("--data", metavar="FILE.h5", help="cnn, features: an existing dataset file (pump-env dataset) "
                                                      "instead of a temporary one, deleted after training")
    p.add_argument("--out", required=True, metavar="MODEL.pt", help="checkpoint to write")
    p.add_argument("--epochs", type=int, default=5, help="cnn: training epochs")
    p.add_argument("--stride", type=int, default=1, help="cnn: train on every N-th window of the split")
    p.add_argument("--false-alarm-cost", type=float, default=0.0,
                   help="ppo on features, Detect: reward taken from each alarm raised with no fault present, "
                        "in training only (default 0: the env's reward)")
    p.add_argument("--cost-budget", type=float, default=None, metavar="FA_PER_FH",
                   help="ppo, Detect: constrained PPO (Lagrangian) holding false alarms to this many per flight "
                        "hour; trains on the current Detect env (its info['cost'] counts false alarms) with the "
                        "suite split's episodes, the false alarm priced in the cost alone")
    p.add_argument("--multiplier-lr", type=float, default=0.01,
                   help="ppo with --cost-budget: step of the multiplier per rollout, reward units per "
                        "(false alarm per flight hour) over the budget")
    p.add_argument("--multiplier-kp", type=float, default=0.0,
                   help="ppo with --cost-budget: proportional gain of the multiplier (PID Lagrangian), reward "
                        "units per (false alarm per flight hour) over the budget (default 0: the integral alone)")
    p.add_argument("--multiplier-window", type=int, default=1, metavar="ROLLOUTS",
                   help="ppo with --cost-budget: rollouts over which the false-alarm rate is measured (default 1)")
    p.add_argument("--multiplier-max-error", type=float, default=float("inf"), metavar="FA_PER_FH",
                   help="ppo with --cost-budget: the most a rollout's false-alarm rate over the budget adds to the "
                        "multiplier's integral (an anti-windup; default: no limit)")
    p.add_argument("--timesteps", type=int, default=100_000, help="ppo: environment steps")
    p.add_argument("--features", metavar="MODEL.skops", default=None,
                   help="ppo: learn on the engineered features and the class probabilities of this "
                        "features model (keep it beside the PPO model) instead of the raw window")
    p.add_argument("--evidence", action="store_true",
                   help="ppo with --features: the policy also sees the classifier's log-odds of a fault and how "
                        "long its verdict has held; on Diagnose it only decides when to declare, the class being "
                        "the classifier's most probable fault")
    p.add_argument("--num-envs", type=int, default=8, help="ppo: sub-envs stepped together, 1 .. 256 (default %(default)s)")
    p.add_argument("--n-steps", type=int, default=None,
                   help="ppo: steps per sub-env and rollout, 2 .. 8192 (default 2048 over the sub-envs)")
    p.add_argument("--batch-size", type=int, default=256, help="ppo: minibatch, up to the rollout (default %(default)s)")
    p.add_argument("--n-epochs", type=int, default=10, help="ppo: passes over each rollout, 1 .. 100 (default %(default)s)")
    p.add_argument("--gamma", type=float, default=0.99,
                   help="ppo: discount per 0.1 s decision step, [0.9, 1) (default %(default)s: about 10 s ahead)")
    p.add_argument("--seed", type=int, default=0, help="seed of the training run")
    p.add_argument("--workers", type=int, default=1, help="processes writing the dataset")
    p.add_argument("--limit", type=int, default=None, help="only the first N episodes of the split")
    p.add_argument("--retimed", type=int, default=0, metavar="N",
                   help="features: also learn from N episodes of the split's distribution on its mission "
                        "family, every load edge given a rise time of 0.02 .. 0.3 s (agents/augment.py; "
                        "default 0)")
    p.add_argument("--detect-seeds", type=int, default=1, metavar="N",
                   help="features: fit the Detect classifier N times (seeds --seed ..) and average "
                        "their probabilities (default 1)")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("dataset", help="write a labelled dataset of a suite split (HDF5 windows, "
                                       "or env episodes as a Minari dataset)")
    p.add_argument("suite", help="detect-v3, diagnose-v3, diagnose-pistons-v3, detect-v2 or diagnose-v2 (hdf5); "
                                 "any suite (minari)")
    p.add_argument("--split", default="quick", help=SPLITS_HELP)
    p.add_argument("--format", choices=("hdf5", "minari"), default="hdf5",
                   help="hdf5: labelled windows in FILE.h5; minari: episodes as a Minari dataset "
                        "pump-env/SUITE-SPLIT-AGENT-v0 in the Minari datasets folder --out")
    p.add_argument("--out", required=True, metavar="FILE.h5|DIR",
                   help="output file (hdf5) or a Minari datasets folder (minari); written atomically")
    p.add_argument("--agent", default=None, help="minari: behaviour policy, any agent of pump-env evaluate "
                                                 "(default: never for Detect/Diagnose, run-to-failure for Maintain)")
    _backend_arguments(p, "worker processes (local), or CPUs of the local Ray instance (--backend ray "
                          "without --address)")
    p.add_argument("--limit", type=int, default=None, help="only the first N episodes of the split")
    p.set_defaults(func=cmd_dataset)

    p = sub.add_parser("simulate", help="run a built-in scenario or a scenario file (YAML/JSON)")
    p.add_argument("scenario", help="built-in name (see pump-env scenarios) or path to a file")
    p.add_argument("--out", metavar="FILE.npz", help="write t and every signal (SI) as arrays")
    p.add_argument("--readings", action="store_true",
                   help="with --out, also the sensor readings an env would see (noise and sensor faults "
                        "applied, SI): t_reading and reading_<channel> at the scenario's sensor rate")
    p.add_argument("--plot", metavar="FILE.png", help="save a plot of the run")
    p.add_argument("--fidelity", choices=("mean", "piston", "ripple"), default=None,
                   help="model fidelity: mean (cycle-averaged pistons), piston (every piston, its "
                        "kidneys and gaps resolved; slower) or ripple (mean with the piston model's "
                        "periodic ripple synthesised; its table is built on first use, minutes); "
                        "default: the scenario's")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("ripple-table", help="build (or find) ripple fidelity's table of a pump in the cache: the "
                                            "piston model's periodic ripple over the operating envelope")
    p.add_argument("--pistons", type=int, default=9, help="the pump's piston count (5..13)")
    p.add_argument("--workers", type=int, default=2, help="processes that build it side by side")
    p.add_argument("--wear", action="store_true", help="and the table of one worn piston (slipper or bore wear "
                                                       "on one piston alone; minutes more)")
    p.set_defaults(func=cmd_ripple_table)

    p = sub.add_parser("scenarios", help="list the built-in scenarios")
    p.set_defaults(func=cmd_scenarios)

    p = sub.add_parser("figures", help="redraw the seed paper's figures 13, 14 and 15 (PNG)")
    p.add_argument("--out", default="pump-env-figures", help="folder for the figures (default: %(default)s)")
    p.add_argument("--fidelity", choices=("mean", "piston"), default="mean",
                   help="piston: draw the piston-fidelity runs over the mean-value ones (*-piston.png)")
    p.set_defaults(func=cmd_figures)

    p = sub.add_parser("architecture", help="list the model's blocks, ports and bonds")
    p.add_argument("--plot", metavar="FILE.png", help="draw the bond graph by domain")
    p.add_argument("--pistons", type=int, default=None, metavar="N",
                   help="the piston-fidelity pump of N pistons (5..13) instead of the mean-value one")
    p.set_defaults(func=cmd_architecture)
    for action in sub._choices_actions:  # each subcommand: its help as description, defaults shown
        sub.choices[action.dest].description = action.help
        sub.choices[action.dest].formatter_class = _DefaultsShown
    return parser


class _DefaultsShown(argparse.ArgumentDefaultsHelpFormatter):
    """Each option's default after its help, unless it has none (None) or the help says it."""

    def _get_help_string(self, action):
        if action.default is None or "default" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


#: Optional packages -> the extra of pyproject.toml that installs them.
EXTRAS = {"h5py": "data", "minari": "data", "torch": "train", "stable_baselines3": "train", "ray": "distributed",
          "sklearn": "features"}


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except OSError as err:  # a full disk, a vanished folder: a message, and nothing half-written
        raise SystemExit(f"pump-env {args.command}: {err.strerror or err}"
                         + (f": {err.filename}" if err.filename else "")) from None
    except ModuleNotFoundError as err:
        extra = EXTRAS.get((err.name or "").split(".")[0])
        if extra is None:
            raise
        raise SystemExit(f"pump-env {args.command}: needs the optional package {err.name!r}; install it with "
                         f"pip install -e \".[{extra}]\" (for torch without a GPU, first "
                         "pip install torch --index-url https://download.pytorch.org/whl/cpu)") from None


if __name__ == "__main__":
    sys.exit(main())
