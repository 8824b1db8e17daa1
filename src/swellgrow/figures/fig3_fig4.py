"""Figures 3 and 4 of the paper: the fast-diffusion limit ``G/mu* -> 0`` of section 5.1.

No physics lives here: every number comes from :mod:`swellgrow.physics.limits`;
this module only loops over parameter values, collects the results in
:class:`~swellgrow.figures.output.Table` objects and describes the panels.

* Fig. 3 (fig:fgbar, ``G/mu* -> 0``): the driving stress against the swelling
  ratio, (a) for several ``chi`` at ``Delta mu_0 = 0`` with the maxima of
  eq:maxfg as markers, (b) for several ``eta`` at ``chi = 0.6``.
* Fig. 4 (fig:fig4, ``G/mu* -> 0``): (a) the critical conversion energy against
  ``chi``, (b) the critical solid fraction against ``chi`` for several ``eta``.

The parameter values are module-level data (:data:`FIG3_PARAMETERS`,
:data:`FIG4_PARAMETERS`), each with a ``provenance`` entry saying which values the
paper names and which are our choices.  Points where the physics reports an
infeasible combination are skipped and listed in the CSV header.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from swellgrow.figures.builders import CHI, DMU0, ETA, JS, attempt, scaled
from swellgrow.figures.output import Column, FigureData, Layer, Panel, Table, format_values
from swellgrow.physics.limits import (
    conversion_energy,
    dmu0_crit,
    fg_bar_zero,
    js_max,
    max_fg_mix,
    phi_crit,
)

__all__ = ["FIG3_PARAMETERS", "FIG4_PARAMETERS", "build_fig3", "build_fig4"]

FIG3_PARAMETERS: dict[str, Any] = {
    "provenance": (
        "named by the paper (fig:fgbar caption and section 5.1): G/mu* -> 0, Delta mu_0 = 0 "
        "in (a), chi = 0.6 in (b); the text also mentions chi = 0.9 in (a) and eta = 1 in (b). "
        "All other chi and eta values, the J^s range and the point count are our "
        "representative choices."
    ),
    "g": 0.0,
    "chi_a": (0.1, 0.3, 0.5, 0.6, 0.7, 0.9),
    "dmu0_bar_a": 0.0,
    "chi_b": 0.6,
    "eta_b": (-1.0, -0.5, 0.0, 0.5, 0.9, 1.0),
    # J^s - 1 is spaced geometrically between these bounds, so that J^s -> 1 is resolved
    "Js_minus_1_range": (1e-3, 29.0),
    "n_Js": 200,
}
"""Fig. 3: ``G/mu* -> 0``; (a) ``chi`` values at ``Delta mu_0 = 0``, (b) ``eta`` at one ``chi``."""

FIG4_PARAMETERS: dict[str, Any] = {
    "provenance": (
        "named by the paper (fig:fig4 caption): G/mu* -> 0. The chi range, the eta values "
        "and the point count are our representative choices."
    ),
    "g": 0.0,
    "chi_range": (0.01, 1.2),
    "n_chi": 200,
    "eta_b": (-2.0, -1.0, 0.0, 0.5, 0.9, 0.99),
}
"""Fig. 4: ``G/mu* -> 0``; ``chi`` grid, and the ``eta`` values of panel (b)."""

_PHI = Column("phi", "solid volume fraction phi = 1/J^s", symbol=r"\phi")
_FG = scaled("fg_bar", "growth driving stress f_g/mu*", "mu*", r"\bar{f}_g")


def _js_grid(p: Mapping[str, Any]) -> np.ndarray:
    lo, hi = p["Js_minus_1_range"]
    return 1.0 + np.geomspace(lo, hi, int(p["n_Js"]))


# ---------------------------------------------------------------------------
# Fig. 3
# ---------------------------------------------------------------------------


def build_fig3(params: Mapping[str, Any] = FIG3_PARAMETERS) -> FigureData:
    """Compute Fig. 3 (driving stress against swelling ratio, ``G/mu* -> 0``).

    Parameters
    ----------
    params
        Parameter values, by default :data:`FIG3_PARAMETERS`.

    Returns
    -------
    FigureData
        Panels (a) and (b); tables ``fig3a``, ``fig3a_maxima`` and ``fig3b``.
    """
    p = params
    g = float(p["g"])
    js = _js_grid(p)
    phi = 1.0 / js
    grid = (
        f"J^s - 1 geometric from {p['Js_minus_1_range'][0]:g} to {p['Js_minus_1_range'][1]:g}, "
        f"{int(p['n_Js'])} points"
    )
    provenance = p["provenance"]

    dmu0_a = float(p["dmu0_bar_a"])
    a = Table(
        stem="fig3a",
        figure="fig3",
        panel="a",
        title="growth driving stress f_g/mu* against the swelling ratio J^s in the limit "
        f"G/mu* -> 0, Delta mu_0/mu* = {dmu0_a:g}, for several chi",
        columns=(CHI, JS, _PHI, _FG),
        parameters=(
            "G/mu* -> 0 (limit)",
            f"Delta mu_0/mu* = {dmu0_a:g}",
            f"chi = {format_values(p['chi_a'])}",
            grid,
        ),
        equations=("eq:fgbar_zero", "eq:fgbarmix", "eq:solidvolfrac"),
        provenance=provenance,
    )
    maxima = Table(
        stem="fig3a_maxima",
        figure="fig3",
        panel="a",
        title="maxima of the driving stress of panel (a): J^s_max = 2 chi/(2 chi - 1) and "
        "max f_g^mix/mu* (drawn as points)",
        columns=(
            CHI,
            Column("Js_max", "swelling ratio J^s_max maximising f_g^mix", symbol="J^s_{max}"),
            scaled("fg_bar_max", "maximum of f_g/mu* = Delta mu_0/mu* + max f_g^mix/mu*", "mu*"),
        ),
        parameters=a.parameters,
        equations=("eq:maxfg",),
        provenance=provenance,
    )
    for chi in p["chi_a"]:
        chi = float(chi)
        fg = np.asarray(fg_bar_zero(phi, chi, dmu0_a), dtype=float)
        for j, f_, ph in zip(js, fg, phi, strict=True):
            if math.isfinite(f_):
                a.add_row(chi, j, ph, f_)
            else:  # pragma: no cover - the grid stays away from J^s = 1
                a.skip(f"chi = {chi:g}, J^s = {j:g}", f"non-finite f_g = {f_!r}")
        jm = js_max(chi)
        if math.isfinite(jm) and jm <= js[-1]:
            maxima.add_row(chi, jm, dmu0_a + max_fg_mix(chi))
        else:
            reason = (
                "the maximum is the supremum as J^s -> inf (chi <= 1/2)"
                if not math.isfinite(jm)
                else f"J^s_max = {jm:g} is outside the plotted range"
            )
            maxima.skip(f"marker for chi = {chi:g}", reason)

    chi_b = float(p["chi_b"])
    b = Table(
        stem="fig3b",
        figure="fig3",
        panel="b",
        title="growth driving stress f_g/mu* against the swelling ratio J^s in the limit "
        f"G/mu* -> 0, chi = {chi_b:g}, for several conversion energy ratios eta",
        columns=(ETA, DMU0, JS, _PHI, _FG),
        parameters=(
            "G/mu* -> 0 (limit)",
            f"chi = {chi_b:g}",
            f"eta = {format_values(p['eta_b'])}",
            f"Delta mu_0^c/mu* = {dmu0_crit(chi_b, g):.12g} (G/mu* -> 0)",
            grid,
        ),
        equations=("eq:fgbar_zero", "eq:fgbarmix", "eq:maxcost", "eq:maxfg", "eq:solidvolfrac"),
        provenance=provenance,
    )
    for eta in p["eta_b"]:
        dmu0, eta = conversion_energy(chi_b, g, eta=float(eta))
        fg = np.asarray(fg_bar_zero(phi, chi_b, dmu0), dtype=float)
        for j, f_, ph in zip(js, fg, phi, strict=True):
            if math.isfinite(f_):
                b.add_row(eta, dmu0, j, ph, f_)
            else:  # pragma: no cover - the grid stays away from J^s = 1
                b.skip(f"eta = {eta:g}, J^s = {j:g}", f"non-finite f_g = {f_!r}")

    fg_label = r"$\bar{f}_g = f_g/\mu^*$"
    return FigureData(
        name="fig3",
        title=r"Growth driving stress, $G/\mu^* \to 0$",
        panels=(
            Panel(
                tag="a",
                title=r"$\Delta\bar{\mu}_0 = 0$",
                layers=(
                    Layer(a, x="Js", y="fg_bar", group_by=("chi",)),
                    Layer(
                        maxima,
                        x="Js_max",
                        y="fg_bar_max",
                        style="points",
                        label=r"maximum at $J^s_{max}$",
                    ),
                ),
                xlabel=r"swelling ratio $J^s$",
                ylabel=fg_label,
                xlim=(1.0, float(js[-1])),
                ylim=(-1.5, 1.0),
            ),
            Panel(
                tag="b",
                title=rf"$\chi = {chi_b:g}$",
                layers=(Layer(b, x="Js", y="fg_bar", group_by=("eta",)),),
                xlabel=r"swelling ratio $J^s$",
                ylabel=fg_label,
                xlim=(1.0, float(js[-1])),
                ylim=(-1.5, 1.0),
            ),
        ),
    )


# ---------------------------------------------------------------------------
# Fig. 4
# ---------------------------------------------------------------------------


def build_fig4(params: Mapping[str, Any] = FIG4_PARAMETERS) -> FigureData:
    """Compute Fig. 4 (critical conversion energy and solid fraction, ``G/mu* -> 0``).

    Parameters
    ----------
    params
        Parameter values, by default :data:`FIG4_PARAMETERS`.

    Returns
    -------
    FigureData
        Panels (a) and (b); tables ``fig4a`` and ``fig4b``.
    """
    p = params
    g = float(p["g"])
    lo, hi = p["chi_range"]
    chis = np.linspace(lo, hi, int(p["n_chi"]))
    grid = f"chi uniform from {lo:g} to {hi:g}, {int(p['n_chi'])} points"
    provenance = p["provenance"]

    a = Table(
        stem="fig4a",
        figure="fig4",
        panel="a",
        title="critical conversion energy Delta mu_0^c/mu* against chi in the limit G/mu* -> 0",
        columns=(
            CHI,
            scaled(
                "dmu0c_bar",
                "critical conversion energy Delta mu_0^c/mu* (growth impossible below it)",
                "mu*",
            ),
        ),
        parameters=("G/mu* -> 0 (limit)", grid),
        equations=("eq:maxcost", "eq:maxfg"),
        provenance=provenance,
    )
    for chi in chis:
        chi = float(chi)
        value = attempt(a, f"chi = {chi:g}", dmu0_crit, chi, g)
        if value is not None:
            a.add_row(chi, value)

    b = Table(
        stem="fig4b",
        figure="fig4",
        panel="b",
        title="critical solid volume fraction phi_c (f_g(phi_c) = 0) against chi in the limit "
        "G/mu* -> 0, for several conversion energy ratios eta",
        columns=(
            ETA,
            CHI,
            DMU0,
            Column("phi_c", "critical solid volume fraction phi_c", symbol=r"\phi_c"),
        ),
        parameters=("G/mu* -> 0 (limit)", f"eta = {format_values(p['eta_b'])}", grid),
        equations=("eq:fgbar_zero", "eq:fgbarmix", "eq:maxcost", "eq:maxfg"),
        provenance=provenance,
    )
    for eta in p["eta_b"]:
        for chi in chis:
            chi = float(chi)
            dmu0, eta_v = conversion_energy(chi, g, eta=float(eta))
            value = attempt(b, f"eta = {eta_v:g}, chi = {chi:g}", phi_crit, chi, dmu0, g)
            if value is not None:
                b.add_row(eta_v, chi, dmu0, value)

    return FigureData(
        name="fig4",
        title=r"Critical conversion energy and solid fraction, $G/\mu^* \to 0$",
        panels=(
            Panel(
                tag="a",
                layers=(Layer(a, x="chi", y="dmu0c_bar"),),
                xlabel=r"Flory-Huggins parameter $\chi$",
                ylabel=r"$\Delta\bar{\mu}_0^c = \Delta\mu_0^c/\mu^*$",
                xlim=(float(lo), float(hi)),
            ),
            Panel(
                tag="b",
                layers=(Layer(b, x="chi", y="phi_c", group_by=("eta",)),),
                xlabel=r"Flory-Huggins parameter $\chi$",
                ylabel=r"critical solid fraction $\phi_c$",
                xlim=(float(lo), float(hi)),
                ylim=(0.0, 1.0),
            ),
        ),
    )
