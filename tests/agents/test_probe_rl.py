"""The learned probe's parts (agents.probe_rl): a belief that files each hold under its
opening and the side it was approached from, a hold env that passes Gymnasium's checker,
prices holds as the env does and always ends in a verdict, and the benchmark's scores."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from sklearn.dummy import DummyClassifier

import pump_env  # noqa: F401  (registers the ids)
from agents.probe import SUMMARY_SIZE, hold_summary
from agents.probe_rl import (BELIEF_SIZE, HOLD_STEPS, MAX_HOLDS, SLOTS, STOP, ProbeBelief, ProbeHoldEnv,
                             belief_prefixes, hold)
from pump_env.envs import env_id
from pump_env.envs.probe import DECISION_DT, OPENINGS, TEST_COST, TEST_TIME, VERDICTS


def _prior_classifier():
    """A fitted classifier that answers the class prior whatever it sees (every class present)."""
    return DummyClassifier(strategy="prior").fit(np.zeros((len(VERDICTS), BELIEF_SIZE)), np.arange(len(VERDICTS)))


def test_the_belief_files_each_hold_by_opening_and_approach():
    rng = np.random.default_rng(0)
    belief = ProbeBelief()
    assert np.isnan(belief.vector()).all() and belief.vector().size == len(SLOTS) * SUMMARY_SIZE
    windows = {k: rng.normal(size=(HOLD_STEPS, 100, 7)) for k in range(4)}
    belief.add(0, windows[0])  # open, held from the start: from above
    belief.add(4, windows[1])  # closing to 0.1: from above
    belief.add(0, windows[2])  # reopening: from below
    belief.add(0, windows[3])  # held again: from above, the start's slot overwritten
    filled = {SLOTS[i] for i in np.flatnonzero(~np.isnan(belief.values[:, 0]))}
    assert filled == {(0, 0), (4, 0), (0, 1)} and belief.holds == 4 and belief.opening == 0
    assert np.array_equal(belief.values[SLOTS.index((0, 1))], hold_summary(windows[2]))
    assert np.array_equal(belief.values[SLOTS.index((0, 0))], hold_summary(windows[3]))
    assert (len(OPENINGS) - 1, 1) not in SLOTS  # dead head is never approached from below


def test_the_hold_env_passes_the_checker_prices_holds_and_ends_in_a_verdict():
    env = ProbeHoldEnv(_prior_classifier(), range(100, 110))
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    obs, reward, done, _, info = env.step(0)  # a hold at the rated load: five steps of test time
    assert not done and reward == pytest.approx(-HOLD_STEPS * DECISION_DT * TEST_COST) and info["cost"] == 0.0
    steps = 1
    while not done:
        obs, reward, done, _, info = env.step(0)
        steps += 1
    # holds never run into the time limit: past MAX_HOLDS the action is the verdict
    assert steps == MAX_HOLDS + 1 and "verdict" in info and reward in (1.0, -1.0)
    assert (1 + MAX_HOLDS * HOLD_STEPS) * DECISION_DT <= TEST_TIME < (1 + (MAX_HOLDS + 1) * HOLD_STEPS) * DECISION_DT
    assert info["verdict"] == int(np.argmax(_prior_classifier().predict_proba(np.zeros((1, BELIEF_SIZE)))[0]))
    env.reset(seed=4)
    _, reward, done, _, info = env.step(STOP)
    assert done and reward == (1.0 if info["verdict"] == info["fault_class"] else -1.0)


def test_a_random_probe_gives_a_belief_per_hold_and_the_class():
    env = gym.make(env_id("probe")).unwrapped
    rows, cls = belief_prefixes(env, 7)
    again, cls2 = belief_prefixes(env, 7)
    assert np.array_equal(rows, again, equal_nan=True) and cls == cls2 and 0 <= cls < len(VERDICTS)
    filled = (~np.isnan(rows.reshape(len(rows), len(SLOTS), SUMMARY_SIZE)[:, :, 0])).sum(axis=1)
    assert filled[0] == 1 and np.all(np.diff(filled) >= 0)  # each hold fills a slot or refreshes one
    env.reset(seed=0)
    windows, reward, info, ended = hold(env, 3)
    assert windows.shape[0] == HOLD_STEPS and not ended and reward == pytest.approx(-HOLD_STEPS * 0.001 - 0.05 * info["cost"])


def test_the_probe_scores_count_verdicts_and_returns():
    import sys
    import pathlib

    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "benchmarks"))
    from probe_baseline import scores

    classes = np.array([0, 0, 1, 2, 2, 5])
    verdicts = np.array([0, 5, 1, 2, 0, 5])
    s = scores(classes, verdicts, np.full(6, -0.1), np.array([0, 1, 0, 0, 2, 0]))
    assert s["accuracy"] == pytest.approx(4 / 6)
    assert s["balanced_accuracy"] == pytest.approx(np.mean([0.5, 1.0, 0.5, 1.0]))
    assert s["mean_return"] == pytest.approx((4 - 2) / 6 - 0.1) and s["excursions_per_test"] == 0.5
    assert s["confusion"][0] == [1, 0, 0, 0, 0, 1] and s["recall"] == {"healthy": 0.5, "jamming": 1.0,
                                                                      "erosion": 0.5, "sensor": 1.0}



def test_the_compiled_classifier_predicts_as_scikit_learn_does():
    from sklearn.ensemble import HistGradientBoostingClassifier

    from agents.tree_kernel import CompiledClassifier

    rng = np.random.default_rng(1)
    x = rng.normal(size=(2000, 12))
    y = (x[:, 0] > 0).astype(int) + 2 * (x[:, 3] > 0.4) + (np.nan_to_num(x[:, 5]) > 1.2)
    x[rng.random(x.shape) < 0.3] = np.nan  # missing values take the side each node learned
    model = HistGradientBoostingClassifier(max_iter=30, class_weight="balanced", random_state=0).fit(x, y)
    fast = CompiledClassifier(model)
    new = rng.normal(size=(400, 12))
    new[rng.random(new.shape) < 0.3] = np.nan
    assert np.allclose(fast.predict_proba(new), model.predict_proba(new), rtol=0, atol=1e-12)
    assert np.array_equal(fast.predict(new), model.predict(new)) and len(set(y)) == 5
    with pytest.raises(ValueError, match="expected \\(rows, 12\\)"):
        fast.predict_proba(new[:, :5])
    binary = HistGradientBoostingClassifier(max_iter=30, random_state=0).fit(x, np.nan_to_num(x[:, 0]) > 0.2)
    assert np.allclose(CompiledClassifier(binary).predict_proba(new), binary.predict_proba(new), rtol=0, atol=1e-12)
    assert np.array_equal(CompiledClassifier(binary).predict(new), binary.predict(new))
    binary.n_trees_per_iteration_ = 2  # a layout this kernel does not know is refused, not misread
    with pytest.raises(ValueError, match="one tree per class and round"):
        CompiledClassifier(binary)
