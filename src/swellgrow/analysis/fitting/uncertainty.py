"""Local (linearised) uncertainties of a least-squares estimate and its identifiability.

``cov = (J^T J)^-1`` in the fitted variables, from the singular value decomposition
of the Jacobian with columns scaled by the parameters' typical sizes, scaled by the
reduced chi-square unless ``absolute_sigma``; directions with a relative singular
value below :data:`NULL_RCOND` are numerically null (their parameters are *not
determined*), below :data:`WEAK_RCOND` weakly determined.  See
:mod:`swellgrow.analysis.fit`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swellgrow.analysis.fitting.problem import FitProblem

__all__ = [
    "NULL_RCOND",
    "WEAK_RCOND",
    "Uncertainty",
    "uncertainty",
]

#: Relative singular value below which a direction counts as numerically null.
NULL_RCOND = 1e-7
#: Relative singular value below which a direction is reported as weakly determined.
WEAK_RCOND = 1e-3


@dataclass
class Uncertainty:
    """The uncertainty of the fitted variables ``z`` (``log10`` for log parameters).

    ``covariance`` has ``inf`` rows and columns, ``correlation`` ``NaN`` ones, for
    parameters not determined; ``std_errors`` are those of the fitted variables and
    ``t_quantile`` the Student-t quantile of the confidence level at ``dof``.
    """

    covariance: np.ndarray
    correlation: np.ndarray
    singular_values: np.ndarray
    reduced_chi2: float
    dof: int
    statuses: list[str]
    notes: list[str]
    std_errors: np.ndarray
    t_quantile: float


def uncertainty(problem: FitProblem, z: np.ndarray, r: np.ndarray, jac: np.ndarray) -> Uncertainty:
    """The uncertainty at the optimum ``z`` from its residuals ``r`` and Jacobian ``jac``."""
    from scipy import stats

    opts = problem.config.options
    m, p = jac.shape
    dof = m - p
    # in the optimiser's units (residuals over a power of 2 that makes them of order one,
    # FitProblem.optimizer_scale), so that neither chi^2 nor the singular values underflow
    c = problem.optimizer_scale
    rs = r / c
    red_scaled = float(rs @ rs) / dof
    red = red_scaled * c * c
    scaled = jac / c * problem.scale  # columns: residual change per typical parameter change
    _, s, vt = np.linalg.svd(scaled, full_matrices=False)
    s_max = float(s[0]) if s.size and s[0] > 0 else 0.0
    rel = s / s_max if s_max > 0 else np.zeros_like(s)
    null = rel <= NULL_RCOND
    inv = np.where(null, 0.0, 1.0 / np.where(null, 1.0, s) ** 2)
    cov_scaled = (vt.T * inv) @ vt
    cov = cov_scaled * np.outer(problem.scale, problem.scale)
    cov = cov * red_scaled if not opts.absolute_sigma else cov / (c * c)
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
    return Uncertainty(
        covariance=cov_out,
        correlation=corr,
        singular_values=s,
        reduced_chi2=red,
        dof=dof,
        statuses=statuses,
        notes=notes,
        std_errors=se,
        t_quantile=q,
    )
