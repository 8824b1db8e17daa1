"""NetCDF output of a run (xarray + h5netcdf, the ``io`` extra), CF-1.10 conformant.

The dataset is the result's own :meth:`~swellgrow.models.base.Result.to_xarray`:
global ``Conventions = "CF-1.10"``; a ``time`` coordinate (in the scenario's time
unit for a physical run, e.g. ``"day"``, with ``tau_g_seconds`` and a
``time_over_tau_g`` coordinate; units ``"1"`` with ``time_scale = "tau_g"`` for a
dimensionless one); for a model with profiles the coordinates ``R`` (dry reference
radius of the cell centres) and ``r`` (current radius, over ``time`` and ``R``); the
scenario parameters as scalar coordinates (``chi``, ``eta``, ``tau_g_over_tau_d``,
...: see :data:`~swellgrow.models.base.SCENARIO_COORDS`), kept by ``xr.concat`` over
runs.  Every variable carries ``long_name`` and ``units`` (pint-xarray's
``ds.pint.quantify()`` accepts them all); the global attributes hold the scenario
(JSON), the derived groups, the solver statistics, the events, whether the run is
complete and the swellgrow version.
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
