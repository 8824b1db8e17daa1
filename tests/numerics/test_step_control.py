"""The shared BDF controller: difference quotients, predictor, error constant, policy.

The closed forms of variable-step BDF1/BDF2 and Milne's constants at equal steps are
the references; the policy's rules are checked at their bounds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from swellgrow.numerics import step_control as sc


def test_order_rises_with_the_history():
    assert [sc.order_of(n, 2) for n in (1, 2, 3, 4)] == [1, 1, 2, 2]
    assert [sc.order_of(n, 3) for n in (1, 2, 3, 4, 9)] == [1, 1, 2, 3, 3]


@pytest.mark.parametrize("ratio", [0.3, 1.0, 1.7])
def test_difference_weights_are_variable_step_bdf2_in_closed_form(ratio):
    h_prev, h = 0.2, 0.2 * ratio
    times = [1.0, 1.0 + h_prev]
    a = sc.difference_weights(times, times[-1] + h, 2)
    w = h / h_prev
    closed = [(1 + 2 * w) / ((1 + w) * h), -(1 + w) / h, w * w / ((1 + w) * h)]
    assert a == pytest.approx(closed, rel=1e-13)
    assert sc.difference_weights(times, times[-1] + h, 1) == pytest.approx([1 / h, -1 / h])


def test_predictor_is_exact_for_polynomials_of_the_order():
    times = [0.0, 0.3, 0.7]
    t_new = 1.6
    for order, degree in ((1, 1), (2, 2)):
        w = sc.predictor_weights(times, t_new, order)
        nodes = np.array(times[-w.size :])
        assert np.dot(w, nodes**degree) == pytest.approx(t_new**degree, rel=1e-13)
    assert sc.predictor_weights([0.5], 0.7, 2).tolist() == [1.0]  # a start: the last state


@pytest.mark.parametrize(("order", "milne"), [(1, 1 / 3), (2, 2 / 11)])
def test_error_constant_at_equal_steps_is_milnes(order, milne):
    times = [0.0, 0.1, 0.2]
    assert sc.local_error_constant(times, 0.3, order) == pytest.approx(milne, rel=1e-13)


def test_step_policy_at_its_bounds():
    assert sc.accepted_factor(0.0, 2, 2) == sc.MAX_RATIO[2]  # no estimate: the cap
    assert sc.accepted_factor(1e-12, 1, 2) == sc.MAX_RATIO[2]
    assert sc.accepted_factor(1.0, 2, 3) == pytest.approx(sc.SAFETY)
    assert sc.rejected_factor(math.nan, 2) == sc.MIN_SHRINK  # NaN is refused, not accepted
    assert sc.rejected_factor(1e9, 1) == sc.MIN_SHRINK
    assert sc.rejected_factor(8.0, 2) == pytest.approx(sc.SAFETY / 2.0)
    assert sc.landing_time(1.0, 0.1, 1.105) == 1.105  # within 10 % of the step: land
    assert sc.landing_time(1.0, 0.1, 1.2) == pytest.approx(1.1)
    assert sc.step_floor(0.5) == sc.STEP_FLOOR
    assert sc.step_floor(-4.0) == 4.0 * sc.STEP_FLOOR


def test_predict_applies_the_predictor_weights_to_the_states():
    times = [0.0, 0.3, 0.7]
    states = [np.array([t**2, 1.0 - t]) for t in times]
    pred = sc.predict(times, states, 1.6, 2)
    np.testing.assert_allclose(pred, [1.6**2, 1.0 - 1.6], rtol=1e-13)
    start = sc.predict([0.5], [states[0]], 0.7, 2)
    assert start is not states[0] and np.array_equal(start, states[0])  # a copy
