"""The least-squares solve of a fit: :func:`fit`, with its solves in a process pool.

:func:`scipy.optimize.least_squares` (``method = "trf"``, bounds, ``x_scale``)
minimises the weighted residuals of a :class:`~swellgrow.analysis.fitting.problem.FitProblem`
with forward-difference Jacobians; at the optimum a central-difference Jacobian
gives the :mod:`~swellgrow.analysis.fitting.uncertainty`.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from typing import Any

import numpy as np

from swellgrow.analysis.data import TIME_UNITS
from swellgrow.analysis.fit_config import FitConfig
from swellgrow.analysis.fitting.problem import FitError, FitProblem
from swellgrow.analysis.fitting.result import FitResult, ParameterEstimate
from swellgrow.analysis.fitting.uncertainty import Uncertainty, uncertainty
from swellgrow.errors import SwellgrowError

__all__ = ["fit"]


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


def _estimates(
    problem: FitProblem,
    z: np.ndarray,
    values: dict[str, float],
    unc: Uncertainty,
    notes: list[str],
) -> list[ParameterEstimate]:
    """Each free parameter's estimate with its interval; a note for each one at a bound.

    ``z`` the optimum (the fitted variables), ``values`` every parameter's value there,
    ``unc`` its :func:`~swellgrow.analysis.fitting.uncertainty.uncertainty`.
    """
    statuses, se, q = unc.statuses, unc.std_errors, unc.t_quantile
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
    return estimates


def _datasets(
    config: FitConfig,
    problem: FitProblem,
    z: np.ndarray,
    values: dict[str, float],
    r: np.ndarray,
    notes: list[str],
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Each dataset with the model, its residuals and the fitted curve; the fitted scenarios.

    ``r`` the weighted residuals at the optimum ``z``; a curve that cannot be computed is
    left empty, with a note.
    """
    opts = config.options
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

    return datasets, scenarios


def fit(
    config: FitConfig,
    *,
    log: Callable[[str], None] | None = None,
    workers: int | None = None,
) -> FitResult:
    """Fit the free parameters of ``config`` to its datasets (see :mod:`swellgrow.analysis.fit`).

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
            problem.optimizer_residuals,
            problem.z0,
            jac=problem.optimizer_jacobian,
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
    unc = uncertainty(problem, z, r, jac)
    statuses, notes, q = unc.statuses, unc.notes, unc.t_quantile
    values = problem.values(z)
    estimates = _estimates(problem, z, values, unc, notes)
    identifiable = all(st == "determined" for st in statuses)
    if not problem.weighted:
        notes.append(
            "no errors given for some datasets: unit weights, uncertainties from the "
            "scatter of the residuals"
        )
    if problem.failures:
        notes.append(f"{len(problem.failures)} trial points failed (rejected by the optimiser)")

    datasets, scenarios = _datasets(config, problem, z, values, r, notes)
    return FitResult(
        parameters=estimates,
        covariance=unc.covariance,
        correlation=unc.correlation,
        chi2=float(r @ r),
        dof=unc.dof,
        reduced_chi2=unc.reduced_chi2,
        n_data=problem.n_data,
        singular_values=unc.singular_values,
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
