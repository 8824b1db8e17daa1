"""The fit problem: parameters -> scenarios -> weighted residuals and their Jacobian.

A :class:`FitProblem` builds each dataset's scenario at a trial parameter vector
(output times = the data times, converted with ``tau_g`` when the data are in
physical time), solves it and returns the weighted residuals ``(model - data) /
error`` of all datasets, cached, with finite-difference Jacobians whose solves
run as one batch (a process pool maps them, see
:mod:`~swellgrow.analysis.fitting.least_squares`).  The accuracy rules (solver
tolerance, step) are described in :mod:`swellgrow.analysis.fit`.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from swellgrow.analysis.config_base import TIME_SCALE, ConfigError, set_parameter
from swellgrow.analysis.data import TIME_UNITS
from swellgrow.analysis.fit_config import FitConfig, FreeParameter
from swellgrow.errors import ConvergenceError, SwellgrowError
from swellgrow.models.spherical import FIT_RTOL as SPHERICAL_FIT_RTOL_MODEL

#: The largest error (sigma, in the residuals' units) of a data point: ``1/sigma^2``
#: stays a normal double below it, so that the chi^2 of residuals of the data's own
#: size is representable (the reported chi^2 of a good fit may still underflow).
MAX_SIGMA = 1.0 / math.sqrt(float(np.finfo(float).tiny))

__all__ = [
    "MAX_SIGMA",
    "SPHERICAL_FIT_RTOL",
    "FitError",
    "FitProblem",
    "fmt_values",
    "solve_series",
]

#: Solver tolerance of the spherical model during a fit (rtol and atol; default atol 1e-5).
#: The spherical model's fit tolerance (one source: the model).
SPHERICAL_FIT_RTOL = SPHERICAL_FIT_RTOL_MODEL


class FitError(SwellgrowError):
    """A fit cannot be carried out (e.g. the model fails at the initial guess)."""


def _default_fit_rtol(model: str) -> float | None:
    """The model's solver tolerance for fits (``None``: its own default is tight enough)."""
    from swellgrow.models.registry import MODELS

    return MODELS[model].default_fit_rtol if model in MODELS else None


def _solver_tightened(model: str) -> bool:
    # asked of the model: a default tolerance too loose for finite differences (the
    # spherical model's), whose atol is a relative error (logarithmic unknowns)
    from swellgrow.models.registry import MODELS

    return model in MODELS and MODELS[model].fit_atol_follows_rtol


def _fd_step(rtol: float | None) -> float:
    """Default relative finite-difference step: 100 x the solver tolerance, in [1e-6, 1e-3]."""
    r = 1e-10 if rtol is None else rtol
    return float(min(1e-3, max(1e-6, 100.0 * r)))


# ---------------------------------------------------------------------------


class FitProblem:
    """Residuals and Jacobians of a fit as functions of the fitted variables ``z``.

    ``z_j = x_j`` for a linear parameter and ``log10 x_j`` for one with
    ``log = true``.  Failed solves (the model does not converge or the trial
    point is infeasible) give a large constant residual, which the trust region
    rejects; they are counted in :attr:`failures`.
    """

    def __init__(self, config: FitConfig, log: Callable[[str], None] | None = None) -> None:
        self.config = config
        self.free: tuple[FreeParameter, ...] = config.free
        self.names = [p.name for p in self.free]
        self.log = log
        opts = config.options
        self.base_solver = dict(config.base.get("solver") or {})
        base_rtol = self.base_solver.get("rtol")
        if opts.rtol is not None:
            self.rtol: float | None = opts.rtol
        elif base_rtol is not None:
            self.rtol = float(base_rtol)
        else:
            self.rtol = _default_fit_rtol(config.model)
        self.diff_step = opts.diff_step if opts.diff_step is not None else _fd_step(self.rtol)
        if self.rtol is not None and self.diff_step < 10 * self.rtol:
            raise ConfigError(
                f"{config.where}: fit.diff_step: {self.diff_step:g} is below 10 x the solver "
                f"tolerance rtol = {self.rtol:g}"
            )
        self.z0 = np.array([self._to_z(p, p.initial) for p in self.free])
        self.lower = np.array([self._to_z(p, p.lower) for p in self.free])
        self.upper = np.array([self._to_z(p, p.upper) for p in self.free])
        self.scale = np.array(
            [
                (abs(z) if z != 0 else 0.0) or (hi - lo)
                for z, lo, hi in zip(self.z0, self.lower, self.upper, strict=True)
            ]
        )
        self.scale = np.where(self.scale > 0, self.scale, 1.0)
        self.n_data = sum(d.data.time.size for d in config.datasets)
        if self.n_data <= len(self.free):
            raise ConfigError(
                f"{config.where}: parameters: {len(self.free)} free parameters for "
                f"{self.n_data} data points; need more data points than parameters"
            )
        self.sigmas = [self._sigma(d) for d in config.datasets]
        for spec, sigma in zip(config.datasets, self.sigmas, strict=True):
            if not np.all(sigma < MAX_SIGMA):
                raise ConfigError(
                    f"{config.where}: dataset {spec.name!r}: errors up to {np.max(sigma):.3g} "
                    f"(in the residuals' units), above {MAX_SIGMA:.3g}, where 1/sigma^2 "
                    f"underflows in double precision: give errors the data can be fitted with"
                )
        self.optimizer_scale = self._optimizer_scale()
        self.weighted = all(
            d.data.error is not None or d.sigma is not None for d in config.datasets
        )
        if opts.absolute_sigma and not self.weighted:
            raise ConfigError(
                f"{config.where}: fit.absolute_sigma: needs errors for every dataset (an error "
                "column, or relative_error / error in [[datasets]])"
            )
        if opts.residuals == "log":
            for d in config.datasets:
                if np.any(d.data.value <= 0):
                    raise ConfigError(f"{config.where}: fit.residuals: 'log' needs positive data")
        self.n_solves = 0
        self.n_evaluations = 0
        self.failures: list[str] = []
        self._cache: dict[bytes, np.ndarray | None] = {}
        # model values behind each cached residual, so the report needs no re-solve
        self._predicted: dict[bytes, list[np.ndarray]] = {}
        self._failed_at: dict[bytes, str] = {}
        #: how a batch of solves is mapped: ``map``, or a process pool's ``map``
        self.map: Callable[..., Any] = map
        self.penalty: float | None = None
        # validate the scenarios at the initial values (one-line errors naming the dataset)
        from swellgrow.scenario import ScenarioError, parse_scenario

        values = self.values(self.z0)
        for spec in config.datasets:
            try:
                parse_scenario(self.scenario(spec, values))
            except ScenarioError as exc:
                raise ConfigError(
                    f"{config.where}: dataset {spec.name!r}: scenario at the initial values: {exc}"
                ) from None

    # --- variables --------------------------------------------------------

    @staticmethod
    def _to_z(p: FreeParameter, x: float) -> float:
        return math.log10(x) if p.log else float(x)

    def values(self, z: np.ndarray) -> dict[str, float]:
        """Natural parameter values (``tau_g`` in its configured unit) for fitted variables z."""
        return {
            p.name: float(10.0**zj) if p.log else float(zj)
            for p, zj in zip(self.free, z, strict=True)
        }

    def tau_g_seconds(self, values: dict[str, float]) -> float | None:
        if TIME_SCALE in values:
            unit = self.config.tau_g_unit
            return values[TIME_SCALE] * (TIME_UNITS[unit] or 1.0)
        return self.config.tau_g

    # --- scenarios ----------------------------------------------------------

    def scenario(
        self, spec, values: dict[str, float], output: np.ndarray | None = None
    ) -> dict[str, Any]:
        """The scenario mapping of dataset ``spec`` at ``values`` (output at the data times)."""
        scn = copy.deepcopy(self.config.base)
        if spec.loading is not None:
            if spec.loading:
                scn["loading"] = copy.deepcopy(spec.loading)
            else:
                scn.pop("loading", None)
        for name, v in {**self.config.fixed, **values}.items():
            if name != TIME_SCALE:
                set_parameter(scn, name, v)
        tau = self.tau_g_seconds(values)
        grid = np.unique(spec.data.model_time(tau)) if output is None else output
        t_end = float(grid[-1])
        if spec.burst_time is not None:
            per = TIME_UNITS[spec.data.time_unit]
            burst = spec.burst_time if per is None else spec.burst_time * per / tau
            scn["loading"]["shell"]["burst_time"] = float(burst)
            t_end = max(t_end, float(burst))
        scn["time"] = {"t_end": t_end, "output": [float(v) for v in grid]}
        if self.rtol is not None:
            solver = {**scn.get("solver", {}), "rtol": self.rtol}
            if _solver_tightened(self.config.model) and "atol" not in self.base_solver:
                solver["atol"] = self.rtol
            scn["solver"] = solver
        return scn

    def _optimizer_scale(self) -> float:
        """The common factor the optimiser's residuals are divided by: 1, or a power of 2.

        SciPy's ``gtol`` is absolute, so with errors far larger than the data (weighted
        residuals of order ``1/relative_error``) the optimiser would stop at the initial
        values.  Where the RMS of ``|value|/sigma`` (``1/sigma`` for log residuals) is
        below 1, the residuals and the Jacobian the optimiser sees are divided by the
        power of 2 below it, exactly, so that they are of order one; the minimiser is
        the same.  Otherwise 1: the residuals are used as they are.
        """
        log = self.config.options.residuals == "log"
        ratios = np.concatenate(
            [
                (1.0 if log else np.abs(d.data.value)) / sigma
                for d, sigma in zip(self.config.datasets, self.sigmas, strict=True)
            ]
        )
        top = float(np.max(ratios))
        rms = top * float(np.sqrt(np.mean((ratios / top) ** 2))) if top > 0 else 0.0
        if not 0.0 < rms < 1.0:
            return 1.0
        return 2.0 ** math.floor(math.log2(rms))

    def optimizer_residuals(self, z: np.ndarray) -> np.ndarray:
        """:meth:`residuals` over :attr:`optimizer_scale`, for the optimiser."""
        return self.residuals(z) / self.optimizer_scale

    def optimizer_jacobian(self, z: np.ndarray, *args: Any) -> np.ndarray:
        """:meth:`jac_for_least_squares` over :attr:`optimizer_scale`, for the optimiser."""
        return self.jac_for_least_squares(z) / self.optimizer_scale

    def _sigma(self, spec) -> np.ndarray:
        d = spec.data
        if d.error is not None:
            sigma = d.error.copy()
        elif spec.sigma is not None:
            kind, v = spec.sigma
            sigma = v * np.abs(d.value) if kind == "relative" else np.full(d.value.size, v)
        else:
            sigma = np.ones(d.value.size)
        if self.config.options.residuals == "log":
            sigma = sigma / np.abs(d.value)
        return sigma

    def solve_dataset(self, spec, values: dict[str, float], output=None):
        """Solve the scenario of one dataset; the model result."""
        from swellgrow.scenario import parse_scenario
        from swellgrow.solve import solve

        self.n_solves += 1
        return solve(parse_scenario(self.scenario(spec, values, output)))

    def _tasks(self, values: dict[str, float]) -> list[tuple[dict[str, Any], str]]:
        return [(self.scenario(spec, values), spec.data.quantity) for spec in self.config.datasets]

    def _assemble(self, values: dict[str, float], series: list[np.ndarray]) -> list[np.ndarray]:
        out = []
        tau = self.tau_g_seconds(values)
        for spec, s in zip(self.config.datasets, series, strict=True):
            grid, inverse = np.unique(spec.data.model_time(tau), return_inverse=True)
            if s.size != grid.size:
                raise ConvergenceError(
                    f"dataset {spec.name!r}: the model returned {s.size} of {grid.size} "
                    "output times"
                )
            out.append(s[inverse])
        return out

    def predict(self, z: np.ndarray) -> list[np.ndarray]:
        """Model values at the data points of every dataset (raises on solver failure).

        Reuses the solves behind :meth:`try_residuals` at the same ``z``.
        """
        if self.try_residuals(z) is None:
            raise ConvergenceError(self.failure_at(z))
        return self._predicted[np.asarray(z, dtype=float).tobytes()]

    def failure_at(self, z: np.ndarray) -> str:
        """Why the model failed at ``z`` (a point :meth:`try_residuals` returned ``None`` for)."""
        return self._failed_at[np.asarray(z, dtype=float).tobytes()]

    def _weighted(self, predicted: list[np.ndarray]) -> np.ndarray:
        parts = []
        log = self.config.options.residuals == "log"
        for spec, pred, sigma in zip(self.config.datasets, predicted, self.sigmas, strict=True):
            y = spec.data.value
            if log:
                with np.errstate(divide="ignore", invalid="ignore"):
                    diff = np.log(pred) - np.log(y)
            else:
                diff = pred - y
            parts.append(diff / sigma)
        r = np.concatenate(parts)
        if not np.all(np.isfinite(r)):
            raise ConvergenceError("non-finite model values")
        return r

    def try_residuals_many(self, zs: list[np.ndarray]) -> list[np.ndarray | None]:
        """Weighted residuals at several points (``None`` where the model fails), cached.

        All solves of the batch (points x datasets) go to :attr:`map` at once, so a
        process pool (``workers > 1``) evaluates them in parallel.
        """
        if len(self._cache) > 256:  # before the look-ups below, which must all hit
            self._cache.clear()
            self._predicted.clear()
            self._failed_at.clear()
        keys = [np.asarray(z, dtype=float).tobytes() for z in zs]
        todo = [i for i, k in enumerate(keys) if k not in self._cache]
        todo = [i for n, i in enumerate(todo) if keys[i] not in {keys[j] for j in todo[:n]}]
        batch, owners = [], []
        for i in todo:
            values = self.values(zs[i])
            for task in self._tasks(values):
                batch.append(task)
                owners.append(i)
        outcomes = list(self.map(_solve_task, batch)) if batch else []
        self.n_solves += len(batch)
        for i in todo:
            values = self.values(zs[i])
            mine = [outcomes[k] for k, o in enumerate(owners) if o == i]
            failed = [msg for ok, msg in mine if not ok]
            r = None
            if failed:
                message = failed[0]
            else:
                try:
                    predicted = self._assemble(values, [s for _, s in mine])
                    r = self._weighted(predicted)
                    self._predicted[keys[i]] = predicted
                except SwellgrowError as exc:
                    message = str(exc)
            if r is None:
                msg = f"{fmt_values(values)}: {message}"
                self.failures.append(msg)
                self._failed_at[keys[i]] = msg
                if self.log:
                    self.log(f"  model failed at {msg}")
            self._cache[keys[i]] = r
        return [self._cache[k] for k in keys]

    def try_residuals(self, z: np.ndarray) -> np.ndarray | None:
        """Weighted residuals at ``z``, or ``None`` when the model fails there (cached)."""
        return self.try_residuals_many([z])[0]

    def residuals(self, z: np.ndarray) -> np.ndarray:
        """Weighted residuals for :func:`scipy.optimize.least_squares` (penalty on failure)."""
        self.n_evaluations += 1
        r = self.try_residuals(z)
        if r is None:
            if self.penalty is None:
                raise FitError(f"the model fails at the initial values: {self.failure_at(z)}")
            return np.full(self.n_data, self.penalty)
        if self.penalty is None:
            self.penalty = 1e3 * (float(np.max(np.abs(r))) + self.optimizer_scale)
        if self.log:
            self.log(
                f"  evaluation {self.n_evaluations}: chi2 = {float(r @ r):.6g} at "
                f"{fmt_values(self.values(z))}"
            )
        return r

    def jacobian(self, z: np.ndarray, central: bool = False) -> np.ndarray:
        """Finite-difference Jacobian of the residuals in the fitted variables.

        Step ``h_j = diff_step x scale_j``; forward (backward at the upper bound, or
        when the forward point fails), central with ``central = True`` where both
        points lie within the bounds.  The perturbed points are evaluated as one batch.
        """
        z = np.asarray(z, dtype=float)
        f0 = self.try_residuals(z)
        if f0 is None:
            raise ConvergenceError(f"model failure at {fmt_values(self.values(z))}")
        p = z.size
        h = self.diff_step * self.scale
        up_ok = z + h <= self.upper
        down_ok = z - h >= self.lower
        plus: dict[int, np.ndarray | None] = {}
        minus: dict[int, np.ndarray | None] = {}

        def run(wanted: list[tuple[int, int]]) -> None:
            points = [_shift(z, j, sign * h[j]) for j, sign in wanted]
            for (j, sign), r in zip(wanted, self.try_residuals_many(points), strict=True):
                (plus if sign > 0 else minus)[j] = r

        wanted = [(j, 1) for j in range(p) if up_ok[j]]
        wanted += [(j, -1) for j in range(p) if down_ok[j] and (central or not up_ok[j])]
        run(wanted)
        # the other side where the first choice failed
        run([(j, -1) for j in range(p) if plus.get(j) is None and j not in minus and down_ok[j]])
        jac = np.empty((f0.size, p))
        for j in range(p):
            fp, fm = plus.get(j), minus.get(j)
            if central and fp is not None and fm is not None:
                jac[:, j] = (fp - fm) / (2 * h[j])
            elif fp is not None:
                jac[:, j] = (fp - f0) / h[j]
            elif fm is not None:
                jac[:, j] = (f0 - fm) / h[j]
            else:
                raise ConvergenceError(
                    f"the model fails on both sides of {self.names[j]} at "
                    f"{fmt_values(self.values(z))}: no derivative"
                )
        return jac

    def jac_for_least_squares(self, z: np.ndarray, *args: Any) -> np.ndarray:
        return self.jacobian(z, central=False)


def solve_series(scn: dict[str, Any], quantity: str) -> tuple[bool, Any]:
    """Solve a scenario mapping; ``(True, values of quantity)`` or ``(False, message)``."""
    from swellgrow.scenario import parse_scenario
    from swellgrow.solve import solve

    try:
        res = solve(parse_scenario(scn))
    except SwellgrowError as exc:
        return False, str(exc)
    return True, np.asarray(getattr(res, quantity), dtype=float)


def _solve_task(task: tuple[dict[str, Any], str]) -> tuple[bool, Any]:
    return solve_series(*task)


def _shift(z: np.ndarray, j: int, h: float) -> np.ndarray:
    out = z.copy()
    out[j] += h
    return out


def fmt_values(values: dict[str, float]) -> str:
    return ", ".join(f"{k} = {v:.8g}" for k, v in values.items())


# ---------------------------------------------------------------------------
