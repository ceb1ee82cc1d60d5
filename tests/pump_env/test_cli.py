"""The command line: simulate writes every contract signal, errors are clear, nothing is
overwritten by a run that fails validation."""

import numpy as np
import pytest

from pump_env.cli import main

CONTRACT = ("t", "speed", "p_out", "p_control", "p_case", "x_spool", "v_spool", "swash_angle",
            "q_out", "q_load", "q_relief", "q_case", "torque", "load_opening")


def test_simulate_writes_npz_and_plot(tmp_path, capsys):
    npz, png = tmp_path / "jam.npz", tmp_path / "jam.png"
    assert main(["simulate", "jam-at-closure", "--out", str(npz), "--plot", str(png)]) == 0
    data = np.load(npz, allow_pickle=False)
    for name in CONTRACT:
        assert name in data.files, name
        assert data[name].shape == data["t"].shape
        assert np.all(np.isfinite(data[name]))
    assert data["t"][-1] == pytest.approx(1.5)
    assert png.stat().st_size > 10_000
    out = capsys.readouterr().out
    assert "relief valve open" in out and "bar" in out


def test_a_moving_inlet_pressure_is_plotted_with_the_inlet_panels(tmp_path):
    from pump_env import scenarios
    from pump_env.cli import _panels_for
    from pump_env.plotting import INLET_PANELS, PAPER_PANELS, SWEEP_PANELS

    assert _panels_for(scenarios.builtin("low-inlet")) is INLET_PANELS
    assert _panels_for(scenarios.builtin("paper-jamming")) is PAPER_PANELS
    assert _panels_for(scenarios.builtin("paper-erosion-new")) is SWEEP_PANELS
    held = scenarios.from_dict({"base": "rated", "inlet_pressure": {"kind": "constant", "value": 2e5}})
    assert _panels_for(held) is INLET_PANELS  # a boosted inlet, held: still not the reservoir's
    png = tmp_path / "inlet.png"
    assert main(["simulate", "low-inlet", "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000


def test_bad_scenario_is_rejected_before_anything_is_written(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: rated\nduration: -2\n")
    npz = tmp_path / "keep.npz"
    npz.write_bytes(b"precious")
    with pytest.raises(SystemExit, match="field 'duration'"):
        main(["simulate", str(bad), "--out", str(npz)])
    assert npz.read_bytes() == b"precious"


def test_scenarios_and_architecture(tmp_path, capsys):
    assert main(["scenarios"]) == 0
    listing = capsys.readouterr().out
    assert "paper-jamming " in listing and "rated " in listing
    png = tmp_path / "arch.png"
    assert main(["architecture", "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "[compensator] Compensator" in text and "bonds:" in text
    assert png.stat().st_size > 10_000


@pytest.mark.slow
def test_figures_and_demo_write_the_papers_figures(tmp_path, capsys):
    assert main(["figures", "--out", str(tmp_path / "f")]) == 0
    names = sorted(p.name for p in (tmp_path / "f").iterdir())
    assert names == ["figure13-jamming.png", "figure14-erosion.png", "figure15-erosion-zoom.png"]
    assert main(["demo", "--out", str(tmp_path / "d"), "--no-baselines"]) == 0
    out = capsys.readouterr().out
    assert "Rated point" in out and "160.00 bar" in out and "27.170 L/min" in out
    assert len(list((tmp_path / "d").glob("figure1*.png"))) == 3


@pytest.mark.slow
def test_the_examples_take_help_and_write_only_into_their_out_folder(tmp_path, monkeypatch, capsys):
    from tests.helpers import load_script

    monkeypatch.chdir(tmp_path)
    for script in ("examples/paper_jamming.py", "examples/random_policy.py"):
        with pytest.raises(SystemExit) as done:
            load_script(script).main(["--help"])
        assert done.value.code == 0 and "--out" in capsys.readouterr().out
    jam = load_script("examples/paper_jamming.py").main(["--out", "figs"])
    policy = load_script("examples/random_policy.py").main(["--out", "figs"], sampler={"duration": 2.0})
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == sorted(p.name for p in [jam] + policy)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs"]


def test_architecture_lists_the_piston_fidelity_graph(capsys):
    assert main(["architecture", "--pistons", "7"]) == 0
    text = capsys.readouterr().out
    assert "[piston_7] PistonChamber" in text and "[piston_8]" not in text
    assert "piston_3.outlet" in text and "1-junction barrel" in text
    with pytest.raises(SystemExit, match=r"--pistons: pistons = 4: allowed 5 \.\. 13"):
        main(["architecture", "--pistons", "4"])


@pytest.mark.slow
def test_the_wear_spectra_figure_shows_one_worn_slippers_shaft_line(tmp_path):
    """What the figure draws: a line at the shaft frequency f (76.7 Hz) in the outlet
    pressure and the case drain of one worn slipper, ten times above the same growth
    spread over the nine slippers, and the pumping line 2N·f in every bank."""
    import numpy as np

    from pump_env.figures import PISTONS, _WEAR, wear_spectra, wear_spectra_data

    freq, spectra = wear_spectra_data(seconds=0.2)
    one, uniform, healthy = (spectra[tag] for tag, _ in _WEAR)
    shaft = 4600.0 / 60.0

    def line(amplitude, f):
        return amplitude[np.abs(freq - f) <= 5.0].max()  # 5 Hz bins over 0.2 s

    for name in ("p_out", "q_case"):
        assert line(one[name], shaft) > 10.0 * line(uniform[name], shaft), name
        assert line(one[name], shaft) > 10.0 * line(healthy[name], shaft), name
    for name in ("p_out", "q_case"):  # the pumping line: the same in every bank, far above the floor
        pumping = [line(bank[name], 2 * PISTONS * shaft) for bank in (one, uniform, healthy)]
        assert max(pumping) < 1.2 * min(pumping), name
        assert min(pumping) > 100.0 * np.median(healthy[name]), name
    path = wear_spectra(tmp_path, seconds=0.05)
    assert path.name == "wear-spectra-piston.png" and path.stat().st_size > 10_000
