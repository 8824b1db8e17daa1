"""Figures 3-5 of the paper: the fast-diffusion limits of sections 5.1 and 5.2.

No physics lives here: every number comes from :mod:`swellgrow.physics.limits`;
this module only loops over parameter values, collects the results in
:class:`~swellgrow.figures.output.Table` objects and describes the panels.

* Fig. 3 (fig:fgbar, ``G/mu* -> 0``): the driving stress against the swelling
  ratio, (a) for several ``chi`` at ``Delta mu_0 = 0`` with the maxima of
  eq:maxfg as markers, (b) for several ``eta`` at ``chi = 0.6``.
* Fig. 4 (fig:fig4, ``G/mu* -> 0``): (a) the critical conversion energy against
  ``chi``, (b) the critical solid fraction against ``chi`` for several ``eta``.
* Fig. 5 (fig:fig5, ``G/mu* = 4e-5``, incompressible, uniform state): (a) the
  equilibrium solid fraction against the pressure, (b) the homeostatic pressure,
  (c) ``phi_f / phi_c`` against ``eta``, (d) the growth rate against ``P_b/P_h``.

The parameter values are module-level data (:data:`FIG3_PARAMETERS`,
:data:`FIG4_PARAMETERS`, :data:`FIG5_PARAMETERS`), each with a ``provenance``
entry saying which values the paper names and which are our choices.  Points
where the physics reports an infeasible combination are skipped and listed in
the CSV header.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from swellgrow.errors import GrowthInfeasibleError, NoEquilibriumError
from swellgrow.figures.output import (
    Column,
    FigureData,
    Layer,
    Panel,
    Table,
    format_values,
    write_figure,
)
from swellgrow.physics.limits import (
    conversion_energy,
    dmu0_crit,
    fg_bar_zero,
    growth_rate,
    js_max,
    max_fg_mix,
    p_homeostatic,
    phi_crit,
    phi_eq,
    phi_free,
    pressure_eq,
)

__all__ = [
    "FIG3_PARAMETERS",
    "FIG4_PARAMETERS",
    "FIG5_PARAMETERS",
    "build_fig3",
    "build_fig4",
    "build_fig5",
    "fig3",
    "fig4",
    "fig5",
]

# ---------------------------------------------------------------------------
# parameter values, with provenance
# ---------------------------------------------------------------------------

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

FIG5_PARAMETERS: dict[str, Any] = {
    "provenance": (
        "named by the paper (section 5.2, fig:fig5 caption): G/mu* = 4e-5, perfect "
        "incompressibility (K/G -> inf), uniform state with infinitely fast diffusion, "
        "P_b >= 0 in (a), and only (chi, eta) with P_h > 0 in (d). The chi values, the "
        "(chi, eta) pairs, the ranges and the point counts are our representative choices."
    ),
    "g": 4e-5,
    "chi": (0.3, 0.45, 0.55, 0.6, 0.7),
    "Pb_over_G_range": (0.0, 2000.0),
    "n_Pb": 150,
    # eta: uniform from eta_range[0] to eta_fine_from, then finer up to eta_range[1],
    # where P_h drops steeply
    "eta_range": (-1.0, 0.99),
    "eta_fine_from": 0.9,
    "n_eta": 50,
    "n_eta_fine": 30,
    "chi_eta_d": ((0.55, 0.95), (0.6, 0.9), (0.6, 0.5), (0.45, 0.0)),
    "Pb_over_Ph_range": (0.0, 1.2),
    "n_ratio": 49,
    # extra geometric points (first, last, count) resolving the steep start of Gamma_bar
    "Pb_over_Ph_near_0": (1e-4, 0.02, 8),
}
"""Fig. 5: ``G/mu* = 4e-5``, incompressible; ``chi`` values, ranges and (d)'s pairs."""

# ---------------------------------------------------------------------------
# columns shared by several tables
# ---------------------------------------------------------------------------

_CHI = Column("chi", "Flory-Huggins interaction parameter", symbol=r"\chi")
_ETA = Column("eta", "conversion energy ratio Delta mu_0 / Delta mu_0^c (input)", symbol=r"\eta")
_DMU0 = Column(
    "dmu0_bar",
    "conversion energy Delta mu_0/mu* from eta (swellgrow.physics.limits.conversion_energy)",
    unit="dimensionless (units of mu*)",
    symbol=r"\Delta\bar{\mu}_0",
)
_JS = Column("Js", "swelling ratio J^s = 1/phi", symbol="J^s")
_PHI = Column("phi", "solid volume fraction phi = 1/J^s", symbol=r"\phi")
_FG = Column(
    "fg_bar",
    "growth driving stress f_g/mu*",
    unit="dimensionless (units of mu*)",
    symbol=r"\bar{f}_g",
)

_PHYSICS_ERRORS = (GrowthInfeasibleError, NoEquilibriumError)


def _attempt(table: Table, what: str, fn: Callable[..., float], *args: float) -> float | None:
    """``fn(*args)`` as a float, or ``None`` (recorded in ``table``) if infeasible."""
    try:
        value = float(fn(*args))
    except _PHYSICS_ERRORS as err:
        table.skip(what, err)
        return None
    if not math.isfinite(value):
        table.skip(what, f"non-finite result {value!r} of {fn.__name__}")
        return None
    return value


def _math_number(x: float) -> str:
    """``x`` as math text, e.g. ``4e-05`` as ``4 \\times 10^{-5}``."""
    text = f"{x:g}"
    if "e" not in text:
        return text
    mantissa, exponent = text.split("e")
    return rf"{mantissa} \times 10^{{{int(exponent)}}}"


def _js_grid(p: Mapping[str, Any]) -> np.ndarray:
    lo, hi = p["Js_minus_1_range"]
    return 1.0 + np.geomspace(lo, hi, int(p["n_Js"]))


def _trace_phi_eq(table: Table, chi: float, g: float, pb_lo: float, pb_hi: float, n: int) -> None:
    """Rows ``(chi, P_b/G, phi_eq)`` of the equilibrium curve for ``pb_lo <= P_b/G <= pb_hi``.

    The end points come from :func:`phi_eq`, the interior ones from the exact
    inverse :func:`pressure_eq` on a grid uniform in ``phi`` (two root solves per
    curve instead of ``n``).  If that parametrisation does not give pressures
    strictly increasing inside the range (no equilibrium at an end, or a jump of
    the stable branch), the curve is traced point by point with :func:`phi_eq`
    on a grid uniform in ``P_b/G`` instead, and the header says so.
    """
    what = f"chi = {chi:g}"
    try:
        ends = (phi_eq(pb_lo, chi, g), phi_eq(pb_hi, chi, g))
    except NoEquilibriumError:
        ends = None
    if ends is not None and n >= 2:
        phis = np.linspace(ends[0], ends[1], n)[1:-1]
        pbs = np.asarray(pressure_eq(phis, chi, g), dtype=float)
        inside = np.concatenate(([pb_lo], pbs, [pb_hi]))
        if np.all(np.isfinite(pbs)) and np.all(np.diff(inside) > 0):
            table.add_row(chi, pb_lo, ends[0])
            for pb, phi in zip(pbs, phis, strict=True):
                table.add_row(chi, pb, phi)
            table.add_row(chi, pb_hi, ends[1])
            return
    table.notes.append(f"{what}: traced point by point with phi_eq on a grid uniform in P_b/G")
    for pb in np.linspace(pb_lo, pb_hi, n):
        pb = float(pb)
        value = _attempt(table, f"{what}, P_b/G = {pb:g}", phi_eq, pb, chi, g)
        if value is not None:
            table.add_row(chi, pb, value)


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
        columns=(_CHI, _JS, _PHI, _FG),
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
            _CHI,
            Column("Js_max", "swelling ratio J^s_max maximising f_g^mix", symbol="J^s_{max}"),
            Column(
                "fg_bar_max",
                "maximum of f_g/mu* = Delta mu_0/mu* + max f_g^mix/mu*",
                unit="dimensionless (units of mu*)",
            ),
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
        columns=(_ETA, _DMU0, _JS, _PHI, _FG),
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
            _CHI,
            Column(
                "dmu0c_bar",
                "critical conversion energy Delta mu_0^c/mu* (growth impossible below it)",
                unit="dimensionless (units of mu*)",
            ),
        ),
        parameters=("G/mu* -> 0 (limit)", grid),
        equations=("eq:maxcost", "eq:maxfg"),
        provenance=provenance,
    )
    for chi in chis:
        chi = float(chi)
        value = _attempt(a, f"chi = {chi:g}", dmu0_crit, chi, g)
        if value is not None:
            a.add_row(chi, value)

    b = Table(
        stem="fig4b",
        figure="fig4",
        panel="b",
        title="critical solid volume fraction phi_c (f_g(phi_c) = 0) against chi in the limit "
        "G/mu* -> 0, for several conversion energy ratios eta",
        columns=(
            _ETA,
            _CHI,
            _DMU0,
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
            value = _attempt(b, f"eta = {eta_v:g}, chi = {chi:g}", phi_crit, chi, dmu0, g)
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


# ---------------------------------------------------------------------------
# Fig. 5
# ---------------------------------------------------------------------------


def build_fig5(params: Mapping[str, Any] = FIG5_PARAMETERS) -> FigureData:
    """Compute Fig. 5 (uniform swelling-growth, ``G/mu* = 4e-5``, incompressible).

    Parameters
    ----------
    params
        Parameter values, by default :data:`FIG5_PARAMETERS`.

    Returns
    -------
    FigureData
        Panels (a)-(d); tables ``fig5a`` to ``fig5d``.
    """
    p = params
    g = float(p["g"])
    chis = tuple(float(c) for c in p["chi"])
    base = (f"G/mu* = {g:g}", "K/G -> inf (perfectly incompressible)")
    provenance = p["provenance"]
    eta_lo, eta_hi = p["eta_range"]
    eta_mid = float(p["eta_fine_from"])
    n_eta, n_fine = int(p["n_eta"]), int(p["n_eta_fine"])
    etas = np.concatenate(
        (np.linspace(eta_lo, eta_mid, n_eta, endpoint=False), np.linspace(eta_mid, eta_hi, n_fine))
    )
    eta_grid = (
        f"eta uniform from {eta_lo:g} to {eta_mid:g} ({n_eta} points), then uniform from "
        f"{eta_mid:g} to {eta_hi:g} ({n_fine} points)"
    )
    eta_note = (
        "eta converts to Delta mu_0 with the exact Delta mu_0^c at this G/mu* (eq:exact_uniform)"
    )

    # (a) equilibrium solid fraction against pressure
    pb_lo, pb_hi = p["Pb_over_G_range"]
    a = Table(
        stem="fig5a",
        figure="fig5",
        panel="a",
        title="equilibrium solid volume fraction phi_eq against the applied pressure P_b/G, "
        "uniform state, infinitely fast diffusion, perfect incompressibility",
        columns=(
            _CHI,
            Column(
                "Pb_over_G",
                "applied pressure P_b/G",
                unit="dimensionless (units of G)",
                symbol=r"\bar{P}_b",
            ),
            Column("phi_eq", "equilibrium solid volume fraction phi_eq", symbol=r"\phi_{eq}"),
        ),
        parameters=(
            *base,
            f"chi = {format_values(chis)}",
            f"P_b/G from {pb_lo:g} to {pb_hi:g}, {int(p['n_Pb'])} points per curve: the end "
            "points solve eq:eqb_sol_incomp for phi_eq (physics.limits.phi_eq), the interior "
            "points are uniform in phi between them with P_b/G from the exact inverse "
            "relation (physics.limits.pressure_eq)",
        ),
        equations=("eq:eqb_sol_incomp",),
        provenance=provenance,
    )
    for chi in chis:
        _trace_phi_eq(a, chi, g, float(pb_lo), float(pb_hi), int(p["n_Pb"]))

    # (b) homeostatic pressure and (c) phi_f / phi_c against eta
    ph_col = Column(
        "Ph_over_G",
        "homeostatic pressure P_h/G",
        unit="dimensionless (units of G)",
        symbol=r"\bar{P}_h",
    )
    b = Table(
        stem="fig5b",
        figure="fig5",
        panel="b",
        title="homeostatic pressure P_h/G against the conversion energy ratio eta, uniform "
        "state, infinitely fast diffusion, perfect incompressibility",
        columns=(_CHI, _ETA, _DMU0, ph_col),
        parameters=(*base, f"chi = {format_values(chis)}", eta_grid, eta_note),
        equations=("eq:Th_sol", "eq:eqb_sol_incomp", "eq:exact_uniform", "eq:exact_fg"),
        provenance=provenance,
    )
    c = Table(
        stem="fig5c",
        figure="fig5",
        panel="c",
        title="ratio phi_f/phi_c of the free to the critical solid volume fraction against "
        "eta (P_h > 0 where it is below 1), uniform state, perfect incompressibility",
        columns=(
            _CHI,
            _ETA,
            _DMU0,
            Column("phi_f", "free solid volume fraction phi_f = phi_eq(P_b = 0)"),
            Column("phi_c", "critical solid volume fraction phi_c (exact at this G/mu*)"),
            Column("phi_f_over_phi_c", "ratio phi_f/phi_c", symbol=r"\phi_f/\phi_c"),
        ),
        parameters=b.parameters,
        equations=("eq:free_phi", "eq:eqb_sol_incomp", "eq:exact_uniform", "eq:exact_fg"),
        provenance=provenance,
    )
    for chi in chis:
        pf = _attempt(c, f"all points of chi = {chi:g}", phi_free, chi, g)
        for eta in etas:
            dmu0, eta_v = conversion_energy(chi, g, eta=float(eta))
            what = f"chi = {chi:g}, eta = {eta_v:g}"
            ph = _attempt(b, what, p_homeostatic, chi, dmu0, g)
            if ph is not None:
                b.add_row(chi, eta_v, dmu0, ph)
            if pf is not None:
                pc = _attempt(c, what, phi_crit, chi, dmu0, g)
                if pc is not None:
                    c.add_row(chi, eta_v, dmu0, pf, pc, pf / pc)

    # (d) growth rate against P_b / P_h
    r_lo, r_hi = p["Pb_over_Ph_range"]
    z_lo, z_hi, n_z = p["Pb_over_Ph_near_0"]
    ratios = np.union1d(
        np.linspace(r_lo, r_hi, int(p["n_ratio"])), np.geomspace(z_lo, z_hi, int(n_z))
    )
    pairs = tuple((float(ch), float(et)) for ch, et in p["chi_eta_d"])
    d = Table(
        stem="fig5d",
        figure="fig5",
        panel="d",
        title="dimensionless volumetric growth rate Gamma_bar against P_b/P_h, uniform state, "
        "infinitely fast diffusion, perfect incompressibility, f_g^* = f_g(phi_f)",
        columns=(
            _CHI,
            _ETA,
            _DMU0,
            ph_col,
            Column("Pb_over_Ph", "applied over homeostatic pressure P_b/P_h"),
            Column("Pb_over_G", "applied pressure P_b/G", unit="dimensionless (units of G)"),
            Column("Gamma_bar", "dimensionless volumetric growth rate Gamma_bar"),
        ),
        parameters=(
            *base,
            "(chi, eta) = " + "; ".join(f"({ch:g}, {et:g})" for ch, et in pairs),
            f"P_b/P_h uniform from {r_lo:g} to {r_hi:g} ({int(p['n_ratio'])} points), plus "
            f"{int(n_z)} geometric points from {z_lo:g} to {z_hi:g}",
            eta_note,
        ),
        equations=(
            "eq:gammabar_dimlss",
            "eq:exact_fg",
            "eq:eqb_sol_incomp",
            "eq:Th_sol",
            "eq:free_phi",
        ),
        provenance=provenance,
    )
    for chi, eta in pairs:
        what = f"curve chi = {chi:g}, eta = {eta:g}"
        dmu0, eta_v = conversion_energy(chi, g, eta=eta)
        ph = _attempt(d, what, p_homeostatic, chi, dmu0, g)
        if ph is None:
            continue
        if not ph > 0:
            d.skip(what, f"P_h/G = {ph:.6g} <= 0, so P_b/P_h does not order the pressures")
            continue
        for ratio in ratios:
            ratio = float(ratio)
            pb = ratio * ph
            gamma = _attempt(
                d,
                f"chi = {chi:g}, eta = {eta:g}, P_b/P_h = {ratio:g}",
                growth_rate,
                pb,
                chi,
                dmu0,
                g,
            )
            if gamma is not None:
                d.add_row(chi, eta_v, dmu0, ph, ratio, pb, gamma)

    return FigureData(
        name="fig5",
        title=rf"Uniform swelling-growth, $G/\mu^* = {_math_number(g)}$, incompressible",
        panels=(
            Panel(
                tag="a",
                layers=(Layer(a, x="Pb_over_G", y="phi_eq", group_by=("chi",)),),
                xlabel=r"applied pressure $\bar{P}_b = P_b/G$",
                ylabel=r"equilibrium solid fraction $\phi_{eq}$",
                xlim=(float(pb_lo), float(pb_hi)),
            ),
            Panel(
                tag="b",
                layers=(Layer(b, x="eta", y="Ph_over_G", group_by=("chi",)),),
                xlabel=r"conversion energy ratio $\eta$",
                ylabel=r"homeostatic pressure $\bar{P}_h = P_h/G$",
                yscale="symlog",
                linthresh=10.0,
                xlim=(float(eta_lo), float(eta_hi)),
            ),
            Panel(
                tag="c",
                layers=(Layer(c, x="eta", y="phi_f_over_phi_c", group_by=("chi",)),),
                xlabel=r"conversion energy ratio $\eta$",
                ylabel=r"$\phi_f/\phi_c$",
                xlim=(float(eta_lo), float(eta_hi)),
            ),
            Panel(
                tag="d",
                layers=(Layer(d, x="Pb_over_Ph", y="Gamma_bar", group_by=("chi", "eta")),),
                xlabel=r"$P_b/P_h$",
                ylabel=r"growth rate $\bar{\Gamma}$",
                xlim=(float(r_lo), float(r_hi)),
            ),
        ),
    )


# ---------------------------------------------------------------------------
# writers used by the registry
# ---------------------------------------------------------------------------


def fig3(out_dir: Path) -> list[Path]:
    """Write Fig. 3 (CSV files, then PNG) into ``out_dir``; see :func:`build_fig3`."""
    return write_figure(build_fig3(), out_dir)


def fig4(out_dir: Path) -> list[Path]:
    """Write Fig. 4 (CSV files, then PNG) into ``out_dir``; see :func:`build_fig4`."""
    return write_figure(build_fig4(), out_dir)


def fig5(out_dir: Path) -> list[Path]:
    """Write Fig. 5 (CSV files, then PNG) into ``out_dir``; see :func:`build_fig5`."""
    return write_figure(build_fig5(), out_dir)
