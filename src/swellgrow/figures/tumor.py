"""Fig. 1(b) of the paper: tumor spheroids in capsules, cases A-D of Table 4.

No physics lives here: the time series come from the spherical model
(:func:`swellgrow.solve.solve` on scenarios built from the stored parameter set
``tumor`` with :meth:`swellgrow.parameters.ParameterSet.case_scenario`); this
module only chooses the time grid, collects the results in
:class:`~swellgrow.figures.output.Table` objects and describes the panel.

Fig. 1(b) (fig:tumor, subsec:tumorresults, Tables 2 and 4): the tumor volume ratio
of cases A-D against time in days.  The experimental points of Alessandri et
al. (2013) are not distributed with swellgrow.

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
    for case in p["cases"]:
        c = ps.cases[case]
        desc = c.get("description", "")
        scn = tumor_scenario(
            case, t_out, n_cells=int(p["n_cells"]), grading=float(p["grading"]), name=ps.name
        )
        shell = scn.get("loading", {}).get("shell")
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
                        f"; removed (burst) at t = {burst_day:g} day = "
                        f"{shell['burst_time']:.10g} tau_g"
                    )
                else:
                    loading += (
                        f"; the burst at t = {burst_day:g} day falls after the end time and is "
                        "not simulated"
                    )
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
            ),
        ),
        ncols=1,
    )
