"""Variable-step BDF of order 1-3 for implicit index-1 DAEs ``F(t, x, x') = 0``.

Each step solves ``F(t_{n+1}, x, D(x)) = 0`` for ``x = x_{n+1}``, where ``D`` is the
variable-step, variable-coefficient BDF difference quotient of order ``k`` (the
derivative at ``t_{n+1}`` of the polynomial through ``x_{n+1}`` and the last ``k``
accepted points), by a globalised Newton method with an exact banded Jacobian from
:func:`swellgrow.numerics.jacobian.banded_jacobian`, factorised by LAPACK's banded
LU and reused while Newton contracts well.

The local error of the differential components is estimated from the distance
between the corrector and the polynomial extrapolated through the last ``k + 1``
points (Milne's device); its constant is computed for the actual step ratios
(``2/11`` for BDF2 at constant steps) and the step is controlled to
``rtol``/``atol``.  The order starts at one after every (re)start and rises to
``BDFOptions.order`` as history accumulates.  Steps land exactly on requested
output times and on restart times, where the history is reset (e.g. when a
confining shell bursts).  The order, the difference quotient, the predictor, the
error constant and the step policy are :mod:`swellgrow.numerics.step_control`'s,
which the finite elements' time stepping shares.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import lapack

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.numerics.jacobian import banded_jacobian
from swellgrow.numerics.step_control import (
    FAILURE_SHRINK,
    MAX_RATIO,
    accepted_factor,
    difference_weights,
    landing_time,
    local_error_constant,
    order_of,
    predict,
    rejected_factor,
    step_floor,
)

__all__ = [
    "BDF",
    "C0_REFACTOR",
    "MAX_RATIO",
    "NEWTON_TOL",
    "ROUNDOFF_RESIDUAL",
    "BDFOptions",
    "BDFStats",
    "IntegratorState",
]

#: Refactorise ``dF/dx + c0 dF/dxdot`` when ``c0`` (~1/h) moved by more than this;
#: a smaller mismatch only slows the simplified Newton iteration slightly.
C0_REFACTOR = 0.2

#: Newton stops when the distance to the solution, estimated from the last correction
#: and the observed contraction rate, is below this fraction of the error tolerance.
NEWTON_TOL = 1e-2

#: A row-equilibrated residual this small is round-off: failing there means the
#: tolerances are tighter than double precision allows for the problem's conditioning.
ROUNDOFF_RESIDUAL = 1e-10


@dataclass
class BDFStats:
    """Solver statistics reported with every result."""

    steps: int = 0
    rejected_steps: int = 0
    newton_iterations: int = 0
    newton_failures: int = 0
    jacobians: int = 0
    factorisations: int = 0
    residual_evaluations: int = 0

    def as_dict(self) -> dict[str, int]:
        return dict(self.__dict__)


@dataclass
class BDFOptions:
    """Tolerances and limits of :class:`BDF` (times in the model's units).

    ``order`` is the highest BDF order used (1, 2 or 3).  The first ``order`` steps
    after a start run at lower order (BDF1, BDF1, BDF2 for order 3), so the global
    error of a fixed-step run is of order ``min(order, 2)`` unless it starts from
    an exact history (``start``).
    """

    order: int = 2
    rtol: float = 1e-6
    atol: float = 1e-8
    h0: float = 1e-5
    h_max: float = math.inf
    fixed_step: float | None = None
    max_newton: int = 20
    max_steps: int = 200_000


@dataclass
class _History:
    """The last ``size`` accepted points, oldest first."""

    size: int = 3
    t: list[float] = field(default_factory=list)
    x: list[np.ndarray] = field(default_factory=list)

    def push(self, t: float, x: np.ndarray) -> None:
        self.t.append(t)
        self.x.append(x)
        if len(self.t) > self.size:
            self.t.pop(0)
            self.x.pop(0)

    def order(self, max_order: int) -> int:
        """The order of the next step: as high as the history allows (BDF1 at a start)."""
        return order_of(len(self.t), max_order)


class BDF:
    """Integrator for ``F(t, x, xdot) = 0``; ``differential`` marks components with ``xdot``.

    ``F`` must return an array of the broadcast shape and the result type of ``x`` and
    ``xdot`` (either may be complex: the Jacobian is taken by complex steps).

    ``lower``/``upper`` bound the band of the Jacobian ``dF/dx``; ``batched`` says
    that ``residual`` accepts states with a leading batch axis (faster Jacobians);
    ``constant_mass`` that ``dF/dxdot`` does not depend on the state (then it is
    differentiated once).
    """

    def __init__(
        self,
        residual: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
        n: int,
        differential: np.ndarray,
        lower: int,
        upper: int,
        options: BDFOptions,
        *,
        batched: bool = False,
        constant_mass: bool = False,
    ) -> None:
        self.F = residual
        self.batched = batched
        self.constant_mass = constant_mass
        self._jd_const: np.ndarray | None = None
        self.n = n
        self.diff = differential
        self.lower, self.upper = lower, upper
        self.opt = options
        self.stats = BDFStats()
        self._lu: np.ndarray | None = None
        self._parts: tuple[np.ndarray, np.ndarray] | None = None
        self._c0 = 1.0
        self._band_rows: np.ndarray | None = None
        self._band_valid: np.ndarray | None = None
        if options.order not in MAX_RATIO:
            raise ValueError(f"BDF order must be 1, 2 or 3, got {options.order!r}")

    def invalidate(self) -> None:
        """Forget the Jacobian (after a change of the equations)."""
        self._lu = None
        self._parts = None

    # ------------------------------------------------------------------ norms
    def _weights(self, x: np.ndarray) -> np.ndarray:
        return 1.0 / (self.opt.atol + self.opt.rtol * np.abs(x))

    @staticmethod
    def _norm(v: np.ndarray, w: np.ndarray) -> float:
        vw = v * w
        return math.sqrt(float(np.dot(vw, vw)) / vw.size)

    def scaled_residual(self, res: np.ndarray) -> float:
        """RMS of the residual with rows equilibrated by the current Jacobian."""
        return self._norm(res, self._rows)

    # ------------------------------------------------------------------ Newton
    @np.errstate(invalid="ignore", divide="ignore", over="ignore")
    def solve_newton(
        self,
        fun: Callable[[np.ndarray], np.ndarray],
        x0: np.ndarray,
        t: float,
        jacobian: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> np.ndarray:
        """Globalised Newton for ``fun(x) = 0`` from ``x0``.

        ``jacobian(x)`` returns the banded Jacobian at ``x``; by default it is the
        complex-step Jacobian of ``fun``.  The last factorisation is reused when no
        new one was requested (see :meth:`step`).

        Damping follows the natural monotonicity test (Deuflhard): a step ``lam dx``
        is accepted when the next simplified Newton correction, in the
        error-weighted norm, shrinks by ``1 - lam/4``.  That test does not depend on
        how the equations are scaled (stresses, fluxes and constraints differ by
        orders of magnitude here), unlike a residual norm.  The Jacobian is reused
        while corrections contract by 0.5 or better.  Converged when the weighted
        correction, or the distance to the solution estimated from it and the
        contraction rate (``theta / (1 - theta) |dx|``), is below ``NEWTON_TOL`` (a
        hundredth of the error tolerance).
        """
        if jacobian is None:

            def jacobian(x):
                self.stats.jacobians += 1
                self.stats.residual_evaluations += (
                    1 if self.batched else self.lower + self.upper + 1
                )
                return banded_jacobian(fun, x, self.lower, self.upper, batched=self.batched)

        x = x0.copy()
        fresh = False  # the factorised Jacobian is the one at the current iterate
        if self._lu is None:
            self._factor(jacobian(x))
            fresh = True
        res = fun(x)
        self.stats.residual_evaluations += 1
        if not np.all(np.isfinite(res)):
            raise ConvergenceError("residual not finite at the predicted state", time=t)
        dx = self._solve(res)
        safety = 1.0  # theta/(1 - theta) of the last full simplified-Newton step, at most 1
        for _ in range(self.opt.max_newton):
            w = self._weights(x)
            ndx = self._norm(dx, w)
            # the rate-based estimate only once the correction is within the tolerance:
            # one contraction sample is too little to trust for a larger one
            if ndx < NEWTON_TOL or (ndx <= 1.0 and ndx * safety < NEWTON_TOL):
                return x + dx
            lam, accepted, theta, dx_bar, x_try, r_try = 1.0, False, 1.0, dx, x, res
            while lam >= 1e-4:
                x_try = x + lam * dx
                r_try = fun(x_try)
                self.stats.residual_evaluations += 1
                if np.all(np.isfinite(r_try)):
                    dx_bar = self._solve(r_try)
                    theta = self._norm(dx_bar, w) / ndx
                    if theta < 1.0 - 0.25 * lam:
                        accepted = True
                        break
                lam *= 0.5
            self.stats.newton_iterations += 1
            if not accepted:
                if not fresh:  # a stale Jacobian: rebuild it here and try again
                    self._factor(jacobian(x))
                    fresh = True
                    safety = 1.0  # the failure has just shown the old rate to be wrong
                    dx = self._solve(res)
                    continue
                self.stats.newton_failures += 1
                nres = self.scaled_residual(res)
                raise ConvergenceError(
                    f"Newton's method stalled (weighted correction {ndx:.3e}, "
                    f"scaled residual {nres:.3e})",
                    time=t,
                    residual=nres,
                )
            x, res = x_try, r_try
            if lam == 1.0 and theta < 0.5:
                safety = theta / (1.0 - theta)
                dx, fresh = dx_bar, False  # simplified Newton: keep the Jacobian
            else:
                safety = 1.0
                self._factor(jacobian(x))
                fresh = True
                dx = self._solve(res)
        self.stats.newton_failures += 1
        nres = self.scaled_residual(res)
        hint = ""
        if nres < ROUNDOFF_RESIDUAL:
            hint = (
                "; the residual is at round-off level: rtol/atol ask for more than it allows "
                "(loosen them, e.g. to 1e-9)"
            )
        raise ConvergenceError(
            f"Newton's method did not converge in {self.opt.max_newton} iterations "
            f"(scaled residual {nres:.3e}){hint}",
            time=t,
            residual=nres,
        )

    def _solve(self, res: np.ndarray) -> np.ndarray:
        """Newton correction ``-J^-1 res`` with the stored factorisation."""
        rhs = (-res * self._rows)[:, None]
        sol, info = lapack.dgbtrs(self._lu, self.lower, self.upper, rhs, self._piv)
        if info != 0:  # pragma: no cover - LAPACK argument error
            raise ConvergenceError(f"banded solve failed (info = {info})")
        return sol[:, 0]

    def _factor(self, ab: np.ndarray) -> None:
        """Equilibrate the rows of a banded Jacobian and LU-factorise it."""
        self.stats.factorisations += 1
        n, kl, ku = self.n, self.lower, self.upper
        if self._band_rows is None:
            rows_of = np.arange(n)[None, :] + np.arange(ab.shape[0])[:, None] - ku
            self._band_valid = (rows_of >= 0) & (rows_of < n)
            self._band_rows = np.clip(rows_of, 0, n - 1)
        valid, rows_of = self._band_valid, self._band_rows
        # the largest entry of each row: band diagonal d holds row j + d - ku in column j
        absab = np.abs(ab)
        rowmax = np.zeros(n)
        for d in range(ab.shape[0]):
            shift = d - ku
            lo, hi = max(0, -shift), min(n, n - shift)
            np.maximum(
                rowmax[lo + shift : hi + shift],
                absab[d, lo:hi],
                out=rowmax[lo + shift : hi + shift],
            )
        rowmax[rowmax == 0] = 1.0
        self._rows = 1.0 / rowmax
        work = np.zeros((2 * kl + ku + 1, n))
        work[kl:, :] = np.where(valid, ab * self._rows[rows_of], 0.0)
        lu, piv, info = lapack.dgbtrf(work, kl, ku, overwrite_ab=1)
        if info > 0:
            raise ConvergenceError(f"singular Jacobian (zero pivot in column {info - 1})")
        self._lu, self._piv = lu, piv

    # ------------------------------------------------------------------ stepping
    def _coefficients(self, hist: _History, t_new: float) -> tuple[float, np.ndarray]:
        """``D(x) = c0 x + rest``: the BDF difference quotient of the next step's order."""
        k = hist.order(self.opt.order)
        a = difference_weights(hist.t, t_new, k)
        rest = a[1] * hist.x[-1]
        for j in range(2, k + 1):
            rest = rest + a[j] * hist.x[-j]
        return float(a[0]), rest

    def _predict(self, hist: _History, t_new: float) -> np.ndarray:
        """Extrapolation through the last ``k + 1`` points (``k`` the next step's order)."""
        return predict(hist.t, hist.x, t_new, hist.order(self.opt.order))

    def step(self, hist: _History, t_new: float, x_pred: np.ndarray) -> np.ndarray:
        """Solve one BDF step to ``t_new`` from the predictor ``x_pred``; returns ``x_{n+1}``.

        The Jacobian of the step, ``dF/dx + c0 dF/dxdot``, is kept as its two parts,
        so that a new step size only needs a new factorisation, not new derivatives.
        """
        c0, rest = self._coefficients(hist, t_new)
        diff = self.diff

        def xdot_of(x):
            xdot = np.zeros_like(x)
            xdot[..., diff] = c0 * x[..., diff] + rest[diff]
            return xdot

        def fun(x):
            return self.F(t_new, x, xdot_of(x))

        def jacobian(x):
            xd = xdot_of(x)
            kw = dict(batched=self.batched)
            jx = banded_jacobian(lambda v: self.F(t_new, v, xd), x, self.lower, self.upper, **kw)
            jd = self._jd_const
            if jd is None:
                jd = banded_jacobian(
                    lambda v: self.F(t_new, x, v), xd, self.lower, self.upper, **kw
                )
                self.stats.residual_evaluations += 1 if self.batched else jx.shape[0]
                if self.constant_mass:
                    self._jd_const = jd
            self._parts = (jx, jd)
            self._c0 = c0
            self.stats.jacobians += 1
            self.stats.residual_evaluations += 1 if self.batched else jx.shape[0]
            return jx + c0 * jd

        if self._parts is None:
            self._lu = None  # whatever is factorised belongs to another function
        elif self._lu is None or abs(c0 / self._c0 - 1.0) > C0_REFACTOR:
            self._factor(self._parts[0] + c0 * self._parts[1])
            self._c0 = c0
        return self.solve_newton(fun, x_pred, t_new, jacobian)

    def _error(self, hist: _History, x_new: np.ndarray, x_pred: np.ndarray, t_new: float) -> float:
        """Weighted local error of the step just solved (needs ``k + 1`` past points)."""
        const = local_error_constant(hist.t, t_new, hist.order(self.opt.order))
        w = self._weights(x_new)[self.diff]
        return self._norm(const * (x_new - x_pred)[self.diff], w)

    def integrate(
        self,
        t0: float,
        x0: np.ndarray,
        t_end: float,
        t_out: np.ndarray,
        *,
        record: Callable[[float, np.ndarray], None],
        restarts: tuple[float, ...] = (),
        on_restart: Callable[[float, np.ndarray], np.ndarray] | None = None,
        progress: Callable[[float], None] | None = None,
        on_step: Callable[[float, np.ndarray], None] | None = None,
        stops: tuple[float, ...] = (),
        on_stop: Callable[[float, IntegratorState], None] | None = None,
        start: IntegratorState | None = None,
    ) -> np.ndarray:
        """Integrate from a consistent ``x0`` to ``t_end``, calling ``record`` at ``t_out``.

        At each time in ``restarts`` the history is reset and ``on_restart(t, x)``
        returns the consistent state to continue from.  ``on_step(t, x)`` sees every
        accepted step, ``progress(t)`` its time.  At each time in ``stops`` the
        integrator lands exactly, forgets its Jacobian and hands ``on_stop(t, state)``
        its :class:`IntegratorState`; integrating with that state as ``start`` (``x0``
        and ``t0`` are then its last point) continues exactly as if it had not stopped.
        Raises :class:`ConvergenceError` with the time of failure.
        """
        opt = self.opt
        outputs = {float(t) for t in t_out}
        restart_set = {float(t) for t in restarts if t0 < t < t_end}
        stop_set = {float(t) for t in stops if t0 < t < t_end}
        size = opt.order + 1
        hist = _History(size)
        if start is None:
            hist.push(t0, x0.copy())
            if t0 in outputs:
                record(t0, x0)
            h = opt.fixed_step or opt.h0
            t, x = t0, x0
        else:
            for ti, xi in zip(start.hist_t, start.hist_x, strict=True):
                hist.push(ti, xi.copy())
            t, x, h = hist.t[-1], hist.x[-1].copy(), opt.fixed_step or start.h
            self.stats = BDFStats(**start.stats.as_dict())
            self.invalidate()
            self._jd_const = None
        marks = sorted({m for m in outputs | restart_set | stop_set | {t_end} if t < m <= t_end})
        while marks:
            target = marks[0]
            h = min(h, opt.h_max)
            t_new = landing_time(t, h, target)
            if self.stats.steps + self.stats.rejected_steps >= opt.max_steps:
                raise ConvergenceError(
                    f"more than {opt.max_steps} steps (accepted and rejected)", time=t
                )
            try:
                x_pred = self._predict(hist, t_new)  # Newton's start and the error estimate
                x_new = self.step(hist, t_new, x_pred)
            except ConvergenceError as exc:
                if opt.fixed_step is not None or (t_new - t) < step_floor(t):
                    raise ConvergenceError(str(exc), time=t_new, residual=exc.residual) from exc
                self.stats.rejected_steps += 1
                h = FAILURE_SHRINK * (t_new - t)
                self.invalidate()
                continue
            k = hist.order(opt.order)  # the order of the step just solved
            err = 0.0  # no estimate: the first step, or a fixed step
            if opt.fixed_step is None and len(hist.t) >= 2:
                err = self._error(hist, x_new, x_pred, t_new)
                if not err <= 1.0:  # NaN included
                    self.stats.rejected_steps += 1
                    h = (t_new - t) * rejected_factor(err, k)
                    if h < step_floor(t):
                        raise ConvergenceError(
                            f"step size {h:.3e} too small for the error tolerance "
                            f"(error estimate {err:.3e}): a singularity or blow-up?",
                            time=t,
                        )
                    continue
            self.stats.steps += 1
            h_taken = t_new - t
            t, x = t_new, x_new
            hist.push(t, x.copy())
            factor = accepted_factor(err, k, hist.order(opt.order))  # capped by the next order
            if progress is not None:
                progress(t)
            if on_step is not None:
                on_step(t, x)
            if opt.fixed_step is None:
                h = h_taken * factor
            if t != target:
                continue
            marks.pop(0)
            if t in restart_set:  # first: an output at a restart reports the state after it
                if on_restart is not None:
                    x = on_restart(t, x)
                hist = _History(size)
                hist.push(t, x.copy())
                h = opt.fixed_step or max(opt.h0, 1e-3 * h_taken)
                self.invalidate()
            if t in outputs:
                record(t, x)
            if t in stop_set:
                # a run started from this state has no Jacobian (its constant mass part
                # included, whose evaluation is counted): neither have we, for equal statistics
                self.invalidate()
                self._jd_const = None
                if on_stop is not None:
                    state = IntegratorState(list(hist.t), list(hist.x), h, self.stats)
                    on_stop(t, state)
        return x


@dataclass(frozen=True)
class IntegratorState:
    """All :meth:`BDF.integrate` needs to continue a run: history, next step, statistics.

    ``hist_t``/``hist_x``: the last accepted points, oldest first; ``h``: the next step
    size; ``stats``: the statistics so far (copied in and out: a state is a value).
    """

    hist_t: list[float]
    hist_x: list[np.ndarray]
    h: float
    stats: BDFStats

    def __post_init__(self) -> None:
        object.__setattr__(self, "stats", BDFStats(**self.stats.as_dict()))

    def as_dict(self) -> dict:
        """Plain lists, arrays and numbers (``hist_t``, ``hist_x``, ``h``, ``stats``)."""
        return dict(
            hist_t=list(self.hist_t),
            hist_x=np.array(self.hist_x),
            h=self.h,
            stats=self.stats.as_dict(),
        )

    @classmethod
    def from_dict(cls, state: dict, n: int) -> IntegratorState:
        """The state of :meth:`as_dict` for ``n`` unknowns, checked (``ParameterError``)."""
        hist_t, hist_x, h, stats = _check_resume(state, n)
        return cls(hist_t, hist_x, h, stats)


def _check_resume(resume: dict, n: int) -> tuple[list[float], list[np.ndarray], float, BDFStats]:
    """The history, step size and statistics of a ``resume`` state, or ``ParameterError``.

    A state that no run of :meth:`BDF.integrate` can have produced is refused rather
    than continued into a result that would look valid.
    """
    try:
        hist_t = np.asarray(resume["hist_t"], dtype=float)
        hist_x = np.asarray(resume["hist_x"], dtype=float)
        h = float(resume["h"])
        saved = resume["stats"]
    except (KeyError, TypeError, ValueError) as exc:
        raise ParameterError(f"resume: not an integrator state ({exc!r})") from None
    # a longer history (e.g. of a higher-order run) is fine: only its last points are used
    if hist_t.ndim != 1 or hist_t.size == 0:
        raise ParameterError(f"resume: the history has shape {hist_t.shape}, not (n >= 1,)")
    if not (np.all(np.isfinite(hist_t)) and np.all(np.diff(hist_t) > 0)):
        raise ParameterError("resume: the history times are not finite and strictly increasing")
    if hist_x.shape != (hist_t.size, n) or not np.all(np.isfinite(hist_x)):
        raise ParameterError(
            f"resume: the history states have shape {hist_x.shape}, not {(hist_t.size, n)}, "
            "or are not finite"
        )
    if not (math.isfinite(h) and h > 0):
        raise ParameterError(f"resume: the step size {h!r} is not finite and positive")
    fields = set(BDFStats().as_dict())
    if (
        not isinstance(saved, dict)
        or not set(saved) <= fields  # a count left out starts at zero
        or not all(
            isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in saved.values()
        )
    ):
        raise ParameterError(
            "resume: the solver statistics must be a dict of non-negative integers "
            f"(keys among {', '.join(sorted(fields))}), got {saved!r}"
        )
    return list(hist_t.tolist()), list(hist_x), h, BDFStats(**saved)
