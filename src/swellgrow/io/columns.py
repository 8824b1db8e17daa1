"""What every column of a result file means, and its unit (shared by CSV and NetCDF).

Each model declares its columns (``series_columns``, ``profile_columns``, see
:class:`swellgrow.models.base.Model`); these tables collect them from the registry.
"""

from __future__ import annotations

from swellgrow.models.registry import MODELS, get_model

__all__ = [
    "PROFILE_COLUMNS",
    "TIMESERIES_COLUMNS",
    "profile_columns",
    "result_series_columns",
    "series_columns",
]

#: Column descriptions of the time series, per model (all dimensionless).
TIMESERIES_COLUMNS: dict[str, dict[str, str]] = {
    name: dict(model.series_columns) for name, model in MODELS.items()
}

#: Column descriptions of the profiles (of every model that has them).
PROFILE_COLUMNS: dict[str, str] = {
    key: text for model in MODELS.values() for key, text in model.profile_columns.items()
}


def series_columns(model: str) -> dict[str, str]:
    """The time-series columns of the model called ``model``."""
    return get_model(model).series_columns


def result_series_columns(d: dict) -> dict[str, str]:
    """The time-series columns of a result dict ``d``: its model's, and the optional
    series (``optional_series_columns``, e.g. the spherical model's stability margins)
    that ``d`` holds."""
    model = get_model(d["model"])
    columns = dict(model.series_columns)
    optional = model.optional_series_columns
    columns.update({k: v for k, v in optional.items() if k in d})
    return columns


def profile_columns(model: str) -> dict[str, str]:
    """The profile columns of the model called ``model`` (empty without profiles)."""
    return get_model(model).profile_columns
