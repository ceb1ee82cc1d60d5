"""Piecewise-linear signals: evaluation at steps and addition."""

import numpy as np

from dynamics import signals as sg


def test_sum_keeps_every_step_and_kink_exactly():
    a = sg.window(1.0, 2.0, 5.0)                     # 0, 5 on [1, 3), 0
    b = sg.ramp(0.0, 4.0, 0.0, 4.0) + sg.step(3.0, 0.0, 1.0)
    c = a + b
    t = np.array([0.0, 0.5, 1.0, 2.0, 3.0, 3.5, 4.0, 9.0])
    assert np.allclose(c(t), a(t) + b(t))
    assert c.times.count(1.0) == 2 and c.times.count(3.0) == 2   # steps stay steps
    assert c.times.count(0.0) == 1 and c.times.count(4.0) == 1   # kinks stay single points
    i = c.times.index(3.0)
    assert c.values[i] == 5.0 + 3.0 and c.values[i + 1] == 0.0 + 3.0 + 1.0  # left, right limits
    cancel = sg.step(2.0, 0.0, 1.0) + sg.step(2.0, 1.0, 0.0)    # opposite steps cancel
    assert cancel.times == (2.0,) and cancel.values == (1.0,)
    assert (sg.constant(2.0) + sg.constant(3.0)).values == (5.0,)
