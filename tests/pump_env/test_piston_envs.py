"""The monitoring environments at piston fidelity: they step the piston-resolved pump,
replay their own records bit for bit, and refuse scenarios of the other fidelity."""

import json

import gymnasium as gym
import numpy as np
import pytest

import pump_env  # noqa: F401  (registers the ids)

SAMPLER = {"duration": 1.0, "p_healthy": 1.0}
CHANNELS4 = ("p_out", "p_case", "q_case", "speed")


def test_detect_at_piston_fidelity_steps_replays_and_refuses_the_other_fidelity():
    env = gym.make("PumpHealth/Detect-v3", fidelity="piston", sampler=SAMPLER, channels=CHANNELS4,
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
    mean_env = gym.make("PumpHealth/Detect-v3", sampler=SAMPLER, obs_mode="physical", channels=CHANNELS4)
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


@pytest.mark.slow
def test_vector_env_at_piston_fidelity_matches_its_scalar_env():
    vec = gym.make_vec("PumpHealth/Diagnose-v3", num_envs=2, vectorization_mode="vector_entry_point",
                       fidelity="piston", pistons=7, sampler=SAMPLER)
    obs, info = vec.reset(seed=11)
    first = info["scenario"][1]
    assert first["parameters"]["piston_bank.count"] == 7
    scalar = gym.make("PumpHealth/Diagnose-v3", fidelity="piston", pistons=7, sampler=SAMPLER)
    alone, _ = scalar.reset(options={"scenario": first})
    np.testing.assert_array_equal(alone, obs[1])


def test_bad_fidelity_arguments_are_named():
    with pytest.raises(ValueError, match="fidelity 'pistons': allowed 'mean'"):
        gym.make("PumpHealth/Detect-v3", fidelity="pistons")
    with pytest.raises(ValueError, match=r"pistons 4: allowed 5 \.\. 13"):
        gym.make("PumpHealth/Detect-v3", fidelity="piston", pistons=4)


def _p_out_line(scenario_faults, seconds=1.0, fidelity="piston"):
    """Amplitude [Pa] at the shaft frequency of the outlet-pressure readings a Diagnose env
    at ``fidelity`` gives over ``seconds``, read at 10 kHz with the transducer's noise."""
    sampler = {"duration": 2.0, "output_rate": 10_000.0, "p_healthy": 1.0}
    env = gym.make("PumpHealth/Diagnose-v3", fidelity=fidelity, sampler=sampler, obs_mode="physical")
    scenario = {"duration": 2.0, "output_rate": 10_000.0, "fidelity": fidelity, "faults": scenario_faults,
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


def _one_piston_scenario(piston=3):
    from pump_env.scenarios import from_dict

    return from_dict({"duration": 1.0, "fidelity": "piston", "parameters": {"piston_bank.count": 9.0},
                      "faults": [{"kind": "slipper-wear", "piston": piston, "onset": 0.2, "severity": 1.0}]})


def test_one_piston_wear_is_a_class_of_its_own_at_piston_fidelity():
    """Leakage all on one piston is class 6 (one-piston leakage) in the labels, the
    Diagnose rule and the benchmark's judge, up to the onset of wear on another piston
    or on all of them; the mean-value env keeps its six actions."""
    from faults import (CLASS_NAMES, ONE_PISTON_LABEL, PISTON_CLASS_NAMES, class_up_to, episode_class,
                        first_onsets, labels, one_piston_until)
    from pump_env.benchmark.runner import diagnosis_truth, score
    from pump_env.envs.tasks import DiagnoseTask
    from pump_env.scenarios import from_dict

    assert PISTON_CLASS_NAMES[ONE_PISTON_LABEL] == "one-piston-leakage"
    assert PISTON_CLASS_NAMES[:len(CLASS_NAMES)] == CLASS_NAMES
    one = _one_piston_scenario()

    def with_faults(*faults):
        return from_dict({**one.model_dump(mode="json"), "faults": list(faults)})

    later_uniform = with_faults({"kind": "slipper-wear", "piston": 3, "onset": 0.2, "severity": 1.0},
                                {"kind": "piston-wear", "onset": 0.5, "severity": 1.0})
    two_pistons = with_faults({"kind": "slipper-wear", "piston": 2, "onset": 0.2, "severity": 1.0},
                              {"kind": "piston-wear", "piston": 5, "onset": 0.5, "severity": 1.0})
    uniform = with_faults({"kind": "slipper-wear", "onset": 0.2, "severity": 1.0})
    t = np.array([0.1, 0.3, 0.6])
    for scenario, classes, until in ((one, [0, 6, 6], np.inf), (later_uniform, [0, 6, 3], 0.5),
                                     (two_pistons, [0, 6, 3], 0.5), (uniform, [0, 3, 3], -np.inf)):
        events = scenario.fault_events()
        assert one_piston_until(events) == until
        np.testing.assert_array_equal(labels(events, t)["fault_class"], classes)
        onsets = np.repeat(first_onsets(events)[None, :], 3, axis=0)
        np.testing.assert_array_equal(class_up_to(onsets, t, np.full(3, until)), classes)
        assert episode_class(events, 1.0) == classes[-1]
        assert episode_class(events, 0.4) == classes[1]  # the later wear is past this end
        assert diagnosis_truth(scenario.model_dump(mode="json"), 0.3)[1] == classes[1]
    assert class_up_to(first_onsets(one.fault_events())[None, :], [0.3])[0] == 3  # without the flag

    record = {"scenario": one.model_dump(mode="json"), "t_decision": 0.5, "solver_ok": True,
              "terminated": True, "action": 6, "t": 0.5}
    metrics = score("diagnose", None, [record])
    assert metrics["confusion_rows"][6] == "one-piston-leakage" and metrics["balanced_accuracy"] == 1.0

    rules = DiagnoseTask(3, piston_fidelity=True)
    assert rules.n_actions == 7 and DiagnoseTask(1).n_actions == 6
    for i, s in enumerate((one, later_uniform, uniform)):
        rules.load(i, s, first_onsets(s.fault_events()))
    active, end = np.ones(3, dtype=bool), np.zeros(3, dtype=bool)
    reward, declared = rules.step(np.array([6, 6, 3]), np.full(3, 0.6), np.full(3, 0.7), active, end)
    np.testing.assert_array_equal(reward, [1.0, -1.0, 1.0])  # at 0.6 s the second's wear is on all
    assert declared.all()

    env = gym.make("PumpHealth/Diagnose-v3", fidelity="piston", sampler=SAMPLER)
    assert env.action_space.n == 7 and gym.make("PumpHealth/Diagnose-v3").action_space.n == 6
    env.reset(options={"scenario": _one_piston_scenario().model_dump(mode="json")})
    for _ in range(3):
        _, reward, terminated, _, info = env.step(0)
    assert info["fault_class"] == 6 and not terminated
    assert env.step(6)[1] == pytest.approx(1.0)


def test_half_the_drawn_worn_pumps_wear_one_piston_and_the_draw_replays():
    """At piston fidelity the env's draw moves every wear entry of half the worn pumps
    onto one piston, drawn from the episode's key; other episodes are left alone."""
    from pump_env.envs.monitor import ONE_PISTON_SHARE, at_piston_fidelity, one_piston_wear
    from pump_env.sampler import SamplerConfig

    sampler = SamplerConfig()
    worn = moved = 0
    for key in range(800):
        scenario = at_piston_fidelity(sampler.sample(key), 9)
        out = one_piston_wear(scenario, key)
        assert out == one_piston_wear(scenario, key)
        wear = [f for f in out.faults if f.kind in ("slipper-wear", "piston-wear")]
        others = [f for f in out.faults if f.kind not in ("slipper-wear", "piston-wear")]
        assert others == [f for f in scenario.faults if f.kind not in ("slipper-wear", "piston-wear")]
        if not wear:
            assert out == scenario
            continue
        worn += 1
        pistons = {f.piston for f in wear}
        assert pistons == {None} or (len(pistons) == 1 and 1 <= pistons.pop() <= 9)
        moved += wear[0].piston is not None
    assert worn > 60
    assert abs(moved / worn - ONE_PISTON_SHARE) < 0.15
    # through the env: a seed whose draw wears one piston, its severity and onset kept
    env = gym.make("PumpHealth/Diagnose-v3", fidelity="piston", sampler={"duration": 1.0})
    episodes = env.unwrapped._episodes
    seed = next(s for s in range(200) if any(
        f.piston for f in episodes.draw(int(np.random.default_rng(s).integers(2**62))).faults))
    _, info = env.reset(seed=seed)
    drawn = [f for f in info["scenario"]["faults"] if f["piston"] is not None]
    mean_draw = episodes.sampler.sample(int(np.random.default_rng(seed).integers(2**62)))
    assert drawn and [(f["kind"], f["onset"], f["severity"]) for f in drawn] == \
        [(f.kind, f.onset, f.severity) for f in mean_draw.faults if f.kind in ("slipper-wear", "piston-wear")]
    _, again = env.reset(seed=seed)
    assert again["scenario"] == info["scenario"]


def test_maintain_at_piston_fidelity_runs_its_built_in_test_on_the_resolved_pump():
    env = gym.make("PumpHealth/Maintain-v2", fidelity="piston")
    obs, _ = env.reset(seed=5)
    batch = env.unwrapped._episodes.batch
    assert batch.pistons == 9 and obs.shape == (101, 4)
    obs, reward, terminated, _, info = env.step(0)
    assert info["solver_ok"] and not terminated and reward == 0.0  # a new pump passes its BIT
    from dynamics.layout import G
    steady = batch.last_signals[0, 300:500, G.p_out]
    assert abs(steady.mean() - 160e5) < 1.5e5 and np.ptp(steady) > 0.1e5  # regulated, with ripple
    # the wear reaches the resolved pump: a pump 3000 h old drains more case oil at its BIT
    q_new = batch.last_signals[0, 300:500, G.q_case].mean()
    env.unwrapped._episodes.age[0] = 3000.0
    _, _, _, _, info = env.step(0)
    assert info["severity"].max() > 0.5
    assert batch.last_signals[0, 300:500, G.q_case].mean() > 1.3 * q_new
    record = env.unwrapped._episodes.record(0)
    assert record["pistons"] == 9
    with pytest.raises(ValueError, match=r"recorded with pistons = 9 .*this environment runs pistons = None"):
        gym.make("PumpHealth/Maintain-v2").reset(options={"scenario": record})
    with pytest.raises(ValueError, match=r"pistons 14: allowed 5 \.\. 13"):
        gym.make("PumpHealth/Maintain-v2", fidelity="piston", pistons=14)


@pytest.fixture
def small_ripple_grid(tmp_path, monkeypatch):
    """Ripple tables on a small grid about the rated point, built into a fresh cache."""
    from dynamics import ripple, ripple_build
    from dynamics.blocks.shaft import RATED_SPEED

    from dynamics import ripple_wear

    grid = ripple.RippleGrid(pressures=(150e5, 170e5), swash_angles=(0.25, 0.265, 0.3), speeds=(RATED_SPEED,),
                             temperatures=(40.0, 80.0))
    monkeypatch.setattr(ripple_build, "CACHE_BASE", tmp_path)
    monkeypatch.setattr(ripple_build, "_LOADED", {})
    monkeypatch.setattr(ripple_build, "DEFAULT_GRID", grid)
    monkeypatch.setattr(ripple_wear, "_LOADED", {})
    monkeypatch.setattr(ripple_wear, "WEAR_GRID", grid)


def _line(p: np.ndarray, rate: float, hz: float) -> float:
    spectrum = np.abs(np.fft.rfft(p - p.mean())) * 2 / p.size
    return spectrum[np.argmin(np.abs(np.fft.rfftfreq(p.size, 1 / rate) - hz))]


@pytest.mark.slow
def test_detect_at_ripple_fidelity_reads_the_piston_ripple_and_replays_it(small_ripple_grid):
    """A Detect env at ripple fidelity draws its scenarios at ripple fidelity, reads the
    pumping line N·f in the outlet-pressure readings at 10 kHz within 5 % of what the
    piston-fidelity env reads on the same flight (the shaft angle carried over the
    windows), replays its own record bit for bit, and refuses a mean-value scenario."""
    sampler = {"duration": 1.0, "output_rate": 10_000.0, "p_healthy": 1.0}
    env = gym.make("PumpHealth/Detect-v3", fidelity="ripple", sampler=sampler, channels=CHANNELS4,
                   obs_mode="physical")
    _, info = env.reset(seed=5)
    assert info["scenario"]["fidelity"] == "ripple" and info["scenario"]["parameters"]["piston_bank.count"] == 9
    rated = {"duration": 0.4, "output_rate": 10_000.0, "parameters": {"piston_bank.count": 9.0}}
    reads = {}
    for fidelity in ("ripple", "piston"):
        e = env if fidelity == "ripple" else gym.make("PumpHealth/Detect-v3", fidelity="piston", sampler=sampler,
                                                      channels=CHANNELS4, obs_mode="physical")
        obs, _ = e.reset(options={"scenario": {**rated, "fidelity": fidelity}})
        reads[fidelity] = np.concatenate([obs] + [e.step(0)[0] for _ in range(3)])
    line = {f: _line(r[:, 0].astype(np.float64), 10_000.0, 9 * 4600 / 60) for f, r in reads.items()}
    assert line["piston"] > 1e5 and line["ripple"] == pytest.approx(line["piston"], rel=0.05)
    again, _ = env.reset(options={"scenario": {**rated, "fidelity": "ripple"}})
    again = np.concatenate([again] + [env.step(0)[0] for _ in range(3)])
    np.testing.assert_array_equal(again, reads["ripple"])
    with pytest.raises(ValueError, match="is at mean-value fidelity; this environment runs at ripple fidelity "
                                         "with 9 pistons"):
        env.reset(options={"scenario": {"duration": 0.4, "output_rate": 10_000.0}})


@pytest.mark.slow
def test_diagnose_at_ripple_fidelity_has_the_one_piston_class_and_reads_its_line(small_ripple_grid):
    """At ripple fidelity Diagnose has the one-piston class and draws it as at piston
    fidelity; a worn slipper on one piston puts the shaft-frequency line in the
    outlet-pressure readings within 10 % of the piston env's, over ten times the same
    wear spread over the nine slippers; declaring it pays."""
    env = gym.make("PumpHealth/Diagnose-v3", fidelity="ripple", sampler={"duration": 1.0})
    assert env.action_space.n == 7
    episodes = env.unwrapped._episodes
    assert episodes.batch.ripple.wear is not None  # made with the env, as the bank table is
    seed = next(s for s in range(200) if any(
        f.piston for f in episodes.draw(int(np.random.default_rng(s).integers(2**62))).faults))
    _, info = env.reset(seed=seed)
    assert info["scenario"]["fidelity"] == "ripple" and any(f["piston"] for f in info["scenario"]["faults"])
    one = {"kind": "slipper-wear", "piston": 4, "onset": 0.0, "severity": 1.0}
    lines = {f: _p_out_line([one], fidelity=f) for f in ("ripple", "piston")}
    assert lines["ripple"] == pytest.approx(lines["piston"], rel=0.10)
    assert lines["ripple"] > 10 * _p_out_line([{"kind": "slipper-wear", "severity": 1.0 / 9}], fidelity="ripple")
    scenario = {"duration": 1.0, "fidelity": "ripple", "parameters": {"piston_bank.count": 9.0},
                "faults": [{**one, "onset": 0.2}]}
    env.reset(options={"scenario": scenario})
    for _ in range(3):
        _, _, terminated, _, info = env.step(0)
    assert info["fault_class"] == 6 and not terminated
    assert env.step(6)[1] == pytest.approx(1.0)


@pytest.mark.slow
def test_the_piston_resolved_split_is_drawn_at_ripple_fidelity_and_replays_bit_for_bit(small_ripple_grid, tmp_path):
    """``diagnose-pistons-v3`` draws its episodes at ripple fidelity; its dataset records
    the fidelity and the seven class names, and a Diagnose env replaying it gives what the
    live env gives, without building a ripple table."""
    import h5py

    from dynamics import ripple_build
    from pump_env.benchmark.suites import suite
    from pump_env.datasets import write_dataset

    split = suite("diagnose-pistons-v3").split("quick")
    assert split.fidelity == "ripple" and split.env_kwargs()["fidelity"] == "ripple"
    seeds = list(split.seeds)[:2]
    path = write_dataset("diagnose-pistons-v3", "quick", tmp_path / "quick.h5", limit=len(seeds), progress=False)
    with h5py.File(path, "r") as f:
        attrs = f["quick"].attrs
        assert attrs["fidelity"] == "ripple" and json.loads(attrs["class_names"])[6] == "one-piston-leakage"
    live = gym.make(suite("diagnose-pistons-v3").env_id, **split.env_kwargs())
    ripple_build._LOADED.clear()  # a replay reads no table: none is loaded or built
    replay = gym.make(suite("diagnose-pistons-v3").env_id, episodes=str(path))
    assert not ripple_build._LOADED and replay.action_space.n == 7
    for seed in seeds:
        (o1, i1), (o2, i2) = live.reset(seed=seed), replay.reset(seed=seed)
        assert i1["scenario"]["fidelity"] == "ripple" and i1["scenario"] == i2["scenario"]
        np.testing.assert_array_equal(o1, o2)
        for _ in range(5):
            np.testing.assert_array_equal(live.step(0)[0], replay.step(0)[0])


def test_maintain_refuses_ripple_fidelity_naming_what_it_allows():
    with pytest.raises(ValueError, match="fidelity 'ripple': allowed 'mean' .cycle-averaged pistons. or 'piston'"):
        gym.make("PumpHealth/Maintain-v2", fidelity="ripple")
