"""Helpers shared by the figure modules: columns, rows, model runs, math text.

A figure module chooses parameter values, loops over them and describes its
panels (:mod:`swellgrow.figures.output`).  What every one of them did again lives
here instead:

* :func:`scaled` makes the columns of quantities in units of ``G``, ``mu*`` or
  ``tau_g``, and :data:`TBAR`, :data:`JS` are the columns several figures share;
* :func:`attempt` calls a closed-form function of :mod:`swellgrow.physics` and
  records an infeasible point as skipped; :func:`add_finite` and
  :func:`add_series` append rows, recording non-finite points as skipped;
* :func:`solve_or_skip` runs one scenario mapping through
  :func:`swellgrow.solve.solve` and records a failed run in the tables it feeds;
* :func:`math_number`, :func:`row_tag` format numbers and panel rows.

No physics lives here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from swellgrow.errors import GrowthInfeasibleError, NoEquilibriumError
from swellgrow.figures.output import SOLVER_ERRORS, Column, Layer, Panel, Table, scenario_number
from swellgrow.scenario import parse_scenario
from swellgrow.solve import solve

__all__ = [
    "CHI",
    "DMU0",
    "ETA",
    "JS",
    "PHYSICS_ERRORS",
    "TBAR",
    "add_finite",
    "add_series",
    "attempt",
    "math_number",
    "row_tag",
    "scaled",
    "scenario",
    "solve_or_skip",
    "time_panel",
    "time_table",
]

PHYSICS_ERRORS = (GrowthInfeasibleError, NoEquilibriumError)
"""The failures of a closed-form limit that a figure records as a skipped point."""


def scaled(name: str, description: str, of: str, symbol: str | None = None) -> Column:
    """A column of a dimensionless quantity in units of ``of`` (``'G'``, ``'mu*'``, ``'tau_g'``)."""
    return Column(name, description, unit=f"dimensionless (units of {of})", symbol=symbol)


TBAR = scaled("t_bar", "time t/tau_g", "tau_g", r"\bar{t}")
"""Time in units of the growth time scale, the abscissa of every time series."""

JS = Column("Js", "swelling ratio J^s = 1/phi", symbol="J^s")
"""Swelling ratio of a uniform state."""

CHI = Column("chi", "Flory-Huggins interaction parameter", symbol=r"\chi")
"""The Flory-Huggins parameter, a curve parameter of the closed-form figures."""

ETA = Column("eta", "conversion energy ratio Delta mu_0 / Delta mu_0^c (input)", symbol=r"\eta")
"""The conversion energy ratio as given (converted with ``conversion_energy``)."""

DMU0 = scaled(
    "dmu0_bar",
    "conversion energy Delta mu_0/mu* from eta (swellgrow.physics.limits.conversion_energy)",
    "mu*",
    r"\Delta\bar{\mu}_0",
)
"""The conversion energy that ``eta`` gives, in units of ``mu*``."""


def attempt(table: Table, what: str, fn: Callable[..., float], *args: float) -> float | None:
    """``fn(*args)`` as a float, or ``None`` (recorded in ``table``) if infeasible.

    Infeasible means one of :data:`PHYSICS_ERRORS` or a non-finite result.
    """
    try:
        value = float(fn(*args))
    except PHYSICS_ERRORS as err:
        table.skip(what, err)
        return None
    if not math.isfinite(value):
        table.skip(what, f"non-finite result {value!r} of {fn.__name__}")
        return None
    return value


def add_finite(table: Table, what: str, *values: float) -> bool:
    """Append a row if every value is finite, else record the point as skipped."""
    if all(math.isfinite(float(v)) for v in values):
        table.add_row(*values)
        return True
    table.skip(what, f"non-finite value in {values!r}")
    return False


def add_series(table: Table, what: str, t: np.ndarray, *values: float | np.ndarray) -> None:
    """One row per output time ``t[k]``: each value is a scalar (repeated) or ``array[k]``.

    A row with a non-finite value is recorded as ``"{what}, t_bar = ..."`` skipped
    (``what`` may be empty).
    """
    arrays = [np.asarray(v) for v in values]
    for k in range(t.size):
        point = f"t_bar = {t[k]:g}"
        add_finite(
            table,
            f"{what}, {point}" if what else point,
            *(a if a.ndim == 0 else a[k] for a in arrays),
        )


def solve_or_skip(tables: Sequence[Table], what: str, data: Mapping[str, Any]) -> Any | None:
    """Run the scenario mapping ``data``; on failure record ``what`` as skipped in ``tables``.

    Returns
    -------
    Result or None
        The model's result, or ``None`` after one of
        :data:`~swellgrow.figures.output.SOLVER_ERRORS` (the message says up to which
        time a partial result converged).
    """
    try:
        return solve(parse_scenario(data))
    except SOLVER_ERRORS as err:
        partial = getattr(err, "partial", None)
        reason: str | BaseException = err
        if partial is not None and getattr(partial, "t", np.empty(0)).size:
            reason = f"{type(err).__name__}: {err} (converged up to t_bar = {partial.t[-1]:g})"
        for table in tables:
            table.skip(what, reason)
        return None


TIME_LABEL = r"time $\bar{t} = t/\tau_g$"
"""Axis label of the dimensionless time."""


def time_panel(
    tag: str, title: str, layers: Sequence[Layer], ylabel: str, yscale: str = "linear"
) -> Panel:
    """A panel of curves against the dimensionless time ``t_bar``."""
    return Panel(
        tag=tag, title=title, layers=tuple(layers), xlabel=TIME_LABEL, ylabel=ylabel, yscale=yscale
    )


def math_number(x: float) -> str:
    """``x`` as math text, e.g. ``1e+06`` as ``10^{6}`` and ``4e-05`` as ``4 \\times 10^{-5}``."""
    text = f"{x:g}"
    if "e" not in text:
        return text
    mantissa, exponent = text.split("e")
    if mantissa == "1":
        return f"10^{{{int(exponent)}}}"
    return rf"{mantissa} \times 10^{{{int(exponent)}}}"


def row_tag(i: int) -> str:
    """The letter of the ``i``-th row of panels (``0 -> 'a'``)."""
    return "abcdefghijklmnopqrstuvwxyz"[i]


def _numbers(table: Mapping[str, Any]) -> dict[str, Any]:
    """A scenario table with its numbers spelled as a scenario file does (``"inf"``)."""
    return {
        k: _numbers(v) if isinstance(v, Mapping) else scenario_number(v) for k, v in table.items()
    }


def time_table(t_out: Sequence[float]) -> dict[str, Any]:
    """The ``[time]`` table of a run with output times ``t_out`` (the last is the end)."""
    return {"t_end": float(t_out[-1]), "output": [float(t) for t in t_out]}


def scenario(
    model: str,
    material: Mapping[str, float],
    t_out: Sequence[float],
    *,
    tau_g_over_tau_d: float | None = None,
    loading: Mapping[str, Any] | None = None,
    mesh: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The scenario mapping of one run of ``model`` (``'uniform'`` or ``'spherical'``).

    Parameters
    ----------
    model
        The model name of the scenario.
    material
        ``[material]`` values (``inf`` allowed).
    t_out
        Output times in units of ``tau_g``; the last one is the end time.
    tau_g_over_tau_d
        The ``[diffusion]`` ratio (spherical model), or ``None`` for none.
    loading
        The ``[loading]`` table, e.g. ``{"shell": {...}}``, or ``None`` for free growth.
    mesh
        A mapping with ``n_cells`` and ``grading`` for ``[mesh]``, or ``None``.
    """
    data: dict[str, Any] = {
        "model": model,
        "material": _numbers(material),
        "time": time_table(t_out),
    }
    if tau_g_over_tau_d is not None:
        data["diffusion"] = {"tau_g_over_tau_d": scenario_number(tau_g_over_tau_d)}
    if mesh is not None:
        data["mesh"] = {"n_cells": int(mesh["n_cells"]), "grading": float(mesh["grading"])}
    if loading is not None:
        data["loading"] = _numbers(loading)
    return data
