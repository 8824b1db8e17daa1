"""Numerical building blocks: banded complex-step Jacobians, meshes, BDF2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.numerics.bdf import BDF2, BDFOptions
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


def _integrate_linear_dae(options):
    """y' = -y + z, 0 = z - cos(t) (index 1); exact y = (cos t + sin t)/2 + c e^-t."""

    def F(t, x, xdot):
        y, z = x[..., 0], x[..., 1]
        out = np.empty(np.broadcast_shapes(x.shape, xdot.shape), np.result_type(x, xdot))
        out[..., 0] = xdot[..., 0] + y - z
        out[..., 1] = z - np.cos(t)
        return out

    solver = BDF2(F, 2, np.array([True, False]), 1, 1, options)
    rec = {}
    solver.integrate(
        0.0,
        np.array([1.0, 1.0]),
        5.0,
        np.array([2.0, 5.0]),
        record=lambda t, x: rec.__setitem__(t, x.copy()),
    )
    exact = (math.cos(5) + math.sin(5)) / 2 + 0.5 * math.exp(-5)
    return abs(rec[5.0][0] - exact), solver.stats


def test_bdf2_fixed_step_is_second_order():
    errors = [_integrate_linear_dae(BDFOptions(fixed_step=h))[0] for h in (0.04, 0.02, 0.01)]
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:], strict=False)]
    assert orders == pytest.approx([2.0, 2.0], abs=0.15)


def test_bdf2_adaptive_meets_its_tolerance_and_reports_statistics():
    loose, s1 = _integrate_linear_dae(BDFOptions(rtol=1e-4, atol=1e-6))
    tight, s2 = _integrate_linear_dae(BDFOptions(rtol=1e-7, atol=1e-9))
    assert tight < loose < 1e-3
    assert tight < 1e-5
    assert s2.steps > s1.steps > 0
    assert s1.jacobians >= 1 and s1.newton_iterations >= s1.steps


def test_bdf2_failure_is_a_convergence_error_with_the_time():
    def F(t, x, xdot):
        out = xdot - 1.0 + 0.0 * x
        return out if t < 0.5 else out * np.nan

    solver = BDF2(F, 1, np.array([True]), 0, 0, BDFOptions(fixed_step=0.1))
    with pytest.raises(ConvergenceError) as exc:
        solver.integrate(0.0, np.zeros(1), 1.0, np.array([1.0]), record=lambda t, x: None)
    assert exc.value.time == pytest.approx(0.5)
