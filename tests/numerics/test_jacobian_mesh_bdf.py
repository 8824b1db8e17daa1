"""Numerical building blocks: banded complex-step Jacobians, meshes, BDF."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.numerics import step_control
from swellgrow.numerics.bdf import BDF, BDFOptions, IntegratorState
from swellgrow.numerics.jacobian import banded_jacobian, dense_from_banded
from swellgrow.numerics.mesh import RadialMesh


def banded_test_function(lower, upper, n, seed):
    rng = np.random.default_rng(seed)
    coef = rng.normal(size=(n, lower + upper + 1))

    def fun(x):
        out = np.zeros(np.broadcast_shapes(x.shape), dtype=x.dtype)
        for i in range(n):
            for k, j in enumerate(range(i - lower, i + upper + 1)):
                if 0 <= j < n:
                    out[..., i] += coef[i, k] * np.sin(x[..., j]) * x[..., i] ** 2
        return out

    def exact(x):
        J = np.zeros((n, n))
        for i in range(n):
            for k, j in enumerate(range(i - lower, i + upper + 1)):
                if 0 <= j < n:
                    J[i, j] += coef[i, k] * np.cos(x[j]) * x[i] ** 2
                    J[i, i] += coef[i, k] * np.sin(x[j]) * 2 * x[i]
        return J

    return fun, exact


@pytest.mark.parametrize(("lower", "upper", "n"), [(9, 6, 40), (2, 3, 11), (0, 0, 5), (4, 1, 7)])
@pytest.mark.parametrize("batched", [False, True])
def test_banded_complex_step_jacobian_is_exact(lower, upper, n, batched):
    fun, exact = banded_test_function(lower, upper, n, seed=n)
    x = np.random.default_rng(1).uniform(0.5, 2.0, size=n)  # generic: no structural zeros
    ab = banded_jacobian(fun, x, lower, upper, batched=batched)
    J = dense_from_banded(ab, lower, upper)
    assert np.max(np.abs(J - exact(x))) <= 1e-13 * np.max(np.abs(exact(x)))


def test_meshes():
    m = RadialMesh.graded(50, 100.0)
    assert m.nodes[0] == 0 and m.nodes[-1] == 1
    assert np.all(np.diff(m.nodes) > 0)
    assert m.h[0] / m.h[-1] == pytest.approx(100.0, rel=1e-12)
    assert np.sum(m.volume) == pytest.approx(1 / 3, rel=1e-14)
    u = RadialMesh.uniform(10)
    assert np.allclose(u.h, 0.1)
    for bad in (1, 2.5):
        with pytest.raises(ParameterError):
            RadialMesh.uniform(bad)
    with pytest.raises(ParameterError):
        RadialMesh.graded(10, 0.5)


def _linear_dae(t, x, xdot):
    """y' = -y + z, 0 = z - cos(t) (index 1); exact y = (cos t + sin t)/2 + c e^-t."""
    y, z = x[..., 0], x[..., 1]
    out = np.empty(np.broadcast_shapes(x.shape, xdot.shape), np.result_type(x, xdot))
    out[..., 0] = xdot[..., 0] + y - z
    out[..., 1] = z - np.cos(t)
    return out


def _exact(t):
    return np.array([(math.cos(t) + math.sin(t)) / 2 + 0.5 * math.exp(-t), math.cos(t)])


def _integrate_linear_dae(options, resume=None, t0=0.0):
    solver = BDF(_linear_dae, 2, np.array([True, False]), 1, 1, options)
    rec = {}
    solver.integrate(
        t0,
        _exact(t0),
        5.0,
        np.array([2.0, 5.0]),
        record=lambda t, x: rec.__setitem__(t, x.copy()),
        start=None if resume is None else IntegratorState.from_dict(resume, 2),
    )
    return abs(rec[5.0][0] - _exact(5.0)[0]), solver.stats


def test_bdf2_fixed_step_is_second_order():
    errors = [
        _integrate_linear_dae(BDFOptions(order=2, fixed_step=h))[0] for h in (0.04, 0.02, 0.01)
    ]
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:], strict=False)]
    assert orders == pytest.approx([2.0, 2.0], abs=0.15)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_bdf_from_an_exact_history_has_its_order(order):
    # started from exact past values, no lower-order start-up step limits the order
    def errors_for(h):
        ts = [k * h for k in range(order + 1)]
        resume = dict(
            hist_t=ts,
            hist_x=[_exact(t) for t in ts],
            h=h,
            stats=dict(steps=0),
        )
        opts = BDFOptions(order=order, fixed_step=h, rtol=1e-12, atol=1e-12)
        return _integrate_linear_dae(opts, resume=resume)[0]

    errors = [errors_for(h) for h in (0.04, 0.02, 0.01)]
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:], strict=False)]
    assert orders == pytest.approx([order, order], abs=0.15)


def test_error_constants_of_milnes_device_at_constant_steps():
    # corrector error over (corrector - predictor): C/(1 + C) with the BDF error constants
    # C = 1/2, 2/9, 3/22 of BDF1-3 and a predictor error of exactly one h^(k+1) y^(k+1)
    for k, c in ((1, 1 / 2), (2, 2 / 9), (3, 3 / 22)):
        past = -np.arange(k + 1, 0, -1, dtype=float)  # oldest first, in steps
        corrector = np.concatenate([[0.0], past[::-1][:k]])
        assert step_control.error_constant(corrector, past) == pytest.approx(c / (1 + c), rel=1e-13)


def test_bdf_difference_quotients_are_exact_for_polynomials_of_their_order():
    nodes = np.array([0.0, -0.7, -1.9, -2.4])  # variable steps
    for k in (1, 2, 3):
        a = step_control.derivative_weights(nodes[: k + 1])
        for p in range(k + 1):
            assert np.dot(a, nodes[: k + 1] ** p) == pytest.approx(p * 0.0 ** max(p - 1, 0))


@pytest.mark.parametrize("order", [2, 3])
def test_bdf_adaptive_meets_its_tolerance_and_reports_statistics(order):
    loose, s1 = _integrate_linear_dae(BDFOptions(order=order, rtol=1e-4, atol=1e-6))
    tight, s2 = _integrate_linear_dae(BDFOptions(order=order, rtol=1e-7, atol=1e-9))
    assert tight < loose < 1e-3
    assert tight < 1e-5
    assert s2.steps > s1.steps > 0
    assert s1.jacobians >= 1 and s1.newton_iterations >= 1


def test_bdf3_takes_fewer_steps_than_bdf2_at_a_tight_tolerance():
    opts = dict(rtol=1e-8, atol=1e-10)
    e2, s2 = _integrate_linear_dae(BDFOptions(order=2, **opts))
    e3, s3 = _integrate_linear_dae(BDFOptions(order=3, **opts))
    assert s3.steps < 0.5 * s2.steps
    assert e3 < 1e-6 and e2 < 1e-6


def test_bdf_rejects_an_unsupported_order():
    with pytest.raises(ValueError, match="order"):
        BDF(_linear_dae, 2, np.array([True, False]), 1, 1, BDFOptions(order=4))


def test_bdf2_failure_is_a_convergence_error_with_the_time():
    def F(t, x, xdot):
        out = xdot - 1.0 + 0.0 * x
        return out if t < 0.5 else out * np.nan

    solver = BDF(F, 1, np.array([True]), 0, 0, BDFOptions(fixed_step=0.1))
    with pytest.raises(ConvergenceError) as exc:
        solver.integrate(0.0, np.zeros(1), 1.0, np.array([1.0]), record=lambda t, x: None)
    assert exc.value.time == pytest.approx(0.5)


def _cubic_through(x0, f0, df0, x1, f1, df1, curvature=0.0):
    """A scalar residual with given values and slopes at x0 and x1 (and curvature at x1)."""
    # f(y) = f1 + df1 y + curvature y^2 + c3 y^3 + c4 y^4 with y = x - x1
    y0 = x0 - x1
    a = np.array([[y0**3, y0**4], [3 * y0**2, 4 * y0**3]])
    b = np.array([f0 - f1 - df1 * y0 - curvature * y0**2, df0 - df1 - 2 * curvature * y0])
    c3, c4 = np.linalg.solve(a, b)

    def f(x):
        y = x - x1
        return f1 + df1 * y + curvature * y**2 + c3 * y**3 + c4 * y**4

    def df(x):
        y = x - x1
        return np.reshape(df1 + 2 * curvature * y + 3 * c3 * y**2 + 4 * c4 * y**3, (1, 1))

    return f, df


def _newton(f, df, x0):
    solver = BDF(lambda t, x, xd: x, 1, np.array([False]), 0, 0, BDFOptions())
    return solver.solve_newton(f, np.array([x0]), 0.0, jacobian=df)


def test_newton_does_not_trust_an_old_contraction_rate_after_a_failure():
    # a full step from x = 1 lands at x = 2 (good contraction); there the curvature is
    # huge and f has no root nearby: Newton must fail, not stop on the old rate
    f, df = _cubic_through(1.0, -1.0, 1.0, 2.0, 1e-3, -100.0, curvature=1e7)
    assert np.min(f(np.linspace(1.99, 2.01, 20001))) > 0  # no root near 2
    with pytest.raises(ConvergenceError):
        _newton(f, df, 1.0)


def test_newton_uses_the_rate_estimate_only_for_small_corrections():
    # one tiny contraction sample must not accept a correction 100x the tolerance
    f, df = _cubic_through(1.0, -1.0, 1.0, 2.0, 1e-4, -1.0)
    x = _newton(f, df, 1.0)[0]
    root = brentq(f, 1.999, 2.001)
    weight = 1.0 / (BDFOptions().atol + BDFOptions().rtol * abs(x))
    assert abs(x - root) * weight < 1e-1  # the old test stopped at about 99


def test_a_blow_up_raises_a_convergence_error_near_its_time():
    # y' = y^2, y(0) = 1 blows up at t = 1: the step must not creep towards it forever
    solver = BDF(
        lambda t, x, xd: xd - x * x, 1, np.array([True]), 0, 0, BDFOptions(order=3, rtol=1e-6)
    )
    with pytest.raises(ConvergenceError) as exc:
        solver.integrate(0.0, np.ones(1), 2.0, np.array([2.0]), record=lambda t, x: None)
    assert exc.value.time == pytest.approx(1.0, abs=1e-3)
    assert solver.stats.steps + solver.stats.rejected_steps < 10_000
