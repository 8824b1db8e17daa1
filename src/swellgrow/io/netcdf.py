"""NetCDF output of a run (xarray + h5netcdf, the ``io`` extra).

The dataset is the result's own :meth:`~swellgrow.models.base.Result.to_xarray`: a
``time`` coordinate (and ``R``, the dry reference radius of the cell centres, for a
model with profiles); every variable carries ``units`` and ``description``
attributes; the global attributes hold the scenario (JSON), the derived groups, the
solver statistics, the events, whether the run is complete and the swellgrow version.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from swellgrow.errors import SwellgrowError
from swellgrow.io.atomic import ResultSet, atomic_path
from swellgrow.models.base import INSTALL_HINT

__all__ = ["INSTALL_HINT", "to_dataset", "write_netcdf"]


def to_dataset(result: Any, scenario: Any):
    """An :class:`xarray.Dataset` of a result: ``result.to_xarray(scenario)``."""
    return result.to_xarray(scenario)


def write_netcdf(path: Path, result: Any, scenario: Any, *, files: ResultSet | None = None) -> Path:
    """Write the run to ``path`` (NetCDF4 via h5netcdf), atomically.

    With ``files`` (a :class:`~swellgrow.io.atomic.ResultSet` of ``path``'s folder)
    the file joins that set's manifest.
    """
    ds = to_dataset(result, scenario)
    path = Path(path)
    target = files.path(path.name) if files is not None else atomic_path(path)
    try:
        with target as tmp:
            ds.to_netcdf(tmp, engine="h5netcdf")
    except ImportError as exc:  # a backend piece missing after all: say which
        raise SwellgrowError(f"NetCDF output failed ({exc}): {INSTALL_HINT}") from None
    return path
