"""Fit model parameters to measured growth curves by bounded nonlinear least squares.

A :class:`~swellgrow.analysis.config.FitConfig` names a base scenario, one or more
datasets (each with its own loading, e.g. the free and the confined tumor cases,
which then share one parameter set) and the free parameters with bounds.  For a
trial parameter vector each dataset's scenario is built (output times = the data
times, converted with ``tau_g`` when the data are in physical time) and solved.
The weighted residuals ``(model - data) / error`` of all datasets are minimised
with :func:`scipy.optimize.least_squares` (``method = "trf"``, bounds, ``x_scale``).

Accuracy of the derivatives.  The parameter Jacobian is computed by finite
differences of whole solves, so the solver error must be far below the change a
step causes: the solver tolerance is tightened during a fit (spherical model:
``rtol = atol = 1e-6`` instead of its default ``atol = 1e-5``; uniform model: its default
``1e-10``) and the relative step is ``diff_step = 100 x rtol`` (clipped to
``[1e-6, 1e-3]``), i.e. two orders of magnitude above the solver's relative
error.  Forward differences drive the iterations; the Jacobian at the optimum,
from which the uncertainties are computed, uses central differences (one-sided
at a bound).  Parameters with ``log = true`` are fitted as ``log10``.

Uncertainties.  ``cov = (J^T J)^-1`` (in the fitted variables), scaled by the
reduced chi-square unless ``absolute_sigma = true``; standard errors, Student-t
confidence intervals (log parameters: intervals transformed back, hence
asymmetric) and the correlation matrix follow.  These are local (linearised)
estimates; ``--bayes`` samples the posterior with emcee for a global picture.

Identifiability.  The singular values of the Jacobian with columns scaled by the
parameters' typical sizes show directions the data do not constrain.  A parameter
is *not determined* when it lies in a numerically null direction (its column is
nearly zero: e.g. ``eta`` in free growth of the uniform model, where the growth
rate is 1 whatever ``eta``, or a very favourable ``eta`` against a soft
confinement), and *poorly determined* when its confidence interval is wider
than the value itself or than its bounds.  Estimates at a bound are flagged too.
"""

from __future__ import annotations

import copy
import csv
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from swellgrow.analysis.config import (
    TIME_SCALE,
    ConfigError,
    FitConfig,
    FreeParameter,
    set_parameter,
)
from swellgrow.analysis.data import TIME_UNITS
from swellgrow.errors import ConvergenceError, SwellgrowError

#: Solver tolerance of the spherical model during a fit (rtol and atol; default atol 1e-5).
SPHERICAL_FIT_RTOL = 1e-6
#: Relative singular value below which a direction counts as numerically null.
NULL_RCOND = 1e-7
#: Relative singular value below which a direction is reported as weakly determined.
WEAK_RCOND = 1e-3


class FitError(SwellgrowError):
    """A fit cannot be carried out (e.g. the model fails at the initial guess)."""


def _fd_step(rtol: float | None) -> float:
    """Default relative finite-difference step: 100 x the solver tolerance, in [1e-6, 1e-3]."""
    r = 1e-10 if rtol is None else rtol
    return float(min(1e-3, max(1e-6, 100.0 * r)))


# ---------------------------------------------------------------------------
# the problem: parameters -> scenarios -> residuals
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
            self.rtol = SPHERICAL_FIT_RTOL if config.model == "spherical" else None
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
            if self.config.model == "spherical" and "atol" not in self.base_solver:
                # its differential unknowns are logarithms: atol is their relative error
                solver["atol"] = self.rtol
            scn["solver"] = solver
        return scn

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
                msg = f"{_fmt_values(values)}: {message}"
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
            self.penalty = 1e3 * (float(np.max(np.abs(r))) + 1.0)
        if self.log:
            self.log(
                f"  evaluation {self.n_evaluations}: chi2 = {float(r @ r):.6g} at "
                f"{_fmt_values(self.values(z))}"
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
            raise ConvergenceError(f"model failure at {_fmt_values(self.values(z))}")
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
                    f"{_fmt_values(self.values(z))}: no derivative"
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


def _fmt_values(values: dict[str, float]) -> str:
    return ", ".join(f"{k} = {v:.8g}" for k, v in values.items())


# ---------------------------------------------------------------------------
# result
# ---------------------------------------------------------------------------


@dataclass
class ParameterEstimate:
    """One fitted parameter with its uncertainty and identifiability status."""

    name: str
    estimate: float
    std_error: float
    ci_lower: float
    ci_upper: float
    lower: float
    upper: float
    log: bool = False
    unit: str | None = None
    initial: float = math.nan
    status: str = "determined"  # determined | poorly determined | not determined
    at_bound: bool = False

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class FitResult:
    """Estimates, uncertainties, goodness of fit, identifiability and fitted curves."""

    parameters: list[ParameterEstimate]
    covariance: np.ndarray  # of the fitted variables (log10 for log parameters)
    correlation: np.ndarray
    chi2: float
    dof: int
    reduced_chi2: float
    n_data: int
    singular_values: np.ndarray
    identifiable: bool
    diagnosis: list[str]
    datasets: list[dict[str, Any]]
    success: bool
    message: str
    settings: dict[str, Any]
    stats: dict[str, Any]
    scenarios: dict[str, dict[str, Any]] = field(default_factory=dict)
    posterior: dict[str, Any] | None = None

    @property
    def estimates(self) -> dict[str, float]:
        return {p.name: p.estimate for p in self.parameters}

    def __getitem__(self, name: str) -> ParameterEstimate:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        return dict(
            parameters=[p.as_dict() for p in self.parameters],
            covariance=self.covariance.tolist(),
            correlation=self.correlation.tolist(),
            chi2=self.chi2,
            dof=self.dof,
            reduced_chi2=self.reduced_chi2,
            n_data=self.n_data,
            singular_values=self.singular_values.tolist(),
            identifiable=self.identifiable,
            diagnosis=self.diagnosis,
            datasets=self.datasets,
            success=self.success,
            message=self.message,
            settings=self.settings,
            stats=self.stats,
            scenarios=self.scenarios,
            posterior=self.posterior,
        )


def _uncertainty(problem: FitProblem, z: np.ndarray, r: np.ndarray, jac: np.ndarray) -> tuple:
    """Covariance, correlation, singular values, reduced chi2, dof, statuses, notes, std
    errors (fitted variables) and the t quantile at the optimum."""
    from scipy import stats

    opts = problem.config.options
    m, p = jac.shape
    dof = m - p
    chi2 = float(r @ r)
    red = chi2 / dof
    scaled = jac * problem.scale  # columns: residual change per typical parameter change
    _, s, vt = np.linalg.svd(scaled, full_matrices=False)
    s_max = float(s[0]) if s.size and s[0] > 0 else 0.0
    rel = s / s_max if s_max > 0 else np.zeros_like(s)
    null = rel <= NULL_RCOND
    inv = np.where(null, 0.0, 1.0 / np.where(null, 1.0, s) ** 2)
    cov_scaled = (vt.T * inv) @ vt
    cov = cov_scaled * np.outer(problem.scale, problem.scale)
    if not opts.absolute_sigma:
        cov = cov * red
    undetermined = np.zeros(p, dtype=bool)
    for k in np.flatnonzero(null):
        undetermined |= np.abs(vt[k]) > 0.05
    col_norm = np.linalg.norm(scaled, axis=0)
    undetermined |= col_norm <= NULL_RCOND * max(float(col_norm.max()), 1e-300)
    var = np.diag(cov).copy()
    var[undetermined] = np.inf
    q = float(stats.t.ppf(0.5 * (1.0 + opts.confidence), dof))
    se = np.sqrt(np.maximum(var, 0.0))
    statuses, notes = [], []
    for j, par in enumerate(problem.free):
        width = problem.upper[j] - problem.lower[j]
        half = q * se[j]
        if undetermined[j]:
            statuses.append("not determined")
            notes.append(
                f"{par.name}: not determined by the data (its Jacobian column lies in a "
                "numerically null direction: changing it does not change the model at the "
                "data points)"
            )
            continue
        # a decade for log parameters; the value itself (5% of the bounds near zero)
        size = 1.0 if par.log else max(abs(z[j]), 0.05 * width)
        if half > size or 2 * half > width:
            statuses.append("poorly determined")
            what = "a factor 10" if par.log else "the value itself"
            notes.append(
                f"{par.name}: poorly determined (the {opts.confidence:.0%} interval is wider "
                f"than {what} or than the bounds)"
            )
        else:
            statuses.append("determined")
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.sqrt(np.diag(cov))
        corr = cov / np.outer(d, d)
    corr[undetermined, :] = np.nan
    corr[:, undetermined] = np.nan
    np.fill_diagonal(corr, 1.0)
    for k in np.flatnonzero((rel <= WEAK_RCOND) & ~null):
        involved = [problem.names[j] for j in np.flatnonzero(np.abs(vt[k]) > 0.3)]
        notes.append(
            f"weakly determined direction in the parameters (mostly {', '.join(involved)}): "
            f"singular value {rel[k]:.2e} of the largest"
        )
    for i in range(p):
        for j in range(i + 1, p):
            if np.isfinite(corr[i, j]) and abs(corr[i, j]) > 0.99:
                notes.append(
                    f"{problem.names[i]} and {problem.names[j]} are strongly correlated "
                    f"(correlation {corr[i, j]:+.4f})"
                )
    cov_out = cov.copy()
    cov_out[undetermined, :] = np.inf
    cov_out[:, undetermined] = np.inf
    return cov_out, corr, s, red, dof, statuses, notes, se, q


class _pool:
    """Context: evaluate the problem's batches of solves in ``workers`` spawned processes."""

    def __init__(self, problem: FitProblem, workers: int) -> None:
        self.problem, self.workers, self.executor = problem, workers, None

    def __enter__(self):
        if self.workers > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            ctx = multiprocessing.get_context("spawn")
            self.executor = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx)
            self.problem.map = self.executor.map
        return self

    def __exit__(self, *exc):
        self.problem.map = map
        if self.executor is not None:
            self.executor.shutdown()


def fit(
    config: FitConfig,
    *,
    log: Callable[[str], None] | None = None,
    workers: int | None = None,
) -> FitResult:
    """Fit the free parameters of ``config`` to its datasets (see the module docstring).

    ``log(message)`` receives one line per model evaluation of the optimiser.
    ``workers > 1`` (default: ``[fit] workers``, 1) evaluates the solves of each
    finite-difference Jacobian (parameters x datasets) in that many processes.

    Raises
    ------
    FitError
        If the model fails at the initial values.
    ConfigError
        If the configuration is inconsistent (e.g. fewer data than parameters).
    """
    from scipy.optimize import least_squares

    t0 = _time.perf_counter()
    problem = FitProblem(config, log=log)
    opts = config.options
    with _pool(problem, opts.workers if workers is None else workers):
        res = least_squares(
            problem.residuals,
            problem.z0,
            jac=problem.jac_for_least_squares,
            bounds=(problem.lower, problem.upper),
            method="trf",
            x_scale=problem.scale,
            xtol=opts.xtol,
            ftol=opts.ftol,
            gtol=opts.gtol,
            max_nfev=opts.max_nfev,
        )
        z = np.asarray(res.x, dtype=float)
        r = problem.try_residuals(z)
        if r is None:
            raise FitError(f"the model fails at the optimum: {problem.failure_at(z)}")
        jac = problem.jacobian(z, central=True)
    cov, corr, s, red, dof, statuses, notes, se, q = _uncertainty(problem, z, r, jac)

    values = problem.values(z)
    estimates = []
    for j, par in enumerate(problem.free):
        x = values[par.name]
        if par.log:
            lo, hi = 10.0 ** (z[j] - q * se[j]), 10.0 ** (z[j] + q * se[j])
            sd = x * math.log(10.0) * se[j]
        else:
            lo, hi, sd = x - q * se[j], x + q * se[j], se[j]
        width = problem.upper[j] - problem.lower[j]
        at_bound = bool(
            z[j] - problem.lower[j] <= 1e-6 * width or problem.upper[j] - z[j] <= 1e-6 * width
        )
        if at_bound:
            notes.append(
                f"{par.name}: the estimate is at a bound ({x:.6g}); the data may favour values "
                "beyond it and the interval assumes an interior optimum"
            )
        estimates.append(
            ParameterEstimate(
                name=par.name,
                estimate=x,
                std_error=float(sd),
                ci_lower=float(lo),
                ci_upper=float(hi),
                lower=par.lower,
                upper=par.upper,
                log=par.log,
                unit=par.unit,
                initial=par.initial,
                status=statuses[j],
                at_bound=at_bound,
            )
        )
    identifiable = all(st == "determined" for st in statuses)
    if not problem.weighted:
        notes.append(
            "no errors given for some datasets: unit weights, uncertainties from the "
            "scatter of the residuals"
        )
    if problem.failures:
        notes.append(f"{len(problem.failures)} trial points failed (rejected by the optimiser)")

    predicted = problem.predict(z)
    tau = problem.tau_g_seconds(values)
    datasets = []
    offset = 0
    scenarios = {}
    for spec, pred in zip(config.datasets, predicted, strict=True):
        d = spec.data
        n = d.time.size
        entry: dict[str, Any] = dict(
            name=spec.name,
            file=str(d.path) if d.path is not None else None,
            quantity=d.quantity,
            condition=d.condition,
            time_unit=d.time_unit,
            time=d.time.tolist(),
            data=d.value.tolist(),
            error=d.error.tolist() if d.error is not None else None,
            model=pred.tolist(),
            residual=r[offset : offset + n].tolist(),
            chi2=float(r[offset : offset + n] @ r[offset : offset + n]),
            synthetic=d.synthetic,
        )
        offset += n
        scenarios[spec.name] = problem.scenario(spec, values)
        t_model = d.model_time(tau)
        dense = np.linspace(0.0, float(t_model.max()), opts.curve_points)
        try:
            cres = problem.solve_dataset(spec, values, output=dense)
            series = np.asarray(getattr(cres, d.quantity), dtype=float)
            per = TIME_UNITS[d.time_unit]
            t_user = cres.t if per is None else np.asarray(cres.t) * tau / per
            entry["curve_time"] = np.asarray(t_user, dtype=float).tolist()
            entry["curve"] = series.tolist()
        except SwellgrowError as exc:
            entry["curve_time"], entry["curve"] = [], []
            notes.append(f"dataset {spec.name}: the fitted curve could not be computed ({exc})")
        datasets.append(entry)

    return FitResult(
        parameters=estimates,
        covariance=cov,
        correlation=corr,
        chi2=float(r @ r),
        dof=dof,
        reduced_chi2=red,
        n_data=problem.n_data,
        singular_values=s,
        identifiable=identifiable,
        diagnosis=notes,
        datasets=datasets,
        success=bool(res.success),
        message=str(res.message),
        settings=dict(
            model=config.model,
            rtol=problem.rtol,
            diff_step=problem.diff_step,
            residuals=opts.residuals,
            absolute_sigma=opts.absolute_sigma,
            confidence=opts.confidence,
            t_quantile=q,
            x_scale=problem.scale.tolist(),
            fitted_variables=[f"log10({p.name})" if p.log else p.name for p in problem.free],
            fixed=dict(config.fixed),
            tau_g_seconds_fixed=config.tau_g,
            tau_g_unit=config.tau_g_unit,
        ),
        stats=dict(
            optimizer_evaluations=int(res.nfev),
            jacobian_evaluations=int(res.njev) if res.njev is not None else None,
            model_solves=problem.n_solves,
            failed_points=len(problem.failures),
            optimality=float(res.optimality),
            seconds=_time.perf_counter() - t0,
        ),
        scenarios=scenarios,
    )


# ---------------------------------------------------------------------------
# Bayesian posterior sampling (optional extra)
# ---------------------------------------------------------------------------


def sample_posterior(
    config: FitConfig,
    result: FitResult,
    *,
    walkers: int | None = None,
    steps: int | None = None,
    burn: int | None = None,
    thin: int | None = None,
    seed: int | None = None,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Sample the posterior of the free parameters with emcee (the ``bayes`` extra).

    Likelihood: Gaussian in the weighted residuals, the errors rescaled by the
    reduced chi-square of ``result`` unless ``absolute_sigma``; prior: uniform in
    the fitted variables within the bounds (log-uniform for ``log = true``).  The
    walkers start in a small ball around the least-squares estimate.  Settings
    default to the ``[bayes]`` table.  Returns a summary dict (mean, std, median
    and the central interval of each parameter, acceptance fraction,
    autocorrelation times) with the flattened ``samples``; it is also stored as
    ``result.posterior``.
    """
    try:
        import emcee
    except ImportError as exc:
        raise SwellgrowError(
            'posterior sampling needs emcee: pip install "swellgrow[bayes]"'
        ) from exc

    b = config.bayes
    problem = FitProblem(config)
    p = len(problem.free)
    nw = walkers if walkers is not None else (b.walkers or max(8, 2 * p + 2))
    nw += nw % 2
    if nw < 2 * p:
        raise ConfigError(f"{config.where}: bayes.walkers: need at least {2 * p} walkers")
    n_steps = steps if steps is not None else b.steps
    n_burn = burn if burn is not None else (b.burn if b.burn >= 0 else n_steps // 4)
    n_thin = thin if thin is not None else b.thin
    rng_seed = seed if seed is not None else b.seed
    if not 0 <= n_burn < n_steps:
        raise ConfigError(f"{config.where}: bayes.burn: must be below steps = {n_steps}")
    scale = 1.0 if config.options.absolute_sigma else max(result.reduced_chi2, 1e-300)
    z_hat = np.array([problem._to_z(par, result[par.name].estimate) for par in problem.free])

    def log_prob(z: np.ndarray) -> float:
        if np.any(z < problem.lower) or np.any(z > problem.upper):
            return -np.inf
        r = problem.try_residuals(z)
        if r is None:
            return -np.inf
        return -0.5 * float(r @ r) / scale

    width = problem.upper - problem.lower
    sd = np.sqrt(np.clip(np.diag(result.covariance), 0.0, None))
    spread = np.where(np.isfinite(sd) & (sd > 0), np.minimum(sd, 0.05 * width), 0.05 * width)
    rng = np.random.default_rng(rng_seed)
    start = z_hat + 0.1 * spread * rng.standard_normal((nw, p))
    start = np.clip(start, problem.lower + 1e-9 * width, problem.upper - 1e-9 * width)
    sampler = emcee.EnsembleSampler(nw, p, log_prob)
    sampler.random_state = np.random.RandomState(rng_seed % 2**32).get_state()
    t0 = _time.perf_counter()
    for i, _ in enumerate(sampler.sample(start, iterations=n_steps)):
        if log and (i + 1) % max(1, n_steps // 10) == 0:
            log(f"  emcee step {i + 1}/{n_steps}")
    chain = sampler.get_chain(discard=n_burn, thin=n_thin, flat=True)
    samples = np.empty_like(chain)
    for j, par in enumerate(problem.free):
        samples[:, j] = 10.0 ** chain[:, j] if par.log else chain[:, j]
    try:
        tau = emcee.autocorr.integrated_time(
            sampler.get_chain(discard=n_burn, thin=n_thin), quiet=True
        ).tolist()
    except Exception:  # noqa: BLE001 - too short a chain: report, do not fail
        tau = [math.nan] * p
    level = config.options.confidence
    lo_q, hi_q = 50 * (1 - level), 50 * (1 + level)
    summary = {}
    for j, name in enumerate(problem.names):
        col = samples[:, j]
        summary[name] = dict(
            mean=float(np.mean(col)),
            std=float(np.std(col, ddof=1)) if col.size > 1 else math.nan,
            median=float(np.median(col)),
            lower=float(np.percentile(col, lo_q)),
            upper=float(np.percentile(col, hi_q)),
        )
    post = dict(
        names=problem.names,
        parameters=summary,
        confidence=level,
        walkers=nw,
        steps=n_steps,
        burn=n_burn,
        thin=n_thin,
        seed=rng_seed,
        acceptance_fraction=float(np.mean(sampler.acceptance_fraction)),
        autocorrelation_time=tau,
        model_solves=problem.n_solves,
        seconds=_time.perf_counter() - t0,
        samples=samples.tolist(),
    )
    result.posterior = post
    return post


# ---------------------------------------------------------------------------
# report and files
# ---------------------------------------------------------------------------


def _g(v: float, fmt: str = ".6g") -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return format(v, fmt)


def format_report(result: FitResult) -> str:
    """A plain-text report: estimates with intervals, fit quality, correlations, diagnosis."""
    level = result.settings["confidence"]
    lines = [
        f"fit of the {result.settings['model']} model to {len(result.datasets)} dataset(s), "
        f"{result.n_data} points: {'converged' if result.success else 'NOT converged'} "
        f"({result.message})",
        f"  chi2 = {result.chi2:.6g}, dof = {result.dof}, reduced chi2 = "
        f"{result.reduced_chi2:.4g}"
        + ("" if result.settings["absolute_sigma"] else " (uncertainties scaled by it)"),
        f"  solver rtol = {_g(result.settings['rtol'], 'g')} (model default if -), "
        f"finite-difference step = {result.settings['diff_step']:g} (relative)",
        "",
        f"  {'parameter':<18} {'estimate':>13} {'std error':>11} "
        f"{f'{level:.0%} interval':>29}  {'bounds':<22} status",
    ]
    for p in result.parameters:
        unit = f" {p.unit}" if p.unit else ""
        ci = f"[{_g(p.ci_lower, '.5g')}, {_g(p.ci_upper, '.5g')}]"
        bounds = f"[{p.lower:g}, {p.upper:g}]" + (" log" if p.log else "")
        status = p.status + (", at bound" if p.at_bound else "")
        lines.append(
            f"  {p.name + unit:<18} {p.estimate:>13.7g} {_g(p.std_error, '.3g'):>11} "
            f"{ci:>29}  {bounds:<22} {status}"
        )
    if len(result.parameters) > 1:
        lines += ["", "  correlation matrix (fitted variables):"]
        names = [p.name for p in result.parameters]
        lines.append("  " + " " * 18 + "".join(f"{n[:10]:>11}" for n in names))
        for i, n in enumerate(names):
            row = "".join(f"{_g(float(c), '+.3f'):>11}" for c in result.correlation[i])
            lines.append(f"  {n:<18}{row}")
    sv = ", ".join(f"{v:.3e}" for v in result.singular_values)
    lines += ["", f"  singular values of the scaled Jacobian: {sv}"]
    lines.append(
        "  identifiability: "
        + ("all parameters determined" if result.identifiable else "NOT all parameters determined")
    )
    for note in result.diagnosis:
        lines.append(f"    - {note}")
    lines.append("")
    for d in result.datasets:
        lines.append(
            f"  dataset {d['name']}: {len(d['time'])} points, chi2 = {d['chi2']:.4g}"
            + (" (synthetic data)" if d["synthetic"] else "")
        )
    st = result.stats
    lines.append(
        f"  {st['model_solves']} model solves, {st['failed_points']} failed, {st['seconds']:.1f} s"
    )
    if result.posterior:
        post = result.posterior
        lines += [
            "",
            f"  posterior (emcee, {post['walkers']} walkers x {post['steps']} steps, burn "
            f"{post['burn']}, acceptance {post['acceptance_fraction']:.2f}):",
        ]
        for name, s in post["parameters"].items():
            lines.append(
                f"  {name:<18} median {s['median']:.7g}, mean {s['mean']:.7g}, std "
                f"{s['std']:.3g}, {post['confidence']:.0%} [{s['lower']:.5g}, {s['upper']:.5g}]"
            )
    return "\n".join(lines)


def write_fit_outputs(result: FitResult, out_dir: str | Path, *, plots: bool = True) -> list[Path]:
    """Write ``fit.json``, ``parameters.csv``, ``residuals.csv``, ``curves.csv`` and the PNGs.

    The PNGs (``fit_curves.png``, ``fit_residuals.png`` and with a posterior
    ``posterior.png``) need matplotlib (the ``plot`` extra); the data files are
    written first.
    """
    from swellgrow import __version__
    from swellgrow.io.atomic import atomic_open, atomic_write_text
    from swellgrow.io.jsonout import dumps

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    d = result.to_dict()
    d["swellgrow_version"] = __version__
    path = out / "fit.json"
    atomic_write_text(path, dumps(d, indent=1) + "\n")
    written.append(path)

    path = out / "parameters.csv"
    with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write(
            f"# swellgrow {__version__} fit: estimates, std errors, "
            f"{result.settings['confidence']:.0%} intervals\n"
        )
        w = csv.writer(fh)
        cols = [
            "name",
            "estimate",
            "std_error",
            "ci_lower",
            "ci_upper",
            "lower",
            "upper",
            "log",
            "unit",
            "status",
            "at_bound",
        ]
        w.writerow(cols)
        for p in result.parameters:
            w.writerow([_csv(getattr(p, c)) for c in cols])
    written.append(path)

    path = out / "residuals.csv"
    with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write("# residual = (model - data) / error (weighted; log residuals if chosen)\n")
        w = csv.writer(fh)
        w.writerow(["dataset", "time", "time_unit", "data", "error", "model", "residual"])
        for ds in result.datasets:
            err = ds["error"] or [math.nan] * len(ds["time"])
            for i, t in enumerate(ds["time"]):
                w.writerow(
                    [
                        ds["name"],
                        _csv(t),
                        ds["time_unit"],
                        _csv(ds["data"][i]),
                        _csv(err[i]),
                        _csv(ds["model"][i]),
                        _csv(ds["residual"][i]),
                    ]
                )
    written.append(path)

    path = out / "curves.csv"
    with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write("# fitted model curves at the estimates\n")
        w = csv.writer(fh)
        w.writerow(["dataset", "time", "time_unit", "quantity", "model"])
        for ds in result.datasets:
            for t, v in zip(ds["curve_time"], ds["curve"], strict=True):
                w.writerow([ds["name"], _csv(t), ds["time_unit"], ds["quantity"], _csv(v)])
    written.append(path)

    if result.posterior:
        path = out / "posterior_samples.csv"
        with atomic_open(path, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(result.posterior["names"])
            for row in result.posterior["samples"]:
                w.writerow([_csv(v) for v in row])
        written.append(path)
    if plots:
        written += plot_fit(result, out)
    return written


def _csv(v: Any) -> str:
    if isinstance(v, float):
        return (
            repr(v)
            if math.isfinite(v)
            else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
        )
    if v is None:
        return ""
    return str(v)


def plot_fit(result: FitResult, out_dir: str | Path) -> list[Path]:
    """Draw the fitted curves over the data and the weighted residuals (PNG, matplotlib)."""
    from swellgrow.io.atomic import atomic_path
    from swellgrow.io.plots import new_figure

    needs = dict(what="the fit plots", note="the CSV and JSON files are written")
    out = Path(out_dir)
    n = len(result.datasets)
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    written = []

    fig = new_figure((4.2 * ncols, 3.4 * nrows), **needs)
    for i, ds in enumerate(result.datasets):
        ax = fig.add_subplot(nrows, ncols, i + 1)
        data = np.array(ds["data"])
        ax.errorbar(
            ds["time"],
            data,
            yerr=ds["error"],
            fmt="o",
            ms=3.5,
            capsize=2,
            label="data" + (" (synthetic)" if ds["synthetic"] else ""),
            color="k",
        )
        if ds["curve"]:
            ax.plot(ds["curve_time"], ds["curve"], "-", color="C0", label="fit")
        if data.max() / max(data.min(), 1e-300) > 20:
            ax.set_yscale("log")
        ax.set_xlabel(f"time ({ds['time_unit']})")
        ax.set_ylabel(ds["quantity"])
        ax.set_title(f"{ds['name']}: {ds['condition']}"[:60], fontsize=9)
        ax.legend(fontsize=8)
    fig.suptitle(
        "fitted curves: " + ", ".join(f"{p.name} = {p.estimate:.4g}" for p in result.parameters),
        fontsize=9,
    )
    fig.tight_layout()
    path = out / "fit_curves.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    written.append(path)

    fig = new_figure((4.2 * ncols, 3.0 * nrows), **needs)
    for i, ds in enumerate(result.datasets):
        ax = fig.add_subplot(nrows, ncols, i + 1)
        ax.axhline(0.0, color="0.5", lw=0.8)
        for level in (-2.0, 2.0):
            ax.axhline(level, color="0.8", lw=0.8, ls="--")
        ax.plot(ds["time"], ds["residual"], "o", ms=3.5, color="C3")
        ax.set_xlabel(f"time ({ds['time_unit']})")
        ax.set_ylabel("(model - data) / error")
        ax.set_title(f"{ds['name']}: chi2 = {ds['chi2']:.3g}", fontsize=9)
    fig.tight_layout()
    path = out / "fit_residuals.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    written.append(path)

    if result.posterior:
        post = result.posterior
        samples = np.array(post["samples"])
        p = samples.shape[1]
        fig = new_figure((3.4 * p, 2.8), **needs)
        for j, name in enumerate(post["names"]):
            ax = fig.add_subplot(1, p, j + 1)
            ax.hist(samples[:, j], bins=40, color="C0", alpha=0.8)
            ax.axvline(result[name].estimate, color="k", lw=1, label="least squares")
            ax.set_xlabel(name)
        fig.tight_layout()
        path = out / "posterior.png"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=110, format="png")
        written.append(path)
    return written
