"""NetCDF output of a run (xarray + h5netcdf, the ``io`` extra).

The file has a ``time`` coordinate (and ``R``, the dry reference radius of the cell
centres, for the spherical model); every variable carries ``units`` and
``description`` attributes; the global attributes hold the scenario (JSON), the
derived groups, the solver statistics, the events, whether the run is complete and
the swellgrow version.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from swellgrow import __version__
from swellgrow.errors import SwellgrowError
from swellgrow.io.atomic import ResultSet, atomic_path
from swellgrow.io.columns import PROFILE_COLUMNS, TIMESERIES_COLUMNS
from swellgrow.io.jsonout import dumps
from swellgrow.io.present import result_dict

INSTALL_HINT = 'pip install "swellgrow[io]"'


def _xarray():
    try:
        import xarray as xr
    except ImportError:
        raise SwellgrowError(f"NetCDF output needs xarray and h5netcdf: {INSTALL_HINT}") from None
    try:
        import h5netcdf  # noqa: F401
        import h5py  # noqa: F401
    except ImportError:
        raise SwellgrowError(f"NetCDF output needs h5netcdf and h5py: {INSTALL_HINT}") from None
    return xr


def to_dataset(result: Any, scenario: Any):
    """An :class:`xarray.Dataset` of a result, self-describing (see module docstring)."""
    xr = _xarray()
    d = result_dict(result, scenario)
    t_unit = d["t_unit"]
    coords = {"time": ("time", d["t"], {"units": t_unit, "description": "output time"})}
    data_vars = {}
    for name, text in TIMESERIES_COLUMNS[d["model"]].items():
        if name == "t":
            continue
        data_vars[name] = ("time", d[name], {"units": "1", "description": text})
    if d["model"] == "spherical":
        coords["R"] = ("R", d["R"], {"units": "1", "description": PROFILE_COLUMNS["R"]})
        for name, values in d["profiles"].items():
            data_vars[f"profile_{name}"] = (
                ("time", "R"),
                values,
                {"units": "1", "description": PROFILE_COLUMNS.get(name, name)},
            )
    attrs = {
        "title": f"swellgrow {d['model']} model run",
        "swellgrow_version": __version__,
        "scenario": dumps(scenario.source),
        "derived_parameters": dumps(d["parameters"]),
        "solver_statistics": dumps(d["stats"]),
        "events": dumps(d.get("events", {})),
        "complete": int(bool(d["complete"])),
        "message": d.get("message", ""),
        "time_unit": t_unit,
    }
    if "units" in d:
        attrs["unit_conversion"] = dumps(d["units"])
    return xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs)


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
