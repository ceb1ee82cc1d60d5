"""Scenario files: validation with clear messages, base inheritance, YAML and JSON."""

import json

import numpy as np
import pytest
import yaml

from pump_env import scenarios
from pump_env.scenarios import ScenarioError


def test_builtins_exist_and_validate():
    names = scenarios.builtin_names()
    for required in ("rated", "paper-jamming", "paper-jamming-healthy",
                     "paper-erosion-new", "paper-erosion-worn"):
        assert required in names
        assert scenarios.builtin(required).description


def test_paper_jamming_is_the_papers_cycle():
    sc = scenarios.builtin("paper-jamming")
    case = sc.case()
    opening = case.inputs["load_circuit.opening"]
    assert opening(0.2) == 1.0 and opening(0.25) == 0.0 and opening(1.24) == 0.0 and opening(1.25) == 1.0
    jam = case.modulations["compensator.friction.breakaway"]  # from the jamming fault entry
    assert jam(0.49) == 0.0 and jam(0.5) == 25.0 and jam(1.09) == 25.0 and jam(1.1) == 0.0
    assert sc.duration == 1.5
    assert sc.modulation_windows() == [(pytest.approx(0.5), pytest.approx(1.1))]


def test_erosion_worn_inherits_the_load_and_sets_the_edges():
    new, worn = scenarios.builtin("paper-erosion-new"), scenarios.builtin("paper-erosion-worn")
    t = np.linspace(0, new.duration, 1001)
    assert np.array_equal(new.load_opening.build()(t), worn.load_opening.build()(t))
    assert worn.parameters["compensator.edge_feed.radius"] == 50e-6
    sweep = new.load_opening.build()(t)
    assert sweep.min() == pytest.approx(0.0) and sweep.max() == pytest.approx(1.0)


@pytest.mark.parametrize("patch, field, allowed", [
    ({"duration": -1.0}, "duration", "greater than 0"),
    ({"output_rate": 0.5}, "output_rate", "greater than or equal to 1"),
    ({"load_opening": {"kind": "constant", "value": 1.5}}, "load_opening", "allowed 0 .. 1"),
    ({"speed": {"kind": "ramp", "start": 0, "end": 1, "before": 400, "after": 2000}}, "speed",
     "allowed 0 .. 1500 rad/s"),
    ({"parameters": {"leakage.slipper.film": 1.0}}, "parameters", "allowed 1e-06 .. 0.0001 m"),
    ({"parameters": {"compensator.nope": 1.0}}, "parameters", "unknown parameter"),
    ({"modulations": [{"parameter": "piston_bank.count",
                       "signal": {"kind": "constant", "value": 1}}]},
     "modulations.0.parameter", "not a modulable parameter"),
    ({"modulations": [{"parameter": "compensator.friction.breakaway",
                       "signal": {"kind": "window", "start": 0.1, "duration": 0.1, "value": 900}}]},
     "(scenario)", "allowed 0 .. 500 N"),
    ({"load_opening": {"kind": "zigzag"}}, "load_opening", "does not match any of the expected tags"),
    ({"durration": 1.0}, "durration", "Extra inputs are not permitted"),
])
def test_bad_fields_are_named_with_their_allowed_range(patch, field, allowed):
    data = {"base": "rated", **patch}
    with pytest.raises(ScenarioError) as err:
        scenarios.from_dict(data)
    assert f"field '{field}'" in str(err.value)
    assert allowed in str(err.value)


def test_unknown_base_is_rejected():
    with pytest.raises(ScenarioError, match="unknown built-in scenario 'nope'"):
        scenarios.from_dict({"base": "nope", "duration": 1})


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_files_load_and_override_their_base(tmp_path, suffix):
    data = {"base": "paper-jamming", "name": "my-jam", "duration": 0.8,
            "parameters": {"leakage.slipper.film": 12e-6}}
    path = tmp_path / f"s{suffix}"
    path.write_text(json.dumps(data) if suffix == ".json" else yaml.safe_dump(data))
    sc = scenarios.load(path)
    assert sc.name == "my-jam" and sc.duration == 0.8
    assert sc.faults and sc.faults == scenarios.builtin("paper-jamming").faults
    assert sc.parameters == {"leakage.slipper.film": 12e-6}


def test_a_base_that_has_a_base_inherits_from_both():
    """``base: paper-jamming`` takes the jam from paper-jamming and the load cycle and
    duration from the built-in it starts from (a base was once resolved one level deep,
    and the duration came out missing)."""
    sc = scenarios.from_dict({"base": "paper-jamming", "name": "longer-jam-story"})
    jam, healthy = scenarios.builtin("paper-jamming"), scenarios.builtin("paper-jamming-healthy")
    assert sc.faults == jam.faults and sc.duration == healthy.duration
    assert sc.model_dump(exclude={"name", "base"}) == jam.model_dump(exclude={"name", "base"})


def test_malformed_file_gets_a_clear_error(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("duration: [1, 2\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        scenarios.load(path)
    with pytest.raises(ScenarioError, match="neither a built-in scenario"):
        scenarios.load(tmp_path / "missing.yaml")


@pytest.mark.parametrize("fault, message", [
    ({"kind": "rust", "severity": 0.5}, "unknown fault kind 'rust'"),
    ({"kind": "jamming", "value": 900.0}, "severity 22.5 out of range 0 .. 12.5 (value 0 .. 500 N)"),
    ({"kind": "slipper-wear", "severity": 0.5, "value": 10e-6}, "exactly one of 'severity'"),
    ({"kind": "slipper-wear"}, "exactly one of 'severity'"),
    ({"kind": "sensor-bias", "magnitude": 1e5}, "needs 'sensor'"),
    ({"kind": "sensor-bias", "sensor": "p_nope", "magnitude": 1e5}, "sensor 'p_nope' is not allowed"),
    ({"kind": "erosion", "severity": 1.0, "edge": "left"}, "edge 'left' is not allowed; allowed: all, supply"),
    ({"kind": "jamming", "onset": -1.0, "severity": 0.5}, "greater than or equal to 0"),
])
def test_bad_fault_entries_are_rejected_with_the_field_and_range(fault, message):
    with pytest.raises(ScenarioError) as err:
        scenarios.from_dict({"base": "rated", "faults": [fault]})
    assert "field 'faults.0" in str(err.value)
    assert message in str(err.value)


def test_fault_entries_become_modulations_and_labels():
    sc = scenarios.from_dict({"base": "rated", "duration": 2.0, "faults": [
        {"kind": "slipper-wear", "onset": 0.5, "value": 12e-6},
        {"kind": "jamming", "episodes": [{"start": 1.0, "duration": 0.2, "value": 10.0},
                                         {"start": 1.5, "duration": 0.1, "severity": 1.0}]},
        {"kind": "sensor-drift", "onset": 0.2, "sensor": "p_case", "magnitude": 1e3}]})
    mods = sc.case().modulations
    assert mods["leakage.slipper.film"](0.6) == pytest.approx(12e-6 - 7.9e-6)
    assert mods["compensator.friction.breakaway"](1.1) == pytest.approx(10.0)
    assert mods["compensator.friction.breakaway"](1.55) == pytest.approx(40.0)
    lab = sc.labels(np.array([0.1, 0.3, 0.6, 1.1, 1.3]))
    assert list(lab["fault_class"]) == [0, 5, 3, 1, 3]  # sensor 5, internal leakage 3, jamming 1
    assert sc.modulation_windows()[0][0] == pytest.approx(0.2)


def test_the_papers_jam_has_both_components_and_clears_over_its_release():
    from faults.schedules import JAM_RELEASE

    case = scenarios.builtin("paper-jamming").case()
    blocked = case.modulations["compensator.edge_supply.obstruction"]
    friction = case.modulations["compensator.friction.breakaway"]
    assert blocked(0.49) == 0.0 and blocked(0.5) == 0.974 and blocked(1.1 - JAM_RELEASE) == 0.974
    assert blocked(1.1 - JAM_RELEASE / 2) == pytest.approx(0.487) and blocked(1.1) == 0.0
    assert friction(1.1 - JAM_RELEASE / 2) == pytest.approx(12.5)


def test_a_jam_shorter_than_its_release_falls_from_its_start():
    """A 4 ms jam (shorter than the 10 ms release) is a valid scenario whose components
    fall linearly from their level at the start to 0 at the end (it was refused: three
    breakpoints at one time); the sampler's short-jam draws are valid."""
    from pump_env.sampler import SamplerConfig

    case = scenarios.from_dict({"base": "rated", "faults": [{"kind": "jamming", "onset": 0.2, "duration": 0.004,
                                                             "value": 20.0, "obstruction": 0.8}]}).case()
    blocked = case.modulations["compensator.edge_supply.obstruction"]
    assert blocked(0.1999) == 0.0 and blocked(0.2) == 0.8
    assert blocked(0.202) == pytest.approx(0.4) and blocked(0.2041) == 0.0
    short = SamplerConfig(p_healthy=0.0, fault_weights={"jamming": 1.0}, jam_median_duration=0.005)
    assert all(short.sample(s).faults for s in range(40))


def test_the_sampler_draws_a_jams_two_components_apart():
    """Each jam episode is pure stiction, pure obstruction or both, by ``jam_mix``, and each
    component present is uniform in ``severity_range``, drawn apart from the other."""
    from pump_env.sampler import SamplerConfig

    config = SamplerConfig(p_healthy=0.0, fault_weights={"jamming": 1.0}, duration=20.0)
    episodes = [e for s in range(60) for f in config.sample(s).fault_events() for e in f.episodes]
    stiction = [e for e in episodes if e.obstruction == 0.0]
    blocked = [e for e in episodes if e.severity == 0.0]
    both = [e for e in episodes if e.severity and e.obstruction]
    assert len(episodes) > 150 and not set(map(id, stiction)) & set(map(id, blocked))
    for part in (stiction, blocked, both):
        assert 0.25 < len(part) / len(episodes) < 0.42
    lo, hi = config.severity_range
    assert all(lo <= e.severity <= hi for e in stiction + both)
    assert all(lo <= e.obstruction <= hi for e in blocked + both)
    assert abs(np.corrcoef([e.severity for e in both], [e.obstruction for e in both])[0, 1]) < 0.25
    only = SamplerConfig(p_healthy=0.0, fault_weights={"jamming": 1.0}, jam_mix={"stiction": 1.0})
    assert all(e.obstruction == 0.0 for f in only.sample(3).fault_events() for e in f.episodes)
    with pytest.raises(ValueError, match="jam_mix"):
        SamplerConfig(jam_mix={"glue": 1.0})


def test_the_sampler_draws_a_second_fault_of_another_class_during_the_first():
    """``second_fault_share``: the second fault is of another class than the first and
    begins inside one of the first's active intervals; at 0 the field stays out of the
    config's record, so frozen suites keep their hash (the behaviour guard holds that
    their draws are the old ones)."""
    from faults import CLASS_OF, group_of
    from pump_env.sampler import SamplerConfig

    both = SamplerConfig(p_healthy=0.0, second_fault_share=1.0, onset_fraction=11 / 12)
    classes = set()
    for seed in range(120):
        first, second = both.sample(seed).fault_events()
        start = min(a for a, _ in second.intervals())
        assert any(a <= start < b for a, b in first.intervals())
        assert CLASS_OF[group_of(first)] != CLASS_OF[group_of(second)]
        classes.add((CLASS_OF[group_of(first)], CLASS_OF[group_of(second)]))
    assert len(classes) >= 10  # every pairing of kinds comes up
    half = SamplerConfig(p_healthy=0.0, second_fault_share=0.5)
    counts = [len(half.sample(s).faults) for s in range(200)]
    assert 0.38 < counts.count(2) / 200 < 0.62
    first_only = SamplerConfig(p_healthy=0.0, onset_fraction=11 / 12)  # the second fault's own stream leaves the first's draw alone
    for s in range(20):
        assert both.sample(s).faults[0] == first_only.sample(s).faults[0]
    plain = SamplerConfig()
    assert "second_fault_share" not in plain.asdict() and half.asdict()["second_fault_share"] == 0.5
    only_jams = SamplerConfig(p_healthy=0.0, fault_weights={"jamming": 1.0}, second_fault_share=1.0)
    assert all(len(only_jams.sample(s).faults) == 1 for s in range(10))  # no other class to draw
    with pytest.raises(ValueError, match="second_fault_share"):
        SamplerConfig(second_fault_share=1.5)


def test_a_jam_entry_takes_its_obstruction_and_release_and_refuses_them_elsewhere():
    base = {"base": "rated", "faults": [{"kind": "jamming", "onset": 0.1, "duration": 0.5, "value": 0.0,
                                         "obstruction": 0.4, "release": 0.05}]}
    case = scenarios.from_dict(base).case()
    assert case.modulations["compensator.edge_supply.obstruction"](0.3) == 0.4
    for fault, match in (({"obstruction": 1.5}, "obstruction"), ({"release": 0.8}, "release"),
                         ({"kind": "erosion", "value": 10e-6}, "for jamming only")):
        bad = {"base": "rated", "faults": [{**base["faults"][0], **fault}]}
        with pytest.raises(ScenarioError, match=match):
            scenarios.from_dict(bad)


def test_the_readme_scenario_file_is_valid():
    """The README's example scenario file loads (a YAML 1.1 exponent such as 2.0e4 is a
    string to PyYAML, which the strict schema refuses: it once did)."""
    from tests.helpers import ROOT

    readme = (ROOT / "README.md").read_text()
    at = readme.index("name: harder-jam")
    text = readme[readme.rfind("```yaml", 0, at) + len("```yaml"):readme.index("```", at)]
    scenario = scenarios.from_dict(yaml.safe_load(text))
    assert scenario.name == "harder-jam" and len(scenario.faults) == 3
    assert scenario.case().modulations["compensator.edge_supply.obstruction"](0.8) == 0.5
