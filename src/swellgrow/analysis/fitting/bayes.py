"""Posterior sampling of the fitted parameters with emcee (the optional ``bayes`` extra)."""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from typing import Any

import numpy as np

from swellgrow.analysis.config_base import ConfigError
from swellgrow.analysis.fit_config import FitConfig
from swellgrow.analysis.fitting.problem import FitProblem
from swellgrow.analysis.fitting.result import FitResult
from swellgrow.errors import SwellgrowError

__all__ = ["sample_posterior"]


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
    # residuals over FitProblem.optimizer_scale (of order one): chi^2 / reduced chi^2 is
    # the same, and neither underflows where the errors are far larger than the data
    c = 1.0 if config.options.absolute_sigma else problem.optimizer_scale
    scale = 1.0 if config.options.absolute_sigma else max(result.reduced_chi2 / c**2, 1e-300)
    z_hat = np.array([problem._to_z(par, result[par.name].estimate) for par in problem.free])

    def log_prob(z: np.ndarray) -> float:
        if np.any(z < problem.lower) or np.any(z > problem.upper):
            return -np.inf
        r = problem.try_residuals(z)
        if r is None:
            return -np.inf
        rs = r / c
        return -0.5 * float(rs @ rs) / scale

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
