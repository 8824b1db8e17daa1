"""The thresholds of a body in hydrostatic tension against independent computations.

* Ball's cavity relation ``T/mu = 5/2 - 2/lambda_a - 1/(2 lambda_a^4)`` against the radial
  equilibrium of an unbounded incompressible neo-Hookean body integrated by quadrature;
  its limit ``5/2`` (the cavitation estimate);
* the pointwise positivity threshold ``T = 2 mu`` against the second variation of the
  neo-Hookean energy, by finite differences of the energy itself, in a prestretched state;
* the units: ``mu = G/lambda`` for a network stretched by ``lambda``;
* where the spherical run's centre passes the estimate is tested with tumor case A in
  tests/physics/test_surface_instability.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from swellgrow.models.stability_check import cavitation_time, central_cavitation_margin
from swellgrow.physics import cavitation as cv


def _quadrature_cavity_tension(lam_a: float) -> float:
    """``int_a^inf 2 (sigma_tt - sigma_rr)/r dr / mu`` for a void of initial radius 1."""
    a = lam_a

    def integrand(r: float) -> float:
        lam = r / np.cbrt(r**3 - a**3 + 1.0)  # hoop stretch r/R, incompressible
        return 2.0 * (lam**2 - lam**-4) / r

    near, _ = quad(integrand, a, 10.0 * a, epsabs=1e-13, epsrel=1e-13, limit=200)
    far, _ = quad(integrand, 10.0 * a, np.inf, epsabs=1e-13, epsrel=1e-13, limit=200)
    return near + far


@pytest.mark.parametrize("lam_a", [1.0, 1.2, 2.0, 5.0, 30.0])
def test_ball_cavity_relation_is_the_radial_equilibrium(lam_a):
    assert cv.cavity_tension(lam_a) == pytest.approx(_quadrature_cavity_tension(lam_a), abs=1e-9)


def test_the_cavity_tension_rises_to_the_cavitation_estimate():
    values = [cv.cavity_tension(lam) for lam in (1.0, 2.0, 10.0, 1e3)]
    assert values[0] == 0.0 and np.all(np.diff(values) > 0)
    assert cv.CAVITATION_TENSION - values[-1] == pytest.approx(2e-3, rel=1e-6)
    assert cv.cavitation_tension(1.0) == cv.CAVITATION_TENSION == 2.5


def _second_variation(L: np.ndarray, lam: float, tension: float, eps: float = 1e-4) -> float:
    """``d^2/de^2`` of ``W(F)/J0 - p (J - J0)/J0`` at ``F = (I + e L) lam I``, per unit ``G``.

    ``W = (G/2)(tr F F^T - 3)``; ``p`` is the pressure of the incompressible solid that
    carries the Cauchy tension ``T`` in the state ``lam I``: ``T = G/lam - p``.
    """
    J0 = lam**3
    p = 1.0 / lam - tension

    def energy(e: float) -> float:
        F = (np.eye(3) + e * L) * lam
        return (0.5 * (np.trace(F @ F.T) - 3.0) - p * (np.linalg.det(F) - J0)) / J0

    return (energy(eps) - 2.0 * energy(0.0) + energy(-eps)) / eps**2


@pytest.mark.parametrize("lam", [1.0, 1.6, 1.94])
def test_the_pointwise_energy_of_an_isochoric_increment_turns_at_twice_mu(lam):
    S = np.diag([1.0, -1.0, 0.0])  # symmetric, traceless: the softening increment
    W = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # skew: stiffens
    mu = cv.current_shear_modulus(lam)
    assert mu == pytest.approx(1.0 / lam, rel=1e-15)
    # the closed form (2 mu - T)|S|^2 + T |W|^2 of the module docstring
    for T in (0.3 * mu, 1.7 * mu, 2.4 * mu):
        assert _second_variation(S, lam, T) == pytest.approx((2 * mu - T) * 2.0, abs=1e-6)
        assert _second_variation(W, lam, T) == pytest.approx(T * 2.0, abs=1e-6)
    T_zero = brentq(lambda T: _second_variation(S, lam, T), 0.1 * mu, 4.0 * mu, xtol=1e-12)
    assert T_zero == pytest.approx(cv.isochoric_positivity_tension(lam), rel=1e-6)
    # cavitation comes after the pointwise turn
    assert cv.cavitation_tension(lam) / cv.isochoric_positivity_tension(lam) == 1.25


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_bad_stretches_are_refused(bad):
    with pytest.raises(ValueError, match="network_stretch"):
        cv.cavitation_tension(bad)


@pytest.mark.parametrize("bad", [0.5, math.nan])
def test_bad_void_stretches_are_refused(bad):
    with pytest.raises(ValueError, match="void_stretch"):
        cv.cavity_tension(bad)


def test_the_central_margin_and_its_first_passage():
    """A centre whose tension rises linearly through 5 mu/2, and one that never reaches it.

    The radial and hoop stresses differ (the mean ``(T_r + 2 T_theta)/3`` is the tension)
    and the network stretch has an elastic part ``Je != 1``."""
    t = np.array([0.0, 1.0, 2.0, 3.0])
    je, js = 1.2, 2.0
    lam = (je * js) ** (1.0 / 3.0)
    tension = np.array([0.0, 1.0, 2.0, 3.0]) * cv.cavitation_tension(lam) / 2.2
    n = len(t)
    profiles = {  # T_r = T - 2 d, T_theta = T + d: their mean is T
        "T_r": np.tile((tension - 0.2)[:, None], (1, 3)),
        "T_theta": np.tile((tension + 0.1)[:, None], (1, 3)),
        "Je": np.full((n, 3), je),
        "Js": np.full((n, 3), js),
    }
    margin = central_cavitation_margin(profiles)
    np.testing.assert_allclose(margin, 1.0 - np.array([0.0, 1.0, 2.0, 3.0]) / 2.2, rtol=1e-14)
    assert cavitation_time(t, margin) == pytest.approx(2.2, rel=1e-14)
    assert cavitation_time(t, np.array([1.0, 0.5, 0.2, 0.1])) is None
