"""Material parameters of the growing body.

A :class:`Material` holds the parameters of the specific constitutive model of
section 4 of the paper (eq:freeenergyspec, eq:psig_mix, eq:volgrowthlaw).  All
stress-like quantities (``G``, ``K``, ``mu_star``, ``dmu0``, ``mu0f``) must be
given in one consistent unit: pascal when the material is built from physical
parameters, or units of ``mu*`` when it is built with :meth:`Material.dimensionless`
(then ``mu_star == 1`` and every stress, energy density and chemical potential
returned by :mod:`swellgrow.physics.constitutive` is the barred quantity of
section 4.5 of the paper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from swellgrow.errors import ParameterError
from swellgrow.physics.solids import NEO_HOOKEAN, SolidEnergy

__all__ = ["Material"]


def _check_finite(name: str, value: float) -> None:
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        raise ParameterError(f"{name} must be a finite number, got {value!r}")


@dataclass(frozen=True)
class Material:
    """Parameters of the swelling-growing solid.

    Parameters
    ----------
    G
        Linear shear modulus of the dry solid (eq:freeenergyspec).
    K
        Bulk modulus of the dry solid; ``math.inf`` selects the perfectly
        incompressible theory of appendix B (eq:app_freeenergyspec), whose
        stresses need the Lagrange multiplier ``P``.
    mu_star
        Characteristic chemical potential ``k_B T / omega^f`` (eq:psig_mix).
    chi
        Flory-Huggins interaction parameter (dimensionless).
    dmu0
        Conversion energy ``Delta mu_0 = mu_0^f - mu_0^m`` per unit referential
        volume (eq:Tg).
    mu0f
        Reference chemical potential of the diffusing species.  It shifts ``mu``
        only, except for non-isochoric conversion (``alpha != 1``).
    alpha
        Ratio ``Omega^f / Omega^m`` of referential specific volumes (appendix A,
        eq:app_Tg2); ``1`` is the isochoric conversion used in the paper.
    solid
        The solid free energy (:data:`swellgrow.physics.law.SOLIDS`); the paper's
        neo-Hookean one by default.
    """

    G: float
    K: float
    mu_star: float
    chi: float
    dmu0: float
    mu0f: float = 0.0
    alpha: float = 1.0
    solid: SolidEnergy = field(default=NEO_HOOKEAN)

    def __post_init__(self) -> None:
        for name in ("G", "mu_star", "chi", "dmu0", "mu0f", "alpha"):
            _check_finite(name, getattr(self, name))
        if self.G <= 0:
            raise ParameterError(f"G must be positive, got {self.G!r}")
        if self.mu_star <= 0:
            raise ParameterError(f"mu_star must be positive, got {self.mu_star!r}")
        if self.alpha <= 0:
            raise ParameterError(f"alpha must be positive, got {self.alpha!r}")
        if not isinstance(self.K, int | float) or isinstance(self.K, bool) or math.isnan(self.K):
            raise ParameterError(f"K must be a number or inf, got {self.K!r}")
        if self.K <= 0:
            raise ParameterError(f"K must be positive (or inf), got {self.K!r}")

    @property
    def incompressible(self) -> bool:
        """True for the perfectly incompressible theory (``K = inf``, appendix B)."""
        return math.isinf(self.K)

    @property
    def mu0m(self) -> float:
        """Reference chemical potential of the solid, ``mu_0^f - Delta mu_0``."""
        return self.mu0f - self.dmu0

    @property
    def dmu0_nis(self) -> float:
        """Non-isochoric conversion energy ``Delta mu_0 + mu_0^f (alpha - 1)`` (eq:app_Tg2)."""
        return self.dmu0 + self.mu0f * (self.alpha - 1.0)

    @classmethod
    def dimensionless(
        cls,
        *,
        G_over_mustar: float,
        K_over_G: float,
        chi: float,
        dmu0_bar: float,
        mu0f_bar: float = 0.0,
        alpha: float = 1.0,
    ) -> Material:
        """Material in units of ``mu*`` (section 4.5): ``mu_star = 1``, ``G = G/mu*``."""
        _check_finite("G_over_mustar", G_over_mustar)
        return cls(
            G=G_over_mustar,
            K=G_over_mustar * K_over_G,
            mu_star=1.0,
            chi=chi,
            dmu0=dmu0_bar,
            mu0f=mu0f_bar,
            alpha=alpha,
        )
