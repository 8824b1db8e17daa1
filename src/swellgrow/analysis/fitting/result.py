"""The outcome of a fit: parameter estimates with uncertainties, fit quality, curves."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["FitResult", "ParameterEstimate"]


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
