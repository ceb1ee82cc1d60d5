"""Random valid scenarios: never an exception, never a silent non-physical result."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dynamics.integrator import P_HIGHEST, P_LOWEST, STATUS_TEXT
from dynamics.layout import PARAMETER_SPECS
from dynamics.simulator import NO_STEADY_STATE, simulate
from pump_env import scenarios

#: Parameters a user is likely to vary, drawn over their whole allowed range.
VARIED = ("swashplate.inertia", "load_circuit.volume", "piston_bank.timing_offset_1",
          "compensator.spring.stiffness", "rate_piston.stiffness", "leakage.slipper.film",
          "case.volume", "relief.spring.stiffness")


@st.composite
def scenario_dicts(draw):
    opening = draw(st.floats(0.0, 1.0))
    data = {"duration": 0.3, "output_rate": 250.0,
            "load_opening": draw(st.sampled_from([
                {"kind": "constant", "value": opening},
                {"kind": "step", "at": 0.1, "before": opening, "after": draw(st.floats(0.0, 1.0))}])),
            "speed": {"kind": "constant", "value": draw(st.floats(300.0, 700.0))},
            "oil_temperature": {"kind": "constant", "value": draw(st.floats(-40.0, 135.0))}}
    names = draw(st.lists(st.sampled_from(VARIED), max_size=2, unique=True))
    data["parameters"] = {n: draw(st.floats(PARAMETER_SPECS[n].low, PARAMETER_SPECS[n].high)) for n in names}
    return data


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario_dicts())
def test_random_valid_scenarios_run_or_fail_with_a_status(data):
    tr = simulate(scenarios.from_dict(data).case())
    if not data["parameters"]:
        assert tr.ok, (tr.status, data)  # the default pump at any flow, speed and oil temperature
    if tr.ok:
        for name in ("p_out", "p_control", "p_case", "p_annulus"):
            assert np.all(np.isfinite(tr[name])) and np.all((tr[name] >= P_LOWEST) & (tr[name] <= P_HIGHEST))
    else:  # a failure is one of the documented statuses, never an arbitrary string
        assert tr.status in set(STATUS_TEXT.values()) | {NO_STEADY_STATE}


def test_the_fuzzed_cases_that_went_non_physical_now_start_at_a_physical_equilibrium():
    """Two scenarios found by fuzzing: one started at a non-physical root (p_control
    -47 464 bar, flagged ok), one ran to 1e11 bar before the step size collapsed."""
    cases = [{"duration": 0.4, "output_rate": 250, "load_opening": {"kind": "constant", "value": 0.6161428506697104},
              "speed": {"kind": "constant", "value": 522.0284906728584},
              "parameters": {"swashplate.inertia": 0.0005710379797765314}},
             {"duration": 0.4, "parameters": {"piston_bank.timing_offset_1": 0.158, "load_circuit.volume": 3.3e-6}}]
    for data in cases:
        tr = simulate(scenarios.from_dict(data).case())
        assert tr.ok, tr.status
        assert 150e5 < tr["p_out"][0] < 170e5 and 0.0 < tr["p_control"][0] < 150e5 and 1e5 < tr["p_case"][0] < 3e5


def test_a_state_outside_the_physical_domain_is_a_status_not_a_result():
    import dynamics.integrator as integ
    from dynamics.compiled import compiled_model
    from dynamics.layout import S, parameter_vector

    y = np.zeros(len(S))
    p = parameter_vector({})
    y[S.swashplate_angle] = 0.2
    physical = compiled_model().physical
    assert physical(y, p)
    y[S.case_pressure] = -3e5  # below full vacuum
    assert not physical(y, p)
    y[S.case_pressure] = 2e5
    y[S.swashplate_angle] = 1.0  # far past the full-stroke stop
    assert not physical(y, p)
    assert integ.STATUS_TEXT[integ.NON_PHYSICAL].startswith("state left the physical domain")
