"""What fit and sweep configurations share: the reader, the base scenario, parameter names.

Parameters are scenario parameters by short name (:data:`SCENARIO_PARAMETERS`) or
by dotted path (``"material.alpha"``), always the dimensionless groups of a
scenario file: a physical base scenario is converted to its dimensionless form
first (:func:`load_base_scenario`).  Every problem is a :class:`ConfigError`
whose one-line message names the file and the key.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from swellgrow.errors import ParameterError
from swellgrow.scenario.reader import TomlTable
from swellgrow.scenario.reader import read_toml as _read_toml

__all__ = [
    "INTEGER_PARAMETERS",
    "SCENARIO_PARAMETERS",
    "SECTIONS",
    "TIME_SCALE",
    "ConfigError",
    "Table",
    "check_parameter_name",
    "has_shell",
    "is_shell_parameter",
    "load_base_scenario",
    "parameter_path",
    "read_bounds",
    "read_toml",
    "scenario_mapping",
    "set_parameter",
]

#: Short parameter names and their place in a (dimensionless) scenario mapping.
SCENARIO_PARAMETERS: dict[str, tuple[str, ...]] = {
    "chi": ("material", "chi"),
    "G_over_mustar": ("material", "G_over_mustar"),
    "K_over_G": ("material", "K_over_G"),
    "eta": ("material", "eta"),
    "dmu0_bar": ("material", "dmu0_bar"),
    "alpha": ("material", "alpha"),
    "tau_g_over_tau_d": ("diffusion", "tau_g_over_tau_d"),
    "pressure_over_G": ("loading", "pressure_over_G"),
    "pressure_over_Ph": ("loading", "pressure_over_Ph"),
    "Gc_over_G": ("loading", "shell", "Gc_over_G"),
    "B_over_A": ("loading", "shell", "B_over_A"),
    "n": ("loading", "shell", "n"),
    "Jc_over_J0": ("loading", "shell", "Jc_over_J0"),
    "burst_time": ("loading", "shell", "burst_time"),
    "n_cells": ("mesh", "n_cells"),
    "grading": ("mesh", "grading"),
}
#: Parameters that take integer values.
INTEGER_PARAMETERS = frozenset({"mesh.n_cells"})
#: Scenario sections a dotted parameter path may start with.
SECTIONS = ("material", "diffusion", "loading", "time", "mesh", "solver")
#: The growth time scale: not a scenario entry but the link between data and model times.
TIME_SCALE = "tau_g"
#: Sweep methods.


class ConfigError(ParameterError):
    """A fit or sweep configuration is unreadable or has a missing or invalid entry."""


class Table(TomlTable):
    """One table of a configuration file: typed getters with one-line :class:`ConfigError`.

    ``where`` (the file name) starts every message, ``name`` is the dotted key of
    the table (``""`` for the top level); :meth:`finish` rejects keys never read.
    """

    error_type = ConfigError


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """Read a TOML file; one-line :class:`ConfigError` when it cannot be read or parsed."""
    return _read_toml(path, what, ConfigError)


def _has_mesh(model: str) -> bool:
    # asked of the model (an unknown name is reported where the model is checked)
    from swellgrow.models.registry import MODELS

    return model in MODELS and MODELS[model].uses_mesh


# ---------------------------------------------------------------------------
# base scenario and parameter paths
# ---------------------------------------------------------------------------


def _inf(value: float) -> Any:
    return "inf" if value == math.inf else value


def scenario_mapping(scenario: Any) -> dict[str, Any]:
    """A dimensionless scenario mapping equivalent to a parsed :class:`Scenario`."""
    d = scenario.as_dict()
    out: dict[str, Any] = {"model": d["model"]}
    out["material"] = {k: _inf(v) for k, v in d["material"].items() if v is not None}
    diffusion = {k: _inf(v) for k, v in d["diffusion"].items() if v is not None}
    out["diffusion"] = diffusion
    loading: dict[str, Any] = {}
    for key, value in d["loading"].items():
        if value is None:
            continue
        if key == "shell":
            loading["shell"] = {k: _inf(v) for k, v in value.items() if v is not None}
        elif key == "pressure_history":
            loading[key] = [list(p) for p in value]
        else:
            loading[key] = value
    if loading:
        out["loading"] = loading
    out["time"] = {"t_end": d["time"]["t_end"], "output": list(d["time"]["output"])}
    solver = {k: v for k, v in d["solver"].items() if v is not None}
    if solver:
        out["solver"] = solver
    if _has_mesh(d["model"]):
        out["mesh"] = dict(d["mesh"])
    return out


def load_base_scenario(top: Table, base_dir: Path) -> dict[str, Any]:
    """The validated base scenario of a configuration, as a dimensionless mapping."""
    from swellgrow.scenario import ScenarioError, parse_scenario

    raw = top.raw("scenario")
    if isinstance(raw, str):
        path = (base_dir / raw).resolve() if not Path(raw).is_absolute() else Path(raw)
        data = read_toml(path, "scenario")
        label = f"{top.where}: scenario {raw}"
    elif isinstance(raw, Mapping):
        data = dict(raw)
        label = f"{top.where}: scenario"
    else:
        raise top.error("scenario", f"expected a file name or a table, got {raw!r}")
    try:
        scn = parse_scenario(data)
    except ScenarioError as exc:
        sep = "." if label.endswith("scenario") else ": "
        raise ConfigError(f"{label}{sep}{exc}") from None
    if scn.units is not None:  # physical units: the dimensionless form of it
        return scenario_mapping(scn)
    return copy.deepcopy(data)


def parameter_path(name: str) -> tuple[str, ...] | None:
    """The scenario path of a parameter name (short or dotted); ``None`` if unknown."""
    if name in SCENARIO_PARAMETERS:
        return SCENARIO_PARAMETERS[name]
    parts = tuple(name.split("."))
    if len(parts) >= 2 and parts[0] in SECTIONS and all(parts):
        return parts
    return None


def check_parameter_name(table: Table, name: str, *, allow_time_scale: bool = False) -> None:
    if allow_time_scale and name == TIME_SCALE:
        return
    if parameter_path(name) is None:
        known = ", ".join(list(SCENARIO_PARAMETERS) + ([TIME_SCALE] if allow_time_scale else []))
        raise table.error(
            name,
            f"unknown parameter (known: {known}; or a dotted scenario path such as "
            "'material.alpha')",
        )


def set_parameter(scn: dict[str, Any], name: str, value: float) -> bool:
    """Set parameter ``name`` in the scenario mapping ``scn`` (in place).

    Setting ``eta`` removes ``dmu0_bar`` and the other way round; ``n_cells`` is
    rounded to an integer.  Returns ``False`` (and changes nothing) for a shell
    parameter when the scenario has no ``[loading.shell]``.
    """
    path = parameter_path(name)
    if path is None:
        raise ConfigError(f"{name}: unknown parameter")
    if path[:2] == ("loading", "shell") and not isinstance(
        scn.get("loading", {}).get("shell"), Mapping
    ):
        return False
    node = scn
    for part in path[:-1]:
        child = node.get(part)
        if not isinstance(child, dict):
            child = dict(child) if isinstance(child, Mapping) else {}
            node[part] = child
        node = child
    if ".".join(path) in INTEGER_PARAMETERS:
        value = int(round(value))
    else:
        value = float(value)
    node[path[-1]] = value
    if path == ("material", "eta"):
        node.pop("dmu0_bar", None)
    elif path == ("material", "dmu0_bar"):
        node.pop("eta", None)
    return True


def has_shell(scn: Mapping[str, Any]) -> bool:
    loading = scn.get("loading")
    return isinstance(loading, Mapping) and isinstance(loading.get("shell"), Mapping)


def is_shell_parameter(name: str) -> bool:
    path = parameter_path(name)
    return path is not None and path[:2] == ("loading", "shell")


def read_bounds(entry: Table) -> tuple[float, float]:
    b = entry.number_list("bounds", min_len=2)
    if len(b) != 2 or not b[0] < b[1]:
        raise entry.error("bounds", f"expected [lower, upper] with lower < upper, got {b!r}")
    return b[0], b[1]
