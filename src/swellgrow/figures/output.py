"""Writing reproduced figures: one CSV per data table and one PNG per figure.

A figure is described as plain data, with no physics in these modules
(:mod:`swellgrow.figures.figure_data`): a :class:`Table` holds the rows behind one panel
and the metadata of its CSV header, a :class:`Layer` says which of its columns are drawn,
a :class:`Panel` is one set of axes and a :class:`FigureData` the whole figure.
:mod:`swellgrow.figures.drawing` draws it (:func:`draw_figure`, :func:`write_png`).  The
figure builders import all of these names from here.

:func:`write_figure` writes every table to CSV first and only then attempts the
PNG, so the data survive a missing or broken matplotlib.  Every curve in the PNG
is drawn from a table, hence every plotted curve is in a CSV.
"""

from __future__ import annotations

from pathlib import Path

from swellgrow.errors import SwellgrowError
from swellgrow.figures.drawing import draw_figure, write_png
from swellgrow.figures.figure_data import (
    SOLVER_ERRORS,
    Column,
    FigureData,
    Layer,
    Panel,
    Table,
    format_values,
    scenario_number,
)

__all__ = [
    "Column",
    "FigureData",
    "Layer",
    "Panel",
    "Table",
    "SOLVER_ERRORS",
    "format_value",
    "format_values",
    "scenario_number",
    "write_csv",
    "draw_figure",
    "write_figure",
    "write_png",
]


def format_value(value: float) -> str:
    """Format a number for a CSV cell: the shortest text that round-trips exactly.

    Parameters
    ----------
    value
        A finite number.

    Returns
    -------
    str
        ``repr(float(value))``, e.g. ``'0.1'`` or ``'-3.0913943691409598'``.
    """
    return repr(float(value))


def write_csv(table: Table, out_dir: Path) -> Path:
    """Write ``table`` to ``out_dir / (table.stem + '.csv')``.

    Parameters
    ----------
    table
        The data with its header metadata.
    out_dir
        Existing output directory.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    path = Path(out_dir) / f"{table.stem}.csv"
    lines = table.header_lines()
    lines.append(",".join(table.names))
    lines += [",".join(format_value(v) for v in row) for row in table.rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_figure(figure: FigureData, out_dir: Path) -> list[Path]:
    """Write every table of ``figure`` as CSV, then the PNG.

    Parameters
    ----------
    figure
        The figure description.
    out_dir
        Output directory; created if missing.

    Returns
    -------
    list of pathlib.Path
        The CSV files, then the PNG.

    Raises
    ------
    SwellgrowError
        If matplotlib is missing; the CSV files are already written then, and the
        message says where.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [write_csv(table, out_dir) for table in figure.tables]
    try:
        paths.append(write_png(figure, out_dir))
    except SwellgrowError as err:
        written = ", ".join(p.name for p in paths)
        raise SwellgrowError(f"{err} (the data were written to {out_dir}: {written})") from err
    return paths
