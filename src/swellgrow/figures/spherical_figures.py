"""Figures 7-10 and Fig. 1(b) of the paper: spherical growth with diffusion-consumption.

No physics lives here: the time series and profiles come from the spherical model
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
* Fig. 8 (fig:spatialfreegr): profiles against the reference radius for
  ``eta = 0.9``, ``tau_g/tau_d = 1000`` at several times: (a) ``J^g``, (b) ``J^s``
  with the critical swelling ratio ``J^s_c``, (c) ``T_r/G``, (d) ``T_theta/G``,
  (e) ``J^e - 1``, (f) ``lambda_r^g/lambda_theta^g - 1``.
* Fig. 9 (fig:moreJs): ``J^s`` profiles for ``eta = 0.9``, ``tau_g/tau_d = 100``,
  (a) free growth, (b) a constant pressure ``P_b = P_h/2``.
* Fig. 10 (fig:appliedStress, subsec:appliedpressure): ``J_bar/J_bar0`` under
  constant pressures ``P_b/P_h`` for each ``eta`` (rows a, b) and ``tau_g/tau_d``
  (columns 1, 2), with the fast-diffusion lines ``exp(Gamma_bar(P_b) t)``.
* Fig. 1(b) (fig:tumor, subsec:tumorresults, Tables 2 and 4): the tumor volume ratio
  of cases A-D against time in days.  The experimental points of Alessandri et
  al. (2013) are not distributed with swellgrow.

The parameter values are module-level data (:data:`FIG7_PARAMETERS` to
:data:`FIG10_PARAMETERS`, :data:`TUMOR_PARAMETERS`), each with a ``provenance``
entry saying which values the paper names and which are our choices; every
builder takes such a mapping, so that reduced versions can be computed.  A run
that fails (no convergence, no equilibrium) is left out and listed in the CSV
header with the solver's message.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from swellgrow import parameters as parameter_sets
from swellgrow.errors import GrowthInfeasibleError, NoEquilibriumError
from swellgrow.figures.output import (
    SOLVER_ERRORS,
    Column,
    FigureData,
    Layer,
    Panel,
    Table,
    format_values,
    scenario_number,
    write_figure,
)
from swellgrow.models.spherical import ATOL, ORDER, RTOL, SphericalResult
from swellgrow.physics.groups import groups_from_values
from swellgrow.physics.limits import (
    conversion_energy,
    growth_rate,
    p_homeostatic,
    phi_crit,
    phi_eq,
    phi_free,
)
from swellgrow.scenario import parse_scenario
from swellgrow.scenario.schema import MeshSpec
from swellgrow.solve import solve

__all__ = [
    "FIG7_PARAMETERS",
    "FIG8_PARAMETERS",
    "FIG9_PARAMETERS",
    "FIG10_PARAMETERS",
    "SECONDS_PER_DAY",
    "TUMOR_PARAMETERS",
    "build_fig7",
    "build_fig8",
    "build_fig9",
    "build_fig10",
    "build_tumor",
    "fig7",
    "fig8",
    "fig9",
    "fig10",
    "tumor",
    "tumor_groups",
    "tumor_scenario",
]

INF = math.inf
SECONDS_PER_DAY = 86400.0

# ---------------------------------------------------------------------------
# parameter values, with provenance
# ---------------------------------------------------------------------------

_MATERIAL_NAMED = (
    "chi = 0.55, G/mu* = 4e-5 and K/G = 1e6 (near incompressibility) of subsec:freegrowth"
)
_OUR_NUMERICS = (
    "the mesh (finite volumes graded towards the surface) and the solver tolerances are "
    "swellgrow's defaults, not the paper's (200 equally spaced points, app:numerics)"
)

FIG7_PARAMETERS: dict[str, Any] = {
    "provenance": (
        f"named by the paper (subsec:freegrowth and the fig:freegr caption): {_MATERIAL_NAMED}, "
        "free growth (P_b = 0), eta = 0 in (a1-a3) and eta = 0.9 in (b1-b3), and the dashed "
        "limit of infinitely fast diffusion and perfect incompressibility (J^s = J^s_f, "
        "Gamma_bar = 1). The tau_g/tau_d values (the paper names 1000 as the tumor value), "
        f"the end time, the output times and the number of limit markers are our choices; "
        f"{_OUR_NUMERICS}."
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

FIG8_PARAMETERS: dict[str, Any] = {
    "provenance": (
        f"named by the paper (subsec:freegrowth and the fig:spatialfreegr caption): "
        f"{_MATERIAL_NAMED}, free growth, eta = 0.9, tau_g/tau_d = 1000, and the critical "
        "swelling ratio J^s_c as the lower bound of J^s. The profile times are our choices; "
        f"{_OUR_NUMERICS}."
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
        f"caption): {_MATERIAL_NAMED}, eta = 0.9, tau_g/tau_d = 100, (a) free growth and "
        "(b) P_b = 0.5 P_h with P_h the homeostatic pressure of the fast-diffusion "
        "incompressible limit (eq:Th_sol). The profile times are our choices; "
        f"{_OUR_NUMERICS}."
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

FIG10_PARAMETERS: dict[str, Any] = {
    "provenance": (
        f"named by the paper (subsec:appliedpressure and the fig:appliedStress caption): "
        f"{_MATERIAL_NAMED}, a constant uniform pressure given as P_b/P_h with P_h of the "
        "fast-diffusion incompressible limit (eq:Th_sol), several eta, tau_g/tau_d and "
        "P_b/P_h, and the dashed lines of infinitely fast diffusion and perfect "
        "incompressibility (J^s = J^s_eq(P_b), constant Gamma_bar(P_b) of fig:fig5(d)). The "
        "values eta = 0, 0.9, tau_g/tau_d = 100, 1000 (those of fig:freegr and fig:moreJs), "
        "P_b/P_h = 0.25, 0.5, 0.75, the end time, the output times and the number of limit "
        f"markers are our choices; {_OUR_NUMERICS}."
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
        f"time and the output times are our choices; {_OUR_NUMERICS}."
    ),
    "parameter_set": "tumor",
    "cases": ("A", "B", "C", "D"),
    "t_end_days": 20.0,
    "n_out": 161,
    "n_cells": MeshSpec.n_cells,
    "grading": MeshSpec.grading,
}
"""Fig. 1(b): Table 2 parameter set, the cases of Table 4 and the time grid in days."""

# ---------------------------------------------------------------------------
# columns
# ---------------------------------------------------------------------------

_ETA = Column(
    "eta", "conversion energy ratio Delta mu_0/Delta mu_0^c (eq:exact_uniform)", symbol=r"\eta"
)
_TAU = Column(
    "tau_g_over_tau_d",
    "growth over diffusion time scale ratio tau_g/tau_d",
    symbol=r"\tau_g/\tau_d",
)
_TBAR = Column("t_bar", "time t/tau_g", unit="dimensionless (units of tau_g)", symbol=r"\bar{t}")
_JJ0 = Column(
    "J_over_J0",
    "total volume ratio over its initial equilibrium value J_bar/J_bar_0 (eq:spatialaverage)",
    symbol=r"\bar{J}/\bar{J}_0",
)
_JBAR = Column(
    "J_bar", "volume ratio J_bar of the body to its dry reference volume (eq:spatialaverage)"
)
_JS = Column(
    "Js_mean",
    "swelling ratio J^s averaged over the dry reference sphere (eq:spatialaverage)",
    symbol=r"\bar{J}^s",
)
_JG = Column(
    "Jg_mean",
    "growth volume ratio J^g averaged over the dry reference sphere (eq:spatialaverage)",
    symbol=r"\bar{J}^g",
)
_GAMMA = Column(
    "growth_rate_mean",
    "growth rate of the total grown volume d ln(Jg_mean)/d t_bar",
    symbol=r"\bar{\Gamma}",
)
_PBPH = Column(
    "Pb_over_Ph",
    "applied over homeostatic pressure P_b/P_h (P_h of eq:Th_sol)",
    symbol="P_b/P_h",
)
_PBG = Column(
    "Pb_over_G",
    "pressure P_b/G on the surface of the body",
    unit="dimensionless (units of G)",
    symbol=r"\bar{P}_b",
)
_R = Column("R", "dry reference radius R/R0 (cell centre of the mesh)", symbol=r"\bar{R}")
_RCUR = Column("r", "current radius r/R0 of the cell centre", symbol=r"\bar{r}")
_TDAY = Column("t_days", "time t = t_bar tau_g", unit="day", symbol="t")

_SPHERICAL_EQUATIONS = (
    "eq:Fsph",
    "eq:spher_eqb",
    "eq:reacdiff_spherical",
    "eq:growthlawspher",
    "eq:gammabar_dimlss",
    "eq:mu_bc",
    "eq:spatialaverage",
)
_SHELL_EQUATIONS = ("eq:Tb_shell", "eq:lama_confine")


def _material(p: Mapping[str, Any], eta: float) -> dict[str, float]:
    return {
        "chi": float(p["chi"]),
        "G_over_mustar": float(p["G_over_mustar"]),
        "K_over_G": float(p["K_over_G"]),
        "eta": float(eta),
    }


def _base(p: Mapping[str, Any]) -> tuple[str, ...]:
    """Header lines on the material and the numerics shared by Figs. 7-10."""
    return (
        f"chi = {float(p['chi']):g}, G/mu* = {float(p['G_over_mustar']):g}, "
        f"K/G = {float(p['K_over_G']):g}",
        _numerics(p),
    )


def _numerics(p: Mapping[str, Any]) -> str:
    return (
        f"spherical model: {int(p['n_cells'])} finite-volume cells, size ratio centre/surface "
        f"{float(p['grading']):g}, BDF of order <= {ORDER} with rtol = {RTOL:g}, atol = {ATOL:g}, "
        "equilibrated "
        "diffusion-consumption (eq:reacdiff_spherical)"
    )


def _spherical_scenario(
    material: Mapping[str, Any],
    tau: float,
    t_out: Sequence[float],
    p: Mapping[str, Any],
    loading: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The scenario mapping of one spherical run."""
    data: dict[str, Any] = {
        "model": "spherical",
        "material": {k: scenario_number(v) for k, v in material.items()},
        "diffusion": {"tau_g_over_tau_d": scenario_number(tau)},
        "time": {"t_end": float(t_out[-1]), "output": [float(t) for t in t_out]},
        "mesh": {"n_cells": int(p["n_cells"]), "grading": float(p["grading"])},
    }
    if loading is not None:
        data["loading"] = dict(loading)
    return data


def _attempt(tables: Sequence[Table], what: str, data: Mapping[str, Any]) -> SphericalResult | None:
    """Run the scenario ``data``; on failure record ``what`` as skipped in every table."""
    try:
        res = solve(parse_scenario(data))
    except SOLVER_ERRORS as err:
        partial = getattr(err, "partial", None)
        reason: str | BaseException = err
        if partial is not None and getattr(partial, "t", np.empty(0)).size:
            reason = f"{type(err).__name__}: {err} (converged up to t_bar = {partial.t[-1]:g})"
        for table in tables:
            table.skip(what, reason)
        return None
    return res


def _add_finite(table: Table, what: str, *values: float) -> bool:
    """Append a row if every value is finite, else record the point as skipped."""
    if all(math.isfinite(float(v)) for v in values):
        table.add_row(*values)
        return True
    table.skip(what, f"non-finite value in {values!r}")
    return False


def _run_note(what: str, res: SphericalResult) -> str:
    mb = res.mass_balance[np.isfinite(res.mass_balance)]
    mb_text = f"{mb.max():.2g}" if mb.size else "n/a"
    return (
        f"{what}: J_bar0 = {res.parameters['J0']:.10g}, J_bar/J_bar0(t_bar = {res.t[-1]:g}) = "
        f"{res.J_over_J0[-1]:.10g}, {res.stats.get('steps', '?')} time steps, largest mismatch "
        f"of surface influx and total consumption over the output times {mb_text} (relative to "
        "the consumption at Gamma_bar = 1, SphericalResult.mass_balance)"
    )


def _time_grid(p: Mapping[str, Any]) -> np.ndarray:
    return np.linspace(0.0, float(p["t_end"]), int(p["n_out"]))


def _marks(p: Mapping[str, Any]) -> np.ndarray:
    return np.linspace(0.0, float(p["t_end"]), int(p["n_limit_marks"]))


def _math_number(x: float) -> str:
    """``x`` as math text, e.g. ``1e+06`` as ``10^{6}`` and ``4e-05`` as ``4 \\times 10^{-5}``."""
    text = f"{x:g}"
    if "e" not in text:
        return text
    mantissa, exponent = text.split("e")
    if mantissa == "1":
        return f"10^{{{int(exponent)}}}"
    return rf"{mantissa} \times 10^{{{int(exponent)}}}"


def _row_tag(i: int) -> str:
    return "abcdefghijklmnopqrstuvwxyz"[i]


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
    t_out = _time_grid(p)
    marks = _marks(p)
    taus = tuple(float(x) for x in p["tau_g_over_tau_d"])
    panels: list[Panel] = []
    for i, eta in enumerate(float(e) for e in p["eta"]):
        tag = _row_tag(i)
        dmu0, _ = conversion_energy(chi, g, eta=eta)
        parameters = (
            *_base(p),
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
            columns=(_TAU, _TBAR, _JJ0, _JBAR, _JS, _JG, _GAMMA),
            parameters=parameters,
            equations=_SPHERICAL_EQUATIONS,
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
                _TBAR,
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
            _add_finite(limit, f"t_bar = {t:g}", t, e, js_f, e, rate)
        for tau in taus:
            what = f"curve tau_g/tau_d = {tau:g}"
            res = _attempt((runs,), what, _spherical_scenario(_material(p, eta), tau, t_out, p))
            if res is None:
                continue
            for k in range(res.t.size):
                _add_finite(
                    runs,
                    f"{what}, t_bar = {res.t[k]:g}",
                    tau,
                    res.t[k],
                    res.J_over_J0[k],
                    res.J_bar[k],
                    res.Js_mean[k],
                    res.Jg_mean[k],
                    res.growth_rate_mean[k],
                )
            runs.notes.append(_run_note(what, res))

        lim_label = r"$\tau_g/\tau_d \to \infty$, $K/G \to \infty$"
        title = rf"$\eta = {eta:g}$"
        tbar = r"time $\bar{t} = t/\tau_g$"
        panels += [
            Panel(
                tag=f"{tag}1",
                title=title,
                layers=(
                    Layer(runs, x="t_bar", y="J_over_J0", group_by=("tau_g_over_tau_d",)),
                    Layer(limit, x="t_bar", y="J_over_J0", style="points", label=lim_label),
                ),
                xlabel=tbar,
                ylabel=r"volume ratio $\bar{J}/\bar{J}_0$",
                yscale="log",
            ),
            Panel(
                tag=f"{tag}2",
                title=title,
                layers=(
                    Layer(runs, x="t_bar", y="Js_mean", group_by=("tau_g_over_tau_d",)),
                    Layer(limit, x="t_bar", y="Js", style="points", label=lim_label),
                ),
                xlabel=tbar,
                ylabel=r"mean swelling ratio $\bar{J}^s$",
            ),
            Panel(
                tag=f"{tag}3",
                title=title,
                layers=(
                    Layer(runs, x="t_bar", y="Jg_mean", group_by=("tau_g_over_tau_d",)),
                    Layer(limit, x="t_bar", y="Jg", style="points", label=lim_label),
                ),
                xlabel=tbar,
                ylabel=r"mean growth volume ratio $\bar{J}^g$",
                yscale="log",
            ),
        ]
    return FigureData(
        name="fig7",
        title=r"Free growth with diffusion-consumption limitations ($\chi = "
        rf"{float(p['chi']):g}$, $K/G = {_math_number(float(p['K_over_G']))}$)",
        panels=tuple(panels),
        ncols=3,
    )


# ---------------------------------------------------------------------------
# Figs. 8 and 9: profiles
# ---------------------------------------------------------------------------

_PROFILE_COLUMNS: dict[str, Column] = {
    "Jg": Column("Jg", "growth volume ratio J^g", symbol="J^g"),
    "Js": Column("Js", "swelling ratio J^s", symbol="J^s"),
    "T_r": Column("T_r_over_G", "radial Cauchy stress T_r/G", unit="dimensionless (units of G)"),
    "T_theta": Column(
        "T_theta_over_G",
        "circumferential Cauchy stress T_theta/G",
        unit="dimensionless (units of G)",
    ),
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
        columns=(_TBAR, _R, _RCUR, _PROFILE_COLUMNS[field]),
        parameters=parameters,
        equations=_SPHERICAL_EQUATIONS,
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
            _add_finite(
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
        *_base(p),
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
    res = _attempt(
        tuple(tables.values()), what, _spherical_scenario(_material(p, eta), tau, times, p)
    )
    if res is not None:
        for f, table in tables.items():
            _fill_profiles(table, f, res)
            table.notes.append(_run_note("the run", res))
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
    tags = "".join(_row_tag(i) for i in range(len(ratios)))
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
                *_base(p),
                f"eta = {eta:g} (Delta mu_0/mu* = {dmu0:.10g}), tau_g/tau_d = {tau:g}",
                f"{load}; P_h/G = {ph:.10g} (eq:Th_sol, fast-diffusion incompressible limit)",
                f"profiles at t/tau_g = {format_values(times)}",
            ),
            p["provenance"],
        )
        loading = None if ratio == 0 else {"pressure_over_Ph": ratio}
        res = _attempt(
            (table,),
            f"every profile of {load}",
            _spherical_scenario(_material(p, eta), tau, times, p, loading),
        )
        if res is not None:
            _fill_profiles(table, "Js", res)
            table.notes.append(_run_note("the run", res))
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
    t_out = _time_grid(p)
    marks = _marks(p)
    taus = tuple(float(x) for x in p["tau_g_over_tau_d"])
    ratios = tuple(float(x) for x in p["Pb_over_Ph"])
    panels: list[Panel] = []
    for i, eta in enumerate(float(e) for e in p["eta"]):
        tag = _row_tag(i)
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
                    _PBPH.description,
                    symbol=r"\tau_g/\tau_d \to \infty:\ P_b/P_h",
                ),
                _PBG,
                Column("Gamma_bar", "uniform growth rate Gamma_bar(P_b) (eq:gammabar_dimlss)"),
                Column("Js_eq", "uniform equilibrium swelling ratio 1/phi_eq(P_b)"),
                _TBAR,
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
            except (GrowthInfeasibleError, NoEquilibriumError) as err:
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
                _add_finite(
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
                columns=(_PBPH, _PBG, _TBAR, _JJ0, _JBAR, _JS, _JG, _GAMMA),
                parameters=(
                    *_base(p),
                    *material,
                    f"tau_g/tau_d = {tau:g}",
                    f"t/tau_g uniform from 0 to {t_out[-1]:g}, {t_out.size} output times per curve",
                ),
                equations=(*_SPHERICAL_EQUATIONS, "eq:Th_sol"),
                provenance=p["provenance"],
                notes=[
                    "each curve is one run of the spherical model (swellgrow.solve.solve) "
                    "with [loading] pressure_over_Ph",
                    "axes: linear time, logarithmic J_bar/J_bar0",
                ],
            )
            for ratio in ratios:
                what = f"curve P_b/P_h = {ratio:g}"
                res = _attempt(
                    (runs,),
                    what,
                    _spherical_scenario(
                        _material(p, eta), tau, t_out, p, {"pressure_over_Ph": ratio}
                    ),
                )
                if res is None:
                    continue
                for k in range(res.t.size):
                    _add_finite(
                        runs,
                        f"{what}, t_bar = {res.t[k]:g}",
                        ratio,
                        res.pressure[k],
                        res.t[k],
                        res.J_over_J0[k],
                        res.J_bar[k],
                        res.Js_mean[k],
                        res.Jg_mean[k],
                        res.growth_rate_mean[k],
                    )
                runs.notes.append(_run_note(what, res))
            panels.append(
                Panel(
                    tag=f"{tag}{j + 1}",
                    title=rf"$\eta = {eta:g}$, $\tau_g/\tau_d = {tau:g}$",
                    layers=(
                        Layer(runs, x="t_bar", y="J_over_J0", group_by=("Pb_over_Ph",)),
                        Layer(
                            limit,
                            x="t_bar",
                            y="J_over_J0",
                            group_by=("Pb_over_Ph",),
                            style="points",
                        ),
                    ),
                    xlabel=r"time $\bar{t} = t/\tau_g$",
                    ylabel=r"volume ratio $\bar{J}/\bar{J}_0$",
                    yscale="log",
                )
            )
    return FigureData(
        name="fig10",
        title=r"Growth under constant pressure with diffusion-consumption ($\chi = "
        rf"{float(p['chi']):g}$, $K/G = {_math_number(float(p['K_over_G']))}$)",
        panels=tuple(panels),
        ncols=len(taus),
    )


# ---------------------------------------------------------------------------
# Fig. 1(b): tumor growth
# ---------------------------------------------------------------------------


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
    inside ``t_out``; otherwise the capsule stays intact.
    """
    ps, grp = tumor_groups(name)
    material = {
        "chi": grp.chi,
        "G_over_mustar": grp.G_over_mustar,
        "K_over_G": grp.K_over_G,
        "dmu0_bar": grp.dmu0_bar,
    }
    p = {"n_cells": n_cells, "grading": grading}
    loading = None
    c = ps.cases[case]
    if "Jc_over_J0" in c:
        shell: dict[str, float] = {
            "Gc_over_G": ps["Gc"] / ps["G"],
            "B_over_A": float(c["B_over_A"]),
            "n": ps["n"],
            "Jc_over_J0": float(c["Jc_over_J0"]),
        }
        if "burst_time" in c:
            burst = float(c["burst_time"]) / grp.tau_g
            if burst <= float(t_out[-1]):
                shell["burst_time"] = burst
        loading = {"shell": shell}
    return _spherical_scenario(material, grp.tau_g_over_tau_d, t_out, p, loading)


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
        _numerics(p),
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
                _TDAY,
                _TBAR,
                _JJ0,
                Column(
                    "volume_mm3",
                    "tumor volume 4/3 pi R0^3 J_bar",
                    unit="mm^3",
                ),
                _JS,
                _JG,
                _PBG,
                Column("Pb_kPa", "capsule pressure P_b", unit="kPa"),
                Column(
                    "growth_rate_per_day",
                    "growth rate of the total grown volume d ln(Jg_mean)/dt",
                    unit="1/day",
                ),
            ),
            parameters=(*base, f"case {case}: {loading}"),
            equations=(*_SPHERICAL_EQUATIONS, *(_SHELL_EQUATIONS if shell else ())),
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
        res = _attempt((table,), f"case {case}", scn)
        if res is not None:
            for k in range(res.t.size):
                _add_finite(
                    table,
                    f"t_bar = {res.t[k]:g}",
                    res.t[k] * tau_day,
                    res.t[k],
                    res.J_over_J0[k],
                    v_ref_mm3 * res.J_bar[k],
                    res.Js_mean[k],
                    res.Jg_mean[k],
                    res.pressure[k],
                    res.pressure[k] * ps["G"] * 1e-3,
                    res.growth_rate_mean[k] / tau_day,
                )
            table.notes.append(_run_note(f"case {case}", res))
        layers.append(
            Layer(table, x="t_days", y="J_over_J0", label=f"case {case}: {desc}".rstrip(": "))
        )
    return FigureData(
        name="tumor",
        title="Tumor spheroids, cases A-D (Tables 2, 4)",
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


# ---------------------------------------------------------------------------
# writers used by the registry
# ---------------------------------------------------------------------------


def fig7(out_dir: Path) -> list[Path]:
    """Write Fig. 7 (CSV files, then PNG) into ``out_dir``; see :func:`build_fig7`."""
    return write_figure(build_fig7(), out_dir)


def fig8(out_dir: Path) -> list[Path]:
    """Write Fig. 8 (CSV files, then PNG) into ``out_dir``; see :func:`build_fig8`."""
    return write_figure(build_fig8(), out_dir)


def fig9(out_dir: Path) -> list[Path]:
    """Write Fig. 9 (CSV files, then PNG) into ``out_dir``; see :func:`build_fig9`."""
    return write_figure(build_fig9(), out_dir)


def fig10(out_dir: Path) -> list[Path]:
    """Write Fig. 10 (CSV files, then PNG) into ``out_dir``; see :func:`build_fig10`."""
    return write_figure(build_fig10(), out_dir)


def tumor(out_dir: Path) -> list[Path]:
    """Write Fig. 1(b) (CSV files, then PNG) into ``out_dir``; see :func:`build_tumor`."""
    return write_figure(build_tumor(), out_dir)
