"""Dimensionless groups of the theory from physical parameters (section 4.5).

Input parameters are SI: pascal for moduli and energies per volume, kelvin,
cubic metres per molecule, m^2/s, metres and seconds.  The groups are

* ``mu* = k_B T / omega^f`` (eq:psig_mix), the characteristic chemical potential;
* ``G/mu*`` and ``K/G``;
* ``Delta mu_0/mu*`` and the conversion energy ratio ``eta`` (section 5.1), using
  the exact critical conversion energy of eq:exact_uniform;
* ``tau_d = R0^2 / D`` (eq:charac1 with ``L* = R0``) and ``tau_g/tau_d``;
* ``f_g^* = f_g^inf(phi_f)`` and the growth constant ``k_g = 1/(tau_g mu* f_g^*)``
  (eq:charac2), so that either ``tau_g`` or ``k_g`` may be given.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass

from swellgrow.errors import ParameterError
from swellgrow.physics import limits

__all__ = [
    "BOLTZMANN",
    "GROUP_INPUTS",
    "DimensionlessGroups",
    "dimensionless_groups",
    "groups_from_values",
    "mu_star",
]

#: Boltzmann constant, J/K (exact in the 2019 SI).
BOLTZMANN = 1.380649e-23


def _positive(name: str, value: float, *, allow_inf: bool = False) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool) and not math.isnan(value)
    if not ok or value <= 0 or (math.isinf(value) and not allow_inf):
        raise ParameterError(f"{name} must be a positive number, got {value!r}")
    return float(value)


def mu_star(temperature: float, omega_f: float) -> float:
    """``mu* = k_B T / omega^f`` in Pa, from T in K and the molecular volume in m^3."""
    return BOLTZMANN * _positive("temperature", temperature) / _positive("omega_f", omega_f)


@dataclass(frozen=True)
class DimensionlessGroups:
    """Groups derived from physical parameters; ``None`` where an input was not given.

    Attributes (units): ``mu_star`` (Pa), ``G_over_mustar``, ``K_over_G``, ``chi``,
    ``dmu0_bar``, ``eta`` (dimensionless), ``dmu0`` (Pa), ``f_star``
    (dimensionless), ``tau_d`` and ``tau_g`` (s), ``tau_g_over_tau_d``,
    ``k_g`` (1/(Pa s)).
    """

    mu_star: float
    G_over_mustar: float
    K_over_G: float
    chi: float
    dmu0: float
    dmu0_bar: float
    eta: float
    f_star: float
    tau_d: float | None = None
    tau_g: float | None = None
    tau_g_over_tau_d: float | None = None
    k_g: float | None = None

    def as_dict(self) -> dict[str, float | None]:
        return asdict(self)


def _representable(name: str, value: float, inputs: str) -> None:
    """Refuse a derived scale that over- or underflowed double precision.

    A zero or infinite time scale from finite inputs is round-off, not physics: for
    the limits themselves the scenario keys take ``"inf"`` explicitly.
    """
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(
            f"{name} = {value:g} is not representable in double precision ({inputs}); "
            "for infinitely fast diffusion give tau_g_over_tau_d = 'inf' instead"
            if "tau_d" in name
            else f"{name} = {value:g} is not representable in double precision ({inputs})"
        )


def dimensionless_groups(
    *,
    G: float,
    K: float,
    temperature: float,
    omega_f: float,
    chi: float,
    dmu0: float | None = None,
    eta: float | None = None,
    D: float | None = None,
    R0: float | None = None,
    tau_g: float | None = None,
    k_g: float | None = None,
) -> DimensionlessGroups:
    """Compute the dimensionless groups of section 4.5 from SI parameters.

    Exactly one of ``dmu0`` (Pa) and ``eta`` must be given, at most one of
    ``tau_g`` (s) and ``k_g`` (1/(Pa s)).  ``D`` (m^2/s) and ``R0`` (m) give
    ``tau_d``; with a growth time scale they give ``tau_g/tau_d``.  ``K = inf`` is
    the perfectly incompressible material.
    """
    ms = mu_star(temperature, omega_f)
    g = _positive("G", G) / ms
    k = _positive("K", K, allow_inf=True) / G
    if (dmu0 is None) == (eta is None):
        raise ParameterError("give exactly one of dmu0 and eta")
    if dmu0 is not None:
        dmu0_bar, eta_val = limits.conversion_energy(chi, g, dmu0_bar=dmu0 / ms)
    else:
        dmu0_bar, eta_val = limits.conversion_energy(chi, g, eta=eta)
    fstar = limits.f_star(chi, dmu0_bar, g)
    if tau_g is not None and k_g is not None:
        raise ParameterError("give at most one of tau_g and k_g")
    if k_g is not None:
        if not fstar > 0:
            raise ParameterError(
                "k_g cannot be converted to tau_g: f_g^* <= 0 (free growth arrested)"
            )
        tau_g = 1.0 / (_positive("k_g", k_g) * ms * fstar)
    elif tau_g is not None:
        tau_g = _positive("tau_g", tau_g)
        k_g = 1.0 / (tau_g * ms * fstar) if fstar > 0 else None
    tau_d = None
    if (D is None) != (R0 is None):
        raise ParameterError("tau_d = R0^2/D needs both D and R0")
    if D is not None:
        R0, D = _positive("R0", R0), _positive("D", D)
        tau_d = R0 / D * R0  # R0^2 alone underflows first
        _representable("tau_d = R0^2/D", tau_d, f"R0 = {R0:g} m, D = {D:g} m^2/s")
    ratio = tau_g / tau_d if (tau_g is not None and tau_d is not None) else None
    if ratio is not None:
        _representable("tau_g/tau_d", ratio, f"tau_g = {tau_g:g} s, tau_d = {tau_d:g} s")
    if tau_g is not None:
        _representable("tau_g", tau_g, f"k_g = {k_g:g} 1/(Pa s)" if k_g else "")
    return DimensionlessGroups(
        mu_star=ms,
        G_over_mustar=g,
        K_over_G=k,
        chi=float(chi),
        dmu0=dmu0_bar * ms,
        dmu0_bar=dmu0_bar,
        eta=eta_val,
        f_star=fstar,
        tau_d=tau_d,
        tau_g=tau_g,
        tau_g_over_tau_d=ratio,
        k_g=k_g,
    )


#: Keys of a parameter set (SI values) that :func:`dimensionless_groups` takes.
GROUP_INPUTS = ("G", "K", "temperature", "omega_f", "chi", "dmu0", "eta", "D", "R0", "tau_g", "k_g")


def groups_from_values(values: Mapping[str, float], **overrides: float) -> DimensionlessGroups:
    """:func:`dimensionless_groups` of a mapping of SI values, e.g. ``ParameterSet.values()``.

    Only the keys of :data:`GROUP_INPUTS` are used; ``overrides`` replace or add
    values (``K=math.inf`` for a perfectly incompressible body).  A missing ``K``
    means ``inf``.
    """
    kw = {k: float(v) for k, v in values.items() if k in GROUP_INPUTS}
    kw.update(overrides)
    kw.setdefault("K", math.inf)
    return dimensionless_groups(**kw)
