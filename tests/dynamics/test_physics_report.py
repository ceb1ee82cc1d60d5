"""The physics report's measures (benchmarks/physics_report.py) read what they claim to."""

import numpy as np
import pytest

from tests.helpers import load_script


@pytest.fixture(scope="module")
def report():
    return load_script("benchmarks/physics_report.py")


def test_revolution_means_average_whole_periods_only(report):
    t = np.arange(0.0, 1.0, 1e-4)
    means_t, means = report.revolution_means(t, 3.0 + np.sin(2 * np.pi * t / 0.1), 0.1)
    assert means.size == 9  # the last, partial period is left out
    np.testing.assert_allclose(means, 3.0, atol=1e-12)
    np.testing.assert_allclose(means_t, 0.05 + 0.1 * np.arange(9))
    _, ramp = report.revolution_means(t, t, 0.1)
    np.testing.assert_allclose(ramp, 0.05 + 0.1 * np.arange(9) - 0.5e-4, atol=1e-12)


def test_ripple_reads_each_line_and_the_peak_to_peak(report):
    rate, f = 50_000.0, 690.0
    t = np.arange(0.0, 0.2, 1.0 / rate)
    x = 160e5 + 0.5e5 * np.sin(2 * np.pi * f * t) + 0.1e5 * np.sin(2 * np.pi * 2 * f * t + 1.0)
    r = report.ripple(x, rate, f)
    assert r["mean"] == pytest.approx(160e5, rel=1e-6)
    np.testing.assert_allclose(r["lines"][:2], [0.5e5, 0.1e5], rtol=0.03)
    assert r["lines"][2] < 0.01e5
    assert r["peak_to_peak"] == pytest.approx(np.ptp(x))


def test_powers_are_the_steady_parts_means(report):
    class Run:
        t = np.linspace(0.0, 1.0, 11)
        signals = {"p_out": np.full(11, 160e5), "q_out": np.full(11, 27.17e-3 / 60), "torque": np.r_[[0.0] * 5, [17.0] * 6],
                   "speed": np.full(11, 481.7)}

        def __getitem__(self, name):
            return self.signals[name]

    hydraulic, shaft = report.powers(Run(), 0.5)
    assert hydraulic == pytest.approx(160e5 * 27.17e-3 / 60)
    assert shaft == pytest.approx(17.0 * 481.7)  # the start-up (zero torque) left out


def test_reversals_and_open_time_count_what_they_say(report):
    assert report.reversals(np.array([0.0, 1.0, 2.0, 2.0, 1.0, 3.0])) == 2  # a flat step is no reversal
    assert report.reversals(np.linspace(0.0, 1.0, 50)) == 0
    ripple = np.array([0.0, 1.0, 0.9, 1.0, 0.95, 3.0, 0.0, 0.05, 0.0])  # small wiggles do not count
    assert report.reversals(ripple, band=0.2) == 1 and report.reversals(ripple) == 7

    class Run:
        t = np.linspace(0.0, 1.0, 1001)
        q = np.where((t >= 0.2) & (t < 0.25), 1e-4, 0.0)

        def __getitem__(self, name):
            return {"q_relief": self.q}[name]

    assert report.open_time(Run()) == pytest.approx(0.05, abs=2e-3)


def test_the_committed_report_is_of_todays_model():
    """benchmarks/results/physics.json is re-measured with every model version bump
    (``python benchmarks/physics_report.py``, under a minute)."""
    import json

    from pump_env.versions import MODEL_VERSION
    from tests.helpers import ROOT

    result = json.loads((ROOT / "benchmarks" / "results" / "physics.json").read_text())
    assert result["model_version"] == MODEL_VERSION
    assert result["rated_point"]["outlet_pressure_pa"] == pytest.approx(160e5, abs=0.01e5)


def test_the_benchmark_pages_look_alikes_quote_the_committed_report():
    """docs/benchmark.md's look-alikes section quotes the committed physics report: every
    number in it is in the report's summary (or is a temperature, a stroke or a count the
    section names itself)."""
    import json
    import re

    from tests.helpers import ROOT, load_script, quotes

    report = load_script("benchmarks/physics_report.py")
    result = json.loads((ROOT / "benchmarks" / "results" / "physics.json").read_text())
    summary = "\n".join(report.summary(result))
    page = (ROOT / "docs" / "benchmark.md").read_text()
    start = page.index("## Look-alikes")
    section = page[start:page.index("\n## ", start + 3)]
    quoted = re.findall(r"\d+\.\d+", section)
    assert len(quoted) >= 10
    for number in quoted:
        assert quotes(number, summary), number


def test_the_readme_losses_paragraph_quotes_the_committed_report():
    import json
    import re

    from tests.helpers import ROOT, load_script, quotes

    report = load_script("benchmarks/physics_report.py")
    summary = "\n".join(report.summary(json.loads((ROOT / "benchmarks" / "results" / "physics.json").read_text())))
    readme = (ROOT / "README.md").read_text()
    start = readme.index("Losses and damping, from named sources")
    paragraph = readme[start:readme.index("\n\n", start)]
    quoted = re.findall(r"\d+\.\d+", paragraph)
    assert len(quoted) >= 12
    for number in quoted:
        assert quotes(number, summary) or number == "3.9", number  # 3.9 cm^3: the area times lever below
    # the control pressure's swing is the quasi-static reaction to a piston crossing a dead centre
    from dynamics.layout import PARAMETER_SPECS as P
    import math
    force = 0.25 * math.pi * P["piston_bank.piston_diameter"].default ** 2 * 160e5
    lever = 0.25 * math.pi * P["stroking_piston.diameter"].default ** 2 * P["stroking_piston.lever"].default
    assert lever * 1e6 == pytest.approx(3.9, abs=0.05)
    assert force * P["piston_bank.pitch_radius"].default / lever == pytest.approx(51e5, rel=0.03)


def test_the_readme_inlet_paragraph_quotes_the_committed_report():
    import json
    import re

    from tests.helpers import ROOT, load_script, quotes

    report = load_script("benchmarks/physics_report.py")
    summary = "\n".join(report.summary(json.loads((ROOT / "benchmarks" / "results" / "physics.json").read_text())))
    readme = " ".join((ROOT / "README.md").read_text().split())
    start = readme.index("Inlet and cavitation (")
    paragraph = readme[start:readme.index("Verification (", start)]
    quoted = re.findall(r"\d+\.\d+", paragraph)
    assert len(quoted) >= 10
    for number in quoted:
        # 0.6 bar and 85 %: the low-inlet scenario's own definition
        assert quotes(number, summary) or number == "0.6", number
