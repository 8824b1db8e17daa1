"""Figures 8 and 9 of the paper: profiles of spherical growth against the radius.

No physics lives here: the profiles come from the spherical model
(:func:`swellgrow.solve.solve` on scenarios built with
:func:`swellgrow.scenario.parse_scenario`), the critical swelling ratio from
:mod:`swellgrow.physics.limits`; this module only chooses the parameter values,
collects the results in :class:`~swellgrow.figures.output.Table` objects and
describes the panels.

* Fig. 8 (fig:spatialfreegr): profiles against the reference radius for
  ``eta = 0.9``, ``tau_g/tau_d = 1000`` at several times: (a) ``J^g``, (b) ``J^s``
  with the critical swelling ratio ``J^s_c``, (c) ``T_r/G``, (d) ``T_theta/G``,
  (e) ``J^e - 1``, (f) ``lambda_r^g/lambda_theta^g - 1``.
* Fig. 9 (fig:moreJs): ``J^s`` profiles for ``eta = 0.9``, ``tau_g/tau_d = 100``,
  (a) free growth, (b) a constant pressure ``P_b = P_h/2``.

The parameter values are module-level data (:data:`FIG8_PARAMETERS`,
:data:`FIG9_PARAMETERS`) (with their ``provenance``); every builder takes
such a mapping, so that reduced versions can be computed.  A failed run is left
out and listed in the CSV header with the solver's message.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from swellgrow.figures.builders import add_finite, row_tag, scaled, solve_or_skip
from swellgrow.figures.output import Column, FigureData, Layer, Panel, Table, format_values
from swellgrow.figures.spherical_runs import (
    MATERIAL_NAMED,
    OUR_NUMERICS,
    RCUR,
    SPHERICAL_EQUATIONS,
    TBAR,
    R,
    base_lines,
    material_table,
    run_note,
    spherical_scenario,
)
from swellgrow.models.spherical import SphericalResult
from swellgrow.physics.limits import conversion_energy, p_homeostatic, phi_crit, phi_eq, phi_free
from swellgrow.scenario.schema import MeshSpec

__all__ = ["FIG8_PARAMETERS", "FIG9_PARAMETERS", "build_fig8", "build_fig9"]

FIG8_PARAMETERS: dict[str, Any] = {
    "provenance": (
        f"named by the paper (subsec:freegrowth and the fig:spatialfreegr caption): "
        f"{MATERIAL_NAMED}, free growth, eta = 0.9, tau_g/tau_d = 1000, and the critical "
        "swelling ratio J^s_c as the lower bound of J^s. The profile times are our choices; "
        f"{OUR_NUMERICS}."
    ),
    "chi": 0.55,
    "G_over_mustar": 4e-5,
    "K_over_G": 1e6,
    "eta": 0.9,
    "tau_g_over_tau_d": 1000.0,
    "times": (0.0, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0),
    "n_cells": MeshSpec.n_cells,
    "grading": MeshSpec.grading,
}
"""Fig. 8: one free-growth run and the times of its profiles."""

FIG9_PARAMETERS: dict[str, Any] = {
    "provenance": (
        f"named by the paper (subsec:freegrowth, subsec:appliedpressure and the fig:moreJs "
        f"caption): {MATERIAL_NAMED}, eta = 0.9, tau_g/tau_d = 100, (a) free growth and "
        "(b) P_b = 0.5 P_h with P_h the homeostatic pressure of the fast-diffusion "
        "incompressible limit (eq:Th_sol). The profile times are our choices; "
        f"{OUR_NUMERICS}."
    ),
    "chi": 0.55,
    "G_over_mustar": 4e-5,
    "K_over_G": 1e6,
    "eta": 0.9,
    "tau_g_over_tau_d": 100.0,
    # P_b/P_h of panels (a) and (b)
    "Pb_over_Ph": (0.0, 0.5),
    "times": (0.0, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0),
    "n_cells": MeshSpec.n_cells,
    "grading": MeshSpec.grading,
}
"""Fig. 9: the swelling profiles of a free and a pressurised body, ``tau_g/tau_d = 100``."""

_PROFILE_COLUMNS: dict[str, Column] = {
    "Jg": Column("Jg", "growth volume ratio J^g", symbol="J^g"),
    "Js": Column("Js", "swelling ratio J^s", symbol="J^s"),
    "T_r": scaled("T_r_over_G", "radial Cauchy stress T_r/G", "G"),
    "T_theta": scaled("T_theta_over_G", "circumferential Cauchy stress T_theta/G", "G"),
    "Je": Column("Je_minus_1", "elastic volume ratio minus one, J^e - 1"),
    "anisotropy": Column(
        "anisotropy", "growth anisotropy lambda_r^g/lambda_theta^g - 1 (0 = isotropic)"
    ),
}

_PROFILE_LABELS: dict[str, str] = {
    "Jg": r"growth volume ratio $J^g$",
    "Js": r"swelling ratio $J^s$",
    "T_r": r"radial stress $T_r/G$",
    "T_theta": r"circumferential stress $T_\theta/G$",
    "Je": r"$J^e - 1$",
    "anisotropy": r"$\lambda_r^g/\lambda_\theta^g - 1$",
}


def _profile_table(
    figure: str,
    panel: str,
    field: str,
    title: str,
    parameters: tuple[str, ...],
    provenance: str,
) -> Table:
    return Table(
        stem=f"{figure}{panel}",
        figure=figure,
        panel=panel,
        title=title,
        columns=(TBAR, R, RCUR, _PROFILE_COLUMNS[field]),
        parameters=parameters,
        equations=SPHERICAL_EQUATIONS,
        provenance=provenance,
        notes=[
            "one run of the spherical model (swellgrow.solve.solve); values at the cell "
            "centres of the dry reference mesh, one curve per output time"
        ],
    )


def _fill_profiles(table: Table, field: str, res: SphericalResult) -> None:
    values = res.profiles[field] - 1.0 if field == "Je" else res.profiles[field]
    for k, t in enumerate(res.t):
        for j, radius in enumerate(res.R):
            add_finite(
                table,
                f"t_bar = {t:g}, R = {radius:g}",
                t,
                radius,
                res.profiles["r"][k, j],
                values[k, j],
            )


def _jsc_table(
    figure: str, stem: str, panel: str, chi: float, dmu0: float, g: float, k: float, prov: str
) -> Table:
    """Reference line ``J^s = J^s_c`` across the body (two rows, ``R = 0`` and ``1``)."""
    js_c = 1.0 / phi_crit(chi, dmu0, g, k)
    js_c_inc = 1.0 / phi_crit(chi, dmu0, g)
    table = Table(
        stem=stem,
        figure=figure,
        panel=panel,
        title="critical swelling ratio J^s_c = 1/phi_c below which f_g < 0 and growth stops "
        "(reference line)",
        columns=(
            Column("R", "dry reference radius R/R0 (ends of the body)", symbol=r"\bar{R}"),
            Column("Js_c", "critical swelling ratio J^s_c", symbol="J^s_c"),
        ),
        parameters=(f"chi = {chi:g}, G/mu* = {g:g}, K/G = {k:g}, Delta mu_0/mu* = {dmu0:.10g}",),
        equations=("eq:exact_uniform", "eq:exact_fg"),
        provenance=prov,
        notes=[
            f"uniform state at diffusion equilibrium with K/G = {k:g} "
            f"(physics.limits.phi_crit): J^s_c = {js_c:.10g}; the incompressible value "
            f"(K/G -> inf) is {js_c_inc:.10g}",
            "constant in R; drawn between R = 0 and R = 1",
        ],
    )
    table.add_row(0.0, js_c)
    table.add_row(1.0, js_c)
    return table


def build_fig8(params: Mapping[str, Any] = FIG8_PARAMETERS) -> FigureData:
    """Compute Fig. 8 (profiles of free growth, ``eta = 0.9``, ``tau_g/tau_d = 1000``).

    Parameters
    ----------
    params
        Parameter values, by default :data:`FIG8_PARAMETERS`.

    Returns
    -------
    FigureData
        Panels (a)-(f); tables ``fig8a`` to ``fig8f`` and ``fig8b_Jsc``.
    """
    p = params
    chi, g, k = float(p["chi"]), float(p["G_over_mustar"]), float(p["K_over_G"])
    eta, tau = float(p["eta"]), float(p["tau_g_over_tau_d"])
    dmu0, _ = conversion_energy(chi, g, eta=eta)
    times = tuple(float(t) for t in p["times"])
    parameters = (
        *base_lines(p),
        f"eta = {eta:g} (Delta mu_0/mu* = {dmu0:.10g}), tau_g/tau_d = {tau:g}, free growth",
        f"profiles at t/tau_g = {format_values(times)}",
    )
    fields = ("Jg", "Js", "T_r", "T_theta", "Je", "anisotropy")
    what = "every profile"
    titles = {
        "Jg": "growth volume ratio J^g",
        "Js": "swelling ratio J^s",
        "T_r": "radial Cauchy stress T_r/G",
        "T_theta": "circumferential Cauchy stress T_theta/G",
        "Je": "elastic volume ratio J^e - 1",
        "anisotropy": "growth anisotropy lambda_r^g/lambda_theta^g - 1",
    }
    tables = {
        f: _profile_table(
            "fig8",
            tag,
            f,
            f"{titles[f]} against the dry reference radius at several times, free growth, "
            f"eta = {eta:g}, tau_g/tau_d = {tau:g}",
            parameters,
            p["provenance"],
        )
        for tag, f in zip("abcdef", fields, strict=True)
    }
    res = solve_or_skip(
        tuple(tables.values()), what, spherical_scenario(material_table(p, eta), tau, times, p)
    )
    if res is not None:
        for f, table in tables.items():
            _fill_profiles(table, f, res)
            table.notes.append(run_note("the run", res))
    jsc = _jsc_table("fig8", "fig8b_Jsc", "b", chi, dmu0, g, k, p["provenance"])
    for table in (tables["T_r"], tables["T_theta"]):
        table.notes.append(
            "axes: symmetric-logarithmic stress axis, linear within +-1 (a curve bends where "
            "|T| crosses 1: that is the axis, not the data)"
        )
    xlabel = r"reference radius $\bar{R} = R/R_0$"
    panels = []
    for tag, f in zip("abcdef", fields, strict=True):
        layers = [Layer(tables[f], x="R", y=_PROFILE_COLUMNS[f].name, group_by=("t_bar",))]
        if f == "Js":
            layers.append(Layer(jsc, x="R", y="Js_c", label=r"$J^s_c$"))
        panels.append(
            Panel(
                tag=tag,
                layers=tuple(layers),
                xlabel=xlabel,
                ylabel=_PROFILE_LABELS[f],
                yscale="log" if f == "Jg" else ("symlog" if f in ("T_r", "T_theta") else "linear"),
                linthresh=1.0,
                xlim=(0.0, 1.0),
            )
        )
    return FigureData(
        name="fig8",
        title=rf"Profiles of free growth, $\eta = {eta:g}$, $\tau_g/\tau_d = {tau:g}$",
        panels=tuple(panels),
        ncols=3,
    )


def build_fig9(params: Mapping[str, Any] = FIG9_PARAMETERS) -> FigureData:
    """Compute Fig. 9 (swelling profiles, ``eta = 0.9``, ``tau_g/tau_d = 100``).

    Parameters
    ----------
    params
        Parameter values, by default :data:`FIG9_PARAMETERS`.

    Returns
    -------
    FigureData
        One panel per ``P_b/P_h`` ((a) free, (b) ``P_h/2``); tables ``fig9a``,
        ``fig9b`` and ``fig9_Jsc``.
    """
    p = params
    chi, g, k = float(p["chi"]), float(p["G_over_mustar"]), float(p["K_over_G"])
    eta, tau = float(p["eta"]), float(p["tau_g_over_tau_d"])
    dmu0, _ = conversion_energy(chi, g, eta=eta)
    ph = p_homeostatic(chi, dmu0, g)
    times = tuple(float(t) for t in p["times"])
    ratios = tuple(float(x) for x in p["Pb_over_Ph"])
    tags = "".join(row_tag(i) for i in range(len(ratios)))
    jsc = _jsc_table("fig9", "fig9_Jsc", tags, chi, dmu0, g, k, p["provenance"])
    panels = []
    for tag, ratio in zip(tags, ratios, strict=True):
        load = "free growth" if ratio == 0 else f"P_b/P_h = {ratio:g} (P_b/G = {ratio * ph:.10g})"
        table = _profile_table(
            "fig9",
            tag,
            "Js",
            f"swelling ratio J^s against the dry reference radius at several times, {load}, "
            f"eta = {eta:g}, tau_g/tau_d = {tau:g}",
            (
                *base_lines(p),
                f"eta = {eta:g} (Delta mu_0/mu* = {dmu0:.10g}), tau_g/tau_d = {tau:g}",
                f"{load}; P_h/G = {ph:.10g} (eq:Th_sol, fast-diffusion incompressible limit)",
                f"profiles at t/tau_g = {format_values(times)}",
            ),
            p["provenance"],
        )
        loading = None if ratio == 0 else {"pressure_over_Ph": ratio}
        res = solve_or_skip(
            (table,),
            f"every profile of {load}",
            spherical_scenario(material_table(p, eta), tau, times, p, loading),
        )
        if res is not None:
            _fill_profiles(table, "Js", res)
            table.notes.append(run_note("the run", res))
            if ratio != 0:
                js_eq = 1.0 / phi_eq(ratio * ph, chi, g)
                table.notes.append(
                    f"for comparison: uniform fast-diffusion swelling ratio at this pressure "
                    f"J^s_eq = {js_eq:.10g}, free J^s_f = {1.0 / phi_free(chi, g):.10g}"
                )
        panels.append(
            Panel(
                tag=tag,
                title="free growth" if ratio == 0 else rf"$P_b = {ratio:g}\,P_h$",
                layers=(
                    Layer(table, x="R", y="Js", group_by=("t_bar",)),
                    Layer(jsc, x="R", y="Js_c", label=r"$J^s_c$"),
                ),
                xlabel=r"reference radius $\bar{R} = R/R_0$",
                ylabel=r"swelling ratio $J^s$",
                xlim=(0.0, 1.0),
            )
        )
    return FigureData(
        name="fig9",
        title=rf"Swelling profiles, $\eta = {eta:g}$, $\tau_g/\tau_d = {tau:g}$",
        panels=tuple(panels),
        ncols=2,
    )
