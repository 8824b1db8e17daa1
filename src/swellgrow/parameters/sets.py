"""Parameter sets of the paper, stored as data files with provenance.

Each set lives in ``data/NAME.toml``: a value in SI units, its unit and its
source for every parameter, and optional named cases (e.g. the tumor
confinements of Table 4).  Nothing here computes physics.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

from swellgrow.errors import ParameterError

#: The SI unit each known parameter must be stored in.
SI_UNITS: dict[str, str] = {
    "R0": "m",
    "G": "Pa",
    "K": "Pa",
    "Gc": "Pa",
    "tau_g": "s",
    "dmu0": "Pa",
    "D": "m^2/s",
    "chi": "1",
    "omega_f": "m^3",
    "temperature": "K",
    "n": "1",
    "B_over_A": "1",
}


@dataclass(frozen=True)
class Parameter:
    """One parameter: ``value`` in ``unit`` (SI), with where it comes from."""

    name: str
    value: float
    unit: str
    source: str


@dataclass(frozen=True)
class ParameterSet:
    """A named parameter set with its citation and optional cases."""

    name: str
    description: str
    source: str
    parameters: dict[str, Parameter]
    cases: dict[str, dict[str, Any]] = field(default_factory=dict)

    def values(self) -> dict[str, float]:
        """Parameter values in SI units, by name."""
        return {k: p.value for k, p in self.parameters.items()}

    def __getitem__(self, name: str) -> float:
        try:
            return self.parameters[name].value
        except KeyError:
            raise ParameterError(
                f"parameter set {self.name!r} has no parameter {name!r}; "
                f"it has {', '.join(sorted(self.parameters))}"
            ) from None


def available() -> list[str]:
    """Names of the stored parameter sets."""
    files = resources.files("swellgrow.parameters").joinpath("data").iterdir()
    return sorted(f.name.removesuffix(".toml") for f in files if f.name.endswith(".toml"))


def load(name: str) -> ParameterSet:
    """Load a stored parameter set by name (``"tumor"``, ``"biofilm"``)."""
    if name not in available():
        raise ParameterError(f"unknown parameter set {name!r}; available: {', '.join(available())}")
    text = resources.files("swellgrow.parameters").joinpath("data", f"{name}.toml").read_text()
    raw = tomllib.loads(text)
    params: dict[str, Parameter] = {}
    for key, entry in raw.get("parameters", {}).items():
        unit = entry["unit"]
        expected = SI_UNITS.get(key)
        if expected is not None and unit != expected:
            raise ParameterError(f"{name}.{key} is stored in {unit!r}, expected SI {expected!r}")
        value = float(entry["value"])
        if math.isnan(value):
            raise ParameterError(f"{name}.{key} is NaN")
        params[key] = Parameter(key, value, unit, entry["source"])
    return ParameterSet(
        name=raw["name"],
        description=raw["description"],
        source=raw["source"],
        parameters=params,
        cases=raw.get("cases", {}),
    )
