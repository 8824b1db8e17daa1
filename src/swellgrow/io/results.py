"""Result files: CSVs with self-describing headers and a JSON summary (no physics here).

* ``timeseries.csv``: the time series of either model;
* ``profiles.csv`` (spherical model): the fields at the cell centres at every
  output time, in long format;
* ``summary.json``: the whole result with the scenario and the package version.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

from swellgrow import __version__
from swellgrow.io.jsonout import dumps
from swellgrow.io.present import result_dict

#: Column descriptions of the time series, per model (all dimensionless).
TIMESERIES_COLUMNS: dict[str, dict[str, str]] = {
    "uniform": {
        "t": "time / tau_g",
        "J_over_J0": "body volume / initial volume",
        "Js_mean": "swelling ratio Js",
        "Jg_mean": "growth volume ratio Jg",
        "Je": "elastic volume ratio Je",
        "phi": "solid volume fraction 1/Js",
        "pressure": "applied pressure P_b / G",
        "growth_rate_mean": "growth rate Gamma_bar = tau_g dlnJg/dt",
    },
    "spherical": {
        "t": "time / tau_g",
        "J_bar": "volume averaged J = body volume / dry reference volume (eq:spatialaverage)",
        "J_over_J0": "J_bar / J_bar(t = 0)",
        "Js_mean": "volume averaged swelling ratio Js over the dry reference sphere",
        "Jg_mean": "volume averaged growth volume ratio Jg",
        "pressure": "applied pressure P_b / G",
        "growth_rate_mean": "growth rate of the total grown volume, tau_g dln(Jg_bar)/dt",
        "mass_balance": "|surface influx - consumption| / consumption at Gamma_bar = 1, "
        "the algebraic residual of the conservative scheme "
        "(nan for transient or infinitely fast diffusion)",
    },
}

#: Column descriptions of the spherical profiles.
PROFILE_COLUMNS: dict[str, str] = {
    "t": "time / tau_g",
    "R": "dry reference radius / R0 (cell centre)",
    "r": "current radius / R0",
    "Jg": "growth volume ratio",
    "Js": "swelling ratio",
    "Je": "elastic volume ratio",
    "T_r": "radial Cauchy stress / G",
    "T_theta": "hoop Cauchy stress / G",
    "anisotropy": "lambda_r^g / lambda_theta^g - 1",
    "mu": "(mu - mu_0^f) / mu*",
    "Gamma": "growth rate Gamma_bar",
}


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
    return _write_timeseries(path, result_dict(result, scenario), scenario.source)


def write_profiles_csv(path: Path, result: Any, scenario: Any) -> Path:
    """Write the spherical profiles in long format: one row per output time and cell."""
    return _write_profiles(path, result_dict(result, scenario), scenario.source)


def _write_timeseries(path: Path, d: dict[str, Any], source: dict) -> Path:
    columns = TIMESERIES_COLUMNS[d["model"]]
    with path.open("w", newline="", encoding="utf-8") as fh:
        _header(fh, d, "time series", columns, source)
        writer = csv.writer(fh)
        writer.writerow(list(columns))
        for i in range(len(d["t"])):
            writer.writerow([_fmt(d[c][i]) for c in columns])
    return path


def _write_profiles(path: Path, d: dict[str, Any], source: dict) -> Path:
    with path.open("w", newline="", encoding="utf-8") as fh:
        _header(fh, d, "profiles", PROFILE_COLUMNS, source)
        writer = csv.writer(fh)
        writer.writerow(list(PROFILE_COLUMNS))
        fields = [c for c in PROFILE_COLUMNS if c not in ("t", "R")]
        for i, t in enumerate(d["t"]):
            for j, R in enumerate(d["R"]):
                row = [_fmt(t), _fmt(R)] + [_fmt(d["profiles"][f][i][j]) for f in fields]
                writer.writerow(row)
    return path


def write_results(
    out_dir: Path, result: Any, scenario: Any, *, warn=None, extras: bool = True
) -> list[Path]:
    """Write the result files into ``out_dir`` (created if needed); returns their paths.

    CSV and JSON first, so that nothing is lost; then, with ``extras``, NetCDF (``io``
    extra) and the PNG plots (``plot`` extra).  A missing extra skips its files with a
    message to ``warn`` (a callable taking a string) instead of failing.
    """
    from swellgrow.errors import SwellgrowError
    from swellgrow.io.netcdf import write_netcdf
    from swellgrow.io.plots import plot_summary

    out_dir.mkdir(parents=True, exist_ok=True)
    d = result_dict(result, scenario)
    paths = [_write_timeseries(out_dir / "timeseries.csv", d, scenario.source)]
    if d["model"] == "spherical":
        paths.append(_write_profiles(out_dir / "profiles.csv", d, scenario.source))
    summary = dict(d, scenario=scenario.source, version=__version__)
    json_path = out_dir / "summary.json"
    json_path.write_text(dumps(summary, indent=1) + "\n", encoding="utf-8")
    paths.append(json_path)
    if not extras:
        return paths
    for make in (
        lambda: [write_netcdf(out_dir / "results.nc", result, scenario)],
        lambda: plot_summary(summary, out_dir),
    ):
        try:
            paths += make()
        except SwellgrowError as exc:
            if warn is None:
                raise
            warn(f"skipped: {exc}")
    return paths
