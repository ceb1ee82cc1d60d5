"""The PPO-on-features baselines' training seed is the one chosen on val, and the
leaderboard trains with it."""

import json

import pytest

from tests.helpers import ROOT, load_script


@pytest.fixture(scope="module")
def scripts():
    return load_script("benchmarks/ppo_seeds.py"), load_script("benchmarks/leaderboard.py")


def test_a_seed_is_set_in_a_training_command_without_touching_the_rest(scripts):
    seeds, _ = scripts
    command = ["train", "ppo", "--suite", "detect-v2", "--timesteps", "10"]
    assert seeds.with_seed(command, 2) == command + ["--seed", "2"]
    assert seeds.with_seed(command + ["--seed", "1"], 2) == command + ["--seed", "2"]
    assert command == ["train", "ppo", "--suite", "detect-v2", "--timesteps", "10"]
    assert seeds.seed_of(command) == 0 and seeds.seed_of(command + ["--seed", "7"]) == 7


def test_the_seed_is_chosen_on_val_alone(scripts):
    seeds, _ = scripts
    per_seed = {2: {"val": {"x": 0.7}}, 0: {"val": {"x": 0.5}}, 1: {"val": {"x": 0.7}}}
    assert seeds.choose(per_seed, "x") == 1  # the best val; the lowest seed on a tie
    assert seeds.choose({0: {"val": {"x": 0.5}, "test": {"x": 0.9}},
                         1: {"val": {"x": 0.6}, "test": {"x": 0.1}}}, "x") == 1  # test is not read


def test_the_leaderboard_trains_each_ppo_features_model_with_the_seed_chosen_on_val(scripts):
    from pump_env.versions import MODEL_VERSION

    seeds, _ = scripts
    result = json.loads((ROOT / "benchmarks" / "results" / "ppo-seeds.json").read_text())
    assert set(result["models"]) == set(seeds.CHOSEN_BY)
    for name, entry in result["models"].items():
        lb = seeds.board(name)  # a v3 model is trained by v3's leaderboard
        assert lb.__name__ == ("leaderboard" if name.endswith("-v2.zip") else "leaderboard_v3")
        _, criterion, tried = seeds.CHOSEN_BY[name]
        per_seed = {int(s): m for s, m in entry["per_seed"].items()}
        assert sorted(per_seed) == list(tried)
        assert entry["model_version"] in (MODEL_VERSION, *lb.PENDING)  # today's, or pending a re-run
        assert entry["chosen_seed"] == seeds.choose(per_seed, criterion)
        assert seeds.seed_of(lb.TRAINING[name]) == entry["chosen_seed"]
        assert entry["summary"] == seeds.summary_of(name, per_seed, entry["chosen_seed"])


def test_the_committed_model_is_the_chosen_candidate_and_its_rows_read_it(scripts):
    """The committed model and sidecar are the chosen candidate's files, and the
    leaderboard's val and test results of the row are the numbers the choice read (v3's
    leaderboard keeps no val result: its test)."""
    from agents.rl import sidecar
    from pump_env.versions import file_sha256

    seeds, _ = scripts
    result = json.loads((ROOT / "benchmarks" / "results" / "ppo-seeds.json").read_text())
    for name, entry in result["models"].items():
        lb = seeds.board(name)
        suite, criterion, _ = seeds.CHOSEN_BY[name]
        assert file_sha256(lb.MODELS / name) == entry["chosen_sha256"]
        assert file_sha256(sidecar(lb.MODELS / name)) == entry["chosen_sidecar_sha256"]
        chosen = entry["per_seed"][str(entry["chosen_seed"])]
        for split in ("val", "test") if name.endswith("-v2.zip") else ("test",):
            row = json.loads((lb.RESULTS / f"{suite}-{lb.tag(f'ppo=benchmarks/models/{name}')}-{split}.json")
                             .read_text())["metrics"]
            for k, v in chosen[split].items():
                assert row[k] == pytest.approx(v, rel=1e-12), (name, split, k)


def test_a_new_choice_removes_exactly_its_rows_results(scripts):
    from pump_env.benchmark.suites import SHIFTS

    seeds, _ = scripts
    for name, (suite, _, _) in seeds.CHOSEN_BY.items():
        names = [p.name for p in seeds.row_results(name, seeds.board(name))]
        if name.endswith("-v3.zip"):  # every column of the v3 table, and nothing of another row
            splits, row = ("test", "test-fresh", *SHIFTS), "ppo-stop"
        else:
            splits = ("healthy-hours", "test", "test-severity", "val") if suite.startswith("detect") \
                else ("test", "test-severity", "val")
            row = "ppo-features"  # not raw PPO's
        assert names == sorted(f"{suite}-{row}-{split}.json" for split in splits)


def test_a_choice_is_settled_only_with_the_same_candidate_keys_and_the_chosen_files(scripts, tmp_path):
    from agents.rl import sidecar
    from pump_env.versions import file_sha256

    seeds, _ = scripts
    target = tmp_path / "m.zip"
    target.write_bytes(b"model")
    sidecar(target).write_bytes(b"sidecar")
    entry = {"candidate_keys": {"0": "a", "1": "b"}, "chosen_sha256": file_sha256(target),
             "chosen_sidecar_sha256": file_sha256(sidecar(target))}
    assert seeds.settled(entry, {"0": "a", "1": "b"}, target)
    assert not seeds.settled(entry, {"0": "a", "1": "c"}, target)  # another command or hash
    assert not seeds.settled(None, {"0": "a", "1": "b"}, target)
    assert not seeds.settled({k: v for k, v in entry.items() if k != "candidate_keys"}, {"0": "a"}, target)
    sidecar(target).write_bytes(b"another sidecar")
    assert not seeds.settled(entry, {"0": "a", "1": "b"}, target)
