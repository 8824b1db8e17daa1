"""Result files: a CSV of the time series with a self-describing header, and a JSON summary."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

from swellgrow import __version__
from swellgrow.io.jsonout import dumps

#: Column descriptions of the uniform time series (all dimensionless).
UNIFORM_COLUMNS: dict[str, str] = {
    "t": "time / tau_g",
    "J_over_J0": "body volume / initial volume",
    "Js_mean": "swelling ratio Js",
    "Jg_mean": "growth volume ratio Jg",
    "Je": "elastic volume ratio Je",
    "phi": "solid volume fraction 1/Js",
    "pressure": "applied pressure P_b / G",
    "growth_rate_mean": "growth rate Gamma_bar = tau_g dlnJg/dt",
}


def write_timeseries_csv(path: Path, result: Any, scenario_source: dict[str, Any]) -> Path:
    """Write the time series of ``result`` with a '# ' header of units, parameters and stats."""
    d = result.to_dict()
    with path.open("w", newline="", encoding="utf-8") as fh:
        fh.write(f"# swellgrow {__version__} - {d['model']} model time series\n")
        for col, text in UNIFORM_COLUMNS.items():
            fh.write(f"# {col}: {text} (dimensionless)\n")
        fh.write(f"# scenario: {dumps(scenario_source)}\n")
        fh.write(f"# derived parameters: {dumps(d['parameters'])}\n")
        fh.write(f"# events: {dumps(d['events'])}\n")
        fh.write(f"# homeostatic: {dumps(d['homeostatic'])}\n")
        fh.write(f"# solver statistics: {dumps(d['stats'])}\n")
        if not d["complete"]:
            fh.write(f"# INCOMPLETE: {d['message']}\n")
        writer = csv.writer(fh)
        writer.writerow(list(UNIFORM_COLUMNS))
        for i in range(len(d["t"])):
            writer.writerow([_fmt(d[c][i]) for c in UNIFORM_COLUMNS])
    return path


def _fmt(v: float) -> str:
    return repr(float(v)) if math.isfinite(v) else ("inf" if v > 0 else "-inf" if v < 0 else "nan")


def write_results(out_dir: Path, result: Any, scenario_source: dict[str, Any]) -> list[Path]:
    """Write ``timeseries.csv`` and ``summary.json`` into ``out_dir`` (created if needed)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    csv_path = write_timeseries_csv(out_dir / "timeseries.csv", result, scenario_source)
    summary = dict(result.to_dict(), scenario=scenario_source, version=__version__)
    json_path = out_dir / "summary.json"
    json_path.write_text(dumps(summary, indent=1) + "\n", encoding="utf-8")
    return [csv_path, json_path]
