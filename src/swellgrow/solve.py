"""The single entry point: ``solve(scenario)`` runs the model the scenario names."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from swellgrow.models.base import Result
from swellgrow.models.registry import get_model
from swellgrow.scenario.schema import Scenario

__all__ = ["solve"]


def solve(
    scenario: Scenario, progress: Callable[[float], None] | None = None, **options: Any
) -> Result:
    """Run ``scenario`` with the model it names (looked up in :mod:`swellgrow.models.registry`).

    ``progress(t)`` is called after each accepted time step by a model that
    ``reports_progress``; ``options`` (e.g. ``checkpoint_every``, ``on_checkpoint``,
    ``resume`` of a model that ``supports_checkpoint``) go to the model's ``solve``,
    which refuses those it does not take.
    """
    return get_model(scenario.model).solve(scenario, progress, **options)
