"""Closed-form and semi-analytic limits of fast diffusion (sections 5.1, 5.2, appendix B.1).

Two limits are covered:

* ``G/mu* -> 0`` (section 5.1): the volumetric driving stress depends on the
  swelling only, ``f_g = Delta mu_0 + f_g^mix(phi)`` (eq:fgbar_zero), which gives
  closed forms for its maximum (eq:maxfg) and the critical conversion energy
  (eq:maxcost).
* Uniform swelling-growth under a uniform pressure with infinitely fast diffusion
  (``tau_g/tau_d -> inf``, section 5.2): the equilibrium solid fraction under a
  pressure (eq:eqb_sol_incomp, or the compressible pair above it), the exact
  driving stress ``f_g^inf`` (eq:exact_fg), the exact critical conversion energy
  and solid fraction (eq:exact_uniform), the free state (eq:free_phi), the
  homeostatic pressure (eq:Th_sol) and the growth rate at a pressure.

All quantities are dimensionless: ``phi`` the solid volume fraction, ``g = G/mu*``,
``dmu0_bar = Delta mu_0 / mu*``, ``pb = P_b / G`` and ``k = K/G`` (``inf`` for the
perfectly incompressible limit), ``eta = dmu0_bar / dmu0_bar^c``.

Numerical note.  Roots are sought in the logit ``s = ln(phi / (1 - phi))``
(:mod:`swellgrow.physics.uniform_logit`, whose relations and roots this module
re-exports) so that both a highly swollen solid (``phi -> 0``) and a nearly dry one
(``phi -> 1``, very favourable conversion energies ``eta -> -inf`` or very large
pressures) are resolved to round-off.  The arguments are checked by
:mod:`swellgrow.physics.limit_checks` (:data:`CHI_RANGE`, :data:`K_MIN`).

Arrays.  Every closed form below takes numpy arrays (or lists) for its parameters
and broadcasts them against each other with numpy's rules:
``phi_crit(np.array([0.55, 0.6]), dmu0, g)`` is an array of two values, and
:func:`fast_diffusion_limits` then returns one record whose fields are arrays of the
broadcast shape.  Scalars in give a ``float`` out, as before.  An element that is out
of range raises the scalar call's error, prefixed by the function, the element's index
in the broadcast shape and its values.  The logit helpers (``*_logit``) take arrays
too (see :mod:`swellgrow.physics.uniform_logit`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, astuple, dataclass

import numpy as np
from numpy.typing import ArrayLike

from swellgrow.errors import GrowthInfeasibleError, ParameterError
from swellgrow.physics.growth_laws import PositivePartGrowth
from swellgrow.physics.limit_checks import (
    CHI_RANGE,
    INF,
    K_MIN,
    as_scalar,
    broadcasts,
    check_chi,
    check_dmu0,
    check_g,
    check_k,
    check_pb,
    check_phi,
    is_array,
    is_real,
)
from swellgrow.physics.mixing import MIXING, fg_mix_bar
from swellgrow.physics.ops import TENSOR
from swellgrow.physics.special import expit
from swellgrow.physics.uniform_logit import (
    LogitState,
    critical_energy,
    equilibrium_residual_logit,
    fg_uniform_logit,
    infeasible_error,
    largest_root_logit,
    ln_je_logit,
    phi_crit_logit,
    phi_eq_logit,
    pressure_logit,
)

__all__ = [
    "CHI_RANGE",
    "INF",
    "K_MIN",
    "FastDiffusionLimits",
    "LogitState",
    "conversion_energy",
    "dmu0_crit",
    "elastic_volume_ratio_eq",
    "equilibrium_residual_logit",
    "f_star",
    "fast_diffusion_limits",
    "fg_bar_inf",
    "fg_bar_uniform",
    "fg_bar_zero",
    "fg_uniform_logit",
    "growth_rate",
    "js_max",
    "largest_root_logit",
    "ln_je_logit",
    "max_fg_mix",
    "p_homeostatic",
    "phi_crit",
    "phi_crit_logit",
    "phi_eq",
    "phi_eq_logit",
    "phi_free",
    "pressure_eq",
    "pressure_logit",
]

_GROWTH = PositivePartGrowth()  # the volumetric growth law of the paper


# ---------------------------------------------------------------------------
# section 5.1: the G/mu* -> 0 limit
# ---------------------------------------------------------------------------


@broadcasts("chi", "dmu0_bar", vectorised=("phi",))
def fg_bar_zero(phi: ArrayLike, chi: ArrayLike, dmu0_bar: ArrayLike) -> np.ndarray:
    """Driving stress in the limit ``G/mu* -> 0``: ``dmu0_bar + f_g^mix(phi)`` (eq:fgbar_zero).

    ``-inf`` in the dry state ``phi = 1``.
    """
    check_chi(chi)
    check_dmu0(dmu0_bar)
    phi = check_phi(phi)
    with np.errstate(divide="ignore"):
        return dmu0_bar + fg_mix_bar(phi, chi)


@broadcasts("chi")
def js_max(chi: ArrayLike) -> float | np.ndarray:
    """Swelling ratio maximising ``f_g^mix``: ``2 chi/(2 chi - 1)`` for ``chi > 1/2``, else inf."""
    check_chi(chi)
    return MIXING.js_max(chi)


@broadcasts("chi")
def max_fg_mix(chi: ArrayLike) -> float | np.ndarray:
    """``max over 1 <= Js < inf`` of ``f_g^mix`` (eq:maxfg).

    ``chi - ln(2 chi)`` for ``chi > 1/2``; ``1 - chi`` (the supremum as ``Js -> inf``)
    otherwise.
    """
    check_chi(chi)
    return MIXING.max_fg(chi)


# ---------------------------------------------------------------------------
# section 5.2: uniform growth with infinitely fast diffusion
# ---------------------------------------------------------------------------


@broadcasts("chi", "dmu0_bar", "g", vectorised=("phi",))
def fg_bar_inf(phi: ArrayLike, chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike) -> np.ndarray:
    """Exact uniform incompressible driving stress ``f_g^inf`` (eq:exact_fg).

    ``dmu0_bar + f_g^mix(phi) + g (ln(1/phi) - (phi^(-2/3) - 1)/2)``.
    """
    return fg_bar_uniform(phi, chi, dmu0_bar, g, INF)


@broadcasts("chi", "dmu0_bar", "g", "k", vectorised=("phi",))
def fg_bar_uniform(
    phi: ArrayLike, chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike, k: ArrayLike = INF
) -> np.ndarray:
    """Uniform driving stress at diffusion equilibrium, compressible or not.

    For ``k = K/G < inf`` the elastic volume ratio follows from diffusion
    equilibrium, ``ln Je = mu^mix(phi) / (g k phi)``, and ``f_g`` from eq:fgbarmech
    with ``Ces = Jes^(2/3) I``; ``k = inf`` gives eq:exact_fg.
    """
    check_chi(chi)
    check_g(g, allow_zero=True)
    check_k(k)
    if g == 0 and not math.isinf(k):
        raise ParameterError("the G/mu* -> 0 limit is incompressible; use k = inf")
    phi = check_phi(phi)
    with np.errstate(divide="ignore"):
        s = np.log(phi) - np.log1p(-phi)
    return fg_uniform_logit(LogitState.at(s), chi, dmu0_bar, g, k)


@broadcasts("chi", "g")
def dmu0_crit(chi: ArrayLike, g: ArrayLike = 0.0) -> float | np.ndarray:
    """Critical conversion energy ``Delta mu_0^c / mu*`` below which growth never occurs.

    ``g = 0``: ``-max f_g^mix`` (eq:maxcost with eq:maxfg).  ``g > 0``: the exact
    ``-max_phi (f_g^inf - Delta mu_0)`` of eq:exact_uniform.  Always negative.
    """
    check_chi(chi)
    check_g(g, allow_zero=True)
    return critical_energy(chi, g)


@broadcasts("chi", "g", "eta", "dmu0_bar", outputs=2)
def conversion_energy(
    chi: ArrayLike,
    g: ArrayLike = 0.0,
    *,
    eta: ArrayLike | None = None,
    dmu0_bar: ArrayLike | None = None,
) -> tuple[float, float] | tuple[np.ndarray, np.ndarray]:
    """Return ``(dmu0_bar, eta)`` from exactly one of them, ``eta = dmu0_bar / dmu0_bar^c``.

    ``dmu0_bar^c`` is exact for ``g > 0`` and the ``G/mu* -> 0`` limit for ``g = 0``
    (section 4.5: the paper converts with the exact value).  ``eta = -inf`` is the
    infinitely favourable conversion, ``dmu0_bar = +inf``.
    """
    if (eta is None) == (dmu0_bar is None):
        raise ParameterError("give exactly one of eta and dmu0_bar")
    crit = dmu0_crit(chi, g)
    if eta is not None:
        if not is_real(eta) or math.isnan(eta) or eta == INF:
            # eta >= 1 is a valid input: the callers then say growth is never feasible
            raise ParameterError(f"eta must be a finite number (or -inf), got {eta!r}")
        return (INF if eta == -INF else eta * crit), float(eta)
    check_dmu0(dmu0_bar)
    return float(dmu0_bar), (-INF if dmu0_bar == INF else dmu0_bar / crit)


@broadcasts("chi", "dmu0_bar", "g", "k")
def phi_crit(
    chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike = 0.0, k: ArrayLike = INF
) -> float | np.ndarray:
    """Critical solid volume fraction ``phi_c``: above it ``f_g < 0`` and growth stops.

    ``g = 0`` uses eq:fgbar_zero (Fig. 4b); ``g > 0`` the exact uniform driving
    stress (eq:exact_uniform, compressible for finite ``k``).  Raises
    :class:`GrowthInfeasibleError` for ``eta >= 1``.  ``dmu0_bar = inf`` gives 1.
    """
    check_chi(chi)
    check_g(g, allow_zero=True)
    check_k(k)
    check_dmu0(dmu0_bar)
    if g == 0 and not math.isinf(k):
        raise ParameterError("the G/mu* -> 0 limit is incompressible; use k = inf")
    return float(expit(phi_crit_logit(chi, dmu0_bar, g, k)))


@broadcasts("pb", "chi", "g", "k")
def phi_eq(pb: ArrayLike, chi: ArrayLike, g: ArrayLike, k: ArrayLike = INF) -> float | np.ndarray:
    """Equilibrium solid fraction ``phi_eq(P_b/G)`` of a uniform body (eq:eqb_sol_incomp).

    For ``k = inf`` the root of ``(phi^(1/3) - phi) + mu^mix(phi)/g + pb = 0``; for a
    finite ``k`` of the compressible pair of equations above eq:eqb_sol_incomp.
    The stable (largest) root is returned.  Raises :class:`NoEquilibriumError` when
    no equilibrium exists (a large enough negative pressure).
    """
    check_pb(pb)
    check_chi(chi)
    check_g(g, allow_zero=False)
    check_k(k)
    return float(expit(phi_eq_logit(pb, chi, g, k)))


@broadcasts("chi", "g", "k", vectorised=("phi",))
def elastic_volume_ratio_eq(
    phi: ArrayLike, chi: ArrayLike, g: ArrayLike, k: ArrayLike
) -> np.ndarray:
    """``Je`` of the uniform diffusion equilibrium, ``exp(mu^mix(phi) / (g k phi))``."""
    check_chi(chi)
    check_g(g, allow_zero=False)
    check_k(k)
    phi = check_phi(phi)
    with np.errstate(divide="ignore"):
        return np.exp(ln_je_logit(LogitState.at(np.log(phi) - np.log1p(-phi)), chi, g, k))


@broadcasts("chi", "g", "k", vectorised=("phi",))
def pressure_eq(phi: ArrayLike, chi: ArrayLike, g: ArrayLike, k: ArrayLike = INF) -> np.ndarray:
    """Pressure ``P_b/G`` at which ``phi`` is the uniform equilibrium (inverts :func:`phi_eq`)."""
    check_chi(chi)
    check_g(g, allow_zero=False)
    check_k(k)
    phi = check_phi(phi)
    with np.errstate(divide="ignore"):
        return pressure_logit(LogitState.at(np.log(phi) - np.log1p(-phi)), chi, g, k)


@broadcasts("chi", "g", "k")
def phi_free(chi: ArrayLike, g: ArrayLike, k: ArrayLike = INF) -> float | np.ndarray:
    """Free solid fraction ``phi_f = phi_eq(0)`` (eq:free_phi)."""
    return phi_eq(0.0, chi, g, k)


@broadcasts("chi", "dmu0_bar", "g")
def f_star(chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike) -> float | np.ndarray:
    """Normalisation ``f_g^* = f_g^inf(phi_f)`` of the growth law (section 5.2, 5.3).

    Always the incompressible uniform value, also when a compressible problem is
    solved (section 5.3).  May be ``<= 0`` when free growth is itself arrested.
    """
    check_dmu0(dmu0_bar)
    if dmu0_bar == INF:
        return INF
    s = phi_eq_logit(0.0, chi, g, INF)
    return float(fg_uniform_logit(LogitState.at(np.array([s])), chi, dmu0_bar, g, INF)[0])


@broadcasts("chi", "dmu0_bar", "g", "k")
def p_homeostatic(
    chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike, k: ArrayLike = INF
) -> float | np.ndarray:
    """Homeostatic pressure ``P_h/G`` with ``phi_eq(P_h) = phi_c`` (eq:Th_sol).

    Closed form given ``phi_c``: the equilibrium relation solved for the pressure.
    ``+inf`` for ``dmu0_bar = inf``.
    """
    check_chi(chi)
    check_g(g, allow_zero=False)
    check_k(k)
    check_dmu0(dmu0_bar)
    s = phi_crit_logit(chi, dmu0_bar, g, k)
    if s == INF:
        return INF
    return float(pressure_logit(LogitState.at(np.array([s])), chi, g, k)[0])


@broadcasts("pb", "chi", "dmu0_bar", "g", "k")
def growth_rate(
    pb: ArrayLike, chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike, k: ArrayLike = INF
) -> float | np.ndarray:
    """Dimensionless uniform growth rate ``Gamma_bar`` at pressure ``P_b/G`` (section 5.2).

    ``max(f_g(phi_eq(pb)), 0) / f_g^*`` (eq:gammabar_dimlss); equal to 1 at
    ``pb = 0`` for an incompressible body.  Raises :class:`GrowthInfeasibleError`
    when ``f_g^* <= 0`` (free growth arrested, ``P_h <= 0``).
    """
    check_pb(pb)
    check_dmu0(dmu0_bar)
    fstar = f_star(chi, dmu0_bar, g)
    s = phi_eq_logit(pb, chi, g, k)
    if dmu0_bar == INF:
        return 1.0
    if not fstar > 0:
        raise GrowthInfeasibleError(
            f"free growth is arrested (f_g(phi_f)/mu* = {fstar:.6g} <= 0, homeostatic pressure "
            f"<= 0) for chi = {chi:g}, Delta mu_0/mu* = {dmu0_bar:.6g}: the growth law normalised "
            "by f_g(phi_f) is undefined"
        )
    fg = float(fg_uniform_logit(LogitState.at(np.array([s])), chi, dmu0_bar, g, k)[0])
    return float(_GROWTH.rate(TENSOR, np.asarray(fg), fstar))  # eq:volgrowthlaw


# ---------------------------------------------------------------------------
# everything at once
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class FastDiffusionLimits:
    """The fast-diffusion limits of one material, all dimensionless (see module docstring)."""

    chi: float
    G_over_mustar: float
    K_over_G: float
    dmu0_crit: float
    dmu0: float
    eta: float
    phi_free: float
    Js_free: float
    phi_crit: float
    Js_crit: float
    Js_max: float
    P_homeostatic: float
    f_star: float
    pressure: float | None = None
    phi_eq: float | None = None
    Js_eq: float | None = None
    growth_rate: float | None = None

    def as_dict(self) -> dict[str, float | None]:
        return asdict(self)


def fast_diffusion_limits(
    chi: ArrayLike,
    g: ArrayLike,
    *,
    eta: ArrayLike | None = None,
    dmu0_bar: ArrayLike | None = None,
    pb: ArrayLike | None = None,
    k: ArrayLike = INF,
) -> FastDiffusionLimits:
    """Evaluate every limit of section 5.1-5.2 for one material (and a pressure).

    Parameters
    ----------
    chi, g
        Flory-Huggins parameter and ``G/mu*``.
    eta, dmu0_bar
        The conversion energy, one of the two: ``eta = Delta mu_0 / Delta mu_0^crit``
        (:func:`dmu0_crit`) or ``Delta mu_0/mu*``.
    pb
        An applied pressure ``P_b/G``: adds the equilibrium there and its growth rate.
    k
        ``K/G`` (``inf``: incompressible).

    Any of them may be an array: they broadcast together (numpy's rules), and every
    field of the record is then an array of the broadcast shape (the fields of
    ``pb`` stay ``None`` without it).  An infeasible element raises its error with
    its index and values.
    """
    args = (chi, g, eta, dmu0_bar, pb, k)
    if not any(map(is_array, args)):
        return _fast_diffusion_limits_one(*map(as_scalar, args))
    fields = dict(zip(_LIMIT_FIELDS, _limit_fields(*args), strict=True))
    if pb is None:  # the record's convention: no pressure, no fields of it
        fields.update(dict.fromkeys(_PRESSURE_FIELDS))
    return FastDiffusionLimits(**fields)


#: The fields of :class:`FastDiffusionLimits`, and those only a pressure ``pb`` gives.
_LIMIT_FIELDS = tuple(FastDiffusionLimits.__dataclass_fields__)
_PRESSURE_FIELDS = ("pressure", "phi_eq", "Js_eq", "growth_rate")


@broadcasts(
    "chi",
    "g",
    "eta",
    "dmu0_bar",
    "pb",
    "k",
    outputs=len(_LIMIT_FIELDS),
    name="fast_diffusion_limits",
)
def _limit_fields(chi, g, eta, dmu0_bar, pb, k) -> tuple[float, ...]:
    """The record's fields for one element (``NaN`` for those of an absent ``pb``)."""
    rec = _fast_diffusion_limits_one(chi, g, eta, dmu0_bar, pb, k)
    return tuple(math.nan if v is None else float(v) for v in astuple(rec))


def _fast_diffusion_limits_one(
    chi: float,
    g: float,
    eta: float | None = None,
    dmu0_bar: float | None = None,
    pb: float | None = None,
    k: float = INF,
) -> FastDiffusionLimits:
    """:func:`fast_diffusion_limits` for scalar arguments."""
    check_g(g, allow_zero=False)
    dmu0, eta_val = conversion_energy(chi, g, eta=eta, dmu0_bar=dmu0_bar)
    if eta_val >= 1:
        raise infeasible_error(chi, g, dmu0)
    pf = phi_free(chi, g, k)
    pc = phi_crit(chi, dmu0, g, k)
    extra: dict[str, float] = {}
    if pb is not None:
        pe = phi_eq(pb, chi, g, k)
        extra = dict(
            pressure=float(pb),
            phi_eq=pe,
            Js_eq=1.0 / pe,
            growth_rate=growth_rate(pb, chi, dmu0, g, k),
        )
    return FastDiffusionLimits(
        chi=float(chi),
        G_over_mustar=float(g),
        K_over_G=float(k),
        dmu0_crit=dmu0_crit(chi, g),
        dmu0=dmu0,
        eta=eta_val,
        phi_free=pf,
        Js_free=1.0 / pf,
        phi_crit=pc,
        Js_crit=1.0 / pc,
        Js_max=js_max(chi),
        P_homeostatic=p_homeostatic(chi, dmu0, g, k),
        f_star=f_star(chi, dmu0, g),
        **extra,
    )
