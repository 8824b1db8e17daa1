"""A circular cylindrical inclusion growing in a confining matrix (plane strain, fast diffusion).

The 1D reference of the FEM inclusion study (docs/fem_studies.md).  A circular cylinder of
the growing material (dry radius ``A_d``) sits in a matrix of the confinement energy
eq:confinefreener, bonded to it.  Both are in plane strain with the out-of-plane stretch
held at ``lambda_f = J_f^(1/3)`` of the free-swollen state (``mu = mu_0^f``, ``Fg = I``),
the configuration in which the matrix is stress-free: the t = 0 state is stress-free
everywhere and the matrix's deformation is measured from the swollen configuration
(matrix inner radius ``A = lambda_f A_d`` at t = 0).

The inclusion
-------------
By symmetry every point of the inclusion is in the same state (a uniform in-plane stretch
``lambda`` from the dry reference, in-plane pressure ``P`` from the matrix):

* ``F = diag(lambda, lambda, lambda_f)``, ``Fg = diag(g_p, g_p, g_z)`` (eq:Fdecomp),
  ``Fes = F Fg^-1``, ``Ces = Bes`` diagonal, ``ln Jes = ln J - ln Jg``;
* fast diffusion, ``mu = mu_0^f`` (eq:mu_spec): ``q = mu_mix(phi)/(g phi)``;
* volume constraint ``ln Jes = s + q/k`` (``s = ln Js``; ``q/k -> 0`` for ``k = inf``);
* equilibrium ``T_11 = -P`` with ``T`` the Cauchy stress of eq:cauchy_stress_spec;
* growth ``dFg/dt = L^g Fg``, ``L^g = Gamma/3 I + dev(L^g)`` with ``Gamma`` from
  eq:volgrowthlaw (driving stress eq:fgtotal) and ``dev(L^g)`` from eq:spec_gr_direc.
  ``L^g`` is diagonal, so ``d ln g_p/dt = L^g_11`` and ``d ln g_z/dt = L^g_33``.

The area ratio is ``J/J0 = (lambda/lambda_f)^2 = lambda_a^2`` with ``lambda_a`` the hoop
stretch of the matrix's inner surface.

The matrix (cavity expansion in plane strain)
---------------------------------------------
With ``lambda_3 = 1`` (from the swollen configuration) and incompressibility the principal
stretches are ``(1/lambda, lambda, 1)``, so ``I2(B) = lambda^-2 lambda^2 + lambda^-2 +
lambda^2 = 1 + lambda^-2 + lambda^2 = I1(B)``: the energy eq:confinefreener reduces to
``G_c/2 (I1 - 3)`` for every ``n``, and ``T_tt - T_rr = G_c (lambda^2 - lambda^-2)``.
Area conservation ``r^2 - R^2 = a^2 - A^2`` and radial equilibrium
``dT_rr/dr + (T_rr - T_tt)/r = 0`` with ``T_rr(b) = 0`` give, with ``x = lambda^2`` and
``dr/r = -dx / (2 x (x - 1))``::

    P / G_c = ln(lambda_a / lambda_b) + (lambda_b^-2 - lambda_a^-2) / 2,
    lambda_b^2 = 1 + (lambda_a^2 - 1) (A/B)^2,

``lambda_b = 1`` for an infinite matrix (``B/A = inf``).  Small strain ``lambda_a = 1 + e``:
``P = 2 G_c e (1 - (A/B)^2)``, the linear plane-strain cavity.  Unlike the sphere
(eq:Tb_shell, cavitation at ``5/2 G_c``) the pressure grows without bound (``ln lambda_a``).

The homeostatic limit
---------------------
A steady state needs ``Gamma = 0`` and ``dev(L^g) = 0``: ``Ces`` isotropic with
``f_g <= 0``.  When it is reached with ``f_g = 0`` it is the uniform homeostatic state,
the inclusion pressure is ``P_h`` (eq:Th_sol) and ``J/J0`` tends to ``lambda_a^2`` with
``P(lambda_a) = P_h`` (:func:`homeostatic_area_ratio`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.physics.law import Law, free_swelling_logit
from swellgrow.physics.ops import TENSOR

__all__ = [
    "InclusionRun",
    "InclusionState",
    "cylindrical_inclusion",
    "homeostatic_area_ratio",
    "inclusion_equilibrium",
    "matrix_pressure",
    "swollen_stretch",
]


def _check_matrix(Gc_over_G: float, B_over_A: float) -> None:
    if not isinstance(Gc_over_G, int | float) or not math.isfinite(Gc_over_G) or Gc_over_G < 0:
        raise ParameterError(f"G_c/G must be a finite number >= 0, got {Gc_over_G!r}")
    if not isinstance(B_over_A, int | float) or math.isnan(B_over_A) or B_over_A <= 1:
        raise ParameterError(f"B/A must be a number > 1 (or inf), got {B_over_A!r}")


def matrix_pressure(lam_a: ArrayLike, Gc_over_G: float, B_over_A: float = math.inf) -> NDArray:
    """Pressure ``P/G`` of a plane-strain incompressible matrix on its cavity (eq:confinefreener).

    ``P/G_c = ln(lambda_a/lambda_b) + (lambda_b^-2 - lambda_a^-2)/2`` with
    ``lambda_b^2 = 1 + (lambda_a^2 - 1)(A/B)^2`` (module docstring); independent of the
    stiffening ``n`` since ``I2 = I1`` in plane strain.

    Parameters
    ----------
    lam_a
        Hoop stretch of the cavity from the matrix's stress-free state.
    Gc_over_G
        ``G_c/G``.
    B_over_A
        Outer over inner radius in the stress-free state (``inf``: an infinite matrix).
    """
    _check_matrix(Gc_over_G, B_over_A)
    la = np.asarray(lam_a, dtype=float)
    la2 = la * la
    lb2 = np.ones_like(la2) if math.isinf(B_over_A) else 1.0 + (la2 - 1.0) / B_over_A**2
    return Gc_over_G * (0.5 * np.log(la2 / lb2) + 0.5 * (1.0 / lb2 - 1.0 / la2))


def swollen_stretch(law: Law) -> float:
    """``lambda_f = J_f^(1/3)`` of the free-swollen state (``mu = mu_0^f``, ``Fg = I``).

    ``J_f = Js Je`` with ``phi_f = 1/Js`` the free-swelling state (eq:free_phi) and
    ``ln Je = q/k``, ``q = mu_mix/(g phi)`` (eq:mu_spec).
    """
    s = free_swelling_logit(law)
    phi = 1.0 / (1.0 + math.exp(-s))
    q = float(law.mixing.mu(TENSOR, np.asarray(phi), law.chi)) / (law.g * phi)
    ln_je = 0.0 if law.incompressible else q / law.k
    return math.exp((ln_je - math.log(phi)) / 3.0)


@dataclass(frozen=True)
class InclusionState:
    """The uniform state of the inclusion at given growth (all dimensionless).

    Attributes
    ----------
    lam
        In-plane stretch from the dry reference.
    Js, q
        Swelling ratio and volumetric stress ``q`` (over ``G``).
    pressure
        Matrix pressure ``P/G`` on the inclusion (``= -T_11``).
    T33
        Out-of-plane Cauchy stress over ``G``.
    fg, gamma
        Driving stress ``f_g/mu*`` and growth rate ``Gamma tau_g``.
    Lg_p, Lg_z
        In-plane and out-of-plane components of ``L^g tau_g``.
    """

    lam: float
    Js: float
    q: float
    pressure: float
    T33: float
    fg: float
    gamma: float
    Lg_p: float
    Lg_z: float


def _response(law: Law, lam_f: float, ln_lam: float, s: float, ln_gp: float, ln_gz: float):
    """Stress, chemical potential and growth at (``ln lambda``, ``s``) for ``Fg``."""
    phi = math.exp(-s)
    q = float(law.mixing.mu(TENSOR, np.asarray(phi), law.chi)) / (law.g * phi)  # mu = 0
    cp = math.exp(2.0 * (ln_lam - ln_gp))
    cz = (lam_f * math.exp(-ln_gz)) ** 2
    X = np.diag([cp, cp, cz])
    ln_jes = 2.0 * ln_lam + math.log(lam_f) - 2.0 * ln_gp - ln_gz
    T = law.cauchy(TENSOR, X, q, math.exp(ln_jes))
    return phi, q, X, ln_jes, T


def _bracketed_root(
    f, x0: float, step: float, *, decreasing: bool, floor: float = -math.inf
) -> float:
    """The root of a monotone ``f`` near ``x0``: bracket by doubling steps, then Brent.

    ``f`` is defined above ``floor`` only (the dry state ``Js = 1`` lies there): downward
    moves halve the distance to it instead of crossing it.
    """
    x0 = max(x0, floor + step) if math.isfinite(floor) else x0
    f0 = f(x0)
    if f0 == 0.0:
        return x0
    # the root lies above x0 when f is below zero and increasing (or above and decreasing)
    up = (f0 < 0) != decreasing
    lo, hi = x0, x0
    for _ in range(400):
        if up:
            hi = hi + step
            fh = f(hi)
            if fh == 0 or (fh > 0) != decreasing:
                break
            lo = hi
        else:
            lo = max(lo - step, 0.5 * (lo + floor))
            fl = f(lo)
            if fl == 0 or (fl < 0) != decreasing:
                break
            hi = lo
        step *= 2.0
    else:
        raise ValueError("no sign change found")
    return brentq(f, lo, hi, xtol=1e-15, rtol=4.0 * np.finfo(float).eps, maxiter=200)


def inclusion_equilibrium(
    law: Law,
    lam_f: float,
    Gc_over_G: float,
    ln_gp: float,
    ln_gz: float,
    *,
    B_over_A: float = math.inf,
    guess: float | None = None,
) -> InclusionState:
    """The inclusion's equilibrium at growth ``Fg = diag(g_p, g_p, g_z)`` (module docstring).

    Solves the volume constraint and ``T_11 = -P(lambda/lambda_f)`` for ``(ln lambda, s)``
    with ``mu = mu_0^f`` (eq:mu_spec, eq:cauchy_stress_spec), then evaluates eq:fgtotal,
    eq:volgrowthlaw and eq:spec_gr_direc.

    Raises
    ------
    ConvergenceError
        When the equilibrium cannot be found.
    """
    _check_matrix(Gc_over_G, B_over_A)
    ln_lf = math.log(lam_f)

    def swelling(ln_lam: float) -> float:
        # the volume constraint ln Jes = s + q(s)/k with q from mu = mu_0^f
        ln_jes = 2.0 * (ln_lam - ln_gp) + ln_lf - ln_gz
        if law.incompressible:
            return ln_jes

        def r1(s: float) -> float:
            return ln_jes - s - _response(law, lam_f, ln_lam, s, ln_gp, ln_gz)[1] / law.k

        return _bracketed_root(r1, max(ln_jes, 1e-3), 1e-3, decreasing=True, floor=0.0)

    def balance(ln_lam: float) -> float:
        # T_11 + P: increasing in the stretch; -inf at the dry state (phi = 1), which the
        # bracketing may touch
        with np.errstate(divide="ignore", invalid="ignore"):
            T = _response(law, lam_f, ln_lam, swelling(ln_lam), ln_gp, ln_gz)[4]
        if not np.isfinite(T[0, 0]):
            return -math.inf
        return float(T[0, 0]) + float(
            matrix_pressure(math.exp(ln_lam - ln_lf), Gc_over_G, B_over_A)
        )

    x0 = ln_lf + ln_gp if guess is None else guess
    # k = inf: Js = Jes > 1 bounds the in-plane stretch from below
    floor = ln_gp + 0.5 * (ln_gz - ln_lf) if law.incompressible else -math.inf
    try:
        ln_lam = _bracketed_root(balance, x0, 1e-3, decreasing=False, floor=floor)
    except (ValueError, OverflowError, FloatingPointError) as exc:
        raise ConvergenceError(
            f"no inclusion equilibrium at ln g_p = {ln_gp:g}, ln g_z = {ln_gz:g}: {exc}"
        ) from exc
    s = swelling(ln_lam)
    phi, q, X, ln_jes, T = _response(law, lam_f, ln_lam, s, ln_gp, ln_gz)
    fg = float(law.driving_stress(TENSOR, X, ln_jes, phi, q))
    gamma = float(law.growth_rate(TENSOR, np.asarray(fg)))
    dev = law.deviatoric_growth_rate(TENSOR, X)
    return InclusionState(
        lam=math.exp(ln_lam),
        Js=math.exp(s),
        q=q,
        pressure=-float(T[0, 0]),
        T33=float(T[2, 2]),
        fg=fg,
        gamma=gamma,
        Lg_p=gamma / 3.0 + float(dev[0, 0]),
        Lg_z=gamma / 3.0 + float(dev[2, 2]),
    )


@dataclass(frozen=True)
class InclusionRun:
    """Time series of the cylindrical inclusion (times over ``tau_g``).

    ``J_over_J0`` is the area ratio ``(lambda/lambda_f)^2``; ``pressure`` is ``P/G``;
    ``ln_gp``, ``ln_gz`` the logarithmic growth stretches; ``Jg = g_p^2 g_z``.
    """

    t: NDArray
    J_over_J0: NDArray
    pressure: NDArray
    Js: NDArray
    Jg: NDArray
    ln_gp: NDArray
    ln_gz: NDArray
    fg: NDArray
    T33: NDArray
    lam_f: float


def cylindrical_inclusion(
    law: Law,
    Gc_over_G: float,
    t_eval: ArrayLike,
    *,
    B_over_A: float = math.inf,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> InclusionRun:
    """Grow the cylindrical inclusion from the stress-free swollen state (fast diffusion).

    Integrates ``d(ln g_p, ln g_z)/dt = (L^g_11, L^g_33)`` (eq:volgrowthlaw,
    eq:spec_gr_direc) with the equilibrium of :func:`inclusion_equilibrium` solved at
    every evaluation (scipy ``solve_ivp``, LSODA).

    Parameters
    ----------
    law
        The growing material (dimensionless; ``f_star`` as the caller normalises it).
    Gc_over_G, B_over_A
        The matrix (see :func:`matrix_pressure`).
    t_eval
        Increasing output times over ``tau_g``, starting at 0.

    Raises
    ------
    ParameterError
        For bad times or matrix parameters.
    ConvergenceError
        When the integration fails (``partial``: the states computed up to then).
    """
    _check_matrix(Gc_over_G, B_over_A)
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size < 1 or not np.all(np.isfinite(t_eval)):
        raise ParameterError("t_eval must be a 1D array of finite times")
    if t_eval[0] != 0.0 or np.any(np.diff(t_eval) <= 0):
        raise ParameterError("t_eval must start at 0 and increase")
    lam_f = swollen_stretch(law)
    last = [None]

    def state(y) -> InclusionState:
        guess = None if last[0] is None else math.log(last[0].lam)
        st = inclusion_equilibrium(
            law, lam_f, Gc_over_G, float(y[0]), float(y[1]), B_over_A=B_over_A, guess=guess
        )
        last[0] = st
        return st

    def rhs(_t, y):
        st = state(y)
        return [st.Lg_p, st.Lg_z]

    state(np.zeros(2))  # the stress-free start
    if t_eval.size == 1:
        ys = np.zeros((2, 1))
    else:
        try:
            sol = solve_ivp(
                rhs,
                (0.0, float(t_eval[-1])),
                [0.0, 0.0],
                method="LSODA",
                t_eval=t_eval,
                rtol=rtol,
                atol=atol,
            )
        except ConvergenceError as exc:
            raise ConvergenceError(str(exc), partial=last[0]) from exc
        if sol.status != 0:
            raise ConvergenceError(
                f"the inclusion's growth could not be integrated: {sol.message}",
                time=float(sol.t[-1]) if sol.t.size else 0.0,
                partial=sol,
            )
        ys = sol.y
    states = []
    last[0] = None
    for y in ys.T:
        states.append(state(y))
    return InclusionRun(
        t=t_eval,
        J_over_J0=np.array([(st.lam / lam_f) ** 2 for st in states]),
        pressure=np.array([st.pressure for st in states]),
        Js=np.array([st.Js for st in states]),
        Jg=np.exp(2.0 * ys[0] + ys[1]),
        ln_gp=ys[0].copy(),
        ln_gz=ys[1].copy(),
        fg=np.array([st.fg for st in states]),
        T33=np.array([st.T33 for st in states]),
        lam_f=lam_f,
    )


def homeostatic_area_ratio(
    P_h_over_G: float, Gc_over_G: float, B_over_A: float = math.inf
) -> float:
    """``J/J0 = lambda_a^2`` at which the matrix pressure reaches ``P_h`` (module docstring).

    ``inf`` when ``G_c = 0`` or a finite matrix never reaches ``P_h``.
    """
    _check_matrix(Gc_over_G, B_over_A)
    if P_h_over_G <= 0:
        return 1.0
    if Gc_over_G == 0:
        return math.inf

    def excess(ln_la: float) -> float:
        return float(matrix_pressure(math.exp(ln_la), Gc_over_G, B_over_A)) - P_h_over_G

    hi = 1.0
    while excess(hi) < 0:
        hi *= 2.0
        if hi > 700:
            return math.inf
    return math.exp(2.0 * brentq(excess, 0.0, hi, xtol=1e-15, rtol=1e-15))
