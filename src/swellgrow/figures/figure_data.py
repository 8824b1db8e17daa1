"""How a reproduced figure is described: as plain data, with no physics.

* a :class:`Table` holds the rows behind one panel (or behind one set of markers
  drawn on a panel) in long format, one row per plotted point, together with the
  metadata written to the commented CSV header (columns and units, parameter
  values, equation labels, points that were skipped and why);
* a :class:`Layer` says which columns of a table are drawn against each other and
  which columns tell the curves apart;
* a :class:`Panel` is one set of axes, a :class:`FigureData` the whole figure.

:mod:`swellgrow.figures.output` writes such a figure (its tables as CSV, then the PNG that
:mod:`swellgrow.figures.drawing` draws) and is where the figure builders import these
names from.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

import swellgrow
from swellgrow.errors import ConvergenceError, GrowthInfeasibleError, NoEquilibriumError

__all__ = [
    "Column",
    "FigureData",
    "Layer",
    "Panel",
    "SOLVER_ERRORS",
    "Table",
    "format_values",
    "scenario_number",
]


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
        ``'line'`` for curves, ``'points'`` for markers.  Grouped markers take the
        colour of the curve with the same group values on the panel, a marker shape of
        their own, and one legend entry (``label``) for the whole layer; on a panel
        without such curves each group gets the next colour of the panel's cycle (in
        group order) and a legend entry of its own (as grouped curves do).
    label
        Legend text for a layer without ``group_by`` (and for a grouped marker layer);
        ignored for grouped curves.
    legend
        Legend text of a grouped curve from its group values (default: ``symbol = value``).
    axis
        ``'right'`` draws the layer on a second y-axis (see :attr:`Panel.ylabel_right`).
    distinct
        Give each curve its own line style and markers, for curves that lie on top of
        each other.
    """

    table: Table
    x: str
    y: str
    group_by: tuple[str, ...] = ()
    style: Literal["line", "points"] = "line"
    label: str | None = None
    legend: Callable[[tuple[float, ...]], str] | None = None
    axis: Literal["left", "right"] = "left"
    distinct: bool = False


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
    ylabel_right, yscale_right
        Label and scale of the second y-axis of the layers with ``axis='right'``.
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
    ylabel_right: str = ""
    yscale_right: str = "linear"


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
