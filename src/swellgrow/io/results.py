"""Result files: CSVs with self-describing headers and a JSON summary (no physics here).

* ``timeseries.csv``: the time series of either model;
* ``profiles.csv`` (spherical model): the fields at the cell centres at every
  output time, in long format;
* ``summary.json``: the time series, derived parameters, events and solver
  statistics with the scenario and the package version, one line per key; the
  profiles are not repeated there (they are in ``profiles.csv`` and ``results.nc``,
  named by its ``profiles_file``), which keeps it small (a few kB for 41 times);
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
from typing import TYPE_CHECKING, Any

from swellgrow import __version__
from swellgrow.io.atomic import MANIFEST, ResultSet, atomic_open, is_temporary
from swellgrow.io.checkpoint import NAME as CHECKPOINT
from swellgrow.io.columns import (
    PROFILE_COLUMNS,
    TIMESERIES_COLUMNS,
    profile_columns,
    result_series_columns,
)
from swellgrow.io.jsonout import dumps, dumps_lines
from swellgrow.io.present import result_dict

if TYPE_CHECKING:
    from swellgrow.io.plots import PlotWorker

__all__ = [
    "OWNED",
    "PROFILE_COLUMNS",
    "PROFILE_KEYS",
    "TIMESERIES_COLUMNS",
    "clear_owned",
    "owned_files",
    "read_profiles_csv",
    "read_summary",
    "summary_dict",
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
    columns = result_series_columns(d)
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
    # the same text as csv.writer with _fmt per value (repr of a float spells inf and
    # nan as _fmt does and never needs quoting), a row at a time without the per-value
    # calls: a few times faster for the 40 x 200 x 8 values of a tumor run
    R = [repr(float(v)) for v in d["R"]]
    for i, t in enumerate(d["t"]):
        lead = repr(float(t))
        cols = zip(*(map(repr, map(float, d["profiles"][f][i])) for f in fields), strict=True)
        fh.write("".join(f"{lead},{r},{','.join(c)}\r\n" for r, c in zip(R, cols, strict=True)))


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


#: Keys of a result dict that ``summary.json`` leaves to ``profiles.csv`` and ``results.nc``.
PROFILE_KEYS = ("R", "profiles")


def summary_dict(d: dict[str, Any], source: Any) -> dict[str, Any]:
    """The content of ``summary.json`` for a presented result dict ``d``.

    Everything but the profiles (:data:`PROFILE_KEYS`), plus the scenario and the
    version; a result with profiles names the file that holds them
    (``profiles_file``).
    """
    summary = {k: v for k, v in d.items() if k not in PROFILE_KEYS}
    if "profiles" in d:
        summary["profiles_file"] = "profiles.csv"
    return dict(summary, scenario=source, version=__version__)


def write_results(
    out_dir: Path,
    result: Any,
    scenario: Any,
    *,
    warn: Callable[[str], None] | None = None,
    extras: bool = True,
    plots: bool = True,
    guard: Callable[[], contextlib.AbstractContextManager] = contextlib.nullcontext,
    plotter: PlotWorker | None = None,
) -> list[Path]:
    """Write the result files into ``out_dir`` (created if needed); returns their paths.

    CSV and JSON first, then the manifest, so that the data are safe whatever
    happens next; then, with ``extras``, NetCDF (``io`` extra) and, with ``plots``
    too, the PNG plots (``plot`` extra), each added to the manifest once it is in
    place.  A missing extra skips its files with a message to ``warn`` (a callable
    taking a string) instead of failing.  ``guard()`` is entered around each step
    that must not be cut short (the command line defers Ctrl-C and SIGTERM there).

    A file of an earlier result that this result does not have (``profiles.*`` of
    a spherical run in a folder now written by a uniform one, or the PNGs of a run
    written again without plots) is removed, so the folder holds one result only.

    A ``plotter`` (:class:`swellgrow.io.plots.PlotWorker`, started by the caller
    early) draws the PNGs in a second process while the other files are written
    here; it is closed when this returns, whether or not it was used.
    """
    try:
        return _write_results(out_dir, result, scenario, warn, extras, plots, guard, plotter)
    finally:
        if plotter is not None:
            plotter.close()


def _write_results(out_dir, result, scenario, warn, extras, plots, guard, plotter) -> list[Path]:
    from swellgrow.errors import SwellgrowError

    d = result_dict(result, scenario)
    summary = summary_dict(d, scenario.source)
    # the plots draw the profiles too: from the dict, not from summary.json
    drawn = dict(d, scenario=scenario.source, version=__version__)
    if plotter is not None and extras and plots and d["t"]:
        plotter.submit(drawn)  # drawn there while the files below are written here
    files = ResultSet(
        out_dir,
        meta={"swellgrow_version": __version__, "model": d["model"], "complete": d["complete"]},
    )
    with guard():
        files.write("timeseries.csv", lambda fh: _timeseries(fh, d, scenario.source))
        if "profiles" in d:  # a model with profiles (Model.has_profiles)
            files.write("profiles.csv", lambda fh: _profiles(fh, d, scenario.source))
        files.write("summary.json", lambda fh: fh.write(dumps_lines(summary) + "\n"))
        _remove_stale(out_dir, files)  # the extras come back below if they are written again
        files.commit()
    if not extras or not d["t"]:
        return list(files.files)

    def netcdf() -> None:
        from swellgrow.io.netcdf import write_netcdf  # xarray only when it is used

        write_netcdf(out_dir / "results.nc", result, scenario, files=files)

    def png() -> None:
        from swellgrow.io.plots import plot_summary  # matplotlib only when it is used

        plot_summary(drawn, out_dir, files=files, worker=plotter)

    for make in (netcdf, png) if plots else (netcdf,):
        try:
            make()
        except SwellgrowError as exc:
            if warn is None:
                raise
            warn(f"skipped: {exc}")
        with guard():
            files.commit()
    return list(files.files)


def read_profiles_csv(path: Path) -> tuple[list[float], dict[str, list[list[float]]]]:
    """The profiles of a ``profiles.csv``: ``R`` and ``{field: [[value at R] per time]}``.

    The inverse of the long format :func:`write_profiles_csv` writes (rows grouped
    by output time, the cells in the same order each time); ``inf``/``nan`` are read
    back as floats.

    Raises
    ------
    ParameterError
        If the file cannot be read or is not a swellgrow profiles file.
    """
    from swellgrow.errors import ParameterError

    path = Path(path)
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the profiles ({exc.strerror})") from None
    if not rows or rows[0][:2] != ["t", "R"]:
        raise ParameterError(f"{path}: not a swellgrow profiles file (no 't,R,...' header)")
    fields = rows[0][2:]
    times: list[str] = []
    R: list[float] = []
    profiles: dict[str, list[list[float]]] = {f: [] for f in fields}
    try:
        for row in rows[1:]:
            if not times or row[0] != times[-1]:
                times.append(row[0])
                for f in fields:
                    profiles[f].append([])
            if len(times) == 1:
                R.append(float(row[1]))
            for f, value in zip(fields, row[2:], strict=True):
                profiles[f][-1].append(float(value))
    except (ValueError, IndexError) as exc:
        raise ParameterError(f"{path}: not a swellgrow profiles file ({exc})") from None
    if any(len(p) != len(R) for rows_ in profiles.values() for p in rows_):
        raise ParameterError(f"{path}: the output times do not all have the same cells")
    return R, profiles


def read_summary(out_dir: Path) -> dict[str, Any]:
    """A result folder's ``summary.json``, with its profiles added back from ``profiles.csv``.

    Folders written before the profiles left ``summary.json`` hold them in it; those
    are returned as they are.

    Raises
    ------
    ParameterError
        If ``summary.json`` is missing, not JSON or not a run summary, or names a
        profiles file that cannot be read.
    """
    import json

    from swellgrow.errors import ParameterError

    path = Path(out_dir) / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the run summary ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}: not a swellgrow summary ({exc.msg})") from None
    needed = ("model", "t", "J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")
    if not isinstance(summary, dict) or any(k not in summary for k in needed):
        raise ParameterError(f"{path}: not a swellgrow run summary (needs {', '.join(needed)})")
    name = summary.get("profiles_file")
    if isinstance(name, str) and "profiles" not in summary:
        summary["R"], summary["profiles"] = read_profiles_csv(Path(out_dir) / Path(name).name)
    return summary


def write_failure(out_dir: Path, scenario: Any, message: str) -> list[Path]:
    """Record a run that failed before it produced any result: the scenario and why.

    Writes ``summary.json`` (``complete: false``, the message, the scenario, no
    rows) and the manifest, replacing an earlier result in ``out_dir``.
    """
    files = ResultSet(out_dir, meta={"swellgrow_version": __version__, "complete": False})
    body = {
        "model": None if scenario is None else scenario.model,
        "complete": False,
        "message": message,
        "t": [],
        "scenario": None if scenario is None else scenario.source,
        "version": __version__,
    }
    files.write("summary.json", lambda fh: fh.write(dumps_lines(body) + "\n"))
    _remove_stale(out_dir, files)
    files.commit()
    return list(files.files)
