"""The single entry point: ``solve(scenario)`` runs the model the scenario names."""

from __future__ import annotations

from swellgrow.errors import ParameterError
from swellgrow.models.uniform import UniformResult, solve_uniform
from swellgrow.scenario.schema import Scenario


def solve(scenario: Scenario) -> UniformResult:
    """Run ``scenario`` with the model it names (``"uniform"``; ``"spherical"`` to come)."""
    if scenario.model == "uniform":
        return solve_uniform(scenario)
    raise ParameterError(
        f"model: {scenario.model!r} is not implemented yet in this version; "
        'use model = "uniform" (infinitely fast diffusion)'
    )
