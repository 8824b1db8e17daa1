"""Fig. 1(b) of the paper: tumor spheroids in capsules, cases A-D of Table 4.

No physics lives here: the time series come from the spherical model
(:func:`swellgrow.solve.solve` on scenarios built from the stored parameter set
``tumor`` with :meth:`swellgrow.parameters.ParameterSet.case_scenario`); this
module only chooses the time grid, collects the results in
:class:`~swellgrow.figures.output.Table` objects and describes the panel.

Fig. 1(b) (fig:tumor, subsec:tumorresults, Tables 2 and 4): the tumor volume ratio
of cases A-D against time in days.  The experimental points of Alessandri et
al. (2013) are not distributed with swellgrow.

Each curve is marked where the linear stability analysis of the spherical state
(``[stability]``, drained, :mod:`swellgrow.analysis.stability`) says that it loses
stability: the rest of the curve follows the symmetric branch, which a non-spherical
perturbation would leave.  The table ``tumor_onsets`` gives those times with the first
unstable degree, and its notes the time the surface passes the creasing estimate.

The parameter values are module-level data (:data:`TUMOR_PARAMETERS`, with its
``provenance``); :func:`build_tumor` takes such a mapping, so that reduced versions
can be computed.  A failed run is left out and listed in the CSV header with the
solver's message.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from swellgrow import parameters as parameter_sets
from swellgrow.figures.builders import add_series, solve_or_skip, time_table
from swellgrow.figures.output import Column, FigureData, Layer, Panel, Table
from swellgrow.figures.spherical_runs import (
    JG,
    JJ0,
    JS,
    OUR_NUMERICS,
    PBG,
    SHELL_EQUATIONS,
    SPHERICAL_EQUATIONS,
    TBAR,
    TDAY,
    numerics_line,
    run_note,
)
from swellgrow.physics.groups import groups_from_values
from swellgrow.scenario.schema import MeshSpec

__all__ = ["SECONDS_PER_DAY", "TUMOR_PARAMETERS", "build_tumor", "tumor_groups", "tumor_scenario"]

SECONDS_PER_DAY = 86400.0

TUMOR_PARAMETERS: dict[str, Any] = {
    "provenance": (
        "named by the paper (subsec:tumorresults, Table 2 Table:tumor_matparms, Table 4 "
        "table:dimensions, fig:tumor caption): R0 = 56.33 um, G = 1 kPa, K = 1 GPa, "
        "tau_g = 1.0317 day, Delta mu_0 = -10.15 MPa, D = 3.6e-7 cm^2/s, chi = 0.6, "
        "omega_f = 1.66e-28 m^3, T = 300 K, G_c = 250 kPa, n = 0.9; cases B-D with B/A = "
        "1.25, 1.25, 1.12 and J_c/J_bar0 = 40, 1, 1.135; the capsule of case D removed at "
        "t = 10.35 day; time in days and the volume ratio J_bar/J_bar0. Converted to "
        "dimensionless groups with swellgrow.physics.dimensionless_groups (parameter set "
        "'tumor'); the paper quotes the rounded groups G/mu* = 4e-5, tau_g/tau_d = 1000, "
        "eta = 0.972, we use the values of the table's dimensional parameters instead "
        "(tau_g/tau_d = 1011.3, eta = 0.9739 with k_B = 1.380649e-23 J/K). The 20 day end "
        f"time and the output times are our choices; {OUR_NUMERICS}."
    ),
    "parameter_set": "tumor",
    "cases": ("A", "B", "C", "D"),
    "t_end_days": 20.0,
    "n_out": 161,
    "n_cells": MeshSpec.n_cells,
    "grading": MeshSpec.grading,
    # the onset marks: a second run of each case with [stability] (drained, degrees
    # "auto" up to ell_max) on a coarser mesh and output grid; on 60 cells the onsets of
    # cases A and D are within 0.05 % of those on the 200-cell default mesh
    "stability_n_cells": 60,
    "stability_grading": 300.0,
    "stability_step_days": 0.5,
    "stability_ell_max": 100,
}
"""Fig. 1(b): Table 2 parameter set, the cases of Table 4 and the time grid in days."""


def tumor_groups(name: str = "tumor") -> tuple[Any, Any]:
    """The stored tumor parameter set (Tables 2 and 4) and its dimensionless groups.

    Returns
    -------
    tuple
        ``(parameter_set, groups)`` with ``groups`` from
        :func:`swellgrow.physics.dimensionless_groups`, including ``tau_g/tau_d``
        (``tau_d = R0^2/D``).
    """
    ps = parameter_sets.load(name)
    return ps, groups_from_values(ps.values())


def tumor_scenario(
    case: str,
    t_out: Sequence[float],
    *,
    n_cells: int = MeshSpec.n_cells,
    grading: float = MeshSpec.grading,
    name: str = "tumor",
) -> dict[str, Any]:
    """The scenario mapping of tumor case ``case`` (``'A'`` to ``'D'``), times in ``tau_g``.

    Case A is free growth; cases B-D are Mooney-Rivlin capsules of Table 4
    (``G_c/G``, ``n`` of Table 2).  The burst of case D is included when it falls
    inside ``t_out``; otherwise the capsule stays intact.  The material and
    diffusion groups are those of the set's SI values (not the paper's rounded ones).
    """
    ps, grp = tumor_groups(name)
    return ps.case_scenario(
        case,
        material={
            "chi": grp.chi,
            "G_over_mustar": grp.G_over_mustar,
            "K_over_G": grp.K_over_G,
            "dmu0_bar": grp.dmu0_bar,
        },
        diffusion={"tau_g_over_tau_d": grp.tau_g_over_tau_d},
        time=time_table(t_out),
        mesh={"n_cells": int(n_cells), "grading": float(grading)},
    )


def build_tumor(params: Mapping[str, Any] = TUMOR_PARAMETERS) -> FigureData:
    """Compute Fig. 1(b) (tumor volume ratio of cases A-D against time in days).

    Parameters
    ----------
    params
        Parameter values, by default :data:`TUMOR_PARAMETERS`.

    Returns
    -------
    FigureData
        One panel; tables ``tumor_caseA`` ... ``tumor_caseD`` (those in ``cases``).
    """
    p = params
    ps, grp = tumor_groups(p["parameter_set"])
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    days = np.linspace(0.0, float(p["t_end_days"]), int(p["n_out"]))
    t_out = days / tau_day
    r0 = ps["R0"]
    v_ref_mm3 = 4.0 / 3.0 * math.pi * r0**3 * 1e9
    gc_g = ps["Gc"] / ps["G"]
    base = (
        f"parameter set {ps.name!r} ({ps.source}): R0 = {r0:g} m, G = {ps['G']:g} Pa, "
        f"K = {ps['K']:g} Pa, tau_g = {ps['tau_g']:g} s = {tau_day:.6g} day, Delta mu_0 = "
        f"{ps['dmu0']:g} Pa, D = {ps['D']:g} m^2/s, chi = {ps['chi']:g}, omega_f = "
        f"{ps['omega_f']:g} m^3, T = {ps['temperature']:g} K, G_c = {ps['Gc']:g} Pa, "
        f"n = {ps['n']:g}",
        f"dimensionless: mu* = {grp.mu_star:.10g} Pa, G/mu* = {grp.G_over_mustar:.10g}, "
        f"K/G = {grp.K_over_G:g}, Delta mu_0/mu* = {grp.dmu0_bar:.10g}, eta = {grp.eta:.6g} "
        f"(paper: 0.972), tau_d = R0^2/D = {grp.tau_d:.6g} s, tau_g/tau_d = "
        f"{grp.tau_g_over_tau_d:.6g} (paper: 1000), G_c/G = {gc_g:g}",
        numerics_line(p),
        f"time uniform from 0 to {days[-1]:g} day, {days.size} output times per case "
        f"(t_bar = t_days / {tau_day:.6g})",
    )
    data_note = (
        "no measured points: the experimental data of Alessandri et al. (2013) shown in the "
        "paper's fig:tumor(b) are not distributed with swellgrow"
    )
    layers = []
    tables = []
    onsets = _onset_table(p, base)
    top = 1.0  # the largest volume ratio drawn
    for case in p["cases"]:
        c = ps.cases[case]
        desc = c.get("description", "")
        scn = tumor_scenario(
            case, t_out, n_cells=int(p["n_cells"]), grading=float(p["grading"]), name=ps.name
        )
        shell = scn.get("loading", {}).get("shell")
        loading = _loading_text(c, shell)
        table = Table(
            stem=f"tumor_case{case}",
            figure="tumor",
            panel="b",
            title=f"tumor volume ratio J_bar/J_bar0 against time in days, case {case} "
            f"({desc}), spherical model with the parameters of Tables 2 and 4",
            columns=(
                TDAY,
                TBAR,
                JJ0,
                Column(
                    "volume_mm3",
                    "tumor volume 4/3 pi R0^3 J_bar",
                    unit="mm^3",
                ),
                JS,
                JG,
                PBG,
                Column("Pb_kPa", "capsule pressure P_b", unit="kPa"),
                Column(
                    "growth_rate_per_day",
                    "growth rate of the total grown volume d ln(Jg_mean)/dt",
                    unit="1/day",
                ),
            ),
            parameters=(*base, f"case {case}: {loading}"),
            equations=(*SPHERICAL_EQUATIONS, *(SHELL_EQUATIONS if shell else ())),
            provenance=p["provenance"],
            notes=[
                "one run of the spherical model (swellgrow.solve.solve); t_days = t_bar tau_g, "
                "growth_rate_per_day = growth_rate_mean/tau_g, Pb_kPa = (P_b/G) G",
                f"initial volume 4/3 pi R0^3 J_bar0 (paper: 0.003 mm^3); reference dry volume "
                f"4/3 pi R0^3 = {v_ref_mm3:.6g} mm^3",
                "axes: linear time in days, logarithmic volume ratio",
                data_note,
            ],
        )
        tables.append(table)
        res = solve_or_skip((table,), f"case {case}", scn)
        if res is not None:
            add_series(
                table,
                "",
                res.t,
                res.t * tau_day,
                res.t,
                res.J_over_J0,
                v_ref_mm3 * res.J_bar,
                res.Js_mean,
                res.Jg_mean,
                res.pressure,
                res.pressure * ps["G"] * 1e-3,
                res.growth_rate_mean / tau_day,
            )
            table.notes.append(run_note(f"case {case}", res))
        layers.append(
            Layer(table, x="t_days", y="J_over_J0", label=f"case {case}: {desc}".rstrip(": "))
        )
        if res is not None:
            _add_onset(onsets, case, p, tau_day, res)
            top = max(top, float(np.nanmax(res.J_over_J0)))
    layers.append(
        Layer(
            onsets,
            x="t_days",
            y="J_over_J0",
            style="points",
            label="the sphere loses stability (linear analysis)",
        )
    )
    tables.append(onsets)
    return FigureData(
        name="tumor",
        title="Tumor spheroids, cases A-D (paper Fig. 1b; Tables 2, 4)",
        panels=(
            Panel(
                tag="b",
                layers=tuple(layers),
                xlabel=r"time $t$ [day]",
                ylabel=r"tumor volume ratio $\bar{J}/\bar{J}_0$",
                yscale="log",
                xlim=(0.0, float(days[-1])),
                # a decade of headroom above the curves holds the legend
                ylim=(0.7, 10.0 * top),
            ),
        ),
        ncols=1,
    )


def _onset_table(p: Mapping[str, Any], base: Sequence[str]) -> Table:
    """The table of the onset marks, one row per case that loses stability."""
    return Table(
        stem="tumor_onsets",
        figure="tumor",
        panel="b",
        title="where each case's spherical state loses stability (linear analysis of the "
        "Y_l modes, drained, frozen growth)",
        columns=(
            Column("case", "case of Table 4 (1 = A, 2 = B, 3 = C, 4 = D)"),
            TDAY,
            TBAR,
            Column("J_over_J0", "volume ratio J_bar/J_bar0 of the curve at t_c"),
            Column("ell_c", "first degree l to lose stability, of those analysed"),
        ),
        parameters=(
            *base,
            f"stability runs: [stability] modes = 'auto', ell_max = {p['stability_ell_max']}, "
            f"drained; {p['stability_n_cells']} cells graded {p['stability_grading']:g}, "
            f"outputs every {p['stability_step_days']:g} day",
        ),
        equations=SPHERICAL_EQUATIONS,
        provenance=p["provenance"],
        notes=[
            "t_days = t_c tau_g: the first zero crossing of a mode's margin (linear "
            "interpolation between the stability run's output times); J_over_J0 is the "
            "curve of the case's table interpolated at t_c; a case that stays stable up to "
            "the end time has no row. The analysis is ours, not the paper's "
            "(docs/stability.md)",
            "the creasing estimate: the surface hoop elastic stretch falls to 2.4^(-1/3) = "
            "0.747 (neo-Hookean, Hong, Zhao & Suo 2009), an energy estimate and not a linear "
            "instability (docs/stability.md)",
        ],
    )


def _add_onset(onsets: Table, case: str, p: Mapping[str, Any], tau_day: float, res: Any) -> None:
    """Run ``case`` again with ``[stability]`` and add its onset (if any) to ``onsets``."""
    step = float(p["stability_step_days"])
    days = np.arange(0.0, float(p["t_end_days"]) + 0.5 * step, step)
    scn = tumor_scenario(
        case,
        np.minimum(days, float(p["t_end_days"])) / tau_day,
        n_cells=int(p["stability_n_cells"]),
        grading=float(p["stability_grading"]),
        name=str(p["parameter_set"]),
    )
    scn["stability"] = {"modes": "auto", "ell_max": int(p["stability_ell_max"])}
    checked = solve_or_skip((onsets,), f"case {case} with [stability]", scn)
    if checked is None or checked.events.get("instability_time") is None:
        return
    t_c = float(checked.events["instability_time"])
    onsets.add_row(
        float("ABCD".index(case) + 1),
        t_c * tau_day,
        t_c,
        float(np.interp(t_c, res.t, res.J_over_J0)),
        float(checked.events["instability_mode"]),
    )
    crease = checked.events.get("crease_time")
    onsets.notes.append(
        f"case {case}: loses stability at t = {t_c * tau_day:.4g} day in l = "
        f"{checked.events['instability_mode']}; "
        + (
            f"passes the creasing estimate at {crease * tau_day:.4g} day"
            if crease is not None
            else "does not pass the creasing estimate"
        )
    )


def _loading_text(c: Mapping[str, Any], shell: Mapping[str, Any] | None) -> str:
    """How a case is loaded, for its table's parameters: free, or its capsule and burst."""
    if shell is None:
        loading = "free growth (no capsule)"
    else:
        loading = (
            f"Mooney-Rivlin capsule: G_c/G = {shell['Gc_over_G']:g}, B/A = "
            f"{shell['B_over_A']:g}, n = {shell['n']:g}, J_c/J_bar0 = "
            f"{shell['Jc_over_J0']:g} (inner volume {c.get('inner_volume', math.nan) * 1e9:g} "
            "mm^3)"
        )
        if "burst_time" in c:
            burst_day = float(c["burst_time"]) / SECONDS_PER_DAY
            if "burst_time" in shell:
                loading += (
                    f"; removed (burst) at t = {burst_day:g} day = {shell['burst_time']:.10g} tau_g"
                )
            else:
                loading += (
                    f"; the burst at t = {burst_day:g} day falls after the end time and is "
                    "not simulated"
                )
    return loading
