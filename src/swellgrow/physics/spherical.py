"""The constitutive laws of section 4 specialised to spherical symmetry (section 5.3).

All deformation tensors are diagonal in the spherical basis, ``F = diag(lr, lt, lt)``
(eq:Fsph, eq:F_lam_connect), so the one law :class:`~swellgrow.physics.law.Law` is
evaluated here on diagonal tensors ``diag(r, t, t)`` (the namespace
:data:`~swellgrow.physics.ops.DIAGONAL`): the spherical form is derived from the same
definition as the tensor form of :mod:`swellgrow.physics.constitutive`, for any
registered solid energy.  Everything is dimensionless (stresses over ``G``, chemical
potentials and driving stresses over ``mu*``) and written with complex-safe
operations so that a solver may differentiate it by the complex-step method.

The volumetric stress ``q = K ln(Je) / G`` is carried as its own variable (the
mixed form): it stays ``O(pressure)`` as ``K/G -> inf``, where it becomes
``1 - P/G`` of the perfectly incompressible theory (appendix B; ``w - P/G`` for a
solid whose energy has ``-w ln Jes``), and the
constraint ``ln J = ln Jg + ln Js + q/(K/G)`` closes the system.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swellgrow.physics.law import Law
from swellgrow.physics.ops import DIAGONAL, Diag

__all__ = [
    "CellLaws",
    "cell_laws",
    "chemical_potential",
    "driving_stress",
    "growth_directionality",
    "growth_rate",
    "law_cells",
    "radial_mobility",
    "stresses",
    "volume_constraint",
]


def _law(chi, g, k, dmu0, f_star=1.0, alpha=1.0) -> Law:
    return Law(chi=chi, g=g, k=k, dmu0=dmu0, f_star=f_star, alpha=alpha)


def _elastic(lr, lt, lrg, ltg):
    # Ces = Bes = diag(lres^2, ltes^2, ltes^2) and Jes of the spherical state
    lres, ltes = lr / lrg, lt / ltg
    return Diag(lres * lres, ltes * ltes), lres * ltes * ltes


def stresses(lr, lt, lrg, ltg, q, *, law: Law | None = None):
    """Dimensionless Cauchy and Piola stresses ``(T_r, T_t, S_R, S_T)``.

    ``T_i = ((l_i^es)^2 - 1 + q) / Jes`` with ``l_i^es = l_i / l_i^g`` and
    ``Jes = J / Jg`` (section 5.3, eq:stress_spec_dimless) for the neo-Hookean solid:
    :meth:`Law.cauchy <swellgrow.physics.law.Law.cauchy>` on ``diag(lr, lt, lt)``;
    ``S_R = lt^2 T_r``, ``S_T = lr lt T_t`` (eq:Piola_dimless).
    """
    law = _law(0.0, 1.0, math.inf, 0.0) if law is None else law
    X, jes = _elastic(lr, lt, lrg, ltg)
    T = law.cauchy(DIAGONAL, X, q, jes)
    return T.r, T.t, lt * lt * T.r, lr * lt * T.t


def volume_constraint(lr, lt, lrg, ltg, ln_js, q, k: float):
    """Residual ``ln J - ln Jg - ln Js - q / (K/G)``; ``k = inf`` drops the last term."""
    res = np.log(lr * lt * lt) - np.log(lrg * ltg * ltg) - ln_js
    return res if np.isinf(k) else res - q / k


def chemical_potential(ln_js, q, chi: float, g: float):
    """``(mu - mu_0^f)/mu* = mu_mix(phi) - (G/mu*) q phi`` (eq:mu_dimless, eq:app_mu_spec)."""
    return _law(chi, g, math.inf, 0.0).chemical_potential(DIAGONAL, np.exp(-ln_js), q)


def driving_stress(lr, lt, lrg, ltg, ln_js, q, *, chi, g, k, dmu0, alpha=1.0):
    """Volumetric driving stress ``f_g / mu*`` (section 5.3, eq:fgbarmech).

    ``dmu0 + f_mix(phi) + g (ln Jes - q^2/(2 k) - (lres^2 + 2 ltes^2 - 3)/6)``, plus
    ``(alpha - 1)(mu - mu_0^f)/mu*`` for non-isochoric conversion (appendix A, taking
    ``mu_0^f = 0``): :meth:`Law.driving_stress <swellgrow.physics.law.Law.driving_stress>`.

    For ``alpha = 1`` the value of ``mu_0^f`` only shifts ``mu`` (section 5.3). For
    ``alpha != 1`` it does not drop out, and ``dmu0`` here is the paper's
    ``Delta mu_0^nis = Delta mu_0 + (alpha - 1) mu_0^f`` (eq:app_Tg2) over ``mu*``.
    Converting ``eta`` with the isochoric ``Delta mu_0^c`` stays valid, since
    ``mu = mu_0^f`` in the fast-diffusion limit.
    """
    law = _law(chi, g, k, dmu0, alpha=alpha)
    X, jes = _elastic(lr, lt, lrg, ltg)
    return law.driving_stress(DIAGONAL, X, np.log(jes), np.exp(-ln_js), q)


def growth_rate(fg, f_star: float):
    """``Gamma_bar = max(f_g, 0)/f_g^*`` (eq:gammabar_dimlss), complex-step safe."""
    return _law(0.0, 1.0, math.inf, 0.0, f_star).growth_rate(DIAGONAL, np.asarray(fg))


def growth_directionality(lr, lt, lrg, ltg, *, g: float, f_star: float):
    """Deviatoric growth rates ``(d ln lrg/dt, d ln ltg/dt) - Gamma/3`` (eq:growthlawspher).

    ``-2 c (ltes^2 - lres^2)`` and ``c (ltes^2 - lres^2)`` with ``c = g / (9 f*)``:
    eq:devLg_dimlss in the spherical basis (neo-Hookean solid).
    """
    X, _ = _elastic(lr, lt, lrg, ltg)
    d = _law(0.0, g, math.inf, 0.0, f_star).deviatoric_growth_rate(DIAGONAL, X)
    return d.r, d.t


@dataclass(frozen=True)
class CellLaws:
    """All constitutive quantities of a cell state at once (see :func:`cell_laws`)."""

    T_r: np.ndarray
    T_t: np.ndarray
    S_R: np.ndarray
    S_T: np.ndarray
    mu: np.ndarray
    fg: np.ndarray
    gamma: np.ndarray
    dev_r: np.ndarray
    dev_t: np.ndarray


def law_cells(law: Law, lr, lt, lrg, ltg, ln_js, q) -> CellLaws:
    """Every constitutive quantity of cell states under ``law``, in one pass.

    The law of :class:`~swellgrow.physics.law.Law` evaluated on the diagonal tensors
    ``Ces = Bes = diag(lres^2, ltes^2, ltes^2)`` (eq:Fsph), sharing ``l^es`` and
    ``phi``: the solver evaluates it for every cell at every Newton iteration.
    """
    X, jes = _elastic(lr, lt, lrg, ltg)
    phi = np.exp(-ln_js)
    mu = law.chemical_potential(DIAGONAL, phi, q)
    T = law.cauchy(DIAGONAL, X, q, jes)
    fg = law.driving_stress(DIAGONAL, X, np.log(jes), phi, q, mu)
    dev = law.deviatoric_growth_rate(DIAGONAL, X)
    gamma = law.growth_rate(DIAGONAL, fg)
    return CellLaws(T.r, T.t, lt * lt * T.r, lr * lt * T.t, mu, fg, gamma, dev.r, dev.t)


def cell_laws(lr, lt, lrg, ltg, ln_js, q, *, chi, g, k, dmu0, f_star, alpha=1.0) -> CellLaws:
    """:func:`stresses`, :func:`chemical_potential`, :func:`driving_stress`,
    :func:`growth_rate` and :func:`growth_directionality` in one pass.

    :func:`law_cells` with the neo-Hookean law of these parameters.
    """
    return law_cells(_law(chi, g, k, dmu0, f_star, alpha), lr, lt, lrg, ltg, ln_js, q)


def radial_mobility(h, lt, lr):
    """Referential radial mobility ``h(Js) lt^2 / lr`` over ``m*`` (eq:reacdiff_dimlss).

    ``h`` is :func:`swellgrow.physics.constitutive.mobility_swelling_factor`.
    """
    return h * lt**2 / lr
