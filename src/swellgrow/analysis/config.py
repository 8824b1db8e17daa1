"""TOML configuration of ``swellgrow fit`` and ``swellgrow sweep`` (the public names).

The code lives in :mod:`~swellgrow.analysis.config_base` (the shared reader, base
scenario and parameter names), :mod:`~swellgrow.analysis.fit_config` and
:mod:`~swellgrow.analysis.sweep_config`; this module gathers their public names.

Both files name a *base scenario* (``scenario = "path.toml"``, relative to the
configuration file, or an inline ``[scenario]`` table) and a ``[parameters]`` table
whose entries are scenario parameters by short name (``eta``, ``chi``, ``n``, ...,
see :data:`SCENARIO_PARAMETERS`) or by dotted path (``"material.alpha"``).
Parameters are always the dimensionless groups of a scenario file; a physical base
scenario is converted to its dimensionless form first.

Every problem is a :class:`ConfigError` whose one-line message names the file and
the key (``fit.toml: parameters.eta.bounds: ...``).

The file formats, key by key, are in the docstrings of
:mod:`~swellgrow.analysis.fit_config` (``swellgrow fit``) and
:mod:`~swellgrow.analysis.sweep_config` (``swellgrow sweep``).
"""

from swellgrow.analysis.config_base import (
    INTEGER_PARAMETERS,
    SCENARIO_PARAMETERS,
    SECTIONS,
    TIME_SCALE,
    ConfigError,
    Table,
    check_parameter_name,
    has_shell,
    is_shell_parameter,
    load_base_scenario,
    parameter_path,
    read_toml,
    scenario_mapping,
    set_parameter,
)
from swellgrow.analysis.fit_config import (
    BayesOptions,
    DatasetSpec,
    FitConfig,
    FitOptions,
    FreeParameter,
    load_fit_config,
    parse_fit_config,
)
from swellgrow.analysis.outputs import SWEEP_METHODS, SWEEP_SERIES
from swellgrow.analysis.sweep_config import (
    SensitivityOptions,
    SweepConfig,
    SweepParameter,
    load_sweep_config,
    parse_sweep_config,
)

__all__ = [
    "INTEGER_PARAMETERS",
    "SCENARIO_PARAMETERS",
    "SECTIONS",
    "SWEEP_METHODS",
    "SWEEP_SERIES",
    "TIME_SCALE",
    "BayesOptions",
    "ConfigError",
    "DatasetSpec",
    "FitConfig",
    "FitOptions",
    "FreeParameter",
    "SensitivityOptions",
    "SweepConfig",
    "SweepParameter",
    "Table",
    "check_parameter_name",
    "has_shell",
    "is_shell_parameter",
    "load_base_scenario",
    "load_fit_config",
    "load_sweep_config",
    "parameter_path",
    "parse_fit_config",
    "parse_sweep_config",
    "read_toml",
    "scenario_mapping",
    "set_parameter",
]
