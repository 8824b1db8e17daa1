"""Figure 6 of the paper: uniform swelling-growth against a stiffening confinement.

No physics lives here: the time series come from the uniform model
(:func:`swellgrow.solve.solve` on scenarios built with
:func:`swellgrow.scenario.parse_scenario`); this module only chooses the parameter
values, collects the results in :class:`~swellgrow.figures.output.Table` objects
and describes the panels.

Fig. 6 (fig:us_shell, section 5.2.1): growth against a strain-stiffening
Mooney-Rivlin confinement (``n = 0.9``), infinitely fast diffusion, perfect
incompressibility.  (a1-a3) a confining medium (``B/A -> inf``) of several
stiffness ratios ``G_c/G``; (b1-b3) shells of several thicknesses ``B/A`` at
``G_c/G = 250``.  Panels 1: ``J/J_0`` with the analytic homeostatic volumes
(where the shell pressure equals ``P_h``) as a row of markers; panels 2: the
swelling ratio ``J^s``; panels 3: the growth volume ratio ``J^g``.

The parameter values are module-level data (:data:`FIG6_PARAMETERS`) with a
``provenance`` entry saying which values the paper names and which are our
choices.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from swellgrow.figures.builders import add_series, time_panel
from swellgrow.figures.output import (
    SOLVER_ERRORS,
    Column,
    FigureData,
    Layer,
    Panel,
    Table,
    format_values,
)
from swellgrow.figures.uniform_runs import (
    AB,
    GAMMA,
    GC,
    JG,
    JH,
    JJ0,
    JS,
    PB,
    PH,
    PHI,
    TBAR,
    UNIFORM_EQUATIONS,
    uniform_scenario,
)
from swellgrow.models.uniform import ARREST_RATE, UniformResult
from swellgrow.scenario import parse_scenario
from swellgrow.solve import solve

__all__ = ["FIG6_PARAMETERS", "build_fig6"]

INF = math.inf

FIG6_PARAMETERS: dict[str, Any] = {
    "provenance": (
        "named by the paper (section 5.2.1 and the fig:us_shell caption): G/mu* = 4e-5, "
        "chi = 0.55, eta = 0.95, n = 0.9, perfect incompressibility (K/G -> inf), infinitely "
        "fast diffusion, a confining medium (B/A -> inf) in (a1-a3), G_c/G = 250 in (b1-b3), "
        "and contact at t = 0 (lambda_a^3 = J/J_0, i.e. J_c/J_0 = 1). The G_c/G values of "
        "(a), the B/A values of (b), the end time and the output times are our representative "
        "choices."
    ),
    "chi": 0.55,
    "G_over_mustar": 4e-5,
    "K_over_G": INF,
    "eta": 0.95,
    "n": 0.9,
    "Jc_over_J0": 1.0,
    # (a1-a3): a confining medium of several stiffness ratios (0 = free growth)
    "Gc_over_G_a": (0.0, 25.0, 100.0, 250.0, 1000.0),
    # (b1-b3): shells of several thicknesses at one stiffness ratio (inf = medium)
    "Gc_over_G_b": 250.0,
    "B_over_A_b": (1.05, 1.1, 1.25, 1.5, INF),
    "t_end": 6.0,
    "n_out": 81,
    # the constant homeostatic J/J0 is drawn as a row of this many markers
    "n_homeostatic_marks": 25,
}
"""Fig. 6: material of section 5.2.1, the confinements of (a) and (b), time grid."""


def _fig6_curves(
    p: Mapping[str, Any], cases: list[tuple[float, float]], t_out: np.ndarray
) -> dict[tuple[float, float], UniformResult | BaseException]:
    """Results for each ``(G_c/G, B/A)``, each case run once."""
    material = {k: float(p[k]) for k in ("chi", "G_over_mustar", "K_over_G", "eta")}
    out: dict[tuple[float, float], UniformResult | BaseException] = {}
    for gc, ba in cases:
        if (gc, ba) in out:
            continue
        shell = None
        if gc > 0:
            shell = {"Gc_over_G": gc, "B_over_A": ba, "n": p["n"], "Jc_over_J0": p["Jc_over_J0"]}
        try:
            out[(gc, ba)] = solve(parse_scenario(uniform_scenario(material, shell, t_out)))
        except SOLVER_ERRORS as err:
            out[(gc, ba)] = err
    return out


def _fig6_tables(
    panel: str,
    key_cols: tuple[Column, ...],
    cases: list[tuple[tuple[float, ...], tuple[float, float]]],
    results: Mapping[tuple[float, float], UniformResult | BaseException],
    p: Mapping[str, Any],
    t_out: np.ndarray,
    parameters: tuple[str, ...],
    title: str,
) -> tuple[Table, Table]:
    runs = Table(
        stem=f"fig6{panel}",
        figure="fig6",
        panel=f"{panel}1-{panel}3",
        title=title,
        columns=(*key_cols, TBAR, JJ0, JS, JG, PHI, PB, GAMMA),
        parameters=parameters,
        equations=UNIFORM_EQUATIONS,
        provenance=p["provenance"],
        notes=[
            "each curve is one run of the uniform model (swellgrow.solve.solve, adaptive "
            "DOP853 integration of ln J^g with the swelling in equilibrium at every step)"
        ],
    )
    marks = np.linspace(0.0, float(t_out[-1]), int(p["n_homeostatic_marks"]))
    homeo = Table(
        stem=f"fig6{panel}_homeostatic",
        figure="fig6",
        panel=f"{panel}1",
        title="analytic homeostatic volume ratio J/J_0 against the confinement (dashed lines "
        f"of panel ({panel}1)): the shell pressure of eq:Tb_shell equals the homeostatic "
        "pressure P_h of eq:Th_sol at lambda_a^3 = J/J_0",
        columns=(*key_cols, PH, TBAR, JH),
        parameters=parameters,
        equations=("eq:Th_sol", "eq:Tb_shell", "eq:lamb_confine"),
        provenance=p["provenance"],
        notes=[
            "the homeostatic value is constant in time; each is repeated at "
            f"{marks.size} times from 0 to {marks[-1]:g} to draw it as a row of markers",
            "computed in closed form by the uniform model (UniformResult.homeostatic)",
        ],
    )
    for keys, case in cases:
        what = ", ".join(f"{c.symbol} = {v:g}" for c, v in zip(key_cols, keys, strict=True))
        res = results[case]
        if isinstance(res, BaseException):
            runs.skip(f"curve {what}", res)
            homeo.skip(f"line {what}", "the simulation of this curve failed")
            continue
        add_series(
            runs,
            f"curve {what}",
            res.t,
            *keys,
            res.t,
            res.J_over_J0,
            res.Js_mean,
            res.Jg_mean,
            res.phi,
            res.pressure,
            res.growth_rate_mean,
        )
        jh = res.homeostatic.get("J_over_J0")
        ph = res.homeostatic.get("P_homeostatic")
        arrest = res.events.get("arrest_time")
        runs.notes.append(
            f"{what}: J/J_0(t = {res.t[-1]:g}) = {res.J_over_J0[-1]:.10g}, analytic "
            f"homeostatic J/J_0 = {'none' if jh is None else f'{jh:.10g}'}, arrest time "
            f"(Gamma_bar <= {ARREST_RATE:g}) = "
            f"{'not reached' if arrest is None else f'{arrest:.6g}'}"
        )
        if jh is None or ph is None or not math.isfinite(jh):
            reason = (
                "free growth has no homeostatic volume"
                if case[0] == 0
                else "the confinement pressure never reaches P_h"
            )
            homeo.skip(f"line {what}", reason)
            continue
        for t in marks:
            homeo.add_row(*keys, ph, t, jh)
    return runs, homeo


def _shell_label(key: tuple[float, ...]) -> str:
    """Legend text of a shell curve, by its thickness ratio B/A as the paper gives it."""
    a_over_b = key[0]
    if a_over_b == 0.0:
        return r"$B/A \to \infty$ (medium)"
    return f"$B/A = {1.0 / a_over_b:.3g}$"


def _fig6_panels(panel: str, runs: Table, homeo: Table, key: str, what: str) -> list[Panel]:
    # the table keeps A/B (finite for every shell); the legend names B/A like the paper
    legend = _shell_label if key == "A_over_B" else None

    def curves(y: str) -> Layer:
        return Layer(runs, x="t_bar", y=y, group_by=(key,), legend=legend)

    return [
        time_panel(
            f"{panel}1",
            what,
            (
                curves("J_over_J0"),
                Layer(
                    homeo,
                    x="t_bar",
                    y="J_over_J0_h",
                    group_by=(key,),
                    style="points",
                    label="analytic homeostatic limit",
                ),
            ),
            r"volume ratio $J/J_0$",
            "log",
        ),
        time_panel(f"{panel}2", what, (curves("Js"),), r"swelling ratio $J^s$"),
        time_panel(f"{panel}3", what, (curves("Jg"),), r"growth volume ratio $J^g$", "log"),
    ]


def build_fig6(params: Mapping[str, Any] = FIG6_PARAMETERS) -> FigureData:
    """Compute Fig. 6 (uniform growth against a confining medium and shells).

    Parameters
    ----------
    params
        Parameter values, by default :data:`FIG6_PARAMETERS`.

    Returns
    -------
    FigureData
        Panels (a1)-(a3) and (b1)-(b3); tables ``fig6a``, ``fig6a_homeostatic``,
        ``fig6b`` and ``fig6b_homeostatic``.
    """
    p = params
    t_end = float(p["t_end"])
    t_out = np.linspace(0.0, t_end, int(p["n_out"]))
    gc_a = tuple(float(g) for g in p["Gc_over_G_a"])
    gc_b = float(p["Gc_over_G_b"])
    ba_b = tuple(float(b) for b in p["B_over_A_b"])
    cases = [(gc, INF) for gc in gc_a] + [(gc_b, ba) for ba in ba_b]
    results = _fig6_curves(p, cases, t_out)

    base = (
        f"chi = {p['chi']:g}, G/mu* = {p['G_over_mustar']:g}, eta = {p['eta']:g}",
        "K/G -> inf (perfectly incompressible), tau_g/tau_d -> inf (infinitely fast diffusion)",
        f"Mooney-Rivlin confinement, n = {p['n']:g}, contact at t = 0 (J_c/J_0 = "
        f"{p['Jc_over_J0']:g})",
        f"t/tau_g uniform from 0 to {t_end:g}, {t_out.size} output times per curve",
    )
    a_runs, a_homeo = _fig6_tables(
        "a",
        (GC,),
        [((gc,), (gc, INF)) for gc in gc_a],
        results,
        p,
        t_out,
        (
            *base,
            "B/A -> inf (confining medium)",
            f"G_c/G = {format_values(gc_a)} (0 = free growth)",
        ),
        "uniform swelling-growth against a confining medium (B/A -> inf) of stiffness "
        "ratio G_c/G: J/J_0 (a1), J^s (a2) and J^g (a3) against t/tau_g",
    )
    b_runs, b_homeo = _fig6_tables(
        "b",
        (AB, GC),
        [((0.0 if ba == INF else 1.0 / ba, gc_b), (gc_b, ba)) for ba in ba_b],
        results,
        p,
        t_out,
        (
            *base,
            f"G_c/G = {gc_b:g}",
            f"B/A = {format_values(ba_b)} "
            "(column A_over_B = A/B; A/B = 0 is the medium B/A -> inf)",
        ),
        f"uniform swelling-growth against shells of thickness ratio B/A at G_c/G = {gc_b:g}: "
        "J/J_0 (b1), J^s (b2) and J^g (b3) against t/tau_g",
    )
    panels = [
        *_fig6_panels("a", a_runs, a_homeo, "Gc_over_G", r"medium, $B/A \to \infty$"),
        *_fig6_panels("b", b_runs, b_homeo, "A_over_B", rf"shells, $G_c/G = {gc_b:g}$"),
    ]
    return FigureData(
        name="fig6",
        title=rf"Uniform growth against confinement, $n = {p['n']:g}$, $\chi = {p['chi']:g}$, "
        rf"$\eta = {p['eta']:g}$",
        panels=tuple(panels),
        ncols=3,
    )
