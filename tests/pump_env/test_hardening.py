"""Misuse of the environments is a clear error, never a crash or a silent wrong answer."""

import re

import gymnasium as gym
import numpy as np
import pytest

import pump_env  # noqa: F401


def _vec(n=2):
    return gym.make_vec("PumpHealth/Detect-v3", num_envs=n, vectorization_mode="vector_entry_point",
                        sampler={"duration": 1.0})


def test_vector_step_before_reset_is_refused():
    with pytest.raises(RuntimeError, match="before reset"):
        _vec().step(np.zeros(2, dtype=np.int64))


@pytest.mark.parametrize("actions, message", [
    (np.array([0.99, 1.99]), "whole numbers"),
    (np.zeros(3, dtype=np.int64), r"expected \(2,\)"),
    (np.zeros((2, 1), dtype=np.int64), r"expected \(2,\)"),
    (np.array([0, 2]), "lie in 0 .. 1"),
])
def test_vector_actions_are_checked(actions, message):
    venv = _vec()
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        venv.step(actions)
    venv.step(np.array([0.0, 1.0]))  # whole floats are fine


def test_maintain_with_too_few_channels_is_refused():
    with pytest.raises(ValueError, match="Maintain needs at least 4"):
        gym.make("PumpHealth/Maintain-v2", channels=["p_out"])


@pytest.mark.parametrize("data, message", [
    ({"duration": 10.0, "load_opening": {"kind": "sweep-and-pulse", "low": 0.0, "high": 1.0, "sweep_time": 5.0,
                                         "pulse_period": 0.001, "pulse_width": 0.0005, "pulse_end": 1000.0}},
     "pulses .* at most 10000 allowed"),
    ({"duration": 10.0, "faults": [{"kind": "jamming", "episodes": [
        {"start": 0.001 * i, "duration": 0.0005, "severity": 0.5} for i in range(20000)]}]},
     "at most 10000 items"),
])
def test_a_tiny_file_cannot_demand_unbounded_work(data, message):
    from pump_env import scenarios

    with pytest.raises(scenarios.ScenarioError, match=message):  # refused before building anything
        scenarios.from_dict(data)


def test_dataset_writer_checks_its_output_before_running(tmp_path):
    from pump_env.datasets import write_dataset

    with pytest.raises(ValueError, match="limit = 0: must be >= 1"):
        write_dataset("detect-v2", "quick", tmp_path / "a.h5", limit=0, progress=False)
    with pytest.raises(ValueError, match="is a folder"):
        write_dataset("detect-v2", "quick", tmp_path, limit=1, progress=False)
    import fcntl
    import os

    lock = tmp_path / "b.h5.lock"
    lock.write_text("999999999")  # a file a writer that died left behind: no OS lock on it, taken over
    holder = os.open(lock, os.O_RDWR)
    fcntl.flock(holder, fcntl.LOCK_EX)  # a live writer holds the OS lock
    with pytest.raises(ValueError, match=r"another pump-env dataset \(pid 999999999\) is writing this file"):
        write_dataset("detect-v2", "quick", tmp_path / "b.h5", limit=1, progress=False)
    os.close(holder)  # released (as the kernel releases a killed writer's)
    write_dataset("detect-v2", "quick", tmp_path / "b.h5", limit=1, progress=False)
    assert (tmp_path / "b.h5").exists() and not lock.exists()


def test_two_writers_never_hold_the_dataset_lock_at_once(tmp_path):
    """Writers racing for one lock (threads, each its own file descriptor): at every moment
    at most one holds it, over 200 rounds."""
    import threading

    from pump_env.datasets import _Lock

    path = tmp_path / "r.h5.lock"
    holders, overlaps, rounds = [0], [0], 200
    guard = threading.Lock()

    def writer():
        for _ in range(rounds):
            try:
                with _Lock(path):
                    with guard:
                        holders[0] += 1
                        overlaps[0] += holders[0] > 1
                    with guard:
                        holders[0] -= 1
            except ValueError:
                pass  # refused while the other holds it

    threads = [threading.Thread(target=writer) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert overlaps[0] == 0 and not path.exists()


def test_a_partial_another_program_holds_open_is_kept_and_the_run_refused(tmp_path):
    """HDF5 locks a file another process has open for writing; the resume must not take
    that for damage and delete three episodes of work."""
    import subprocess
    import sys

    import h5py

    from pump_env.datasets import write_dataset

    done = write_dataset("detect-v2", "quick", tmp_path / "h.h5", limit=3, progress=False)
    partial = done.rename(tmp_path / "h.h5.partial")
    holder = subprocess.Popen([sys.executable, "-c", f"import h5py, sys; f = h5py.File({str(partial)!r}, 'a'); "
                                                     "print('open', flush=True); sys.stdin.read()"],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "open"
        with pytest.raises(ValueError, match="another program has it open .*; it is kept as it is"):
            write_dataset("detect-v2", "quick", tmp_path / "h.h5", limit=6, progress=False)
        assert partial.exists() and not (tmp_path / "h.h5").exists()
    finally:
        holder.communicate("")
    write_dataset("detect-v2", "quick", tmp_path / "h.h5", limit=6, progress=False)  # resumes from 3
    with h5py.File(tmp_path / "h.h5") as f:
        assert f["quick"].attrs["episodes_done"] == 6


def test_resuming_with_a_smaller_limit_keeps_that_many_episodes(tmp_path):
    import h5py

    from pump_env.datasets import write_dataset

    done = write_dataset("detect-v2", "quick", tmp_path / "c.h5", limit=3, progress=False)
    done.rename(tmp_path / "c.h5.partial")  # as if interrupted after 3 episodes
    write_dataset("detect-v2", "quick", tmp_path / "c.h5", limit=2, progress=False)
    with h5py.File(tmp_path / "c.h5") as f:
        assert f["quick"].attrs["episodes_done"] == 2 and f["quick"]["scenarios"].shape == (2,)
        assert set(f["quick"]["episode"][:]) == {0, 1}


def test_outputs_land_at_exactly_the_given_name(tmp_path, capsys):
    from pump_env.cli import main

    out = tmp_path / "traj.txt"
    assert main(["simulate", "rated", "--out", str(out)]) == 0
    assert out.exists() and not (tmp_path / "traj.txt.npz").exists()
    assert np.load(out)["p_out"].size > 0
    assert f"wrote {out}" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["traj.txt"]  # no temporary left behind


def test_a_missing_optional_package_is_a_one_line_install_hint(tmp_path, monkeypatch):
    import sys

    from pump_env.cli import main

    monkeypatch.setitem(sys.modules, "h5py", None)  # as on a machine without the data extra
    with pytest.raises(SystemExit, match=r'needs the optional package .h5py.; install it with pip install -e "\.\[data\]"'):
        main(["dataset", "detect-v2", "--split", "quick", "--limit", "1", "--out", str(tmp_path / "d.h5")])


def _write(tmp_path, name, content: bytes):
    path = tmp_path / name
    path.write_bytes(content)
    return path


@pytest.mark.parametrize("make, message", [
    (lambda d: __import__("pump_env").scenarios.load(_write(d, "bad.yaml", b"\xff\xfe\x00duration: 1")),
     "not UTF-8 text"),
    (lambda d: __import__("pump_env").scenarios.load(_write(d, "deep.yaml", b"[" * 100000 + b"]" * 100000)),
     "nested too deeply"),
    (lambda d: gym.make("PumpHealth/Detect-v3", sample_rate=0), "sample_rate 0 Hz: must be a positive divisor"),
    (lambda d: __import__("pump_env.sampler").sampler.SamplerConfig(sensor_channels=("nope",)),
     r"sensor_channels \['nope'\]: give one or more of"),
    (lambda d: __import__("pump_env").scenarios.from_dict({"duration": 36000, "output_rate": 1e6}),
     "output samples: at most"),
    (lambda d: gym.make_vec("PumpHealth/Detect-v3", num_envs=10**9, vectorization_mode="vector_entry_point"),
     r"num_envs = 1000000000: allowed 1 \.\. 65536"),
    (lambda d: __import__("pump_env.sampler").sampler.SamplerConfig(families=()), r"families \[\]: give one or more"),
    (lambda d: __import__("pump_env.sampler").sampler.SamplerConfig(fault_weights={"jamming": float("inf")}),
     "each weight must be finite"),
    (lambda d: gym.make_vec("PumpHealth/Detect-v3", num_envs=2, vectorization_mode="vector_entry_point").reset(seed=-1),
     "seeds must be non-negative integers"),
    (lambda d: __import__("pump_env").scenarios.load(_write(d, "s.yaml", b"base: ../../etc/x\nduration: 1\n")),
     "unknown built-in scenario '../../etc/x'"),
    (lambda d: __import__("pump_env.benchmark.agents").benchmark.agents.load_agent(
        f"cnn={_write(d, 'c.pt', b'garbage')}", "PumpHealth/Diagnose-v3"), "not a pump-env CNN checkpoint"),
    (lambda d: __import__("pump_env.benchmark.agents").benchmark.agents.load_agent(
        f"cnn={d / 'none.pt'}", "PumpHealth/Diagnose-v3"), "no such file"),
    (lambda d: __import__("pump_env").scenarios.from_dict(
        {"duration": 1, "faults": [{"kind": "erosion", "onset": 5.0, "severity": 0.5}]}),
     "onset 5 s is not before the end of the scenario"),
])
def test_bad_inputs_are_clear_errors(tmp_path, make, message):
    with pytest.raises(ValueError, match=message):
        make(tmp_path)


def test_version_and_module_entry_point(capsys):
    import subprocess
    import sys

    from pump_env import __version__
    from pump_env.cli import main

    with pytest.raises(SystemExit):
        main(["--version"])
    assert f"pump-env {__version__}" in capsys.readouterr().out
    run = subprocess.run([sys.executable, "-m", "pump_env", "scenarios"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and "paper-jamming" in run.stdout


def test_agents_load_from_a_file_or_from_the_current_folder(tmp_path, monkeypatch):
    import shutil

    from pump_env.benchmark.agents import load_agent
    from pump_env.benchmark.runner import evaluate
    from tests.helpers import ROOT

    result = evaluate(f"{ROOT / 'examples' / 'my_agent.py'}:make", "detect-v2", "quick", progress=False)
    assert result["episodes"] == 16 and 0.0 <= result["metrics"]["event_detection_rate"] <= 1.0
    shutil.copy(ROOT / "examples" / "my_agent.py", tmp_path / "mine.py")
    monkeypatch.chdir(tmp_path)
    assert load_agent("mine:make", "PumpHealth/Diagnose-v3").declare == 3
    with pytest.raises(ValueError, match="cannot load agent 'nope.py:make'"):
        load_agent("nope.py:make", "PumpHealth/Detect-v3")


def test_more_sub_envs_than_memory_holds_are_refused_before_anything_is_allocated(monkeypatch):
    from pump_env import vector

    assert vector.free_memory() > 0
    free = 4 * 2**20
    monkeypatch.setattr(vector, "free_memory", lambda: free)
    most = int(0.75 * free / vector.SUB_ENV_BYTES)
    with pytest.raises(ValueError, match=f"num_envs = {most + 1}: about .* GiB of sub-env buffers at 1000 Hz"):
        gym.make_vec("PumpHealth/Detect-v4", num_envs=most + 1, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="at 10000 Hz"):  # a faster output holds longer windows
        gym.make_vec("PumpHealth/Detect-v4", num_envs=most // 5, vectorization_mode="vector_entry_point",
                     sampler={"output_rate": 10_000.0})
    gym.make_vec("PumpHealth/Detect-v4", num_envs=most, vectorization_mode="vector_entry_point")


def test_a_ppo_zip_whose_policy_inflates_past_the_limit_is_refused_before_it_is_read(monkeypatch):
    from agents import rl
    from tests.helpers import ROOT

    model = ROOT / "benchmarks" / "models" / "ppo-detect-v2.zip"
    assert rl.load_policy(model, "PumpHealth/Detect-v2") is not None
    monkeypatch.setattr(rl, "MAX_POLICY_BYTES", 1024)
    with pytest.raises(ValueError, match=r"policy.pth inflates to \d+ MiB; at most 0 MiB allowed"):
        rl.load_policy(model, "PumpHealth/Detect-v2")


@pytest.mark.parametrize("shape", [(), (1,), (8, 1)])
def test_an_agent_returning_actions_of_the_wrong_shape_is_refused_by_evaluate(tmp_path, shape):
    from pump_env.benchmark.runner import evaluate

    (tmp_path / "wrong.py").write_text("import numpy as np\n"
                                       "class A:\n"
                                       f"    def act(self, obs, info): return np.zeros({shape!r}, dtype=int)\n"
                                       "def make(env_id): return A()\n")
    with pytest.raises(ValueError, match=rf"returned actions of shape {re.escape(str(shape))}: give one per sub-env"):
        evaluate(f"{tmp_path / 'wrong.py'}:make", "detect-v3", "quick", progress=False)


def test_seeds_of_numpy_integer_types_are_ints_and_bools_are_refused_scalar_and_vector():
    env = gym.make("PumpHealth/Detect-v3")
    a, _ = env.reset(seed=np.uint64(7))
    b, _ = env.reset(seed=7)
    assert np.array_equal(a, b)
    for seed in (True, np.bool_(True), -1, 1.5):
        with pytest.raises(ValueError, match="must be a non-negative integer"):
            env.reset(seed=seed)
    venv = gym.make_vec("PumpHealth/Detect-v3", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="not a bool"):
        venv.reset(seed=True)
    with pytest.raises(ValueError, match="seeds must be non-negative integers"):
        venv.reset(seed=[True, 3])
    c, _ = venv.reset(seed=np.uint64(7))
    assert np.array_equal(c[0], a)


@pytest.mark.parametrize("env_id", ["PumpHealth/Detect-v3", "PumpHealth/Maintain-v2"])
def test_a_copied_or_pickled_env_carries_its_episode(env_id):
    import copy
    import pickle

    env = gym.make(env_id)
    env.reset(seed=3)
    for _ in range(3):
        env.step(0)
    twins = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]
    for _ in range(4):
        a = env.step(0)
        for twin in twins:
            b = twin.step(0)
            assert np.array_equal(a[0], b[0]) and a[1:4] == b[1:4]


def test_simulate_readings_are_what_the_env_sensors_read(tmp_path):
    from pump_env import scenarios
    from pump_env.cli import main

    data = {"base": "rated", "duration": 1.0, "noise_seed": 7,
            "faults": [{"kind": "sensor-bias", "onset": 0.5, "sensor": "p_case", "magnitude": 3e5}]}
    env = gym.make("PumpHealth/Detect-v3", obs_mode="physical")
    obs, info = env.reset(options={"scenario": data})
    windows = [obs]
    done = False
    while not done:
        obs, _, term, trunc, _ = env.step(0)
        windows.append(obs)
        done = term or trunc
    env_read = np.concatenate(windows)
    path = tmp_path / "scenario.json"
    path.write_text(__import__("json").dumps(info["scenario"]))
    out = tmp_path / "r.npz"
    assert main(["simulate", str(path), "--out", str(out), "--readings"]) == 0
    arrays = np.load(out)
    assert arrays["t_reading"].size == 1000 and arrays["t_reading"][0] == pytest.approx(1e-3)
    for j, name in enumerate(("p_out", "p_case", "q_case", "speed")):
        got = arrays[f"reading_{name}"]
        # same noise and faults; the env restarts its integrator each 0.1 s: differences of
        # a quantum or two, far below the sensor noise
        assert np.abs(got - env_read[:got.size, j]).max() <= 3 * np.abs(np.diff(env_read[:, j])).max() + 1e-9
        assert np.median(np.abs(got - env_read[:got.size, j])) <= 1e-3 * max(np.abs(got).max(), 1e-9)
    bias = arrays["reading_p_case"][arrays["t_reading"] >= 0.5].mean() - arrays["reading_p_case"][
        arrays["t_reading"] < 0.5].mean()
    assert bias == pytest.approx(3e5, rel=0.05)
    with pytest.raises(SystemExit, match="--readings needs --out"):
        main(["simulate", "rated", "--readings"])
    assert scenarios.from_dict(info["scenario"]).sensors.channels == ["p_out", "p_case", "q_case", "speed",
                                                                      "oil_temperature"]


def test_sensor_faults_only_on_channels_the_env_reads():
    env = gym.make("PumpHealth/Detect-v3", channels=("p_out", "swash_angle"))
    sampler = env.unwrapped._episodes.sampler
    assert tuple(sampler.sensor_channels) == ("p_out",)  # the sampler draws only what is read
    with pytest.raises(ValueError, match=r"sensor faults on \['p_case'\], which this environment does not read"):
        env.reset(options={"scenario": {"base": "rated", "duration": 1.0, "faults": [
            {"kind": "sensor-bias", "onset": 0.5, "sensor": "p_case", "magnitude": 1e5}]}})


@pytest.mark.slow
def test_a_killed_writer_leaves_no_file_and_the_next_run_resumes_to_the_same_contents(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    import h5py

    from pump_env.datasets import write_dataset

    out = tmp_path / "k.h5"
    code = ("from pump_env.datasets import write_dataset; "
            f"write_dataset('detect-v2', 'quick', {str(out)!r}, limit=16, progress=False)")
    proc = subprocess.Popen([sys.executable, "-c", code])
    partial = tmp_path / "k.h5.partial"
    deadline = time.monotonic() + 300
    while not partial.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    if proc.returncode == -signal.SIGKILL:  # killed mid-write (not already finished)
        assert not out.exists()
        assert (tmp_path / "k.h5.lock").exists()  # left by the dead writer, its OS lock released
    write_dataset("detect-v2", "quick", out, limit=16, progress=False)
    fresh = write_dataset("detect-v2", "quick", tmp_path / "f.h5", limit=16, progress=False)
    with h5py.File(out) as a, h5py.File(fresh) as b:
        for name in ("obs", "fault_class", "episode", "scenarios", "cost"):
            assert np.array_equal(a["quick"][name][:], b["quick"][name][:]), name
    assert not (tmp_path / "k.h5.lock").exists() and not partial.exists()


def test_flat_observations_are_the_window_row_by_row():
    from gymnasium.utils.env_checker import check_env

    window = gym.make("PumpHealth/Detect-v3", sampler={"duration": 1.0})
    flat = gym.make("PumpHealth/Detect-v3", sampler={"duration": 1.0}, obs_shape="flat", render_mode="rgb_array")
    assert flat.observation_space.shape == (500,)
    a, _ = window.reset(seed=4)
    b, _ = flat.reset(seed=4)
    assert np.array_equal(a.reshape(-1), b)
    assert np.array_equal(window.step(0)[0].reshape(-1), flat.step(0)[0])
    assert flat.render().ndim == 3
    check_env(flat.unwrapped, skip_render_check=True)
    venv = gym.make_vec("PumpHealth/Diagnose-v3", num_envs=2, vectorization_mode="vector_entry_point",
                        sampler={"duration": 1.0}, obs_shape="flat")
    assert venv.reset(seed=0)[0].shape == (2, 500)
    with pytest.raises(ValueError, match="obs_shape 'cube'"):
        gym.make("PumpHealth/Detect-v3", obs_shape="cube")


def test_render_labels_units_and_leaves_out_the_maintain_inspection_row():
    from pump_env.sensors import SensorSuite

    suite = SensorSuite()
    assert suite.labels(physical=True)[0] == "p_out [Pa]"
    assert suite.labels()[0].startswith("p_out [x ") and suite.labels()[0].endswith(" Pa]")
    env = gym.make("PumpHealth/Maintain-v2", render_mode="rgb_array")
    obs, _ = env.reset(seed=1)
    assert env.unwrapped._rows(obs).shape == (obs.shape[0] - 1, obs.shape[1])
    assert env.render().ndim == 3


def test_a_failed_write_leaves_the_old_file_whole_and_no_temporary(tmp_path, monkeypatch):
    from pump_env.cli import main

    out = tmp_path / "t.npz"
    assert main(["simulate", "rated", "--out", str(out)]) == 0
    before = out.read_bytes()

    def full_disk(path, **arrays):
        with open(path, "wb") as f:
            f.write(b"PK\x03\x04 half")  # part of a file, then the disk is full
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez_compressed", full_disk)
    with pytest.raises(SystemExit, match="pump-env simulate: No space left on device"):
        main(["simulate", "rated", "--out", str(out)])
    assert out.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["t.npz"]


def test_a_scenario_file_cannot_construct_objects(tmp_path):
    """The YAML loader is a SafeLoader subclass: a tag that would call code is an error,
    and nothing runs."""
    marker = tmp_path / "ran"
    path = tmp_path / "evil.yaml"
    path.write_text(f"duration: 1\nname: !!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(ValueError, match="evil.yaml: not valid YAML"):
        __import__("pump_env").scenarios.load(path)
    assert not marker.exists()


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    from pump_env.datasets import write_dataset

    return write_dataset("detect-v2", "quick", tmp_path_factory.mktemp("rec") / "q.h5", limit=2, progress=False)


def _nan(g):
    g["obs"][5, 3, 1] = np.nan


def _swap(g):
    a, b = g["scenarios"][0], g["scenarios"][1]
    g["scenarios"][0], g["scenarios"][1] = b, a


def _nudge(g):
    g["obs"][150, 0, 0] += 1e-3


def _short(g):
    g["obs"].resize(g["obs"].shape[0] - 7, axis=0)


def _huge(g):
    del g["obs"]
    g.create_dataset("obs", shape=(200_000_000, 100, 5), dtype="float32", chunks=(1, 100, 5))


def _float64(g):
    obs = g["obs"][:]
    del g["obs"]
    g.create_dataset("obs", data=obs.astype(np.float64), maxshape=(None, 100, 5))


def _class_99(g):
    g["fault_class"][3] = 99


def _opaque_channels(g):
    g.attrs["channels"] = np.void(b"\x00\x01opaque")


@pytest.mark.parametrize("tamper, message", [
    (_nan, "windows that are not finite"),
    (_swap, "episode 0's stored windows, labels or scenario do not match its checksum"),
    (_nudge, "episode 1's stored windows, labels or scenario do not match its checksum"),
    (_short, "per-window arrays have different lengths"),
    (_huge, r"array 'obs' declares \d+ MiB but the file holds"),
    (_float64, "array 'obs' is float64 of 3 dimensions; pump-env writes float32 of 3"),
    (_class_99, r"fault classes 0 \.\. 99: allowed 0 \.\. 5"),
    (_opaque_channels, "attribute 'channels' is not JSON of a list"),
])
def test_a_tampered_or_damaged_recording_is_refused_by_replay_and_by_training(recorded, tmp_path, tamper, message):
    """Replay, ``load_arrays`` and ``train --data`` read a split only through the same
    checks: sizes the file holds, dtypes, classes, finite windows, per-episode checksums."""
    import shutil

    import h5py

    from pump_env.datasets import WindowDataset
    from pump_env.envs.replay import Recording

    path = tmp_path / "t.h5"
    shutil.copy(recorded, path)
    Recording.open(path)  # the untouched copy replays
    with h5py.File(path, "a") as f:
        tamper(f["quick"])
    with pytest.raises(ValueError, match=message):
        Recording.open(path)
    with pytest.raises(ValueError, match=message):
        WindowDataset(path, "quick")


def test_train_features_reads_only_what_replay_accepts(recorded, tmp_path):
    import shutil

    import h5py

    from pump_env.cli import main

    path = tmp_path / "old.h5"
    shutil.copy(recorded, path)
    with h5py.File(path, "a") as f:
        f["quick"].attrs["format"] = 4
    with pytest.raises(SystemExit, match="dataset format 4; today's is 5"):
        main(["train", "features", "--suite", "detect-v2", "--split", "quick", "--data", str(path),
              "--out", str(tmp_path / "m.skops")])
    assert not (tmp_path / "m.skops").exists()


@pytest.mark.parametrize("edit, message", [
    (lambda c: c.update(mean=c["mean"][:3], std=c["std"][:3]), r"mean of shape \(3,\); its network reads 5 channels"),
    (lambda c: c["std"].__setitem__(2, 0.0), "std holds values that are not positive"),
    (lambda c: next(iter(c["state_dict"].values())).view(-1).__setitem__(0, float("nan")), "not finite"),
])
def test_a_cnn_checkpoint_that_cannot_score_rightly_is_refused_when_loaded(tmp_path, edit, message):
    import torch

    from agents.classifiers import CnnDiagnoser
    from tests.helpers import ROOT

    ckpt = torch.load(ROOT / "benchmarks" / "models" / "cnn-diagnose-v3.pt", weights_only=True)
    CnnDiagnoser("PumpHealth/Diagnose-v3", str(ROOT / "benchmarks" / "models" / "cnn-diagnose-v3.pt"))
    edit(ckpt)
    torch.save(ckpt, tmp_path / "bad.pt")
    with pytest.raises(ValueError, match=message):
        CnnDiagnoser("PumpHealth/Diagnose-v3", str(tmp_path / "bad.pt"))


def test_a_full_disk_ends_the_writer_with_a_message_and_the_resume_is_bit_identical(tmp_path, monkeypatch):
    """HDF5 crashes the process on a full disk (a segmentation fault after its errno-28
    error); the writer stops before that, with the episodes written kept."""
    import collections
    import shutil

    import h5py

    from pump_env import datasets
    from pump_env.datasets import write_dataset

    real = shutil.disk_usage
    calls = {"n": 0}

    def filling(path):
        calls["n"] += 1
        usage = real(path)
        return usage if calls["n"] <= 3 else collections.namedtuple("u", "total used free")(usage.total,
                                                                                             usage.total, 2**20)

    monkeypatch.setattr(datasets.shutil, "disk_usage", filling)
    out = tmp_path / "full.h5"
    with pytest.raises(ValueError, match=r"disk full: 1.0 MiB free beside .*full.h5.partial, episode 3 needs about "
                                         r".* the 3 episodes written are kept there"):
        write_dataset("detect-v2", "quick", out, limit=6, progress=False)
    with h5py.File(tmp_path / "full.h5.partial", "r") as f:
        assert f["quick"].attrs["episodes_done"] == 3
    monkeypatch.setattr(datasets.shutil, "disk_usage", real)
    write_dataset("detect-v2", "quick", out, limit=6, progress=False)
    clean = write_dataset("detect-v2", "quick", tmp_path / "clean.h5", limit=6, progress=False)
    with h5py.File(out) as a, h5py.File(clean) as b:
        for name in ("obs", "fault_class", "episode", "cost", "scenarios", "checksums"):
            assert np.array_equal(a["quick"][name][:], b["quick"][name][:]), name
