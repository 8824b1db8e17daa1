"""Scenario files: one TOML file describes one simulation (model, material, loading, times)."""

from swellgrow.scenario.load import (
    ScenarioError,
    load_scenario,
    parse_scenario,
    validate_material,
)
from swellgrow.scenario.schema import (
    DiffusionSpec,
    LoadingSpec,
    MaterialSpec,
    Scenario,
    ShellSpec,
    TimeSpec,
)

__all__ = [
    "DiffusionSpec",
    "LoadingSpec",
    "MaterialSpec",
    "Scenario",
    "ScenarioError",
    "ShellSpec",
    "TimeSpec",
    "load_scenario",
    "parse_scenario",
    "validate_material",
]
