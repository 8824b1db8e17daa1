"""Experimental data files: a CSV table with a small ``# key: value`` metadata header.

This is swellgrow's one format for measured growth curves (a volume ratio against
time).  ``swellgrow fit`` reads its datasets in it, and ``swellgrow reproduce fig11
--data FILE`` draws such a file on panel (a) when its ``quantity`` is ``Jg_mean``
(the growth volume ratio; the former ``time_h,Jg`` columns are still read there, with
a deprecation warning).  ``examples/data/`` holds files in it (synthetic, and
labelled so).  The column header names no unit: the time unit is the ``time_unit``
entry, the values are ratios (unit 1).

Format (UTF-8 text)::

    # condition: free growth, no capsule
    # source: Lab notebook 12, spheroid S3 (or a citation)
    # time_unit: day
    # quantity: J_over_J0
    time,volume_ratio,error
    0.0,1.0,0.02
    1.0,2.61,0.08
    ...

* Lines starting with ``#`` are comments.  A comment of the form
  ``# key: value`` (``key`` an identifier) is a metadata entry; other comments
  are free text.  Each key may appear once.
* Required metadata: ``time_unit`` (``tau_g``, ``day``, ``hour`` or ``s``; with
  a physical unit the fit needs the growth time scale ``tau_g``), ``condition``
  (the experiment: free growth, capsule dimensions, applied pressure, ...) and
  ``source`` (where the numbers come from).
* Optional metadata: ``quantity``, the model output the values are compared with
  (:data:`QUANTITIES`, default ``J_over_J0``); ``synthetic: true`` for data made
  by a model, which then must give ``generating_parameters``; ``initial_volume``
  (with a ``volume`` column) and ``volume_unit``.  Other keys are kept as
  free-form metadata.
* The first non-comment line names the columns: ``time``, exactly one of
  ``volume_ratio`` and ``volume``, and optionally ``error`` (one standard
  deviation, in the unit of the values).  A ``volume`` column is divided by
  ``initial_volume`` or, without it, by the mean volume of the rows at time 0
  (errors are scaled alike).
* Every other line is one measurement: finite numbers, ``time >= 0``, values and
  errors ``> 0``.  Replicates (equal times) are allowed.

:func:`read_data` reports every problem as one line naming the file, the line and
what is wrong.  :func:`synthesize` makes a labelled synthetic dataset from a
scenario (model output plus seeded Gaussian noise) and :func:`write_data` writes
one.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from swellgrow.errors import ParameterError

__all__ = [
    "MIN_ERROR",
    "QUANTITIES",
    "REQUIRED_KEYS",
    "TIME_UNITS",
    "DataError",
    "ExperimentalData",
    "format_data",
    "parse_data",
    "read_data",
    "synthesize",
    "write_data",
]

#: Time units of a data file and the seconds per unit (``tau_g``: model time units).
TIME_UNITS: dict[str, float | None] = {"tau_g": None, "s": 1.0, "hour": 3600.0, "day": 86400.0}
#: Model outputs a dataset can be compared with (all volume ratios).
QUANTITIES = ("J_over_J0", "Jg_mean", "Js_mean")
#: Metadata keys every file must have.
REQUIRED_KEYS = ("time_unit", "condition", "source")
_META = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(.*?)\s*$")
_COLUMNS = ("time", "volume_ratio", "volume", "error")


class DataError(ParameterError):
    """A data file is unreadable, malformed or has an invalid entry."""


@dataclass(frozen=True)
class ExperimentalData:
    """Measurements of one experiment.

    ``time`` in ``time_unit``; ``value`` the measured ratio (``quantity``, e.g. the
    volume over the initial volume); ``error`` its standard deviation or ``None``.
    """

    time: np.ndarray
    value: np.ndarray
    error: np.ndarray | None
    time_unit: str
    quantity: str = "J_over_J0"
    condition: str = ""
    source: str = ""
    synthetic: bool = False
    metadata: dict[str, str] = field(default_factory=dict)
    path: Path | None = None

    @property
    def label(self) -> str:
        return self.path.name if self.path is not None else "data"

    def model_time(self, tau_g_seconds: float | None) -> np.ndarray:
        """The measurement times in units of ``tau_g`` (``tau_g_seconds`` for physical units)."""
        per_unit = TIME_UNITS[self.time_unit]
        if per_unit is None:
            return self.time.copy()
        if tau_g_seconds is None or not tau_g_seconds > 0:
            raise DataError(
                f"{self.label}: times are in {self.time_unit}; a time scale tau_g is needed"
            )
        return self.time * per_unit / tau_g_seconds


def _err(path: Path | str, line: int | None, problem: str) -> DataError:
    where = f"{path}: line {line}" if line is not None else f"{path}"
    return DataError(f"{where}: {problem}")


#: Smallest error (absolute, or relative in a fit config) a fit accepts: below it the
#: weighted residuals (model - data)/error overflow double precision when squared, and
#: it asks for more than any model's solver tolerance anyway.
MIN_ERROR = 1e-12


def _positive_number(path, line, column, cell, *, allow_zero=False) -> float:
    try:
        value = float(cell)
    except ValueError:
        raise _err(path, line, f"non-numeric value {cell!r} in column {column}") from None
    if not math.isfinite(value):
        raise _err(path, line, f"non-finite value {cell!r} in column {column}")
    if allow_zero and value < 0:
        raise _err(path, line, f"{column} must be >= 0, got {value!r}")
    if not allow_zero and not value > 0:
        raise _err(path, line, f"{column} must be > 0, got {value!r}")
    if column == "error" and value < MIN_ERROR:
        raise _err(path, line, f"error must be >= {MIN_ERROR:g}, got {value!r}")
    return value


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise _err(path, None, "data file not found") from None
    except IsADirectoryError:
        raise _err(path, None, "is a directory, not a CSV file") from None
    except UnicodeDecodeError:
        raise _err(path, None, "not a UTF-8 text file") from None
    except OSError as exc:
        raise _err(path, None, f"cannot read the data file ({exc.strerror})") from None


def _split(line: str) -> list[str]:
    return [c.strip() for c in next(csv.reader([line]))]


def parse_data(text: str, path: str | Path = "data") -> ExperimentalData:
    """Parse the text of a data file (see the module docstring); ``path`` names it in errors."""
    label = Path(path)
    meta: dict[str, str] = {}
    meta_line: dict[str, int] = {}
    header: list[str] | None = None
    header_no = 0
    rows: list[tuple[int, list[str]]] = []
    for no, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            m = _META.match(line)
            if m:
                key, value = m.group(1), m.group(2)
                if key in meta:
                    raise _err(
                        label, no, f"metadata key {key!r} repeated (first on line {meta_line[key]})"
                    )
                meta[key], meta_line[key] = value, no
            continue
        if header is None:
            header, header_no = _split(line), no
            continue
        rows.append((no, _split(line)))

    for key in REQUIRED_KEYS:
        if key not in meta:
            raise _err(label, None, f"missing metadata '# {key}: ...' in the header")
    unit = meta["time_unit"]
    if unit not in TIME_UNITS:
        raise _err(
            label,
            meta_line["time_unit"],
            f"time_unit {unit!r} is not one of {', '.join(TIME_UNITS)}",
        )
    quantity = meta.get("quantity", "J_over_J0")
    if quantity not in QUANTITIES:
        raise _err(
            label,
            meta_line["quantity"],
            f"quantity {quantity!r} is not one of {', '.join(QUANTITIES)}",
        )
    for key in ("condition", "source"):
        if not meta[key]:
            raise _err(label, meta_line[key], f"metadata {key} is empty")
    synthetic = False
    if "synthetic" in meta:
        flag = meta["synthetic"].lower()
        if flag not in ("true", "false"):
            raise _err(
                label,
                meta_line["synthetic"],
                f"synthetic must be true or false, got {meta['synthetic']!r}",
            )
        synthetic = flag == "true"
        if synthetic and not meta.get("generating_parameters"):
            raise _err(
                label,
                meta_line["synthetic"],
                "synthetic data must say how they were made ('# generating_parameters: ...')",
            )

    if header is None:
        raise _err(label, None, "no column header line (expected time,volume_ratio[,error])")
    if len(set(header)) != len(header):
        dup = sorted({c for c in header if header.count(c) > 1})
        raise _err(label, header_no, f"duplicate column {dup[0]!r}")
    unknown = [c for c in header if c not in _COLUMNS]
    if unknown:
        raise _err(
            label,
            header_no,
            f"unknown column {unknown[0]!r} (accepted: time, volume_ratio or volume, error)",
        )
    if "time" not in header:
        raise _err(label, header_no, "missing column 'time'")
    kinds = [c for c in ("volume_ratio", "volume") if c in header]
    if len(kinds) != 1:
        raise _err(label, header_no, "give exactly one of the columns volume_ratio and volume")
    kind = kinds[0]
    if kind == "volume" and quantity != "J_over_J0":
        raise _err(label, header_no, f"a volume column is compared with J_over_J0, not {quantity}")
    if not rows:
        raise _err(label, None, "no data rows after the column header")

    cols: dict[str, list[float]] = {c: [] for c in header}
    for no, cells in rows:
        if len(cells) != len(header):
            raise _err(
                label, no, f"{len(cells)} values, expected {len(header)} ({','.join(header)})"
            )
        for name, cell in zip(header, cells, strict=True):
            cols[name].append(_positive_number(label, no, name, cell, allow_zero=name == "time"))
    time = np.array(cols["time"], dtype=float)
    value = np.array(cols[kind], dtype=float)
    error = np.array(cols["error"], dtype=float) if "error" in cols else None
    if not np.any(time > 0):
        raise _err(label, None, "all times are 0: nothing to compare with a growth curve")

    if kind == "volume":
        if "initial_volume" in meta:
            try:
                v0 = float(meta["initial_volume"])
            except ValueError:
                v0 = math.nan
            if not (math.isfinite(v0) and v0 > 0):
                raise _err(
                    label,
                    meta_line["initial_volume"],
                    f"initial_volume must be a number > 0, got {meta['initial_volume']!r}",
                )
        else:
            at0 = time == 0
            if not np.any(at0):
                raise _err(
                    label,
                    header_no,
                    "a volume column needs '# initial_volume: V0' or a "
                    "row at time 0 to normalise by",
                )
            v0 = float(np.mean(value[at0]))
        value = value / v0
        error = error / v0 if error is not None else None

    order = np.argsort(time, kind="stable")
    return ExperimentalData(
        time=time[order],
        value=value[order],
        error=error[order] if error is not None else None,
        time_unit=unit,
        quantity=quantity,
        condition=meta["condition"],
        source=meta["source"],
        synthetic=synthetic,
        metadata=meta,
        path=label,
    )


def read_data(path: str | Path) -> ExperimentalData:
    """Read a data file (see the module docstring).

    Raises
    ------
    DataError
        One line: ``FILE: line N: problem`` (or ``FILE: problem`` for the whole file).
    """
    path = Path(path)
    return parse_data(_read_text(path), path)


def _fmt(v: float) -> str:
    return repr(float(v))


def format_data(data: ExperimentalData, comments: Sequence[str] = ()) -> str:
    """The text of a data file for ``data`` (values written as a ``volume_ratio`` column)."""
    out = io.StringIO()
    for line in comments:
        out.write(f"# {line}\n" if line else "#\n")
    meta = dict(data.metadata)
    meta.update(
        time_unit=data.time_unit,
        quantity=data.quantity,
        condition=data.condition,
        source=data.source,
    )
    if data.synthetic:
        meta["synthetic"] = "true"
    for key in ("initial_volume", "volume_unit"):
        meta.pop(key, None)
    for key, value in meta.items():
        out.write(f"# {key}: {value}\n")
    cols = ["time", "volume_ratio"] + (["error"] if data.error is not None else [])
    out.write(",".join(cols) + "\n")
    for i in range(data.time.size):
        cells = [_fmt(data.time[i]), _fmt(data.value[i])]
        if data.error is not None:
            cells.append(_fmt(data.error[i]))
        out.write(",".join(cells) + "\n")
    return out.getvalue()


def write_data(path: str | Path, data: ExperimentalData, comments: Sequence[str] = ()) -> Path:
    """Write ``data`` to ``path`` in the format :func:`read_data` reads; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    from swellgrow.io.atomic import atomic_write_text

    atomic_write_text(path, format_data(data, comments))
    return path


def synthesize(
    scenario: Mapping[str, Any],
    times: Sequence[float],
    *,
    relative_noise: float = 0.05,
    seed: int = 0,
    quantity: str = "J_over_J0",
    time_unit: str = "tau_g",
    tau_g_seconds: float | None = None,
    condition: str = "",
    generating_parameters: Mapping[str, Any] | None = None,
) -> ExperimentalData:
    """Synthetic measurements: the model output of ``scenario`` at ``times`` with noise.

    ``times`` are in ``time_unit`` (converted with ``tau_g_seconds`` for a physical
    unit).  Each value is multiplied by ``1 + relative_noise * N(0, 1)`` (seeded
    :func:`numpy.random.default_rng`), the error column is ``relative_noise`` times
    the noise-free value.  The result is labelled ``synthetic: true`` with the
    generating parameters (``generating_parameters``, or the whole scenario) and the
    noise model in its metadata, so it cannot be mistaken for a measurement.
    """
    from swellgrow import __version__
    from swellgrow.io.jsonout import dumps
    from swellgrow.scenario import parse_scenario
    from swellgrow.solve import solve

    if quantity not in QUANTITIES:
        raise ParameterError(f"quantity: {quantity!r} is not one of {', '.join(QUANTITIES)}")
    if time_unit not in TIME_UNITS:
        raise ParameterError(f"time_unit: {time_unit!r} is not one of {', '.join(TIME_UNITS)}")
    t = np.asarray(times, dtype=float)
    per_unit = TIME_UNITS[time_unit]
    if per_unit is not None and not (tau_g_seconds and tau_g_seconds > 0):
        raise ParameterError(f"tau_g_seconds: needed for times in {time_unit}")
    t_model = t if per_unit is None else t * per_unit / tau_g_seconds
    grid = np.unique(t_model)
    scn = json.loads(json.dumps(dict(scenario)))
    scn["time"] = {"t_end": float(grid[-1]), "output": [float(v) for v in grid]}
    result = solve(parse_scenario(scn))
    clean = np.asarray(getattr(result, quantity), dtype=float)[np.searchsorted(grid, t_model)]
    rng = np.random.default_rng(seed)
    noisy = clean * (1.0 + relative_noise * rng.standard_normal(clean.size))
    gen = dict(generating_parameters) if generating_parameters is not None else scn
    meta = {
        "generating_parameters": dumps(gen),
        "noise": f"relative Gaussian, sigma = {relative_noise:g} x model value, seed {seed}",
        "generated_by": f"swellgrow {__version__} (swellgrow.analysis.data.synthesize)",
    }
    if per_unit is not None:
        meta["tau_g_seconds"] = repr(float(tau_g_seconds))
    return ExperimentalData(
        time=t,
        value=noisy,
        error=relative_noise * clean if relative_noise > 0 else None,
        time_unit=time_unit,
        quantity=quantity,
        condition=condition or "synthetic",
        source="synthetic: generated by the swellgrow model with noise, not a measurement",
        synthetic=True,
        metadata=meta,
    )
