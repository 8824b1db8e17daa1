"""Reproduction of the paper's figures: data as CSV files, plots as PNG.

The back end of ``swellgrow reproduce NAME --out DIR``.  :data:`FIGURES` maps a
figure name to a :class:`Figure`, which knows a one-line description and a
function writing the figure's files into a directory; :func:`reproduce` looks a
figure up and runs it.  A figure with ``accepts_data`` may overlay a user's data
file (``--data`` on the command line).  No physics lives here: the figure modules only call
:mod:`swellgrow.physics` and write files with :mod:`swellgrow.figures.output`.

Adding a figure is one more entry in ``_REGISTERED`` below.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from swellgrow.errors import ParameterError
from swellgrow.figures import limits_figures, spherical_figures, uniform_figures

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
        With ``accepts_data``, it is called as ``produce(out_dir, data=path)``,
        ``path`` a user's data file (:class:`pathlib.Path`) or ``None``.
    accepts_data
        Whether the figure can overlay a user's data file.
    """

    name: str
    description: str
    produce: Callable[..., list[Path]]
    accepts_data: bool = False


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
    Figure(
        "fig6",
        "uniform growth against a stiffening confinement (n = 0.9): J/J0, J^s, J^g over time",
        uniform_figures.fig6,
    ),
    Figure(
        "fig7",
        "free growth with diffusion-consumption, eta = 0 and 0.9: J/J0, J^s, J^g over time",
        spherical_figures.fig7,
    ),
    Figure(
        "fig8",
        "profiles of free growth (eta = 0.9, tau_g/tau_d = 1000): J^g, J^s, stresses, J^e",
        spherical_figures.fig8,
    ),
    Figure(
        "fig9",
        "swelling profiles for eta = 0.9, tau_g/tau_d = 100: free and at P_b = P_h/2",
        spherical_figures.fig9,
    ),
    Figure(
        "fig10",
        "growth under constant pressure P_b/P_h with diffusion-consumption: J/J0 over time",
        spherical_figures.fig10,
    ),
    Figure(
        "fig11",
        "biofilms in a neo-Hookean medium (Table 3): J^g over hours; phi and Gamma vs G_c/G",
        uniform_figures.fig11,
        accepts_data=True,
    ),
    Figure(
        "tumor",
        "tumor spheroids in capsules, cases A-D (Fig. 1b, Tables 2 and 4): volume ratio over days",
        spherical_figures.tumor,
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


def reproduce(
    name: str,
    out_dir: str | os.PathLike[str],
    *,
    data: str | os.PathLike[str] | None = None,
) -> list[Path]:
    """Write the files of figure ``name`` into ``out_dir``.

    Parameters
    ----------
    name
        A key of :data:`FIGURES`, e.g. ``'fig3'``.
    out_dir
        Output directory; created (with parents) if missing.
    data
        A user's data file to overlay, for figures that accept one (``fig11``);
        ``None`` for none.

    Returns
    -------
    list of pathlib.Path
        The files written: one CSV per panel (and per set of markers), then the PNG.

    Raises
    ------
    ParameterError
        If ``name`` is not a known figure, if ``data`` is given for a figure that
        does not take data, or if the data file is missing or invalid.
    SwellgrowError
        If matplotlib is missing (the CSV files are written nevertheless).
    """
    try:
        figure = FIGURES[name]
    except (KeyError, TypeError):
        known = ", ".join(sorted(FIGURES))
        raise ParameterError(f"unknown figure {name!r}; known figures: {known}") from None
    if data is not None and not figure.accepts_data:
        takes = ", ".join(sorted(f.name for f in FIGURES.values() if f.accepts_data)) or "none"
        raise ParameterError(
            f"figure {name} does not take --data (figures that take data: {takes})"
        )
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if figure.accepts_data:
        return figure.produce(out, data=None if data is None else Path(data))
    return figure.produce(out)
