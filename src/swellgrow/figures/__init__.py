"""Reproduction of the paper's figures: data as CSV files, plots as PNG.

The back end of ``swellgrow reproduce NAME --out DIR``.  :data:`FIGURES` maps a
figure name to a :class:`Figure`, which knows a one-line description and a
function writing the figure's files into a directory; :func:`reproduce` looks a
figure up and runs it.  No physics lives here: the figure modules only call
:mod:`swellgrow.physics` and write files with :mod:`swellgrow.figures.output`.

Adding a figure is one more entry in ``_REGISTERED`` below.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from swellgrow.errors import ParameterError
from swellgrow.figures import limits_figures

__all__ = ["FIGURES", "Figure", "reproduce"]


@dataclass(frozen=True)
class Figure:
    """One reproducible figure.

    Parameters
    ----------
    name
        Name used on the command line, e.g. ``'fig3'``.
    description
        One line for ``--help``.
    produce
        ``produce(out_dir)`` writes the figure's files (CSV per panel, then a PNG)
        into the existing or new directory ``out_dir`` and returns their paths.
    """

    name: str
    description: str
    produce: Callable[[Path], list[Path]]


_REGISTERED: tuple[Figure, ...] = (
    Figure(
        "fig3",
        "driving stress f_g against swelling ratio J^s for several chi and eta (G/mu* -> 0)",
        limits_figures.fig3,
    ),
    Figure(
        "fig4",
        "critical conversion energy and critical solid fraction against chi (G/mu* -> 0)",
        limits_figures.fig4,
    ),
    Figure(
        "fig5",
        "uniform growth at G/mu* = 4e-5: phi_eq(P_b), homeostatic pressure, growth rate",
        limits_figures.fig5,
    ),
)


def _registry(figures: tuple[Figure, ...]) -> dict[str, Figure]:
    table: dict[str, Figure] = {}
    for fig in figures:
        if fig.name in table:
            raise RuntimeError(f"figure {fig.name!r} registered twice")
        table[fig.name] = fig
    return table


FIGURES: dict[str, Figure] = _registry(_REGISTERED)
"""Every reproducible figure, by name."""


def reproduce(name: str, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write the files of figure ``name`` into ``out_dir``.

    Parameters
    ----------
    name
        A key of :data:`FIGURES`, e.g. ``'fig3'``.
    out_dir
        Output directory; created (with parents) if missing.

    Returns
    -------
    list of pathlib.Path
        The files written: one CSV per panel (and per set of markers), then the PNG.

    Raises
    ------
    ParameterError
        If ``name`` is not a known figure.
    SwellgrowError
        If matplotlib is missing (the CSV files are written nevertheless).
    """
    try:
        figure = FIGURES[name]
    except (KeyError, TypeError):
        known = ", ".join(sorted(FIGURES))
        raise ParameterError(f"unknown figure {name!r}; known figures: {known}") from None
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return figure.produce(out)
