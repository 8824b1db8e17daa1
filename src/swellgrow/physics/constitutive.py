"""Constitutive laws of the specific swelling-growth model (sections 3.6, 4.1-4.4).

Every function takes a :class:`~swellgrow.physics.kinematics.Kinematics` state and
a :class:`~swellgrow.physics.material.Material`, and is vectorised over material
points.  Units follow the material (see :mod:`swellgrow.physics.material`).

These are the tensor form of the one law :class:`swellgrow.physics.law.Law`,
evaluated with the numpy tensor namespace :data:`swellgrow.physics.ops.TENSOR` and
rescaled to the material's units; the solid energy is ``mat.solid``.

For the perfectly incompressible material (``K = inf``, appendix B) the stresses
depend on the Lagrange multiplier ``P`` of the constraint ``Je = 1``, which must
be passed; the compressible laws are recovered from the incompressible ones by
``K ln Je -> G - P`` (footnote of appendix B).  Both cases are implemented through
the single volumetric term :func:`volumetric_stress`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from swellgrow.errors import ParameterError
from swellgrow.physics.growth_laws import MOBILITY, PositivePartGrowth
from swellgrow.physics.kinematics import Kinematics
from swellgrow.physics.law import Law, mobility_law
from swellgrow.physics.material import Material
from swellgrow.physics.ops import TENSOR
from swellgrow.physics.tensors import inv, transpose

__all__ = [
    "MOBILITY_LAWS",
    "cauchy_stress",
    "chemical_potential",
    "driving_stress",
    "elastic_second_piola",
    "fg_mech",
    "fg_mix",
    "growth_driving_stress_tensor",
    "growth_rate_tensor",
    "mandel_stress",
    "mobility_swelling_factor",
    "mobility_tensor",
    "piola_stress",
    "psi_R",
    "psi_g",
    "psi_mech",
    "psi_mix",
    "volumetric_growth_rate",
    "volumetric_stress",
]


def _law(mat: Material) -> Law:
    """The dimensionless law of ``mat`` (stresses over ``G``, the rest over ``mu*``)."""
    return Law(
        chi=mat.chi,
        g=mat.G / mat.mu_star,
        k=mat.K / mat.G,
        dmu0=mat.dmu0_nis / mat.mu_star,
        alpha=mat.alpha,
        solid=mat.solid,
    )


def _q_bar(kin: Kinematics, mat: Material, P: ArrayLike | None) -> NDArray:
    return volumetric_stress(kin, mat, P) / mat.G


def _ln_jes(kin: Kinematics, mat: Material) -> NDArray:
    # K = inf: the constraint Je = 1 is built in, ln Jes = ln Js (eq:app_freeenergyspec)
    return np.log(kin.Js) if mat.incompressible else np.log(kin.Jes)


# ---------------------------------------------------------------------------
# Free energies
# ---------------------------------------------------------------------------


def psi_mech(kin: Kinematics, mat: Material) -> NDArray:
    """Mechanical free energy per unit grown reference volume (eq:freeenergyspec).

    ``G/2 (Js^(2/3) tr Ce - 3 - 2 ln Jes) + K/2 (ln Je)^2`` for the neo-Hookean
    solid; for ``K = inf`` the constrained form eq:app_freeenergyspec,
    ``G/2 (tr Ces - 3 - 2 ln Js)``.
    """
    w = mat.G * mat.solid.energy(TENSOR, kin.Ces, _ln_jes(kin, mat))
    if mat.incompressible:
        return w
    ln_je = np.log(kin.Je)
    return w + 0.5 * mat.K * ln_je**2


def psi_mix(kin: Kinematics, mat: Material) -> NDArray:
    """Flory-Huggins mixing free energy per unit grown reference volume (eq:psig_mix)."""
    return mat.mu_star * _law(mat).mixing.psi(TENSOR, np.asarray(kin.phi), mat.chi)


def psi_g(kin: Kinematics, mat: Material) -> NDArray:
    """Free energy per unit grown reference volume, mechanical plus mixing (eq:Freeenergy_g)."""
    return psi_mech(kin, mat) + psi_mix(kin, mat)


def psi_R(kin: Kinematics, mat: Material) -> NDArray:
    """Free energy per unit dry reference volume (eq:Freeenergycombined).

    ``Jg psi_g + mu_0^m (Jg - 1) + mu_0^f Jg (Js - 1)``, with the isochoric
    constraints eq:constraintcombined1 and eq:constraintgrowth_integ.  For
    ``alpha != 1`` the chemical term of the formed solid is
    ``mu_0^m Omega^m xi_R`` with ``Omega^m xi_R = Jg - 1`` as well.
    """
    return kin.Jg * psi_g(kin, mat) + mat.mu0m * (kin.Jg - 1.0) + mat.mu0f * kin.Jg * (kin.Js - 1.0)


# ---------------------------------------------------------------------------
# Stresses and chemical potential
# ---------------------------------------------------------------------------


def volumetric_stress(kin: Kinematics, mat: Material, P: ArrayLike | None = None) -> NDArray:
    """The hydrostatic term ``q`` shared by the stresses and ``mu``.

    ``q = K ln Je`` for a compressible material (eq:cauchy_stress_spec) and
    ``q = G - P`` for the perfectly incompressible one (appendix B), where ``P`` is
    the Lagrange multiplier of ``Je = 1``; ``w G - P`` for a solid whose energy has
    ``-w ln Jes`` (``SolidEnergy.ln_jes_weight``).
    """
    if mat.incompressible:
        if P is None:
            raise ParameterError(
                "the perfectly incompressible material (K = inf) needs the Lagrange multiplier P"
            )
        w = mat.solid.ln_jes_weight
        return (mat.G if w == 1.0 else w * mat.G) - np.asarray(P)
    if P is not None:
        raise ParameterError("the Lagrange multiplier P applies only to K = inf")
    return mat.K * np.log(kin.Je)


def cauchy_stress(kin: Kinematics, mat: Material, P: ArrayLike | None = None) -> NDArray:
    """Cauchy stress ``T = (G (Bes - I) + q I) / Jes`` for the neo-Hookean solid.

    eq:cauchy_stress_spec; eq:app_cauchy_stress_spec for ``K = inf``.  In general
    ``T = (G mandel_W(Bes) + q I) / Jes`` (:meth:`swellgrow.physics.law.Law.cauchy`).
    """
    return mat.G * _law(mat).cauchy(TENSOR, kin.Bes, _q_bar(kin, mat, P), kin.Jes)


def piola_stress(kin: Kinematics, mat: Material, P: ArrayLike | None = None) -> NDArray:
    """First Piola stress ``S = J T F^-T`` (eq:Piolastresseqb)."""
    T = cauchy_stress(kin, mat, P)
    return kin.J[..., None, None] * T @ transpose(inv(kin.F))


def mandel_stress(kin: Kinematics, mat: Material, P: ArrayLike | None = None) -> NDArray:
    """Mandel stress ``Mes = G (Ces - I) + q I`` (eq:cauchy_stress_spec, eq:stressdefs).

    The specialisation of ``Mes = 2 Ce d psi_g/d Ce`` (eq:energetic_constit), in general
    ``G mandel_W(Ces) + q I`` (:meth:`swellgrow.physics.law.Law.mandel`).
    """
    return mat.G * _law(mat).mandel(TENSOR, kin.Ces, _q_bar(kin, mat, P))


def elastic_second_piola(kin: Kinematics, mat: Material, P: ArrayLike | None = None) -> NDArray:
    """Elastic second Piola stress ``Te = Je Fe^-1 T Fe^-T`` (eq:stressdefs).

    By eq:Constit_energetic it equals ``(2/Js) d psi_g / d Ce`` (compressible case).
    """
    T = cauchy_stress(kin, mat, P)
    Fe_inv = inv(kin.Fe)
    return kin.Je[..., None, None] * Fe_inv @ T @ transpose(Fe_inv)


def chemical_potential(kin: Kinematics, mat: Material, P: ArrayLike | None = None) -> NDArray:
    """Chemical potential ``mu = mu_0^f + mu^mix(phi) - q phi`` (eq:mu_spec, eq:app_mu_spec)."""
    law = _law(mat)
    mu = law.chemical_potential(TENSOR, np.asarray(kin.phi), _q_bar(kin, mat, P))
    return mat.mu0f + mat.mu_star * mu


# ---------------------------------------------------------------------------
# Growth driving stresses
# ---------------------------------------------------------------------------


def fg_mix(kin: Kinematics, mat: Material) -> NDArray:
    """Mixing part of the volumetric driving stress (eq:fgmixspec, eq:fgbreakup)."""
    return mat.mu_star * _law(mat).mixing.fg(TENSOR, np.asarray(kin.phi), mat.chi)


def fg_mech(kin: Kinematics, mat: Material) -> NDArray:
    """Mechanical part of the volumetric driving stress (eq:fgmechspec, eq:app_fgmechspec).

    ``G (ln Jes - (tr Ces - 3)/6) - K/2 (ln Je)^2``; ``G (ln Js - (tr Ces - 3)/6)``
    for ``K = inf`` (neo-Hookean).  It does not depend on ``P``.  From eq:fgbreakup with
    eq:dpsigmechdJs; in general ``G fg_W(Ces) - K/2 (ln Je)^2``.
    """
    mech = mat.G * mat.solid.fg_mech(TENSOR, kin.Ces, _ln_jes(kin, mat))
    if mat.incompressible:
        return mech
    ln_je = np.log(kin.Je)
    return mech - 0.5 * mat.K * ln_je**2


def driving_stress(kin: Kinematics, mat: Material, P: ArrayLike | None = None) -> NDArray:
    """Volumetric growth driving stress ``f_g = tr(T^g) / 3`` (eq:fgtotal).

    ``f_g = Delta mu_0^nis + (alpha - 1)(mu - mu_0^f) + f_g^mix + f_g^mech``
    (eq:fg_first, appendix A eq:app_Gamma_evln2); with ``alpha = 1`` the isochoric
    ``Delta mu_0 + f_g^mix + f_g^mech``.  ``P`` is needed only for ``alpha != 1``
    with ``K = inf``.
    """
    law = _law(mat)
    # for K = inf, q = G - P enters only through mu (alpha != 1); without P it is unused
    need_q = mat.alpha != 1.0 or not mat.incompressible
    q = _q_bar(kin, mat, P) if need_q else 0.0
    # dry_safe: f_mix + (alpha - 1) mu_mix as one alpha ln(1 - phi); added separately
    # they give inf - inf = nan in the dry state phi = 1, where f_g -> -inf
    fg = law.driving_stress(
        TENSOR, kin.Ces, _ln_jes(kin, mat), np.asarray(kin.phi), q, dry_safe=True
    )
    return mat.mu_star * fg


def growth_driving_stress_tensor(
    kin: Kinematics, mat: Material, P: ArrayLike | None = None
) -> NDArray:
    """Growth driving stress tensor ``T^g`` conjugate to ``L^g`` (eq:Tg, eq:app_Tg2).

    ``T^g = Mes + (Delta mu_0^nis + (Js + alpha - 1)(mu - mu_0^f) - psi_g) I``,
    using ``mu - mu_0^f = d psi_g/d Js - Je tr(T)/3`` (eq:Constit_energetic); the
    form of eq:Fg1 before substituting ``mu``.
    """
    law = _law(mat)
    args = (kin.Ces, _ln_jes(kin, mat), np.asarray(kin.phi), _q_bar(kin, mat, P), kin.Js)
    return mat.mu_star * law.growth_stress_tensor(TENSOR, *args)


# ---------------------------------------------------------------------------
# Growth kinetics
# ---------------------------------------------------------------------------


def volumetric_growth_rate(fg: ArrayLike, k_g: float) -> NDArray:
    """Irreversible piecewise-linear growth law ``Gamma = k_g max(f_g, 0)`` (eq:volgrowthlaw).

    An admissible law in the sense of eq:vol_ev: ``Gamma f_g >= 0``
    (:class:`~swellgrow.physics.growth_laws.PositivePartGrowth`).
    """
    if not k_g >= 0:
        raise ParameterError(f"the growth constant k_g must be non-negative, got {k_g!r}")
    return k_g * PositivePartGrowth().rate(TENSOR, np.asarray(fg), 1.0)


def growth_rate_tensor(
    kin: Kinematics,
    mat: Material,
    k_g: float,
    P: ArrayLike | None = None,
    k_dev: float | None = None,
) -> NDArray:
    """Growth rate tensor ``L^g = Gamma/3 I + dev(L^g)`` (eq:Lgdecomp).

    The volumetric part follows eq:volgrowthlaw, the directionality eq:spec_gr_direc,
    ``dev(L^g) = k_dev/3 dev(Mes)``; the paper uses ``k_dev = k_g`` (the default).
    Admissible in the sense of eq:direc_ev and eq:split_grlaw2 (so eq:gr_ineq holds).
    """
    k_dev = k_g if k_dev is None else k_dev
    if not k_dev >= 0:
        raise ParameterError(f"k_dev must be non-negative, got {k_dev!r}")
    gamma = volumetric_growth_rate(driving_stress(kin, mat, P), k_g)
    law = _law(mat)
    volumetric_stress(kin, mat, P)  # checks P as Mes would; q I has no deviator
    dev_m = mat.G * mat.solid.dev_mandel(TENSOR, kin.Ces)
    return TENSOR.scaled_identity(gamma / 3.0) + law.direction.rate(TENSOR, dev_m, k_dev, 1.0)


# ---------------------------------------------------------------------------
# Diffusion
# ---------------------------------------------------------------------------

MOBILITY_LAWS = tuple(MOBILITY)


def mobility_swelling_factor(Js: ArrayLike, law: str = "one") -> NDArray:
    """Swelling dependence ``h(Js)`` of the Eulerian mobility (eq:mstardef).

    ``"one"``: ``h = 1`` (the paper's choice); ``"js_minus_1"``: ``h = Js - 1``;
    ``"js_minus_1_over_js"``: ``h = (Js - 1)/Js``
    (:data:`~swellgrow.physics.growth_laws.MOBILITY`).
    """
    return mobility_law(law).factor(np.asarray(Js))


def mobility_tensor(kin: Kinematics, m_star: float, law: str = "one") -> NDArray:
    """Referential mobility ``M_mob = h(Js) m* J C^-1`` with ``C = F^T F`` (eq:mobilityspec).

    The pull-back of the Eulerian law eq:diffusionlaw2 into eq:diffusionlaw.

    ``m* = D / mu*``; pass ``m_star = 1`` for the dimensionless mobility of
    eq:reacdiff_dimlss.
    """
    C = transpose(kin.F) @ kin.F
    h = mobility_swelling_factor(kin.Js, law)
    return (m_star * h * kin.J)[..., None, None] * inv(C)
