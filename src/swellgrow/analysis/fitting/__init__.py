"""Fitting, in parts: the public names are gathered in :mod:`swellgrow.analysis.fit`.

* :mod:`~swellgrow.analysis.fitting.problem`: parameters -> scenarios -> residuals;
* :mod:`~swellgrow.analysis.fitting.least_squares`: the bounded least-squares solve;
* :mod:`~swellgrow.analysis.fitting.uncertainty`: covariance, intervals, identifiability;
* :mod:`~swellgrow.analysis.fitting.result`: the estimates and the fitted curves;
* :mod:`~swellgrow.analysis.fitting.bayes`: posterior sampling with emcee;
* :mod:`~swellgrow.analysis.fitting.report`: text report, CSV and JSON files, plots.
"""
