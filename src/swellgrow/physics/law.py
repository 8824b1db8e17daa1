"""The constitutive law of the growing body, written once (sections 3.6 and 4).

A :class:`Law` holds everything that defines the material: the solid free energy
(:mod:`swellgrow.physics.solids`), Flory-Huggins mixing (eq:psig_mix), the
dimensionless groups ``chi``, ``g = G/mu*``, ``k = K/G``, ``dmu0 = Delta mu_0^nis/mu*``,
``f_star = f_g^*/mu*``, ``alpha = Omega^f/Omega^m``, and the growth, direction and
mobility laws (:mod:`swellgrow.physics.growth_laws`).

The free energy per unit grown reference volume is (eq:Freeenergy_g)::

    psi_g = G W(Ces) + K/2 (ln Je)^2 + mu* psi_mix(phi)

and every response follows from it, written in the elastic-swelling tensor ``X = Ces``
(or ``Bes``, same invariants), ``ln Jes``, ``phi = 1/Js`` and the volumetric stress
``q = K ln(Je)/G`` (``G - P`` over ``G`` for ``K = inf``, appendix B):

* Mandel stress ``Mes/G = mandel_W(X) + q I`` (eq:energetic_constit, eq:cauchy_stress_spec);
* Cauchy stress ``T/G = (mandel_W(Bes) + q I)/Jes`` (eq:stressdefs);
* chemical potential ``(mu - mu_0^f)/mu* = mu_mix(phi) - g q phi`` (eq:mu_spec): with
  ``X = Js^(2/3) Ce`` the solid energy contributes ``tr(mandel_W)/(3 Js)`` to
  ``d psi_g/d Js`` and the same to ``Je tr(T)/3``, so it cancels from eq:Constit_energetic;
* driving stress ``f_g/mu* = dmu0 + f_mix(phi) + g (fg_W - q^2/(2k))``
  ``+ (alpha - 1)(mu - mu_0^f)/mu*`` (eq:fg_first, eq:fgbreakup, eq:app_Tg2);
* growth driving stress tensor ``T^g = Mes + (dmu0 + (Js + alpha - 1)(mu - mu_0^f) - psi_g) I``
  (eq:Fg1, eq:Tg).

The methods take an ``ops`` namespace (:mod:`swellgrow.physics.ops`): numpy tensors,
the spherical principal form (:data:`~swellgrow.physics.ops.DIAGONAL`) or UFL.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

from swellgrow.errors import ParameterError
from swellgrow.physics.growth_laws import (
    MOBILITY,
    MandelDirection,
    MobilityLaw,
    PositivePartGrowth,
)
from swellgrow.physics.mixing import MIXING, FloryHuggins
from swellgrow.physics.mooney_rivlin import MooneyRivlin
from swellgrow.physics.solids import NEO_HOOKEAN, NeoHookean, SolidEnergy

__all__ = [
    "NEO_HOOKEAN",
    "SOLIDS",
    "FloryHuggins",
    "Law",
    "free_driving_stress",
    "free_swelling_logit",
    "mobility_law",
    "solid_energy",
    "solid_takes_n",
]

#: The solid free energies by their scenario names (``[material] solid``).  A class
#: with a dataclass field ``n`` takes the scenario's ``solid_n``.
SOLIDS: dict[str, type] = {
    "neo_hookean": NeoHookean,
    "mooney_rivlin": MooneyRivlin,
}


def solid_takes_n(name: str) -> bool:
    """Whether the registered solid ``name`` has the parameter ``n`` (``solid_n``)."""
    return "n" in {f.name for f in fields(SOLIDS[name])}


def solid_energy(name: str = "neo_hookean", n: float = 0.0) -> SolidEnergy:
    """The registered solid energy ``name``, with parameter ``n`` where it takes one."""
    if name not in SOLIDS:
        raise ParameterError(f"unknown solid {name!r}; choose one of {', '.join(SOLIDS)}")
    if name == NEO_HOOKEAN.name:
        return NEO_HOOKEAN
    return SOLIDS[name](n) if solid_takes_n(name) else SOLIDS[name]()


def mobility_law(name: str) -> MobilityLaw:
    """The registered mobility law ``name`` (:data:`~swellgrow.physics.growth_laws.MOBILITY`)."""
    try:
        return MOBILITY[name]
    except KeyError:
        raise ParameterError(
            f"unknown mobility law {name!r}; choose one of {', '.join(MOBILITY)}"
        ) from None


@dataclass(frozen=True)
class Law:
    """One constitutive law: free energy, parameters and kinetics (dimensionless).

    Stresses are over ``G``, chemical potentials, energies and driving stresses over
    ``mu*``, rates over ``1/tau_g``.

    Parameters
    ----------
    chi, g, k, dmu0, f_star, alpha
        Flory-Huggins ``chi``, ``G/mu*``, ``K/G`` (``inf``: incompressible),
        ``Delta mu_0^nis/mu*``, ``f_g^*/mu*`` (eq:gammabar_dimlss), ``Omega^f/Omega^m``.
    solid
        The solid free energy (default: the paper's neo-Hookean one).
    growth, direction, mobility
        The volumetric growth, growth-direction and mobility laws.
    """

    chi: float
    g: float
    k: float = math.inf
    dmu0: float = 0.0
    f_star: float = 1.0
    alpha: float = 1.0
    solid: SolidEnergy = field(default=NEO_HOOKEAN)
    mixing: FloryHuggins = field(default=MIXING)
    growth: PositivePartGrowth = field(default=PositivePartGrowth())
    direction: MandelDirection = field(default=MandelDirection())
    mobility: MobilityLaw = field(default=MOBILITY["one"])

    def with_(self, **changes: Any) -> Law:
        """A copy with some fields replaced."""
        return replace(self, **changes)

    @property
    def incompressible(self) -> bool:
        """``K = inf`` (appendix B)."""
        return math.isinf(self.k)

    # ------------------------------------------------------------ energies
    def psi_mech(self, ops: Any, X: Any, ln_jes: Any, q: Any) -> Any:
        """``psi_mech / G = W(X) + q^2/(2k)`` (eq:freeenergyspec; ``W`` only for k = inf)."""
        w = self.solid.energy(ops, X, ln_jes)
        return w if self.incompressible else w + q * q / (2.0 * self.k)

    def psi_g(self, ops: Any, X: Any, ln_jes: Any, phi: Any, q: Any) -> Any:
        """``psi_g / mu* = g psi_mech/G + psi_mix`` (eq:Freeenergy_g)."""
        return self.g * self.psi_mech(ops, X, ln_jes, q) + self.mixing.psi(ops, phi, self.chi)

    # ------------------------------------------------------------ stresses
    def mandel(self, ops: Any, X: Any, q: Any) -> Any:
        """``Mes / G = mandel_W(Ces) + q I`` (eq:energetic_constit)."""
        return self.solid.mandel(ops, X) + ops.scaled_identity(q)

    def cauchy(self, ops: Any, B: Any, q: Any, jes: Any) -> Any:
        """``T / G = (mandel_W(Bes) + q I) / Jes`` (eq:cauchy_stress_spec)."""
        return ops.over_scalar(self.mandel(ops, B, q), jes)

    def chemical_potential(self, ops: Any, phi: Any, q: Any) -> Any:
        """``(mu - mu_0^f)/mu* = mu_mix(phi) - g q phi`` (eq:mu_spec, eq:mu_dimless)."""
        return self.mixing.mu(ops, phi, self.chi) - self.g * q * phi

    # ------------------------------------------------------------ growth
    def fg_mech(self, ops: Any, X: Any, ln_jes: Any, q: Any) -> Any:
        """``f_g^mech / G = fg_W(X) - q^2/(2k)`` (eq:fgmechspec, eq:app_fgmechspec)."""
        mech = self.solid.fg_mech(ops, X, ln_jes)
        return mech if self.incompressible else mech - q * q / (2.0 * self.k)

    def driving_stress(
        self, ops: Any, X: Any, ln_jes: Any, phi: Any, q: Any, mu: Any = None, *, dry_safe=False
    ) -> Any:
        """``f_g / mu*`` (eq:fg_first, eq:fgtotal; appendix A for ``alpha != 1``).

        ``mu``: :meth:`chemical_potential` when already known (``alpha != 1`` only).
        ``dry_safe``: for ``alpha != 1`` combine ``f_mix + (alpha - 1) mu_mix`` into one
        ``alpha ln(1 - phi)``, finite-minus-infinite free in the dry state ``phi = 1``.
        """
        a = self.alpha
        mech = self.g * self.fg_mech(ops, X, ln_jes, q)
        if a == 1.0 or not dry_safe:
            fg = self.dmu0 + self.mixing.fg(ops, phi, self.chi) + mech
            if a != 1.0:
                mu = self.chemical_potential(ops, phi, q) if mu is None else mu
                fg = fg + (a - 1.0) * mu
            return fg
        mix = self.mixing.fg_with_mu(ops, phi, self.chi, a)
        return self.dmu0 + mix + mech - (a - 1.0) * self.g * q * phi

    def growth_stress_tensor(self, ops: Any, X: Any, ln_jes: Any, phi: Any, q: Any, Js: Any) -> Any:
        """``T^g / mu* = g Mes/G + (dmu0 + (Js + alpha - 1) mu - psi_g) I`` (eq:Tg, eq:Fg1)."""
        mu = self.chemical_potential(ops, phi, q)
        scalar = self.dmu0 + (Js + self.alpha - 1.0) * mu - self.psi_g(ops, X, ln_jes, phi, q)
        return self.mandel(ops, X, q) * self.g + ops.scaled_identity(scalar)

    def growth_rate(self, ops: Any, fg: Any) -> Any:
        """``Gamma tau_g`` from ``f_g/mu*`` (eq:volgrowthlaw, eq:gammabar_dimlss)."""
        return self.growth.rate(ops, fg, self.f_star)

    def deviatoric_growth_rate(self, ops: Any, X: Any) -> Any:
        """``dev(L^g) tau_g`` (eq:spec_gr_direc, eq:devLg_dimlss)."""
        return self.direction.rate(ops, self.solid.dev_mandel(ops, X), self.g, self.f_star)

    def mobility_factor(self, Js: Any) -> Any:
        """``h(Js)`` of the mobility (eq:mstardef)."""
        return self.mobility.factor(Js)


# ---------------------------------------------------------------------------
# the free-swelling state of a law (fast diffusion, no load, Fg = I)
# ---------------------------------------------------------------------------


def free_swelling_logit(law: Law) -> float:
    """Logit ``s = ln(phi/(1 - phi))`` of the stress-free swollen state in a bath ``mu = mu_0^f``.

    Uniform ``Ces = c I`` with ``Fg = I``: ``mu = 0`` gives ``q = mu_mix/(g phi)``
    (``ln Je = q/k``) and a traction-free body ``mandel_W(c I) + q = 0`` with
    ``c = (Je/phi)^(2/3)``; the stable state is the largest root (eq:free_phi for the
    neo-Hookean solid).
    """
    import numpy as np

    from swellgrow.physics.ops import DIAGONAL, Diag
    from swellgrow.physics.uniform_logit import LogitState, largest_root_logit

    def h(s):
        x = LogitState.at(s)
        mu_mix = law.mixing.mu(DIAGONAL, x.phi, law.chi)
        q = mu_mix / (law.g * x.phi)
        ln_je = np.zeros_like(x.phi) if law.incompressible else q / law.k
        c = np.exp(2.0 / 3.0 * (ln_je - x.lnphi))
        m = law.solid.mandel(DIAGONAL, Diag(c, c)).r
        return law.g * x.phi * m + mu_mix

    s = largest_root_logit(h, 10.0)
    if s is None:  # pragma: no cover - h > 0 for phi -> 0 and -> -inf when dry
        raise ParameterError("no free-swelling state found")
    return s


def free_driving_stress(law: Law) -> float:
    """``f_g(phi_f)/mu*`` of the free-swelling state of ``law``: its ``f_g^*`` (eq:gammabar_dimlss).

    Evaluated with ``k = inf``, the convention of the closed form
    :func:`swellgrow.physics.limits.f_star`.
    """
    import numpy as np

    from swellgrow.physics.ops import DIAGONAL, Diag
    from swellgrow.physics.uniform_logit import LogitState

    law = law.with_(k=math.inf, alpha=1.0)
    x = LogitState.at(np.array([free_swelling_logit(law)]))
    c = np.exp(-2.0 / 3.0 * x.lnphi)
    q = law.mixing.mu(DIAGONAL, x.phi, law.chi) / (law.g * x.phi)
    fg = law.driving_stress(DIAGONAL, Diag(c, c), -x.lnphi, x.phi, q)
    return float(fg[0])
