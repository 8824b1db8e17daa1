"""Result files: CSVs with self-describing headers and a JSON summary (no physics here).

* ``timeseries.csv``: the time series of either model;
* ``profiles.csv`` (spherical model): the fields at the cell centres at every
  output time, in long format;
* ``summary.json``: the whole result with the scenario and the package version;
* ``results.nc`` and the PNG plots, when their extras are installed;
* ``manifest.json``, written last: every file of the set with its SHA-256
  (:mod:`swellgrow.io.atomic`), so a folder caught in the middle of a write, or
  holding files of two different runs, can be told from a finished one.

Each file is written atomically; a run killed at any moment leaves the previous
complete set or no manifest.
"""

from __future__ import annotations

import contextlib
import csv
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from swellgrow import __version__
from swellgrow.io.atomic import MANIFEST, ResultSet, atomic_open, is_temporary
from swellgrow.io.checkpoint import NAME as CHECKPOINT
from swellgrow.io.columns import (
    PROFILE_COLUMNS,
    TIMESERIES_COLUMNS,
    profile_columns,
    series_columns,
)
from swellgrow.io.jsonout import dumps
from swellgrow.io.present import result_dict

__all__ = [
    "OWNED",
    "PROFILE_COLUMNS",
    "TIMESERIES_COLUMNS",
    "clear_owned",
    "owned_files",
    "write_failure",
    "write_profiles_csv",
    "write_results",
    "write_timeseries_csv",
]

#: The files ``swellgrow run --out`` writes into a folder (and may replace or remove).
OWNED = (
    "timeseries.csv",
    "profiles.csv",
    "summary.json",
    "results.nc",
    "timeseries.png",
    "profiles.png",
    MANIFEST,
    CHECKPOINT,
)


def _fmt(v: float) -> str:
    v = float(v)
    return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf" if v < 0 else "nan")


def _header(fh, d: dict[str, Any], what: str, columns: dict[str, str], source: dict) -> None:
    fh.write(f"# swellgrow {__version__} - {d['model']} model {what}\n")
    for col, text in columns.items():
        unit = d["t_unit"] if col == "t" else "dimensionless"
        text = text if col != "t" or unit == "tau_g" else f"time in {unit}"
        fh.write(f"# {col}: {text} ({unit})\n")
    fh.write(f"# scenario: {dumps(source)}\n")
    fh.write(f"# derived parameters: {dumps(d['parameters'])}\n")
    fh.write(f"# events: {dumps(d.get('events', {}))}\n")
    if "homeostatic" in d:
        fh.write(f"# homeostatic: {dumps(d['homeostatic'])}\n")
    fh.write(f"# solver statistics: {dumps(d['stats'])}\n")
    if not d["complete"]:
        fh.write(f"# INCOMPLETE: {d['message']}\n")


def write_timeseries_csv(path: Path, result: Any, scenario: Any) -> Path:
    """Write the time series of ``result`` with a '# ' header of units, parameters and stats."""
    d = result_dict(result, scenario)
    with atomic_open(Path(path), "w", encoding="utf-8", newline="") as fh:
        _timeseries(fh, d, scenario.source)
    return Path(path)


def write_profiles_csv(path: Path, result: Any, scenario: Any) -> Path:
    """Write the spherical profiles in long format: one row per output time and cell."""
    d = result_dict(result, scenario)
    with atomic_open(Path(path), "w", encoding="utf-8", newline="") as fh:
        _profiles(fh, d, scenario.source)
    return Path(path)


def _timeseries(fh, d: dict[str, Any], source: dict) -> None:
    columns = series_columns(d["model"])
    _header(fh, d, "time series", columns, source)
    writer = csv.writer(fh)
    writer.writerow(list(columns))
    for i in range(len(d["t"])):
        writer.writerow([_fmt(d[c][i]) for c in columns])


def _profiles(fh, d: dict[str, Any], source: dict) -> None:
    columns = profile_columns(d["model"])
    _header(fh, d, "profiles", columns, source)
    writer = csv.writer(fh)
    writer.writerow(list(columns))
    fields = [c for c in columns if c not in ("t", "R")]
    for i, t in enumerate(d["t"]):
        for j, R in enumerate(d["R"]):
            row = [_fmt(t), _fmt(R)] + [_fmt(d["profiles"][f][i][j]) for f in fields]
            writer.writerow(row)


def owned_files(out_dir: Path) -> list[Path]:
    """The files of ``out_dir`` that ``run --out`` writes (see :data:`OWNED`), with
    temporary files left by an interrupted write."""
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        return []
    return sorted(p for p in out_dir.iterdir() if p.name in OWNED or is_temporary(p.name))


def clear_owned(out_dir: Path) -> list[Path]:
    """Remove the files of an earlier run from ``out_dir`` (only those, see :data:`OWNED`)."""
    removed = owned_files(out_dir)
    for path in removed:
        path.unlink()
    return removed


def _remove_stale(out_dir: Path, files: ResultSet) -> None:
    """Remove the result files of an earlier run that ``files`` has not (re)written.

    The manifest and the checkpoint are not results: the set's commit and the run
    manage them.
    """
    written = {p.name for p in files.files}
    for name in OWNED:
        if name not in written and name not in (MANIFEST, CHECKPOINT):
            (Path(out_dir) / name).unlink(missing_ok=True)


def write_results(
    out_dir: Path,
    result: Any,
    scenario: Any,
    *,
    warn: Callable[[str], None] | None = None,
    extras: bool = True,
    guard: Callable[[], contextlib.AbstractContextManager] = contextlib.nullcontext,
) -> list[Path]:
    """Write the result files into ``out_dir`` (created if needed); returns their paths.

    CSV and JSON first, then the manifest, so that the data are safe whatever
    happens next; then, with ``extras``, NetCDF (``io`` extra) and the PNG plots
    (``plot`` extra), each added to the manifest once it is in place.  A missing
    extra skips its files with a message to ``warn`` (a callable taking a string)
    instead of failing.  ``guard()`` is entered around each step that must not be
    cut short (the command line defers Ctrl-C and SIGTERM there).

    A file of an earlier result that this result does not have (``profiles.*`` of
    a spherical run in a folder now written by a uniform one) is removed, so the
    folder holds one result only.
    """
    from swellgrow.errors import SwellgrowError
    from swellgrow.io.netcdf import write_netcdf
    from swellgrow.io.plots import plot_summary

    d = result_dict(result, scenario)
    summary = dict(d, scenario=scenario.source, version=__version__)
    files = ResultSet(
        out_dir,
        meta={"swellgrow_version": __version__, "model": d["model"], "complete": d["complete"]},
    )
    with guard():
        files.write("timeseries.csv", lambda fh: _timeseries(fh, d, scenario.source))
        if "profiles" in d:  # a model with profiles (Model.has_profiles)
            files.write("profiles.csv", lambda fh: _profiles(fh, d, scenario.source))
        files.write("summary.json", lambda fh: fh.write(dumps(summary, indent=1) + "\n"))
        _remove_stale(out_dir, files)  # the extras come back below if they are written again
        files.commit()
    if not extras or not d["t"]:
        return list(files.files)
    for make in (
        lambda: [write_netcdf(out_dir / "results.nc", result, scenario, files=files)],
        lambda: plot_summary(summary, out_dir, files=files),
    ):
        try:
            make()
        except SwellgrowError as exc:
            if warn is None:
                raise
            warn(f"skipped: {exc}")
        with guard():
            files.commit()
    return list(files.files)


def write_failure(out_dir: Path, scenario: Any, message: str) -> list[Path]:
    """Record a run that failed before it produced any result: the scenario and why.

    Writes ``summary.json`` (``complete: false``, the message, the scenario, no
    rows) and the manifest, replacing an earlier result in ``out_dir``.
    """
    files = ResultSet(out_dir, meta={"swellgrow_version": __version__, "complete": False})
    body = {
        "model": getattr(scenario, "model", None),
        "complete": False,
        "message": message,
        "t": [],
        "scenario": getattr(scenario, "source", None),
        "version": __version__,
    }
    files.write("summary.json", lambda fh: fh.write(dumps(body, indent=1) + "\n"))
    _remove_stale(out_dir, files)
    files.commit()
    return list(files.files)
