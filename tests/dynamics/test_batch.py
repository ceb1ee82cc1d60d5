"""Member i of a batch gives the same bits as the same pump simulated alone."""

import numpy as np
import pytest

from dynamics import signals as sg
from dynamics.simulator import simulate, simulate_batch
from pump_env import scenarios

pytestmark = pytest.mark.slow


def _cases():
    jam = scenarios.builtin("paper-jamming").case()
    healthy = scenarios.builtin("paper-jamming-healthy").case()
    worn = scenarios.builtin("paper-jamming").case()
    worn.parameters["leakage.slipper.film"] = 12e-6
    worn.modulations["compensator.friction.breakaway"] = sg.window(0.4, 0.3, 10.0)
    return [jam, healthy, worn, jam]


def test_batch_members_equal_single_runs_bit_for_bit():
    cases = _cases()
    batch = simulate_batch(cases)
    for case, member in zip(cases, batch):
        alone = simulate(case)
        assert member.steps == alone.steps
        for name, values in alone.signals.items():
            assert np.array_equal(values, member.signals[name], equal_nan=True), name
    # different pumps really differ, identical ones are identical
    assert not np.array_equal(batch[0]["p_out"], batch[2]["p_out"])
    assert np.array_equal(batch[0]["p_out"], batch[3]["p_out"])
