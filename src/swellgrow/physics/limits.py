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

Numerical note.  Roots are sought in the logit ``s = ln(phi / (1 - phi))`` so that
both a highly swollen solid (``phi -> 0``) and a nearly dry one (``phi -> 1``, very
favourable conversion energies ``eta -> -inf`` or very large pressures) are
resolved to round-off: ``ln(1 - phi)`` is carried exactly even where ``phi``
rounds to 1.  Physically admissible roots are bracketed on a grid in ``s`` and
polished with Brent's method; the stable equilibrium (and the critical fraction of
eq:Th_sol) is the largest root, where the function crosses from positive to
negative.

Arrays.  Every closed form below takes numpy arrays (or lists) for its parameters
and broadcasts them against each other with numpy's rules:
``phi_crit(np.array([0.55, 0.6]), dmu0, g)`` is an array of two values, and
:func:`fast_diffusion_limits` then returns one record whose fields are arrays of the
broadcast shape.  Scalars in give a ``float`` out, as before.  An element that is out
of range raises the scalar call's error, prefixed by the function, the element's index
in the broadcast shape and its values.  The logit helpers (``*_logit``) take arrays
too: the state ``x`` is an array already, and their material parameters broadcast
with it (the roots ``phi_crit_logit`` and ``phi_eq_logit`` element by element).
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from dataclasses import asdict, astuple, dataclass
from functools import lru_cache
from numbers import Real
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from swellgrow.errors import (
    GrowthInfeasibleError,
    NoEquilibriumError,
    ParameterError,
    SwellgrowError,
)
from swellgrow.physics.growth_laws import PositivePartGrowth
from swellgrow.physics.mixing import MIXING, fg_mix_bar
from swellgrow.physics.ops import TENSOR
from swellgrow.physics.roots import brentq
from swellgrow.physics.special import expit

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

INF = math.inf
_S_MIN = -80.0  # phi = 1.8e-35: far more swollen than any physical gel
_GRID_PER_UNIT_S = 6
_EPS = np.finfo(float).eps
_GROWTH = PositivePartGrowth()  # the volumetric growth law of the paper

# ---------------------------------------------------------------------------
# argument checks
# ---------------------------------------------------------------------------


def _is_real(x: object) -> bool:
    return isinstance(x, Real) and not isinstance(x, bool)


CHI_RANGE = (-10.0, 10.0)  # physical values lie in 0..1.5; beyond this nothing is validated


def _check_chi(chi: float) -> None:
    if not _is_real(chi) or not math.isfinite(chi) or not CHI_RANGE[0] <= chi <= CHI_RANGE[1]:
        raise ParameterError(
            f"chi must be a number from {CHI_RANGE[0]:g} to {CHI_RANGE[1]:g}, got {chi!r}"
        )


def _check_g(g: float, *, allow_zero: bool) -> None:
    ok = _is_real(g) and math.isfinite(g)
    if not ok or g < 0 or (g == 0 and not allow_zero):
        allowed = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"G/mu* must be a finite number {allowed}, got {g!r}")


K_MIN = 10.0  # validated range; softer bulk lets Je = exp(mu_mix/(g k phi)) overflow


def _check_k(k: float) -> None:
    ok = _is_real(k) and not math.isnan(k)
    if not ok or k < K_MIN:
        raise ParameterError(f"K/G must be at least {K_MIN:g} (or inf), got {k!r}")


def _check_phi(phi) -> np.ndarray:
    phi = np.asarray(phi, dtype=float)
    if not np.all((phi > 0) & (phi <= 1)):
        raise ParameterError("the solid volume fraction phi must lie in (0, 1]")
    return phi


def _check_pb(pb: float) -> None:
    if not _is_real(pb) or not math.isfinite(pb):
        raise ParameterError(f"the pressure P_b/G must be a finite number, got {pb!r}")


def _check_dmu0(dmu0_bar: float) -> None:
    if not _is_real(dmu0_bar) or math.isnan(dmu0_bar) or dmu0_bar == -INF:
        raise ParameterError(
            f"the conversion energy Delta mu_0/mu* must be a number or +inf, got {dmu0_bar!r}"
        )


# ---------------------------------------------------------------------------
# arrays: the closed forms are scalar functions, broadcast element by element
# ---------------------------------------------------------------------------


def _is_array(x: object) -> bool:
    return isinstance(x, np.ndarray | list | tuple)


def _scalar(x: Any) -> Any:
    """A numpy scalar or 0-d array as the Python number it holds (checked as a scalar)."""
    if isinstance(x, np.ndarray | np.generic) and np.ndim(x) == 0:
        return x.item()
    return x


def _broadcasts(
    *names: str, vectorised: tuple[str, ...] = (), outputs: int = 1, name: str | None = None
) -> Callable:
    """Let a scalar closed form take arrays for its arguments ``names``.

    Array arguments are broadcast together (numpy rules) and the function is called
    once per element; its float (or tuple of floats) becomes arrays of the broadcast
    shape.  Arguments in ``vectorised`` (``phi``) the function already takes as
    arrays: when only they are arrays it is called once, directly.  The roots behind
    these functions are bracketed one parameter set at a time, so the loop is the
    computation, not an overhead.  ``outputs``: how many floats the function returns
    (the arrays of an empty broadcast shape); ``name`` the function's name in the errors
    (its own by default).
    """

    def wrap(func: Callable) -> Callable:
        sig = inspect.signature(func)
        label = name or func.__name__
        looped = set(names)
        every = (*names, *vectorised)

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if not any(map(_is_array, args)) and not any(map(_is_array, kwargs.values())):
                return func(*map(_scalar, args), **{k: _scalar(v) for k, v in kwargs.items()})
            bound = sig.bind(*args, **kwargs)
            call = {k: _scalar(v) for k, v in bound.arguments.items()}
            arrays = [k for k in every if k in call and _is_array(call[k])]
            if not looped.intersection(arrays):
                return func(**call)
            try:
                values = np.broadcast_arrays(*(np.asarray(call[k]) for k in arrays))
            except ValueError:
                shapes = ", ".join(f"{k} {np.shape(call[k])}" for k in arrays)
                raise ParameterError(
                    f"{label}: the array arguments do not broadcast together ({shapes})"
                ) from None
            shape = values[0].shape
            outs: list[np.ndarray] | None = None
            for idx in np.ndindex(shape):
                for k, v in zip(arrays, values, strict=True):
                    call[k] = _scalar(v[idx])
                try:
                    res = func(**call)
                except SwellgrowError as exc:
                    where = ", ".join(f"{k} = {call[k]!r}" for k in arrays)
                    raise type(exc)(f"{label} at index {idx} ({where}): {exc}") from None
                res = res if isinstance(res, tuple) else (res,)
                if outs is None:
                    outs = [np.empty(shape) for _ in res]
                for out, r in zip(outs, res, strict=True):
                    out[idx] = r
            if outs is None:  # an empty broadcast shape: no element to call
                outs = [np.empty(shape) for _ in range(outputs)]
            return tuple(outs) if len(outs) > 1 else outs[0]

        return wrapper

    return wrap


# ---------------------------------------------------------------------------
# the uniform state in the logit variable s = ln(phi / (1 - phi))
# (public for the uniform model, which solves the same relations in time)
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


def largest_root_logit(
    h, s_top: float, s_start: float = _S_MIN, *, first: bool = False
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


# ---------------------------------------------------------------------------
# section 5.1: the G/mu* -> 0 limit
# ---------------------------------------------------------------------------


@_broadcasts("chi", "dmu0_bar", vectorised=("phi",))
def fg_bar_zero(phi: ArrayLike, chi: ArrayLike, dmu0_bar: ArrayLike) -> np.ndarray:
    """Driving stress in the limit ``G/mu* -> 0``: ``dmu0_bar + f_g^mix(phi)`` (eq:fgbar_zero).

    ``-inf`` in the dry state ``phi = 1``.
    """
    _check_chi(chi)
    _check_dmu0(dmu0_bar)
    phi = _check_phi(phi)
    with np.errstate(divide="ignore"):
        return dmu0_bar + fg_mix_bar(phi, chi)


@_broadcasts("chi")
def js_max(chi: ArrayLike) -> float | np.ndarray:
    """Swelling ratio maximising ``f_g^mix``: ``2 chi/(2 chi - 1)`` for ``chi > 1/2``, else inf."""
    _check_chi(chi)
    return MIXING.js_max(chi)


@_broadcasts("chi")
def max_fg_mix(chi: ArrayLike) -> float | np.ndarray:
    """``max over 1 <= Js < inf`` of ``f_g^mix`` (eq:maxfg).

    ``chi - ln(2 chi)`` for ``chi > 1/2``; ``1 - chi`` (the supremum as ``Js -> inf``)
    otherwise.
    """
    _check_chi(chi)
    return MIXING.max_fg(chi)


# ---------------------------------------------------------------------------
# section 5.2: uniform growth with infinitely fast diffusion
# ---------------------------------------------------------------------------


@_broadcasts("chi", "dmu0_bar", "g", vectorised=("phi",))
def fg_bar_inf(phi: ArrayLike, chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike) -> np.ndarray:
    """Exact uniform incompressible driving stress ``f_g^inf`` (eq:exact_fg).

    ``dmu0_bar + f_g^mix(phi) + g (ln(1/phi) - (phi^(-2/3) - 1)/2)``.
    """
    return fg_bar_uniform(phi, chi, dmu0_bar, g, INF)


@_broadcasts("chi", "dmu0_bar", "g", "k", vectorised=("phi",))
def fg_bar_uniform(
    phi: ArrayLike, chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike, k: ArrayLike = INF
) -> np.ndarray:
    """Uniform driving stress at diffusion equilibrium, compressible or not.

    For ``k = K/G < inf`` the elastic volume ratio follows from diffusion
    equilibrium, ``ln Je = mu^mix(phi) / (g k phi)``, and ``f_g`` from eq:fgbarmech
    with ``Ces = Jes^(2/3) I``; ``k = inf`` gives eq:exact_fg.
    """
    _check_chi(chi)
    _check_g(g, allow_zero=True)
    _check_k(k)
    if g == 0 and not math.isinf(k):
        raise ParameterError("the G/mu* -> 0 limit is incompressible; use k = inf")
    phi = _check_phi(phi)
    with np.errstate(divide="ignore"):
        s = np.log(phi) - np.log1p(-phi)
    return fg_uniform_logit(LogitState.at(s), chi, dmu0_bar, g, k)


def _argmax_fg_inf_s(chi: ArrayLike, g: ArrayLike) -> float | np.ndarray:
    """Logit of the ``phi`` maximising ``f_g^inf`` for ``g > 0``."""

    def dfds(s):
        x = LogitState.at(s)
        return -x.phi + (1.0 - x.phi) * (
            2.0 * chi * x.phi + g * (np.exp(-2.0 / 3.0 * x.lnphi) / 3.0 - 1.0)
        )

    grid = np.linspace(_S_MIN, 40.0, int((40.0 - _S_MIN) * _GRID_PER_UNIT_S) + 2)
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


@_broadcasts("chi", "g")
def dmu0_crit(chi: ArrayLike, g: ArrayLike = 0.0) -> float | np.ndarray:
    """Critical conversion energy ``Delta mu_0^c / mu*`` below which growth never occurs.

    ``g = 0``: ``-max f_g^mix`` (eq:maxcost with eq:maxfg).  ``g > 0``: the exact
    ``-max_phi (f_g^inf - Delta mu_0)`` of eq:exact_uniform.  Always negative.
    """
    _check_chi(chi)
    _check_g(g, allow_zero=True)
    if g == 0:
        return -max_fg_mix(chi)
    return _dmu0_crit_exact(float(chi), float(g))


@_broadcasts("chi", "g", "eta", "dmu0_bar", outputs=2)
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
        if not _is_real(eta) or math.isnan(eta) or eta == INF:
            # eta >= 1 is a valid input: the callers then say growth is never feasible
            raise ParameterError(f"eta must be a finite number (or -inf), got {eta!r}")
        return (INF if eta == -INF else eta * crit), float(eta)
    _check_dmu0(dmu0_bar)
    return float(dmu0_bar), (-INF if dmu0_bar == INF else dmu0_bar / crit)


def _infeasible(chi: float, g: float, dmu0_bar: float, k: float = INF) -> GrowthInfeasibleError:
    crit = dmu0_crit(chi, g)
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


@_broadcasts("chi", "dmu0_bar", "g", "k")
@lru_cache(maxsize=4096)
def phi_crit_logit(chi: float, dmu0_bar: float, g: float, k: float) -> float:
    """Logit of :func:`phi_crit`.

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
        s_max = _logit(1.0 / js_max(chi)) if chi > 0.5 else _S_MIN
        if not h(np.array([s_max]))[0] > 0:
            raise _infeasible(chi, g, dmu0_bar, k)
        s = largest_root_logit(h, abs(dmu0_bar) + abs(chi) + 10.0, s_start=s_max)
        if s is None:  # pragma: no cover - excluded by the check above
            raise _infeasible(chi, g, dmu0_bar, k)
        return s
    top = abs(dmu0_bar) + abs(chi) + 10.0
    s_f = phi_eq_logit(0.0, chi, g, k)
    if h(np.array([s_f]))[0] > 0:  # the free state grows: the first root above it
        s = largest_root_logit(h, top, s_start=s_f, first=True)
    else:  # free growth arrested (P_h <= 0): the largest root above the maximum of f_g
        if math.isinf(k):
            s_max = _argmax_fg_inf_s(chi, g)
        else:
            grid = np.linspace(_S_MIN, 40.0, int((40.0 - _S_MIN) * _GRID_PER_UNIT_S) + 2)
            s_max = float(grid[int(np.argmax(h(grid)))])
        s = largest_root_logit(h, top, s_start=s_max) if h(np.array([s_max]))[0] > 0 else None
    if s is None:
        raise _infeasible(chi, g, dmu0_bar, k)
    return s


@_broadcasts("chi", "dmu0_bar", "g", "k")
def phi_crit(
    chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike = 0.0, k: ArrayLike = INF
) -> float | np.ndarray:
    """Critical solid volume fraction ``phi_c``: above it ``f_g < 0`` and growth stops.

    ``g = 0`` uses eq:fgbar_zero (Fig. 4b); ``g > 0`` the exact uniform driving
    stress (eq:exact_uniform, compressible for finite ``k``).  Raises
    :class:`GrowthInfeasibleError` for ``eta >= 1``.  ``dmu0_bar = inf`` gives 1.
    """
    _check_chi(chi)
    _check_g(g, allow_zero=True)
    _check_k(k)
    _check_dmu0(dmu0_bar)
    if g == 0 and not math.isinf(k):
        raise ParameterError("the G/mu* -> 0 limit is incompressible; use k = inf")
    return float(expit(phi_crit_logit(chi, dmu0_bar, g, k)))


@_broadcasts("pb", "chi", "g", "k")
@lru_cache(maxsize=4096)
def phi_eq_logit(pb: float, chi: float, g: float, k: float) -> float:
    """Logit of :func:`phi_eq` (cached: the free state is needed again and again)."""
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


@_broadcasts("pb", "chi", "g", "k")
def phi_eq(pb: ArrayLike, chi: ArrayLike, g: ArrayLike, k: ArrayLike = INF) -> float | np.ndarray:
    """Equilibrium solid fraction ``phi_eq(P_b/G)`` of a uniform body (eq:eqb_sol_incomp).

    For ``k = inf`` the root of ``(phi^(1/3) - phi) + mu^mix(phi)/g + pb = 0``; for a
    finite ``k`` of the compressible pair of equations above eq:eqb_sol_incomp.
    The stable (largest) root is returned.  Raises :class:`NoEquilibriumError` when
    no equilibrium exists (a large enough negative pressure).
    """
    _check_pb(pb)
    _check_chi(chi)
    _check_g(g, allow_zero=False)
    _check_k(k)
    return float(expit(phi_eq_logit(pb, chi, g, k)))


@_broadcasts("chi", "g", "k", vectorised=("phi",))
def elastic_volume_ratio_eq(
    phi: ArrayLike, chi: ArrayLike, g: ArrayLike, k: ArrayLike
) -> np.ndarray:
    """``Je`` of the uniform diffusion equilibrium, ``exp(mu^mix(phi) / (g k phi))``."""
    _check_chi(chi)
    _check_g(g, allow_zero=False)
    _check_k(k)
    phi = _check_phi(phi)
    with np.errstate(divide="ignore"):
        return np.exp(ln_je_logit(LogitState.at(np.log(phi) - np.log1p(-phi)), chi, g, k))


@_broadcasts("chi", "g", "k", vectorised=("phi",))
def pressure_eq(phi: ArrayLike, chi: ArrayLike, g: ArrayLike, k: ArrayLike = INF) -> np.ndarray:
    """Pressure ``P_b/G`` at which ``phi`` is the uniform equilibrium (inverts :func:`phi_eq`)."""
    _check_chi(chi)
    _check_g(g, allow_zero=False)
    _check_k(k)
    phi = _check_phi(phi)
    with np.errstate(divide="ignore"):
        return pressure_logit(LogitState.at(np.log(phi) - np.log1p(-phi)), chi, g, k)


@_broadcasts("chi", "g", "k")
def phi_free(chi: ArrayLike, g: ArrayLike, k: ArrayLike = INF) -> float | np.ndarray:
    """Free solid fraction ``phi_f = phi_eq(0)`` (eq:free_phi)."""
    return phi_eq(0.0, chi, g, k)


@_broadcasts("chi", "dmu0_bar", "g")
def f_star(chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike) -> float | np.ndarray:
    """Normalisation ``f_g^* = f_g^inf(phi_f)`` of the growth law (section 5.2, 5.3).

    Always the incompressible uniform value, also when a compressible problem is
    solved (section 5.3).  May be ``<= 0`` when free growth is itself arrested.
    """
    _check_dmu0(dmu0_bar)
    if dmu0_bar == INF:
        return INF
    s = phi_eq_logit(0.0, chi, g, INF)
    return float(fg_uniform_logit(LogitState.at(np.array([s])), chi, dmu0_bar, g, INF)[0])


@_broadcasts("chi", "dmu0_bar", "g", "k")
def p_homeostatic(
    chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike, k: ArrayLike = INF
) -> float | np.ndarray:
    """Homeostatic pressure ``P_h/G`` with ``phi_eq(P_h) = phi_c`` (eq:Th_sol).

    Closed form given ``phi_c``: the equilibrium relation solved for the pressure.
    ``+inf`` for ``dmu0_bar = inf``.
    """
    _check_chi(chi)
    _check_g(g, allow_zero=False)
    _check_k(k)
    _check_dmu0(dmu0_bar)
    s = phi_crit_logit(chi, dmu0_bar, g, k)
    if s == INF:
        return INF
    return float(pressure_logit(LogitState.at(np.array([s])), chi, g, k)[0])


@_broadcasts("pb", "chi", "dmu0_bar", "g", "k")
def growth_rate(
    pb: ArrayLike, chi: ArrayLike, dmu0_bar: ArrayLike, g: ArrayLike, k: ArrayLike = INF
) -> float | np.ndarray:
    """Dimensionless uniform growth rate ``Gamma_bar`` at pressure ``P_b/G`` (section 5.2).

    ``max(f_g(phi_eq(pb)), 0) / f_g^*`` (eq:gammabar_dimlss); equal to 1 at
    ``pb = 0`` for an incompressible body.  Raises :class:`GrowthInfeasibleError`
    when ``f_g^* <= 0`` (free growth arrested, ``P_h <= 0``).
    """
    _check_pb(pb)
    _check_dmu0(dmu0_bar)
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
    if not any(map(_is_array, args)):
        return _fast_diffusion_limits_one(*map(_scalar, args))
    fields = dict(zip(_LIMIT_FIELDS, _limit_fields(*args), strict=True))
    if pb is None:  # the record's convention: no pressure, no fields of it
        fields.update(dict.fromkeys(_PRESSURE_FIELDS))
    return FastDiffusionLimits(**fields)


#: The fields of :class:`FastDiffusionLimits`, and those only a pressure ``pb`` gives.
_LIMIT_FIELDS = tuple(FastDiffusionLimits.__dataclass_fields__)
_PRESSURE_FIELDS = ("pressure", "phi_eq", "Js_eq", "growth_rate")


@_broadcasts(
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
    _check_g(g, allow_zero=False)
    dmu0, eta_val = conversion_energy(chi, g, eta=eta, dmu0_bar=dmu0_bar)
    if eta_val >= 1:
        raise _infeasible(chi, g, dmu0)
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
