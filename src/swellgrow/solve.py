"""The single entry point: ``solve(scenario)`` runs the model the scenario names."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from swellgrow.errors import ParameterError
from swellgrow.models.spherical import SphericalResult, solve_spherical
from swellgrow.models.uniform import UniformResult, solve_uniform
from swellgrow.scenario.schema import Scenario


def solve(
    scenario: Scenario, progress: Callable[[float], None] | None = None, **options: Any
) -> UniformResult | SphericalResult:
    """Run ``scenario`` with the model it names (``"uniform"`` or ``"spherical"``).

    ``progress(t)`` is called after each accepted time step of the spherical model;
    ``options`` (``checkpoint_every``, ``on_checkpoint``, ``resume``) are passed to
    :func:`swellgrow.models.spherical.solve_spherical`.
    """
    if scenario.model == "uniform":
        if options:
            raise ParameterError(
                f"{', '.join(sorted(options))}: not available for the uniform model (it is fast)"
            )
        return solve_uniform(scenario)
    if scenario.model == "spherical":
        return solve_spherical(scenario, progress=progress, **options)
    raise ParameterError(f"model: unknown model {scenario.model!r}")
