"""Figures 7 and 10 of the paper: volume averages of spherical growth over time.

No physics lives here: the time series come from the spherical model
(:func:`swellgrow.solve.solve` on scenarios built with
:func:`swellgrow.scenario.parse_scenario`), the fast-diffusion reference lines from
:mod:`swellgrow.physics.limits`; this module only chooses the parameter values,
collects the results in :class:`~swellgrow.figures.output.Table` objects and
describes the panels.

* Fig. 7 (fig:freegr, subsec:freegrowth): free growth for several ``tau_g/tau_d``,
  (a1-a3) ``eta = 0`` and (b1-b3) ``eta = 0.9``: the volume averages
  ``J_bar/J_bar0``, ``J^s`` and ``J^g`` against time, with the limit of infinitely
  fast diffusion and perfect incompressibility (``J/J0 = J^g = exp(t)``,
  ``J^s = J^s_f``) as a row of markers (dashed in the paper).
* Fig. 10 (fig:appliedStress, subsec:appliedpressure): ``J_bar/J_bar0`` under
  constant pressures ``P_b/P_h`` for each ``eta`` (rows a, b) and ``tau_g/tau_d``
  (columns 1, 2), with the fast-diffusion lines ``exp(Gamma_bar(P_b) t)``.

The parameter values are module-level data (:data:`FIG7_PARAMETERS`,
:data:`FIG10_PARAMETERS`) (with their ``provenance``); every builder takes
such a mapping, so that reduced versions can be computed.  A failed run is left
out and listed in the CSV header with the solver's message.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from swellgrow.figures.builders import PHYSICS_ERRORS, add_finite, math_number, row_tag, time_panel
from swellgrow.figures.output import Column, FigureData, Layer, Panel, Table, format_values
from swellgrow.figures.spherical_runs import (
    GAMMA,
    JBAR,
    JG,
    JJ0,
    JS,
    MATERIAL_NAMED,
    OUR_NUMERICS,
    PBG,
    PBPH,
    SPHERICAL_EQUATIONS,
    TAU,
    TBAR,
    base_lines,
    limit_marks,
    material_table,
    run_averages,
    spherical_scenario,
    time_grid,
)
from swellgrow.physics.limits import conversion_energy, growth_rate, p_homeostatic, phi_eq, phi_free
from swellgrow.scenario.schema import MeshSpec

__all__ = ["FIG7_PARAMETERS", "FIG10_PARAMETERS", "build_fig7", "build_fig10"]

FIG7_PARAMETERS: dict[str, Any] = {
    "provenance": (
        f"named by the paper (subsec:freegrowth and the fig:freegr caption): {MATERIAL_NAMED}, "
        "free growth (P_b = 0), eta = 0 in (a1-a3) and eta = 0.9 in (b1-b3), and the dashed "
        "limit of infinitely fast diffusion and perfect incompressibility (J^s = J^s_f, "
        "Gamma_bar = 1). The tau_g/tau_d values (the paper names 1000 as the tumor value), "
        f"the end time, the output times and the number of limit markers are our choices; "
        f"{OUR_NUMERICS}."
    ),
    "chi": 0.55,
    "G_over_mustar": 4e-5,
    "K_over_G": 1e6,
    "eta": (0.0, 0.9),
    "tau_g_over_tau_d": (100.0, 1000.0, 1e4),
    "t_end": 20.0,
    "n_out": 101,
    # the fast-diffusion limit is drawn as a row of this many markers
    "n_limit_marks": 21,
    "n_cells": MeshSpec.n_cells,
    "grading": MeshSpec.grading,
}
"""Fig. 7: material of subsec:freegrowth, the ``eta`` rows and ``tau_g/tau_d`` curves."""

FIG10_PARAMETERS: dict[str, Any] = {
    "provenance": (
        f"named by the paper (subsec:appliedpressure and the fig:appliedStress caption): "
        f"{MATERIAL_NAMED}, a constant uniform pressure given as P_b/P_h with P_h of the "
        "fast-diffusion incompressible limit (eq:Th_sol), several eta, tau_g/tau_d and "
        "P_b/P_h, and the dashed lines of infinitely fast diffusion and perfect "
        "incompressibility (J^s = J^s_eq(P_b), constant Gamma_bar(P_b) of fig:fig5(d)). The "
        "values eta = 0, 0.9, tau_g/tau_d = 100, 1000 (those of fig:freegr and fig:moreJs), "
        "P_b/P_h = 0.25, 0.5, 0.75, the end time, the output times and the number of limit "
        f"markers are our choices; {OUR_NUMERICS}."
    ),
    "chi": 0.55,
    "G_over_mustar": 4e-5,
    "K_over_G": 1e6,
    "eta": (0.0, 0.9),
    "tau_g_over_tau_d": (100.0, 1000.0),
    "Pb_over_Ph": (0.25, 0.5, 0.75),
    "t_end": 20.0,
    "n_out": 101,
    "n_limit_marks": 21,
    "n_cells": MeshSpec.n_cells,
    "grading": MeshSpec.grading,
}
"""Fig. 10: the ``eta`` rows, ``tau_g/tau_d`` columns and ``P_b/P_h`` curves."""


# ---------------------------------------------------------------------------
# Fig. 7
# ---------------------------------------------------------------------------


_AXES7 = (
    "axes: linear time, logarithmic J_bar/J_bar0 and J^g (the fast-diffusion limit is then a "
    "straight line of slope 1), linear J^s"
)


def build_fig7(params: Mapping[str, Any] = FIG7_PARAMETERS) -> FigureData:
    """Compute Fig. 7 (free growth with diffusion-consumption, averaged quantities).

    Parameters
    ----------
    params
        Parameter values, by default :data:`FIG7_PARAMETERS`.

    Returns
    -------
    FigureData
        Panels (a1)-(a3), (b1)-(b3), ... one row per ``eta``; tables ``fig7a``,
        ``fig7a_limit``, ``fig7b``, ``fig7b_limit``, ...
    """
    p = params
    chi, g = float(p["chi"]), float(p["G_over_mustar"])
    t_out = time_grid(p)
    marks = limit_marks(p)
    taus = tuple(float(x) for x in p["tau_g_over_tau_d"])
    panels: list[Panel] = []
    for i, eta in enumerate(float(e) for e in p["eta"]):
        tag = row_tag(i)
        dmu0, _ = conversion_energy(chi, g, eta=eta)
        parameters = (
            *base_lines(p),
            f"eta = {eta:g} (Delta mu_0/mu* = {dmu0:.10g}), free growth (P_b = 0)",
            f"tau_g/tau_d = {format_values(taus)}",
            f"t/tau_g uniform from 0 to {t_out[-1]:g}, {t_out.size} output times per curve",
        )
        runs = Table(
            stem=f"fig7{tag}",
            figure="fig7",
            panel=f"{tag}1-{tag}3",
            title="free growth with diffusion-consumption: volume averages J_bar/J_bar0, J^s "
            f"and J^g against time for several tau_g/tau_d, eta = {eta:g}",
            columns=(TAU, TBAR, JJ0, JBAR, JS, JG, GAMMA),
            parameters=parameters,
            equations=SPHERICAL_EQUATIONS,
            provenance=p["provenance"],
            notes=["each curve is one run of the spherical model (swellgrow.solve.solve)", _AXES7],
        )
        js_f = 1.0 / phi_free(chi, g)
        rate = growth_rate(0.0, chi, dmu0, g)
        limit = Table(
            stem=f"fig7{tag}_limit",
            figure="fig7",
            panel=f"{tag}1-{tag}3",
            title="limit of infinitely fast diffusion and perfect incompressibility (dashed "
            f"lines of the paper), free growth, eta = {eta:g}: J/J0 = J^g = exp(Gamma_bar t), "
            "J^s = J^s_f",
            columns=(
                TBAR,
                Column("J_over_J0", "volume ratio J/J_0 = exp(Gamma_bar t_bar)"),
                Column("Js", "free swelling ratio J^s_f = 1/phi_f (eq:free_phi)"),
                Column("Jg", "growth volume ratio J^g = exp(Gamma_bar t_bar)"),
                Column("Gamma_bar", "uniform growth rate Gamma_bar(P_b = 0) = 1"),
            ),
            parameters=(
                f"chi = {chi:g}, G/mu* = {g:g}, eta = {eta:g}",
                "K/G -> inf (perfectly incompressible), tau_g/tau_d -> inf",
                f"{marks.size} times uniform from 0 to {marks[-1]:g} (drawn as markers)",
            ),
            equations=("eq:free_phi", "eq:eqb_sol_incomp", "eq:gammabar_dimlss", "eq:exact_fg"),
            provenance=p["provenance"],
            notes=[
                "J^s_f = 1/physics.limits.phi_free, Gamma_bar = physics.limits.growth_rate at "
                "P_b = 0; the uniform state grows as exp(Gamma_bar t) from J^g = 1",
                _AXES7,
            ],
        )
        for t in marks:
            e = math.exp(rate * float(t))
            add_finite(limit, f"t_bar = {t:g}", t, e, js_f, e, rate)
        for tau in taus:
            what = f"curve tau_g/tau_d = {tau:g}"
            data = spherical_scenario(material_table(p, eta), tau, t_out, p)
            run_averages(runs, what, data, tau)

        lim_label = r"$\tau_g/\tau_d \to \infty$, $K/G \to \infty$"
        title = rf"$\eta = {eta:g}$"
        panels += [
            time_panel(
                f"{tag}1",
                title,
                (
                    Layer(runs, x="t_bar", y="J_over_J0", group_by=("tau_g_over_tau_d",)),
                    Layer(limit, x="t_bar", y="J_over_J0", style="points", label=lim_label),
                ),
                r"volume ratio $\bar{J}/\bar{J}_0$",
                "log",
            ),
            time_panel(
                f"{tag}2",
                title,
                (
                    Layer(runs, x="t_bar", y="Js_mean", group_by=("tau_g_over_tau_d",)),
                    Layer(limit, x="t_bar", y="Js", style="points", label=lim_label),
                ),
                r"mean swelling ratio $\bar{J}^s$",
            ),
            time_panel(
                f"{tag}3",
                title,
                (
                    Layer(runs, x="t_bar", y="Jg_mean", group_by=("tau_g_over_tau_d",)),
                    Layer(limit, x="t_bar", y="Jg", style="points", label=lim_label),
                ),
                r"mean growth volume ratio $\bar{J}^g$",
                "log",
            ),
        ]
    return FigureData(
        name="fig7",
        title=r"Free growth with diffusion-consumption limitations ($\chi = "
        rf"{float(p['chi']):g}$, $K/G = {math_number(float(p['K_over_G']))}$)",
        panels=tuple(panels),
        ncols=3,
    )


# ---------------------------------------------------------------------------
# Fig. 10
# ---------------------------------------------------------------------------


def build_fig10(params: Mapping[str, Any] = FIG10_PARAMETERS) -> FigureData:
    """Compute Fig. 10 (growth under a constant pressure with diffusion-consumption).

    Parameters
    ----------
    params
        Parameter values, by default :data:`FIG10_PARAMETERS`.

    Returns
    -------
    FigureData
        Panel (x n) for the n-th ``tau_g/tau_d`` of row x (one row per ``eta``);
        tables ``fig10a1``, ``fig10a2``, ..., and ``fig10a_limit``, ``fig10b_limit``.
    """
    p = params
    chi, g = float(p["chi"]), float(p["G_over_mustar"])
    t_out = time_grid(p)
    marks = limit_marks(p)
    taus = tuple(float(x) for x in p["tau_g_over_tau_d"])
    ratios = tuple(float(x) for x in p["Pb_over_Ph"])
    panels: list[Panel] = []
    for i, eta in enumerate(float(e) for e in p["eta"]):
        tag = row_tag(i)
        dmu0, _ = conversion_energy(chi, g, eta=eta)
        ph = p_homeostatic(chi, dmu0, g)
        pressures = ", ".join(f"{r:g} ({r * ph:.8g} G)" for r in ratios)
        material = (
            f"eta = {eta:g} (Delta mu_0/mu* = {dmu0:.10g}), P_h/G = {ph:.10g} (eq:Th_sol)",
            f"P_b/P_h = {pressures}",
        )
        limit = Table(
            stem=f"fig10{tag}_limit",
            figure="fig10",
            panel=f"{tag}1-{tag}{len(taus)}",
            title="limit of infinitely fast diffusion and perfect incompressibility (dashed "
            f"lines of the paper) under a constant pressure, eta = {eta:g}: "
            "J/J0 = exp(Gamma_bar(P_b) t) with J^s = J^s_eq(P_b)",
            columns=(
                Column(
                    "Pb_over_Ph",
                    PBPH.description,
                    symbol=r"\tau_g/\tau_d \to \infty:\ P_b/P_h",
                ),
                PBG,
                Column("Gamma_bar", "uniform growth rate Gamma_bar(P_b) (eq:gammabar_dimlss)"),
                Column("Js_eq", "uniform equilibrium swelling ratio 1/phi_eq(P_b)"),
                TBAR,
                Column("J_over_J0", "volume ratio J/J_0 = exp(Gamma_bar t_bar)"),
            ),
            parameters=(
                f"chi = {chi:g}, G/mu* = {g:g}",
                "K/G -> inf (perfectly incompressible), tau_g/tau_d -> inf",
                *material,
                f"{marks.size} times uniform from 0 to {marks[-1]:g} (drawn as markers)",
            ),
            equations=("eq:eqb_sol_incomp", "eq:gammabar_dimlss", "eq:exact_fg", "eq:Th_sol"),
            provenance=p["provenance"],
            notes=[
                "Gamma_bar = physics.limits.growth_rate, J^s_eq = 1/physics.limits.phi_eq, "
                "P_h = physics.limits.p_homeostatic; the same P_h sets the pressure of the "
                "spherical runs"
            ],
        )
        for ratio in ratios:
            pb = ratio * ph
            try:
                rate = growth_rate(pb, chi, dmu0, g)
                js_eq = 1.0 / phi_eq(pb, chi, g)
            except PHYSICS_ERRORS as err:
                limit.skip(f"line P_b/P_h = {ratio:g}", err)
                continue
            k = float(p["K_over_G"])
            if not math.isinf(k):
                rate_k = growth_rate(pb, chi, dmu0, g, k)
                limit.notes.append(
                    f"P_b/P_h = {ratio:g}: at the simulated K/G = {k:g} the uniform "
                    f"fast-diffusion rate is Gamma_bar = {rate_k:.10g} instead of {rate:.10g} "
                    "(incompressible, drawn); near P_h a spherical curve may start slightly "
                    "above the drawn line"
                )
            for t in marks:
                add_finite(
                    limit,
                    f"P_b/P_h = {ratio:g}, t_bar = {t:g}",
                    ratio,
                    pb,
                    rate,
                    js_eq,
                    t,
                    math.exp(rate * float(t)),
                )
        for j, tau in enumerate(taus):
            runs = Table(
                stem=f"fig10{tag}{j + 1}",
                figure="fig10",
                panel=f"{tag}{j + 1}",
                title="growth under a constant uniform pressure with diffusion-consumption: "
                f"J_bar/J_bar0 against time for several P_b/P_h, eta = {eta:g}, "
                f"tau_g/tau_d = {tau:g}",
                columns=(PBPH, PBG, TBAR, JJ0, JBAR, JS, JG, GAMMA),
                parameters=(
                    *base_lines(p),
                    *material,
                    f"tau_g/tau_d = {tau:g}",
                    f"t/tau_g uniform from 0 to {t_out[-1]:g}, {t_out.size} output times per curve",
                ),
                equations=(*SPHERICAL_EQUATIONS, "eq:Th_sol"),
                provenance=p["provenance"],
                notes=[
                    "each curve is one run of the spherical model (swellgrow.solve.solve) "
                    "with [loading] pressure_over_Ph",
                    "axes: linear time, logarithmic J_bar/J_bar0",
                ],
            )
            for ratio in ratios:
                what = f"curve P_b/P_h = {ratio:g}"
                loading = {"pressure_over_Ph": ratio}
                data = spherical_scenario(material_table(p, eta), tau, t_out, p, loading)
                run_averages(runs, what, data, ratio, with_pressure=True)
            panels.append(
                time_panel(
                    f"{tag}{j + 1}",
                    rf"$\eta = {eta:g}$, $\tau_g/\tau_d = {tau:g}$",
                    (
                        Layer(runs, x="t_bar", y="J_over_J0", group_by=("Pb_over_Ph",)),
                        Layer(
                            limit,
                            x="t_bar",
                            y="J_over_J0",
                            group_by=("Pb_over_Ph",),
                            style="points",
                            label=r"$\tau_g/\tau_d \to \infty$ (markers, colour of the curve)",
                        ),
                    ),
                    r"volume ratio $\bar{J}/\bar{J}_0$",
                    "log",
                )
            )
    return FigureData(
        name="fig10",
        title=r"Growth under constant pressure with diffusion-consumption ($\chi = "
        rf"{float(p['chi']):g}$, $K/G = {math_number(float(p['K_over_G']))}$)",
        panels=tuple(panels),
        ncols=len(taus),
    )
