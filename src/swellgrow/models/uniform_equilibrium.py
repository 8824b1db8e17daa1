"""The equilibrium swelling of the uniform model at a growth state, under a loading.

:func:`swellgrow.models.uniform.solve_uniform` integrates ``ln Jg`` alone: at each
evaluation the swelling (the logit ``s`` of ``phi``) is the stable root of the
equilibrium residual (eq:eqb_sol_incomp, or the compressible pair above it) under the
pressure of the loading, constant or a confining shell (eq:Tb_shell, eq:lamb_confine,
eq:lama_confine).  :class:`Equilibrium` finds it: a few secant steps from the last root,
else an outward bracket and Brent's method, else a global search; against a rigid shell
the contact state in closed form or by bracketing.
"""

from __future__ import annotations

import math

import numpy as np

from swellgrow.errors import ConvergenceError
from swellgrow.models.loading import ConstantPressure, Loading
from swellgrow.physics import limits as L
from swellgrow.physics.roots import brentq

__all__ = ["Equilibrium", "SECANT_STEPS", "SECANT_XTOL", "S_DRY"]

#: Largest logit of ``phi`` searched for the equilibrium at t = 0.  The bracket search
#: (``limits.largest_root_logit``) doubles its upper end about 60 times, to ~6e19; an
#: equilibrium beyond 1e18 (``1 - phi < exp(-1e18)``: a body squeezed dry) is refused.
S_DRY = 1e18

#: Convergence of the swelling root in logit ``s``, as for Brent's method.
XTOL, RTOL_ROOT = 1e-15, 4 * np.finfo(float).eps
SECANT_STEPS = 8
SECANT_XTOL = 1e-14  # relative, in 1 + |s|: near the noise floor of the residual


class Equilibrium:
    """Equilibrium swelling (logit ``s``) at a growth state ``ln Jg`` under a loading."""

    def __init__(self, chi: float, g: float, k: float) -> None:
        self.chi, self.g, self.k = chi, g, k
        self.solves = 0
        self.residual_evaluations = 0
        self._slope: float | None = None  # d residual / d s at the last root found
        self._s_free: float | None = None  # the free state (rigid shells only)
        # roots under a constant pressure, which do not depend on ln Jg: solved once, so
        # that the growth rate is exactly constant there rather than noisy at round-off
        # (amplified by 1/f_g* near the feasibility limit eta -> eta_max)
        self.constant_roots: dict[float, float] = {}

    def _state(self, s: np.ndarray, ln_jg: float):
        """``(x, ln Je, ln J)`` at logit ``s``: what both the volume and the residual need.

        Logarithms throughout: ``J`` itself may exceed the largest double long before
        any output does (the overflow is caught where the outputs are formed).
        """
        x = L.LogitState.at(s)
        ln_je = L.ln_je_logit(x, self.chi, self.g, self.k)
        return x, ln_je, ln_jg + ln_je - x.lnphi

    def ln_volume(self, s: np.ndarray, ln_jg: float) -> np.ndarray:
        """``ln J`` of the body at logit ``s`` and growth ``ln Jg``."""
        return self._state(s, ln_jg)[2]

    def volume(self, s: np.ndarray, ln_jg: float) -> np.ndarray:
        with np.errstate(over="ignore"):
            return np.exp(self.ln_volume(s, ln_jg))

    def residual(self, s, ln_jg: float, loading: Loading) -> np.ndarray:
        x, ln_je, ln_j = self._state(np.asarray(s, dtype=float), ln_jg)
        pb = loading.pressure_ln(ln_j)
        # exp(ln Je) may overflow in the search far from the root: an inf residual there
        # only says which way the root lies
        with np.errstate(over="ignore", invalid="ignore"):
            return L.equilibrium_residual_logit(x, pb, self.chi, self.g, self.k, ln_je=ln_je)

    def pressure(self, s: float, ln_jg: float, loading: Loading) -> float:
        """``P_b/G`` on the body in the state ``(s, ln Jg)``."""
        if loading.rigid:
            # in contact the pressure is what holds this phi in equilibrium (eq:eqb_sol_incomp
            # solved for P_b; at the contact instant 0 up to round-off, never a tension)
            if self.contact_gap(ln_jg, loading, s) < 0.0:
                return 0.0
            x = L.LogitState.at(np.array([s]))
            return max(float(L.pressure_logit(x, self.chi, self.g, self.k)[0]), 0.0)
        return float(loading.pressure_ln(self.ln_volume(np.array([s]), ln_jg))[0])

    def solve(self, ln_jg: float, loading: Loading, guess: float | None) -> float:
        """Logit of the stable equilibrium; local bracketing from ``guess`` when given."""
        self.solves += 1
        if loading.rigid:
            return self._solve_rigid(ln_jg, loading, guess)
        if loading.shell is None:
            root = self.constant_roots.get(loading.constant)
            if root is None:
                root = self._solve(ln_jg, loading, guess)
                self.constant_roots[loading.constant] = root
            return root
        if loading.shell.Gc_over_G == 0 or self.contact_gap(ln_jg, loading, self.free_logit()) <= 0:
            # out of contact the shell exerts nothing: the free state, exactly (a new root
            # from each guess would differ at round-off, and the rate with it)
            return self.free_logit()
        return self._solve(ln_jg, loading, guess)

    def _solve(self, ln_jg: float, loading: Loading, guess: float | None) -> float:

        def h(s: float) -> float:
            self.residual_evaluations += 1
            return float(self.residual(np.array([s]), ln_jg, loading)[0])

        if guess is None or not math.isfinite(guess):
            s = self.largest_root(ln_jg, loading)
            if s is None:
                raise ConvergenceError(f"no swelling equilibrium at ln Jg = {ln_jg:.6g}")
            self._remember_slope(h, s)
            return s
        h0 = h(guess)
        if h0 == 0.0:
            return guess
        root = self._secant(h, guess, h0)
        if root is not None:
            return root
        root = _bracket_decreasing(h, guess, h0)
        if root is None:
            # the guess is too far for the local search (it reaches |s - guess| ~ 1e21):
            # e.g. a trial stage of a long DOP853 step jumped to a huge compression
            # (s ~ 1e70) and this one is back at moderate ln Jg; search globally
            root = self.largest_root(ln_jg, loading)
        if root is None:
            raise ConvergenceError(f"equilibrium swelling not bracketed at ln Jg = {ln_jg:.6g}")
        self._remember_slope(h, root)
        return root

    def largest_root(
        self, ln_jg: float, loading: Loading, s_start: float | None = None
    ) -> float | None:
        """The stable equilibrium by a global search, or ``None`` if there is none.

        ``None`` also when the root lies beyond logit ``S_DRY`` (a body squeezed dry),
        which the search (``limits.largest_root_logit``) cannot bracket.
        """
        h = lambda s: self.residual(s, ln_jg, loading)  # noqa: E731
        if float(h(np.array([S_DRY]))[0]) >= 0.0:
            return None
        if s_start is None:
            return L.largest_root_logit(h, 40.0)
        return L.largest_root_logit(h, 40.0, s_start)

    def _solve_rigid(self, ln_jg: float, loading: Loading, guess: float | None) -> float:
        """Equilibrium against a rigid shell: the free state, or ``J = Jc`` in contact.

        With the volume held at ``Jc`` the shell takes whatever pressure equilibrium
        needs; it is in contact exactly when that pressure is >= 0, i.e. when the free
        body would be larger than ``Jc`` (the equilibrium pressure rises with ``phi``).
        """
        s_c = self._contact_logit(ln_jg, loading, guess)
        if s_c is not None:
            x = L.LogitState.at(np.array([s_c]))
            if float(L.pressure_logit(x, self.chi, self.g, self.k)[0]) >= 0.0:
                return s_c
        return self.free_logit()

    def free_logit(self) -> float:
        """Logit of the free state (no pressure), which does not depend on ``ln Jg``."""
        if self._s_free is None:
            self._s_free = self.solve(0.0, ConstantPressure(0.0), None)
        return self._s_free

    def contact_gap(self, ln_jg: float, loading: Loading, s: float) -> float:
        """``ln(J/Jc)`` at the state ``(s, ln Jg)``: negative before contact."""
        return self.event_ln_volume(ln_jg, loading, s) - loading.ln_jc

    def event_ln_volume(self, ln_jg: float, loading: Loading, s: float) -> float:
        """The ``ln J`` the loading's events see at the state ``(s, ln Jg)``.

        The body's, except against a rigid shell: there the body volume sticks at ``Jc``
        (a gap of 0 up to round-off of either sign) once in contact, so the crossing is
        located on the free body's volume, which reaches ``Jc`` at the same ``ln Jg`` and
        crosses cleanly.
        """
        if loading.rigid:
            s = self.free_logit()
        return float(self.ln_volume(np.array([s]), ln_jg)[0])

    def _contact_logit(self, ln_jg: float, loading: Loading, guess: float | None):
        """Logit at which ``J = Jc`` (eq:lama_confine with ``lambda_a = 1``), or ``None``.

        ``None`` when no such state exists: the growth volume alone exceeds ``Jc``.
        """
        target = loading.ln_jc - ln_jg  # ln(Je / phi) = ln(Jc / Jg)
        if math.isinf(self.k):  # Je = 1: phi = Jg / Jc in closed form
            if target <= 0.0:
                return None
            return -target - math.log(-math.expm1(-target))

        def f(s: float) -> float:
            self.residual_evaluations += 1
            x = L.LogitState.at(np.array([s]))
            return float((L.ln_je_logit(x, self.chi, self.g, self.k) - x.lnphi)[0]) - target

        # ln(Je/phi) falls from +80 at s = -80 towards -inf as phi -> 1
        start = guess if guess is not None and math.isfinite(guess) else 0.0
        return _bracket_decreasing(f, start, f(start))

    def _remember_slope(self, h, root: float) -> None:
        """Slope at a root found by bracketing, for the next solve's secant steps."""
        d = 1e-7 * (1.0 + abs(root))
        self._slope = (h(root + d) - h(root - d)) / (2.0 * d)

    def _secant(self, h, s0: float, h0: float) -> float | None:
        """The root near ``s0`` by secant steps from the last root's slope, or ``None``.

        Successive solves (the stages of one time step) move the root very little, so
        two or three secant steps replace a bracketing search and ~10 Brent steps.
        ``None`` (the caller brackets instead) as soon as a step does not halve the
        residual or the slope turns non-negative: only the stable root, where the
        residual decreases, is accepted.
        """
        slope = self._slope
        for _ in range(SECANT_STEPS):
            if slope is None or not slope < 0.0:
                return None
            s1 = s0 - h0 / slope
            if abs(s1 - s0) <= SECANT_XTOL * (1.0 + abs(s1)):
                # superlinear convergence: the error is far below this last step
                self._slope = slope
                return s1
            h1 = h(s1)
            if h1 == 0.0:
                self._slope = slope
                return s1
            if not math.isfinite(h1) or abs(h1) > 0.5 * abs(h0):
                return None
            slope = (h1 - h0) / (s1 - s0)
            s0, h0 = s1, h1
        return None


def _bracket_decreasing(h, guess: float, h0: float) -> float | None:
    """Root of a function decreasing through it, bracketed outwards from ``guess``.

    Moves up if ``h0 = h(guess)`` is positive, down if not, doubling the step; ``None``
    if no sign change is found (or only a non-finite value).
    """
    direction = 1.0 if h0 > 0 else -1.0
    step, a = 1e-3, guess
    for _ in range(80):
        b = guess + direction * step
        hb = h(b)
        if math.isnan(hb):
            return None
        if (hb < 0) == (h0 > 0) or hb == 0.0:
            lo, hi = (a, b) if a < b else (b, a)
            return float(brentq(h, lo, hi, xtol=XTOL, rtol=RTOL_ROOT))
        a, step = b, step * 2.0
    return None
