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

from swellgrow.analysis.fitting.bayes import sample_posterior
from swellgrow.analysis.fitting.least_squares import fit
from swellgrow.analysis.fitting.problem import (
    SPHERICAL_FIT_RTOL,
    FitError,
    FitProblem,
    solve_series,
)
from swellgrow.analysis.fitting.report import format_report, plot_fit, write_fit_outputs
from swellgrow.analysis.fitting.result import FitResult, ParameterEstimate
from swellgrow.analysis.fitting.uncertainty import NULL_RCOND, WEAK_RCOND, Uncertainty, uncertainty

__all__ = [
    "NULL_RCOND",
    "SPHERICAL_FIT_RTOL",
    "WEAK_RCOND",
    "FitError",
    "FitProblem",
    "FitResult",
    "ParameterEstimate",
    "Uncertainty",
    "fit",
    "format_report",
    "plot_fit",
    "sample_posterior",
    "solve_series",
    "uncertainty",
    "write_fit_outputs",
]
