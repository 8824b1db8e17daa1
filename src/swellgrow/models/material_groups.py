"""The material groups every model needs, checked once (section 5.1-5.2 definitions)."""

from __future__ import annotations

from swellgrow.errors import GrowthInfeasibleError
from swellgrow.physics import limits as L
from swellgrow.scenario.schema import MaterialSpec


def growth_groups(m: MaterialSpec) -> dict[str, float]:
    """``chi, G_over_mustar, K_over_G, dmu0_bar, eta, f_star`` of a scenario's material.

    Raises :class:`GrowthInfeasibleError` for ``eta >= 1`` (growth never feasible) and
    when free growth is itself arrested (``f_g(phi_f) <= 0``), where the growth law,
    normalised by ``f_g^* = f_g(phi_f)`` (eq:gammabar_dimlss), is undefined.
    """
    g, chi = m.G_over_mustar, m.chi
    dmu0, eta = L.conversion_energy(chi, g, eta=m.eta, dmu0_bar=m.dmu0_bar)
    if eta >= 1:
        raise GrowthInfeasibleError(
            f"material: eta = {eta:.6g} >= 1, growth is never feasible for chi = {chi:g}"
        )
    fstar = L.f_star(chi, dmu0, g)
    if not fstar > 0:
        raise GrowthInfeasibleError(
            f"material: free growth is arrested for chi = {chi:g}, eta = {eta:.6g} (f_g(phi_f) "
            f"= {fstar:.3g} <= 0, P_h <= 0), so the growth law normalised by f_g(phi_f) "
            "is undefined"
        )
    return dict(chi=chi, G_over_mustar=g, K_over_G=m.K_over_G, dmu0_bar=dmu0, eta=eta, f_star=fstar)
