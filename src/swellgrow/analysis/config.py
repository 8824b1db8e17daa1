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

Fit configuration (``swellgrow fit``)::

    scenario = "uniform_shell.toml"      # or an inline [scenario] table
    [[datasets]]                         # one or several
    name = "C"                           # default: the file name without extension
    file = "data/case_C.csv"             # relative to the configuration file
    loading = { shell = { ... } }        # optional: replaces the base [loading] ({}: free)
    burst_time = 10.35                   # optional: shell burst, in the data's time unit
    relative_error = 0.05                # optional, if the file has no error column
    # error = 0.1                        #   (or an absolute 1-sigma error)
    [parameters.eta]                     # free: initial value and bounds
    initial = 0.95
    bounds = [0.9, 0.99]
    [parameters.tau_g_over_tau_d]
    bounds = [100.0, 10000.0]
    log = true                           # fit log10 of the parameter
    [parameters.tau_g]                   # the growth time scale, for physical data times
    initial = 1.0
    bounds = [0.5, 2.0]
    unit = "day"                         # s | hour | day (default: the data's unit)
    [parameters.chi]
    value = 0.6                          # fixed: overrides the base scenario
    [fit]                                # all optional
    rtol = 1e-6            # solver tolerance during the fit (default per model)
    diff_step = 1e-4       # relative finite-difference step (default 100 x rtol)
    residuals = "linear"   # or "log" (log of the data and model values)
    absolute_sigma = false # true: errors are absolute, no rescaling by chi2_red
    max_nfev = 100
    xtol = 1e-6            # least_squares tolerances (ftol 1e-6, gtol 1e-8)
    confidence = 0.95
    curve_points = 200
    workers = 1            # processes for the solves of a Jacobian (--workers overrides)
    [bayes]                              # optional, used by --bayes
    walkers = 16
    steps = 300
    burn = 100
    seed = 0

Sweep configuration (``swellgrow sweep``)::

    scenario = "uniform_shell.toml"
    [sweep]
    method = "grid"        # grid | latin_hypercube | sobol | sobol_sensitivity
    points = 64            # sample size (sampled methods; base size N for Sobol indices)
    seed = 0
    outputs = ["J_over_J0", "Jg_mean"]   # time series to keep (default: all common ones)
    workers = 2            # default number of local processes (--workers overrides)
    [parameters.eta]
    values = [0.9, 0.95]   # grid: explicit values ...
    [parameters.chi]
    bounds = [0.5, 0.6]    # ... or bounds with steps (grid) / bounds (sampled methods)
    steps = 3
    log = false
    [sensitivity]          # method = "sobol_sensitivity" only
    outputs = ["J_over_J0@2.0", "J_over_J0@end", "arrest_time"]
    second_order = false
    resamples = 100
    confidence = 0.95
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
