"""Fitting to experimental data, parameter sweeps and global sensitivity analysis.

* :mod:`swellgrow.analysis.data`: the CSV format of measurements (``read_data``,
  ``write_data``, ``synthesize`` for labelled synthetic data);
* :mod:`swellgrow.analysis.config`: the TOML files of ``swellgrow fit`` and
  ``swellgrow sweep`` (``load_fit_config``, ``load_sweep_config``), gathered from
  :mod:`~swellgrow.analysis.config_base` (read on :mod:`swellgrow.scenario.reader`,
  the reader of scenario files), :mod:`~swellgrow.analysis.fit_config` and
  :mod:`~swellgrow.analysis.sweep_config`;
* :mod:`swellgrow.analysis.fit`: bounded nonlinear least squares with confidence
  intervals, correlations and an identifiability diagnosis (``fit``), optional
  posterior sampling with emcee (``sample_posterior``), gathered from the modules
  of :mod:`swellgrow.analysis.fitting`;
* :mod:`swellgrow.analysis.sweep`: grids and samples over parameters, run serially,
  in local processes or on Dask distributed, gathered into an xarray Dataset
  (``run_sweep``, ``write_dataset``);
* :mod:`swellgrow.analysis.sensitivity`: Sobol indices of scalar outputs (SALib), named
  as in :mod:`swellgrow.analysis.outputs`.

The fitting function is :func:`swellgrow.analysis.fit.fit` (not re-exported here, so
that ``swellgrow.analysis.fit`` stays the module).  Only numpy and scipy are needed to
import this package; xarray, h5netcdf, dask.distributed and SALib (extra ``analysis``)
and emcee (extra ``bayes``) are imported when a function needs them.
"""

from swellgrow.analysis.config import (
    ConfigError,
    FitConfig,
    SweepConfig,
    load_fit_config,
    load_sweep_config,
    parse_fit_config,
    parse_sweep_config,
)
from swellgrow.analysis.data import (
    DataError,
    ExperimentalData,
    parse_data,
    read_data,
    synthesize,
    write_data,
)
from swellgrow.analysis.fit import (
    FitError,
    FitResult,
    format_report,
    sample_posterior,
    write_fit_outputs,
)
from swellgrow.analysis.sweep import run_sweep, run_tasks, sample_points, write_dataset

__all__ = [
    "ConfigError",
    "DataError",
    "ExperimentalData",
    "FitConfig",
    "FitError",
    "FitResult",
    "SweepConfig",
    "format_report",
    "load_fit_config",
    "load_sweep_config",
    "parse_data",
    "parse_fit_config",
    "parse_sweep_config",
    "read_data",
    "run_sweep",
    "run_tasks",
    "sample_points",
    "sample_posterior",
    "synthesize",
    "write_data",
    "write_dataset",
    "write_fit_outputs",
]
