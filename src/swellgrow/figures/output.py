"""Writing reproduced figures: one CSV per data table and one PNG per figure.

A figure is described as plain data, with no physics in this module:

* a :class:`Table` holds the rows behind one panel (or behind one set of markers
  drawn on a panel) in long format, one row per plotted point, together with the
  metadata written to the commented CSV header (columns and units, parameter
  values, equation labels, points that were skipped and why);
* a :class:`Layer` says which columns of a table are drawn against each other and
  which columns tell the curves apart;
* a :class:`Panel` is one set of axes, a :class:`FigureData` the whole figure.

:func:`write_figure` writes every table to CSV first and only then attempts the
PNG, so the data survive a missing or broken matplotlib.  Every curve in the PNG
is drawn from a table, hence every plotted curve is in a CSV.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

import swellgrow
from swellgrow.errors import (
    ConvergenceError,
    GrowthInfeasibleError,
    NoEquilibriumError,
    SwellgrowError,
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
    "write_figure",
    "write_png",
]


# PNG geometry, inches
_PANEL_WIDTH, _PANEL_HEIGHT = 5.2, 4.0
_LEFT, _RIGHT, _BOTTOM, _TOP = 0.85, 0.3, 0.6, 0.75
_WSPACE, _HSPACE = 0.95, 0.9


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


SOLVER_ERRORS = (ConvergenceError, GrowthInfeasibleError, NoEquilibriumError)
"""The failures of one model run that a figure records as a skipped curve."""


def format_values(xs: Iterable[float]) -> str:
    """Numbers as a comma-separated list in ``g`` format, for table parameters."""
    return ", ".join(f"{float(x):g}" for x in xs)


def scenario_number(x: float) -> float | str:
    """A number as a scenario file spells it (``"inf"`` for infinity)."""
    return "inf" if x == math.inf else float(x)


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


@dataclass(frozen=True)
class Column:
    """One column of a :class:`Table`.

    Parameters
    ----------
    name
        Column name in the CSV header row (no commas or spaces).
    description
        What the column holds, in words.
    unit
        Its unit, ``'dimensionless'`` for pure numbers.
    symbol
        Math text (without ``$``) used in legends and axis labels, e.g. ``r'\\chi'``.
    """

    name: str
    description: str
    unit: str = "dimensionless"
    symbol: str | None = None

    def __post_init__(self) -> None:
        if not self.name or any(c in self.name for c in ", \t\n#"):
            raise ValueError(f"invalid column name {self.name!r}")


@dataclass
class Table:
    """Rows of one CSV file with the metadata of its commented header.

    Parameters
    ----------
    stem
        File name without extension, e.g. ``'fig3a'``.
    figure
        Figure name, e.g. ``'fig3'``.
    panel
        Panel tag, e.g. ``'a'``.
    title
        One-line description of the content.
    columns
        The columns, in order.
    parameters
        Lines giving the parameter values that made the curves.
    equations
        Equation labels of the paper used to compute the data (``eq:...``).
    provenance
        Where the parameter values come from.
    notes
        Further lines for the header, e.g. how a curve was traced.
    skipped
        Points or curves left out and why (see :meth:`skip`); ``'skipped: none'``
        is written when empty.
    rows
        The data, one tuple of finite floats per row.
    """

    stem: str
    figure: str
    panel: str
    title: str
    columns: tuple[Column, ...]
    parameters: tuple[str, ...] = ()
    equations: tuple[str, ...] = ()
    provenance: str = ""
    notes: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    rows: list[tuple[float, ...]] = field(default_factory=list)

    def __post_init__(self) -> None:
        names = [c.name for c in self.columns]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate column names in table {self.stem!r}: {names}")

    @property
    def names(self) -> tuple[str, ...]:
        """Column names, in order."""
        return tuple(c.name for c in self.columns)

    def column_spec(self, name: str) -> Column:
        """Return the :class:`Column` called ``name``."""
        for col in self.columns:
            if col.name == name:
                return col
        raise KeyError(f"table {self.stem!r} has no column {name!r}; it has {self.names}")

    def add_row(self, *values: float) -> None:
        """Append one row; every value must be a finite number.

        Raises
        ------
        ValueError
            For a wrong number of values or a non-finite value: the caller must
            skip such a point and record it with :meth:`skip` instead.
        """
        if len(values) != len(self.columns):
            raise ValueError(
                f"table {self.stem!r} has {len(self.columns)} columns, got {len(values)} values"
            )
        row = tuple(float(v) for v in values)
        bad = [n for n, v in zip(self.names, row, strict=True) if not math.isfinite(v)]
        if bad:
            raise ValueError(f"non-finite value in column(s) {bad} of table {self.stem!r}: {row}")
        self.rows.append(row)

    def skip(self, what: str, reason: str | BaseException) -> None:
        """Record in the header that ``what`` (a point or curve) was left out and why."""
        if isinstance(reason, BaseException):
            reason = f"{type(reason).__name__}: {reason}"
        self.skipped.append(f"skipped {_one_line(what)}: {_one_line(reason)}")

    def column(self, name: str) -> np.ndarray:
        """All values of column ``name`` as a float array."""
        i = self.names.index(self.column_spec(name).name)
        return np.array([r[i] for r in self.rows], dtype=float)

    def groups(self, keys: Sequence[str]) -> Iterator[tuple[tuple[float, ...], np.ndarray]]:
        """Rows grouped by the values of the ``keys`` columns, in order of first appearance.

        Yields
        ------
        tuple
            ``(key_values, rows)`` with ``rows`` a 2-D array of the group's rows.
        """
        idx = [self.names.index(self.column_spec(k).name) for k in keys]
        order: dict[tuple[float, ...], list[tuple[float, ...]]] = {}
        for r in self.rows:
            order.setdefault(tuple(r[i] for i in idx), []).append(r)
        for key, rows in order.items():
            yield key, np.array(rows, dtype=float).reshape(len(rows), len(self.columns))

    def header_lines(self) -> list[str]:
        """The commented header, each line starting with ``'# '``."""
        lines = [
            f"swellgrow {swellgrow.__version__}: figure {self.figure}, panel ({self.panel})",
            _one_line(self.title),
            "equations: " + (", ".join(self.equations) if self.equations else "none"),
            "parameters:",
            *(f"  {_one_line(p)}" for p in self.parameters),
        ]
        if self.provenance:
            lines.append("provenance: " + _one_line(self.provenance))
        lines.append("columns:")
        lines += [f"  {c.name}: {_one_line(c.description)} [{c.unit}]" for c in self.columns]
        lines.append("format: long, one row per plotted point")
        lines += [_one_line(n) for n in self.notes]
        lines += [_one_line(n) for n in self.skipped] or ["skipped: none"]
        return ["# " + line for line in lines]


@dataclass(frozen=True)
class Layer:
    """Curves (or markers) drawn on a panel from the rows of one table.

    Parameters
    ----------
    table
        The data.
    x, y
        Names of the abscissa and ordinate columns.
    group_by
        Columns whose values tell one curve from the next (one legend entry each).
    style
        ``'line'`` for curves, ``'points'`` for markers.
    label
        Legend text for a layer without ``group_by``; ignored otherwise.
    """

    table: Table
    x: str
    y: str
    group_by: tuple[str, ...] = ()
    style: Literal["line", "points"] = "line"
    label: str | None = None


@dataclass(frozen=True)
class Panel:
    """One set of axes of a figure.

    Parameters
    ----------
    tag
        Panel letter, e.g. ``'a'``.
    layers
        What is drawn, first layer first.
    xlabel, ylabel
        Axis labels (may contain ``$...$`` math text).
    xscale, yscale
        ``'linear'``, ``'log'`` or ``'symlog'``.
    xlim, ylim
        Axis limits, or ``None`` for automatic ones.
    title
        Short panel title.
    linthresh
        Linear range of a ``'symlog'`` axis.
    """

    tag: str
    layers: tuple[Layer, ...]
    xlabel: str
    ylabel: str
    xscale: str = "linear"
    yscale: str = "linear"
    xlim: tuple[float, float] | None = None
    ylim: tuple[float, float] | None = None
    title: str = ""
    linthresh: float = 1.0


@dataclass(frozen=True)
class FigureData:
    """A whole figure: its panels and, through them, its tables.

    Parameters
    ----------
    name
        Figure name, also the PNG file stem, e.g. ``'fig3'``.
    title
        Figure title.
    panels
        The panels, laid out left to right and top to bottom.
    ncols
        Number of panel columns.
    """

    name: str
    title: str
    panels: tuple[Panel, ...]
    ncols: int = 2

    @property
    def tables(self) -> tuple[Table, ...]:
        """Every table used by the panels, each once, in order of first use."""
        seen: dict[int, Table] = {}
        for panel in self.panels:
            for layer in panel.layers:
                seen.setdefault(id(layer.table), layer.table)
        return tuple(seen.values())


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


def _legend_label(layer: Layer, key: tuple[float, ...]) -> str | None:
    if not layer.group_by:
        return layer.label
    parts = []
    for name, value in zip(layer.group_by, key, strict=True):
        col = layer.table.column_spec(name)
        symbol = col.symbol or col.name
        parts.append(f"{symbol} = {value:g}")
    return "$" + r",\ ".join(parts) + "$"


def write_png(figure: FigureData, out_dir: Path, *, dpi: int = 120) -> Path:
    """Draw all panels of ``figure`` as subplots into ``out_dir / (figure.name + '.png')``.

    matplotlib is imported here, and only its Agg canvas is used (no pyplot, no
    change of the global backend).

    Parameters
    ----------
    figure
        The figure description.
    out_dir
        Existing output directory.
    dpi
        Resolution of the PNG.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    SwellgrowError
        If matplotlib is not installed.
    """
    from swellgrow.io.plots import new_figure

    n = len(figure.panels)
    ncols = max(1, min(figure.ncols, n))
    nrows = math.ceil(n / ncols)
    # fixed margins in inches instead of a layout engine: a layout engine draws the
    # figure twice, which doubles the cost of the PNG
    width, height = _PANEL_WIDTH * ncols, _PANEL_HEIGHT * nrows + _TOP
    ax_width = (width - _LEFT - _RIGHT - (ncols - 1) * _WSPACE) / ncols
    ax_height = (height - _TOP - _BOTTOM - (nrows - 1) * _HSPACE) / nrows
    fig = new_figure((width, height), what=f"{figure.name}.png and other figures")
    fig.subplots_adjust(
        left=_LEFT / width,
        right=1.0 - _RIGHT / width,
        bottom=_BOTTOM / height,
        top=1.0 - _TOP / height,
        wspace=_WSPACE / ax_width,
        hspace=_HSPACE / ax_height,
    )
    if figure.title:
        fig.suptitle(figure.title, y=1.0 - 0.12 / height, va="top")
    for i, panel in enumerate(figure.panels):
        ax = fig.add_subplot(nrows, ncols, i + 1)
        for layer in panel.layers:
            groups = list(layer.table.groups(layer.group_by))
            xi = layer.table.names.index(layer.x)
            yi = layer.table.names.index(layer.y)
            for key, rows in groups:
                label = _legend_label(layer, key)
                if layer.style == "points":
                    ax.plot(rows[:, xi], rows[:, yi], "o", color="k", ms=4, label=label)
                else:
                    ax.plot(rows[:, xi], rows[:, yi], "-", lw=1.5, label=label)
        if panel.xscale == "symlog":
            ax.set_xscale("symlog", linthresh=panel.linthresh)
        else:
            ax.set_xscale(panel.xscale)
        if panel.yscale == "symlog":
            ax.set_yscale("symlog", linthresh=panel.linthresh)
        else:
            ax.set_yscale(panel.yscale)
        if panel.xlim is not None:
            ax.set_xlim(*panel.xlim)
        if panel.ylim is not None:
            ax.set_ylim(*panel.ylim)
        ax.set_xlabel(panel.xlabel)
        ax.set_ylabel(panel.ylabel)
        ax.set_title(f"({panel.tag}) {panel.title}".strip(), fontsize="medium", loc="left")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[1]:
            ax.legend(fontsize="small")
    path = Path(out_dir) / f"{figure.name}.png"
    fig.savefig(path, dpi=dpi)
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
