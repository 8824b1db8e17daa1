"""The constitutive laws of section 4 specialised to spherical symmetry (section 5.3).

All deformation tensors are diagonal in the spherical basis, ``F = diag(lr, lt, lt)``
(eq:Fsph, eq:F_lam_connect), so the tensorial laws of
:mod:`swellgrow.physics.constitutive` reduce to functions of principal stretches.
Everything is dimensionless (stresses over ``G``, chemical potentials and driving
stresses over ``mu*``) and written with complex-safe operations so that a solver
may differentiate it by the complex-step method.

The volumetric stress ``q = K ln(Je) / G`` is carried as its own variable (the
mixed form): it stays ``O(pressure)`` as ``K/G -> inf``, where it becomes
``1 - P/G`` of the perfectly incompressible theory (appendix B), and the
constraint ``ln J = ln Jg + ln Js + q/(K/G)`` closes the system.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swellgrow.physics.mixing import fg_mix_bar, mu_mix_bar


def _stresses_es(lres, ltes, lr, lt, q):
    jes = lres * ltes * ltes
    tr = (lres * lres - 1.0 + q) / jes
    tt = (ltes * ltes - 1.0 + q) / jes
    return tr, tt, lt * lt * tr, lr * lt * tt


def stresses(lr, lt, lrg, ltg, q):
    """Dimensionless Cauchy and Piola stresses ``(T_r, T_t, S_R, S_T)``.

    ``T_i = ((l_i^es)^2 - 1 + q) / Jes`` with ``l_i^es = l_i / l_i^g`` and
    ``Jes = J / Jg`` (section 5.3, eq:stress_spec_dimless); ``S_R = lt^2 T_r``,
    ``S_T = lr lt T_t`` (eq:Piola_dimless).
    """
    return _stresses_es(lr / lrg, lt / ltg, lr, lt, q)


def volume_constraint(lr, lt, lrg, ltg, ln_js, q, k: float):
    """Residual ``ln J - ln Jg - ln Js - q / (K/G)``; ``k = inf`` drops the last term."""
    res = np.log(lr * lt * lt) - np.log(lrg * ltg * ltg) - ln_js
    return res if np.isinf(k) else res - q / k


def _mu(phi, q, chi: float, g: float):
    return mu_mix_bar(phi, chi) - g * q * phi


def chemical_potential(ln_js, q, chi: float, g: float):
    """``(mu - mu_0^f)/mu* = mu_mix(phi) - (G/mu*) q phi`` (eq:mu_dimless, eq:app_mu_spec)."""
    return _mu(np.exp(-ln_js), q, chi, g)


def _fg_es(lres, ltes, phi, q, mu, *, chi, g, k, dmu0, alpha):
    ln_jes = np.log(lres * ltes * ltes)
    mech = ln_jes - (lres * lres + 2.0 * ltes * ltes - 3.0) / 6.0
    if not np.isinf(k):
        mech = mech - q * q / (2.0 * k)
    fg = dmu0 + fg_mix_bar(phi, chi) + g * mech
    if alpha != 1.0:
        fg = fg + (alpha - 1.0) * mu
    return fg


def driving_stress(lr, lt, lrg, ltg, ln_js, q, *, chi, g, k, dmu0, alpha=1.0):
    """Volumetric driving stress ``f_g / mu*`` (section 5.3, eq:fgbarmech).

    ``dmu0 + f_mix(phi) + g (ln Jes - q^2/(2 k) - (lres^2 + 2 ltes^2 - 3)/6)``, plus
    ``(alpha - 1)(mu - mu_0^f)/mu*`` for non-isochoric conversion (appendix A, taking
    ``mu_0^f = 0``).

    For ``alpha = 1`` the value of ``mu_0^f`` only shifts ``mu`` (section 5.3). For
    ``alpha != 1`` it does not drop out, and ``dmu0`` here is the paper's
    ``Delta mu_0^nis = Delta mu_0 + (alpha - 1) mu_0^f`` (eq:app_Tg2) over ``mu*``.
    Converting ``eta`` with the isochoric ``Delta mu_0^c`` stays valid, since
    ``mu = mu_0^f`` in the fast-diffusion limit.
    """
    phi = np.exp(-ln_js)
    mu = _mu(phi, q, chi, g) if alpha != 1.0 else None
    return _fg_es(lr / lrg, lt / ltg, phi, q, mu, chi=chi, g=g, k=k, dmu0=dmu0, alpha=alpha)


def growth_rate(fg, f_star: float):
    """``Gamma_bar = max(f_g, 0)/f_g^*`` (eq:gammabar_dimlss), complex-step safe."""
    fg = np.asarray(fg)
    return np.where(np.real(fg) > 0, fg, 0.0 * fg) / f_star


def _dev_es(lres, ltes, g: float, f_star: float):
    d = (g / (9.0 * f_star)) * (ltes * ltes - lres * lres)
    return -2.0 * d, d


def growth_directionality(lr, lt, lrg, ltg, *, g: float, f_star: float):
    """Deviatoric growth rates ``(d ln lrg/dt, d ln ltg/dt) - Gamma/3`` (eq:growthlawspher).

    ``-2 c (ltes^2 - lres^2)`` and ``c (ltes^2 - lres^2)`` with ``c = g / (9 f*)``:
    eq:devLg_dimlss in the spherical basis.
    """
    return _dev_es(lr / lrg, lt / ltg, g, f_star)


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


def cell_laws(lr, lt, lrg, ltg, ln_js, q, *, chi, g, k, dmu0, f_star, alpha=1.0) -> CellLaws:
    """:func:`stresses`, :func:`chemical_potential`, :func:`driving_stress`,
    :func:`growth_rate` and :func:`growth_directionality` in one pass.

    The same laws, sharing ``l^es`` and ``phi``: the solver evaluates them for every
    cell at every Newton iteration.
    """
    lres, ltes = lr / lrg, lt / ltg
    phi = np.exp(-ln_js)
    mu = _mu(phi, q, chi, g)
    tr, tt, sr, st = _stresses_es(lres, ltes, lr, lt, q)
    fg = _fg_es(lres, ltes, phi, q, mu, chi=chi, g=g, k=k, dmu0=dmu0, alpha=alpha)
    dev_r, dev_t = _dev_es(lres, ltes, g, f_star)
    return CellLaws(tr, tt, sr, st, mu, fg, growth_rate(fg, f_star), dev_r, dev_t)


def radial_mobility(h, lt, lr):
    """Referential radial mobility ``h(Js) lt^2 / lr`` over ``m*`` (eq:reacdiff_dimlss).

    ``h`` is :func:`swellgrow.physics.constitutive.mobility_swelling_factor`.
    """
    return h * lt**2 / lr
