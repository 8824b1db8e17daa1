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

import numpy as np

from swellgrow.physics.mixing import fg_mix_bar, mu_mix_bar


def stresses(lr, lt, lrg, ltg, q):
    """Dimensionless Cauchy and Piola stresses ``(T_r, T_t, S_R, S_T)``.

    ``T_i = ((l_i^es)^2 - 1 + q) / Jes`` with ``l_i^es = l_i / l_i^g`` and
    ``Jes = J / Jg`` (section 5.3, eq:stress_spec_dimless); ``S_R = lt^2 T_r``,
    ``S_T = lr lt T_t`` (eq:Piola_dimless).
    """
    lres, ltes = lr / lrg, lt / ltg
    jes = lres * ltes * ltes
    tr = (lres * lres - 1.0 + q) / jes
    tt = (ltes * ltes - 1.0 + q) / jes
    return tr, tt, lt * lt * tr, lr * lt * tt


def volume_constraint(lr, lt, lrg, ltg, ln_js, q, k: float):
    """Residual ``ln J - ln Jg - ln Js - q / (K/G)``; ``k = inf`` drops the last term."""
    res = np.log(lr * lt * lt) - np.log(lrg * ltg * ltg) - ln_js
    return res if np.isinf(k) else res - q / k


def chemical_potential(ln_js, q, chi: float, g: float):
    """``(mu - mu_0^f)/mu* = mu_mix(phi) - (G/mu*) q phi`` (eq:mu_dimless, eq:app_mu_spec)."""
    phi = np.exp(-ln_js)
    return mu_mix_bar(phi, chi) - g * q * phi


def driving_stress(lr, lt, lrg, ltg, ln_js, q, *, chi, g, k, dmu0, alpha=1.0):
    """Volumetric driving stress ``f_g / mu*`` (section 5.3, eq:fgbarmech).

    ``dmu0 + f_mix(phi) + g (ln Jes - q^2/(2 k) - (lres^2 + 2 ltes^2 - 3)/6)``, plus
    ``(alpha - 1)(mu - mu_0^f)/mu*`` for non-isochoric conversion (appendix A, taking
    ``mu_0^f = 0``).
    """
    lres, ltes = lr / lrg, lt / ltg
    phi = np.exp(-ln_js)
    ln_jes = np.log(lres * ltes * ltes)
    mech = ln_jes - (lres * lres + 2.0 * ltes * ltes - 3.0) / 6.0
    if not np.isinf(k):
        mech = mech - q * q / (2.0 * k)
    fg = dmu0 + fg_mix_bar(phi, chi) + g * mech
    if alpha != 1.0:
        fg = fg + (alpha - 1.0) * chemical_potential(ln_js, q, chi, g)
    return fg


def growth_rate(fg, f_star: float):
    """``Gamma_bar = max(f_g, 0)/f_g^*`` (eq:gammabar_dimlss), complex-step safe."""
    fg = np.asarray(fg)
    return np.where(np.real(fg) > 0, fg, 0.0 * fg) / f_star


def growth_directionality(lr, lt, lrg, ltg, *, g: float, f_star: float):
    """Deviatoric growth rates ``(d ln lrg/dt, d ln ltg/dt) - Gamma/3`` (eq:growthlawspher).

    ``-2 c (ltes^2 - lres^2)`` and ``c (ltes^2 - lres^2)`` with ``c = g / (9 f*)``:
    eq:devLg_dimlss in the spherical basis.
    """
    lres, ltes = lr / lrg, lt / ltg
    d = (g / (9.0 * f_star)) * (ltes * ltes - lres * lres)
    return -2.0 * d, d


def mobility_factor(ln_js, law: str):
    """Swelling dependence ``h(Js)`` of the mobility (eq:mstardef), complex-safe."""
    if law == "one":
        return np.ones_like(ln_js)
    js = np.exp(ln_js)
    if law == "js_minus_1":
        return js - 1.0
    if law == "js_minus_1_over_js":
        return (js - 1.0) / js
    raise ValueError(f"unknown mobility law {law!r}")
