"""The uniform state in the logit ``s = ln(phi / (1 - phi))``, and the roots sought in it.

The closed-form limits of :mod:`swellgrow.physics.limits` (sections 5.1, 5.2) reduce
to roots and maxima of relations of a uniform body: diffusion equilibrium at a
pressure (eq:eqb_sol_incomp, and the compressible pair above it), the uniform driving
stress (eq:exact_fg) and its zero (eq:exact_uniform).  They are written here in the
logit, so that both a highly swollen solid (``phi -> 0``) and a nearly dry one
(``phi -> 1``: very favourable conversion energies ``eta -> -inf`` or very large
pressures) are resolved to round-off: ``ln(1 - phi)`` is carried exactly even where
``phi`` rounds to 1, and the mixing terms (:data:`~swellgrow.physics.mixing.MIXING`)
are given it.  Roots are bracketed on a grid in ``s`` and polished with Brent's method
(:func:`largest_root_logit`); the stable equilibrium (and the critical fraction of
eq:Th_sol) is the largest root, where the function crosses from positive to negative.

The relations (:class:`LogitState`, :func:`ln_je_logit`, :func:`fg_uniform_logit`,
:func:`equilibrium_residual_logit`, :func:`pressure_logit`) are public for the uniform
model, which solves the same relations in time; all are re-exported by
:mod:`swellgrow.physics.limits`.  They take arrays: the state ``x`` is an array
already, and the material parameters broadcast with it (the roots
:func:`phi_crit_logit` and :func:`phi_eq_logit` element by element).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from swellgrow.errors import GrowthInfeasibleError, NoEquilibriumError
from swellgrow.physics.limit_checks import INF, broadcasts
from swellgrow.physics.mixing import MIXING
from swellgrow.physics.ops import TENSOR
from swellgrow.physics.roots import brentq
from swellgrow.physics.special import expit

__all__ = [
    "S_MIN",
    "LogitState",
    "critical_energy",
    "equilibrium_residual_logit",
    "fg_uniform_logit",
    "infeasible_error",
    "largest_root_logit",
    "ln_je_logit",
    "phi_crit_logit",
    "phi_eq_logit",
    "pressure_logit",
]

#: the least logit the roots look at: ``phi = 1.8e-35``, far more swollen than any
#: physical gel
S_MIN = -80.0
_GRID_PER_UNIT_S = 6
_EPS = np.finfo(float).eps


# ---------------------------------------------------------------------------
# the uniform state and its relations
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class LogitState:
    """``phi``, ``ln(1 - phi)`` and ``ln(phi)`` at logit ``s`` (arrays)."""

    phi: np.ndarray
    l1m: np.ndarray
    lnphi: np.ndarray

    @classmethod
    def at(cls, s: float | np.ndarray) -> LogitState:
        s = np.asarray(s, dtype=float)
        return cls(phi=expit(s), l1m=-np.logaddexp(0.0, s), lnphi=-np.logaddexp(0.0, -s))


def _logit(phi: float) -> float:
    if phi <= 0.0:
        return -INF
    if phi >= 1.0:
        return INF
    return math.log(phi) - math.log1p(-phi)


def _mu_mix(x: LogitState, chi: float) -> np.ndarray:
    # ln(1 - phi) of the state: carried exactly even where phi rounds to 1
    return MIXING.mu(TENSOR, x.phi, chi, log1m=x.l1m)


def _fg_mix(x: LogitState, chi: float) -> np.ndarray:
    return MIXING.fg(TENSOR, x.phi, chi, log1m=x.l1m)


def ln_je_logit(x: LogitState, chi: float, g: float, k: float) -> np.ndarray:
    """``ln Je`` from diffusion equilibrium ``mu^mix = K ln(Je) phi`` (uniform state)."""
    if np.ndim(k) == 0 and math.isinf(k):
        return np.zeros_like(x.phi)
    # an incompressible element (k = inf) of an array k gives finite / inf = 0 exactly
    return _mu_mix(x, chi) / (x.phi * g * np.asarray(k, dtype=float))


def fg_uniform_logit(x: LogitState, chi: float, dmu0: float, g: float, k: float) -> np.ndarray:
    """Uniform-state driving stress ``f_g / mu*`` (eq:exact_fg for ``k = inf``)."""
    ln_je = ln_je_logit(x, chi, g, k)
    ln_jes = ln_je - x.lnphi
    mech = ln_jes - 0.5 * np.expm1(2.0 / 3.0 * ln_jes)
    if np.ndim(k) > 0:
        # k = inf elements: ln Je = 0 there, and their term is 0 (not inf * 0)
        kk = np.asarray(k, dtype=float)
        mech = mech - 0.5 * np.where(np.isinf(kk), 0.0, kk) * ln_je**2
    elif not math.isinf(k):
        mech = mech - 0.5 * k * ln_je**2
    return dmu0 + _fg_mix(x, chi) + g * mech


def equilibrium_residual_logit(
    x: LogitState, pb: float, chi: float, g: float, k: float, *, ln_je: np.ndarray | None = None
) -> np.ndarray:
    """``(mu - mu_0^f)/mu*`` inside a uniform body at pressure ``pb``.

    Zero at diffusion equilibrium: ``g (Je^(2/3) phi^(1/3) - phi + Je pb) + mu^mix``
    (eq:eqb_sol_incomp multiplied by ``g``, and the compressible pair above it).
    ``ln_je``: :func:`ln_je_logit` of ``x`` when the caller has it already.
    """
    if ln_je is None:
        ln_je = ln_je_logit(x, chi, g, k)
    je = np.exp(ln_je)
    return g * (np.exp(2.0 / 3.0 * ln_je + x.lnphi / 3.0) - x.phi + je * pb) + _mu_mix(x, chi)


def pressure_logit(x: LogitState, chi: float, g: float, k: float) -> np.ndarray:
    """Inverse of the equilibrium relation: ``pb`` such that ``phi`` is in equilibrium."""
    ln_je = ln_je_logit(x, chi, g, k)
    mech = np.exp(2.0 / 3.0 * ln_je + x.lnphi / 3.0) - x.phi
    return -(mech + _mu_mix(x, chi) / g) * np.exp(-ln_je)


# ---------------------------------------------------------------------------
# the roots and maxima
# ---------------------------------------------------------------------------


def largest_root_logit(
    h, s_top: float, s_start: float = S_MIN, *, first: bool = False
) -> float | None:
    """Largest ``s > s_start`` at which ``h`` crosses from >= 0 to < 0, or ``None``.

    ``h`` must tend to ``-inf`` as ``s -> +inf``; ``s_top`` is a first guess of a
    point beyond the root.  Starting at a known maximum ``s_start`` with
    ``h(s_start) > 0`` guarantees a crossing even when the root is nearly double.
    ``first = True`` returns the smallest such crossing above ``s_start`` instead.
    """
    s_hi = max(s_top, 1.0)
    for _ in range(60):
        if not math.isfinite(s_hi):
            # the crossing lies beyond the largest double (a conversion energy of order
            # 1e308): there phi = 1 to double precision, as for an infinite one
            return INF
        if h(np.array([s_hi]))[0] < 0:
            break
        s_hi = 2.0 * s_hi + 10.0
    else:  # pragma: no cover - h is not decreasing to -inf: a programming error
        raise RuntimeError("no upper bracket found")
    # at most ~20000 points: beyond that the grid coarsens (extreme pressures only); the
    # count is capped before int() since the span may be of order 1e308
    n = int(min((s_hi - s_start) * _GRID_PER_UNIT_S, 20000.0)) + 2
    grid = np.linspace(s_start, s_hi, n)
    vals = h(grid)
    crossing = np.nonzero((vals[:-1] >= 0) & (vals[1:] < 0))[0]
    if crossing.size == 0:
        return None
    i = crossing[0] if first else crossing[-1]
    if vals[i] == 0:
        return float(grid[i])

    def scalar(s: float) -> float:
        return float(h(np.array([s]))[0])

    return float(brentq(scalar, grid[i], grid[i + 1], xtol=1e-14, rtol=4 * _EPS, maxiter=200))


def _argmax_fg_inf_s(chi: ArrayLike, g: ArrayLike) -> float | np.ndarray:
    """Logit of the ``phi`` maximising ``f_g^inf`` for ``g > 0``."""

    def dfds(s):
        x = LogitState.at(s)
        return -x.phi + (1.0 - x.phi) * (
            2.0 * chi * x.phi + g * (np.exp(-2.0 / 3.0 * x.lnphi) / 3.0 - 1.0)
        )

    grid = np.linspace(S_MIN, 40.0, int((40.0 - S_MIN) * _GRID_PER_UNIT_S) + 2)
    vals = fg_uniform_logit(LogitState.at(grid), chi, 0.0, g, INF)
    i = int(np.argmax(vals))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    dlo, dhi = dfds(np.array([lo]))[0], dfds(np.array([hi]))[0]
    if dlo > 0 > dhi:
        return float(
            brentq(lambda s: float(dfds(np.array([s]))[0]), lo, hi, xtol=1e-14, rtol=4 * _EPS)
        )
    return float(grid[i])  # pragma: no cover - maximum at a grid point exactly


@lru_cache(maxsize=4096)
def _dmu0_crit_exact(chi: float, g: float) -> float:
    s = _argmax_fg_inf_s(chi, g)
    return -float(fg_uniform_logit(LogitState.at(np.array([s])), chi, 0.0, g, INF)[0])


def critical_energy(chi: float, g: float) -> float:
    """The critical conversion energy ``Delta mu_0^c / mu*`` (unchecked scalars).

    ``-max f_g^mix`` for ``g = 0``; for ``g > 0``, ``-max (f_g^inf - Delta mu_0)`` with the
    maximum sought in the logit.  :func:`swellgrow.physics.limits.dmu0_crit` is this
    once its arguments are checked.
    """
    if g == 0:
        return -MIXING.max_fg(chi)
    return _dmu0_crit_exact(float(chi), float(g))


def infeasible_error(
    chi: float, g: float, dmu0_bar: float, k: float = INF
) -> GrowthInfeasibleError:
    """The error saying that growth is never feasible at ``dmu0_bar``, with its ``eta``."""
    crit = critical_energy(chi, g)
    if not math.isinf(k):
        return GrowthInfeasibleError(
            f"growth is never feasible: f_g < 0 for every swelling of a uniform body with "
            f"K/G = {k:g} (chi = {chi:g}, G/mu* = {g:g}, Delta mu_0/mu* = {dmu0_bar:.6g}, "
            f"eta = {dmu0_bar / crit:.6g} by the incompressible critical energy)"
        )
    return GrowthInfeasibleError(
        f"growth is never feasible: Delta mu_0/mu* = {dmu0_bar:.6g} is at or below the critical "
        f"conversion energy {crit:.6g} (eta = {dmu0_bar / crit:.6g} >= 1) for chi = {chi:g}, "
        f"G/mu* = {g:g}; choose eta < 1"
    )


@broadcasts("chi", "dmu0_bar", "g", "k")
@lru_cache(maxsize=4096)
def phi_crit_logit(chi: float, dmu0_bar: float, g: float, k: float) -> float:
    """Logit of :func:`~swellgrow.physics.limits.phi_crit`.

    For ``g > 0`` and a growing free state, the root met first along the equilibrium
    path as the pressure rises from zero: the first root above ``phi_f``.  For the
    incompressible body that is the largest root of eq:exact_uniform (``f_g``
    decreases above its maximum), the paper's definition; for a compressible one it
    avoids roots far from any equilibrium, where the elastic term makes ``f_g``
    oscillate.  When free growth is arrested the largest root above the maximum of
    ``f_g`` is used, as in the paper (then ``P_h <= 0``).
    """
    if dmu0_bar == INF:
        return INF

    def h(s):
        x = LogitState.at(s)
        with np.errstate(over="ignore", invalid="ignore"):
            val = dmu0_bar + _fg_mix(x, chi) if g == 0 else fg_uniform_logit(x, chi, dmu0_bar, g, k)
        return np.where(np.isnan(val), -np.inf, val)

    if g == 0:  # the G/mu* -> 0 limit: start at the maximum of f_mix (Fig 3)
        s_max = _logit(1.0 / MIXING.js_max(chi)) if chi > 0.5 else S_MIN
        if not h(np.array([s_max]))[0] > 0:
            raise infeasible_error(chi, g, dmu0_bar, k)
        s = largest_root_logit(h, abs(dmu0_bar) + abs(chi) + 10.0, s_start=s_max)
        if s is None:  # pragma: no cover - excluded by the check above
            raise infeasible_error(chi, g, dmu0_bar, k)
        return s
    top = abs(dmu0_bar) + abs(chi) + 10.0
    s_f = phi_eq_logit(0.0, chi, g, k)
    if h(np.array([s_f]))[0] > 0:  # the free state grows: the first root above it
        s = largest_root_logit(h, top, s_start=s_f, first=True)
    else:  # free growth arrested (P_h <= 0): the largest root above the maximum of f_g
        if math.isinf(k):
            s_max = _argmax_fg_inf_s(chi, g)
        else:
            grid = np.linspace(S_MIN, 40.0, int((40.0 - S_MIN) * _GRID_PER_UNIT_S) + 2)
            s_max = float(grid[int(np.argmax(h(grid)))])
        s = largest_root_logit(h, top, s_start=s_max) if h(np.array([s_max]))[0] > 0 else None
    if s is None:
        raise infeasible_error(chi, g, dmu0_bar, k)
    return s


@broadcasts("pb", "chi", "g", "k")
@lru_cache(maxsize=4096)
def phi_eq_logit(pb: float, chi: float, g: float, k: float) -> float:
    """Logit of :func:`~swellgrow.physics.limits.phi_eq`.

    Cached: the free state is needed again and again.
    """
    s = largest_root_logit(
        lambda s: equilibrium_residual_logit(LogitState.at(s), pb, chi, g, k),
        g * abs(pb) + abs(chi) + 10.0,
    )
    if s is None:
        raise NoEquilibriumError(
            f"no swelling equilibrium exists at P_b/G = {pb:.6g} (chi = {chi:g}, G/mu* = {g:g}): "
            "the applied tension exceeds what the mixing free energy can sustain"
        )
    return s
