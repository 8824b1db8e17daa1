"""Consistent states of the spherical discretisation: the algebraic equations solved.

:class:`swellgrow.models.spherical.SphericalDriver` starts its run, and re-starts it at
a shell's burst, from a state that satisfies the algebraic equations (mechanics and, for
equilibrated diffusion, the diffusion-consumption equation) with the growth state held:
:func:`consistent_state`, from the uniform equilibrium of :func:`uniform_guess`.  The
discretisations it solves on the way (:func:`with_eps`, :func:`initialising`) are new
objects: the run's own is never modified.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from swellgrow.errors import ConvergenceError
from swellgrow.numerics import spherical_fv as fv
from swellgrow.numerics.bdf import BDF
from swellgrow.physics import limits as L
from swellgrow.physics.mixing import mu_mix_bar

__all__ = ["consistent_state", "initialising", "uniform_guess", "with_eps"]


def with_eps(model: fv.SphericalFV, eps: float) -> fv.SphericalFV:
    """The discretisation of ``model`` with ``tau_d/tau_g = eps``: a new one, ``model`` kept.

    The consumption continuation of :func:`consistent_state` solves a sequence of such
    problems; building each keeps the run's discretisation untouched (its parameters
    are those of the scenario throughout).
    """
    other = fv.SphericalFV(dataclasses.replace(model.p, eps=eps), model.mesh, model.pressure)
    other.mu_init, other.initialising = model.mu_init, model.initialising
    return other


def initialising(model: fv.SphericalFV, mu_init: float) -> fv.SphericalFV:
    """The discretisation of the initial transient state: ``mu = mu_init`` in every cell.

    A separate object, so that the run's discretisation never carries the flag.
    """
    other = fv.SphericalFV(model.p, model.mesh, model.pressure)
    other.mu_init, other.initialising = mu_init, True
    return other


def consistent_state(
    model: fv.SphericalFV,
    bdf: BDF,
    x_guess: np.ndarray,
    t: float,
    fixed: np.ndarray,
    depth: int = 0,
    *,
    reuse_jacobian: bool = False,
    hold_swelling: bool = False,
) -> np.ndarray:
    """Solve the algebraic equations at time ``t`` with the growth state ``fixed`` held.

    If Newton fails from ``x_guess``, the consumption is switched on gradually
    (continuation in ``tau_d/tau_g`` from the uniform fast-diffusion state, on
    discretisations built for each value: ``model`` is not modified).
    ``reuse_jacobian`` keeps the solver's last factorisation as a start (for many
    nearby solves, as in the benchmark of the paper's explicit scheme).
    ``hold_swelling`` also keeps ``ln Js`` (a differential state of the transient
    diffusion equation, continuous in time) and solves mechanics alone.
    """
    ia, ib = slice(fv.A, None, fv.NVAR), slice(fv.B, None, fv.NVAR)
    i_s, i_q = slice(fv.S, None, fv.NVAR), slice(fv.Q, None, fv.NVAR)

    def fun(x):
        out = model.residual(t, x, np.zeros_like(x))
        out[..., ia] = x[..., ia] - fixed[ia]
        out[..., ib] = x[..., ib] - fixed[ib]
        if hold_swelling:
            out[..., i_q] = x[..., i_s] - fixed[i_s]
        return out

    if not reuse_jacobian:
        bdf.invalidate()
    try:
        return bdf.solve_newton(fun, x_guess, t)
    except ConvergenceError:
        eps = model.p.eps
        if depth >= 12 or eps == 0.0:
            raise
    x_half = consistent_state(
        with_eps(model, 0.5 * eps), bdf, x_guess, t, fixed, depth + 1, hold_swelling=hold_swelling
    )
    bdf.invalidate()
    return bdf.solve_newton(fun, x_half, t)


def uniform_guess(model: fv.SphericalFV, p: fv.SphericalParameters, pb: float = 0.0) -> np.ndarray:
    """The uniform incompressible equilibrium at pressure ``pb`` with ``Fg = I``.

    ``phi_eq(pb)`` (eq:eqb_sol_incomp) and the volumetric stress ``q`` that puts
    ``mu = 0`` there; a starting point for :func:`consistent_state`.
    """
    phi0 = L.phi_eq(pb, p.chi, p.g)
    return model.uniform_state(1.0 / phi0, float(mu_mix_bar(phi0, p.chi)) / (p.g * phi0))
