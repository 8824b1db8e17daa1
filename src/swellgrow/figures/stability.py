"""The stability map of the spherical solution (issue 15): onset time and critical degree.

No physics lives here: every point is one run of the spherical model with a
``[stability]`` table (:class:`swellgrow.scenario.schema.StabilitySpec`), which reports the
least stability margin over the sampled degrees ``l`` at every output time, the event
``instability_time`` (the first zero crossing of a margin, interpolated linearly between
output times) and the degree ``instability_mode`` that crosses first
(:mod:`swellgrow.numerics.spherical_stability`: frozen growth, drained by default).  This
module chooses the parameter grids, collects the events in
:class:`~swellgrow.figures.output.Table` objects and describes the panels.

The map sweeps one parameter at a time around tumor case A (free growth with the
parameters of Table 2, parameter set ``tumor``): ``tau_g/tau_d`` (10 to 1e4), ``eta``, a
constant pressure ``P_b/P_h`` and the capsule's ``G_c/G`` (the capsule of case C, Table 4);
the biofilms of Table 3 (parameter set ``biofilm``) in a neo-Hookean medium of ``G_c/G``;
and the tumor cases A-D of Table 4 over 20 days.  A capsule enters the stability analysis
only through its pressure, as a follower load on the body's surface: the capsule's own
stiffness against a non-spherical mode is left out, so a confined state reported unstable
may be stabilised by the capsule (docs/stability.md).

The default build is affordable (a modest mesh, a logarithmic sampling of ``l``); with
``finer_check`` it also runs tumor case A on a finer mesh, denser degrees and denser output
times, and states in the CSV headers how far ``t_c`` moved.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from swellgrow import parameters as parameter_sets
from swellgrow.errors import ParameterError
from swellgrow.figures.builders import time_table
from swellgrow.figures.output import SOLVER_ERRORS, Column, FigureData, Layer, Panel, Table
from swellgrow.figures.tumor import SECONDS_PER_DAY, tumor_groups, tumor_scenario
from swellgrow.models.spherical import STABILITY_COLUMNS, SphericalResult
from swellgrow.physics.groups import groups_from_values
from swellgrow.scenario.load import parse_scenario
from swellgrow.solve import solve

__all__ = ["STABILITY_PARAMETERS", "build_stability", "onset_of", "trusted_crossing"]

SECONDS_PER_HOUR = 3600.0

STABILITY_PARAMETERS: dict[str, Any] = {
    "provenance": (
        "tumor: parameter set 'tumor' (Table 2 Table:tumor_matparms, Table 4 "
        "table:dimensions, subsec:tumorresults), converted with "
        "swellgrow.physics.groups.groups_from_values as for swellgrow reproduce tumor; "
        "biofilm: parameter set 'biofilm' (Table 3 table:biofilm, section 5.7) with K -> inf "
        "and infinitely fast diffusion, as for swellgrow reproduce fig11. The sweeps around "
        "tumor case A, the capsule of case C for the G_c/G sweep, the end times, the output "
        "times, the mesh and the sampled degrees are our choices"
    ),
    "tau_g_over_tau_d": (10.0, 31.6, 100.0, 316.0, 1000.0, 3160.0, 1e4),
    "eta": (0.0, 0.5, 0.8, 0.9, 0.95),
    "Pb_over_Ph": (0.0, 0.25, 0.5, 0.75),
    "Gc_over_G": (1.0, 10.0, 100.0, 250.0, 1000.0),
    "shell_case": "C",
    "biofilm_Gc_over_G": (0.1, 1.0, 10.0, 100.0, 1000.0),
    "biofilm_t_end_h": 20.0,
    "cases": ("A", "B", "C", "D"),
    "case_t_end_days": 20.0,
    "t_end": 12.0,
    "dt": 0.25,
    "n_cells": 60,
    "grading": 300.0,
    "ell_max": 600,
    "per_decade": 8,
    "drained": True,
    "finer_check": True,
}
"""The map's grids, end times (``tau_g``), output step ``dt`` (``tau_g``) and resolution."""


def onset_of(res: SphericalResult) -> dict[str, float] | None:
    """What a ``[stability]`` run says about its onset, or ``None`` (stable throughout).

    ``t_c`` (``tau_g``), ``ell_c``, the current radius ``r_s``, the surface hoop elastic
    stretch ``r/(R Js^(1/3) lt^g)`` of the outer cell (both interpolated to ``t_c``) and the
    largest ``|P_b|/G`` up to the first output time at or after ``t_c``.
    """
    t_c, ell_c = res.events.get("instability_time"), res.events.get("instability_mode")
    if t_c is None:
        return None
    pr = res.profiles
    r_s = float(np.interp(t_c, res.t, pr["r"][:, -1]))
    lt_g = np.cbrt(pr["Jg"][:, -1] / (1.0 + pr["anisotropy"][:, -1]))
    hoop = pr["r"][:, -1] / (res.R[-1] * np.cbrt(pr["Js"][:, -1]) * lt_g)
    return dict(
        t_c=float(t_c),
        ell_c=float(ell_c),
        r_s=r_s,
        hoop=float(np.interp(t_c, res.t, hoop)),
        # the largest pressure up to the first output after t_c: a margin that dives
        # between two outputs puts the interpolated t_c early, and the load there low
        pressure=float(np.max(np.abs(res.pressure[: int(np.searchsorted(res.t, t_c)) + 1]))),
    )


def trusted_crossing(res: SphericalResult, limit: float) -> float | None:
    """The first time the least margin turns negative between outputs with ``|P_b| <= limit``.

    Linear interpolation of ``stability_margin`` in that interval; ``None`` if there is
    none (a run whose margins turn negative only under a larger load, see the caution).
    """
    m, p = res.stability_margin, np.abs(res.pressure)
    for i in range(1, res.t.size):
        if m[i] <= 0.0 < m[i - 1] and max(p[i - 1], p[i]) <= limit:
            return float(res.t[i - 1] + (res.t[i] - res.t[i - 1]) * m[i - 1] / (m[i - 1] - m[i]))
    if res.t.size and m[0] <= 0.0 and p[0] <= limit:
        return float(res.t[0])
    return None


def _verdict(
    o: dict[str, float] | None, tau_day: float, days: float, trusted: float | None = None
) -> str:
    """One line on a tumor case: stable, unstable, or an onset under a suspect load."""
    if o is None:
        return f"no margin crossed zero over the {days:g} days"
    line = (
        f"a margin crosses zero at t = {o['t_c'] * tau_day:.3g} day (t_c = {o['t_c']:.4g} "
        f"tau_g, l_c = {o['ell_c']:g}, surface hoop elastic stretch {o['hoop']:.3g}, |P_b| <= "
        f"{o['pressure']:.3g} G)"
    )
    if abs(o["pressure"]) <= PRESSURE_LIMIT:
        return line + ": the spherical state loses stability"
    line += ": under this load the crossing is not trustworthy (see the caution)"
    if trusted is None:
        return line + f"; no crossing at |P_b| <= {PRESSURE_LIMIT:g} G"
    return (
        line + f"; the least margin first turns negative at |P_b| <= {PRESSURE_LIMIT:g} G at "
        f"t = {trusted * tau_day:.3g} day ({trusted:.4g} tau_g)"
    )


def _times(t_end: float, dt: float) -> list[float]:
    n = max(2, int(math.ceil(t_end / dt - 1e-9)) + 1)
    return [float(t) for t in np.linspace(0.0, t_end, n)]


def _stability_table(p: Mapping[str, Any]) -> dict[str, Any]:
    return {
        "ell_max": int(p["ell_max"]),
        "per_decade": int(p["per_decade"]),
        "drained": bool(p["drained"]),
    }


def _run(data: dict[str, Any], p: Mapping[str, Any]) -> tuple[SphericalResult | None, str]:
    """One run with ``[stability]``; a failed run still reports an onset found before it."""
    data = dict(data, stability=_stability_table(p))
    try:
        return solve(parse_scenario(data)), ""
    except SOLVER_ERRORS as err:
        partial = getattr(err, "partial", None)
        t_last = partial.t[-1] if partial is not None and partial.t.size else math.nan
        note = f"{type(err).__name__} after t_bar = {t_last:g}: {err}"
        if partial is not None and partial.t.size >= 2:
            return partial, note
        return None, note


ONSET_COLUMNS = (
    Column(
        "t_c",
        "onset time: first zero crossing of a stability margin",
        "dimensionless (units of tau_g)",
        r"t_c",
    ),
    Column("ell_c", "degree l of the first mode to lose stability", symbol=r"\ell_c"),
    Column(
        "wavelength",
        "its wavelength 2 pi r_s/l_c on the current surface",
        "dimensionless (units of R0)",
    ),
    Column(
        "hoop_stretch",
        "surface hoop elastic stretch r/(R Js^(1/3) lt^g) at t_c (Biot, equibiaxial: 0.666)",
    ),
    Column(
        "Pb_at_t_c",
        "largest applied pressure |P_b|/G up to the first output time at or after t_c",
        "dimensionless (units of G)",
    ),
)

#: The header note on loaded states.  The discrete operator used to lose the
#: follower-pressure invariance of a homogeneous incompressible sphere (spurious short-wave
#: instability by 30 G); since the mean pressure's geometric stiffness is integrated exactly
#: (numerics.spherical_stability) it keeps it to round-off, checked up to 1e4 G, so only
#: loads beyond that are flagged (none of the map's: the biofilm's medium reaches 2.4e3 G).
PRESSURE_LIMIT = 1e4
PRESSURE_CAVEAT = (
    f"caution: an onset with Pb_at_t_c above {PRESSURE_LIMIT:g} G is beyond the loads at which "
    "the stability operator's follower-pressure invariance was checked (docs/stability.md); "
    "at every load, a capsule enters the analysis through its pressure only (a follower "
    "load), its own stiffness against non-spherical modes is left out"
)


def _onset_table(
    stem: str,
    panel: str,
    x: Column,
    title: str,
    base: Sequence[str],
    p: Mapping[str, Any],
    extra: Sequence[Column] = (),
) -> Table:
    return Table(
        stem=stem,
        figure="stability",
        panel=panel,
        title=title,
        columns=(x, *extra, *ONSET_COLUMNS),
        parameters=tuple(base),
        equations=EQUATIONS,
        provenance=p["provenance"],
        notes=[
            "one spherical run per row with [stability] (swellgrow.models.spherical): t_c is "
            "its event instability_time, ell_c its instability_mode",
            "a parameter value without a row is listed below as skipped (stable up to its end "
            "time, or the run failed)",
        ],
    )


def _add_onset(
    table: Table,
    what: str,
    x: Sequence[float],
    res: SphericalResult | None,
    note: str,
    t_end: float,
    ell_max: int,
) -> dict[str, float] | None:
    if res is None:
        table.skip(what, note)
        return None
    o = onset_of(res)
    if o is None:
        reason = f"stable up to t_bar = {res.t[-1]:g}" + (f" ({note})" if note else "")
        if res.t[-1] < t_end:
            reason += f", short of the end time {t_end:g}"
        table.skip(what, reason)
        return None
    table.add_row(
        *x, o["t_c"], o["ell_c"], 2 * math.pi * o["r_s"] / o["ell_c"], o["hoop"], o["pressure"]
    )
    if abs(o["pressure"]) > PRESSURE_LIMIT and PRESSURE_CAVEAT not in table.notes:
        table.notes.append(PRESSURE_CAVEAT)
    if o["ell_c"] >= ell_max:
        table.notes.append(f"{what}: l_c is the largest degree sampled: t_c is an upper bound")
    if note:
        table.notes.append(f"{what}: {note} (the onset came before the failure)")
    return o


EQUATIONS = (
    "eq:Fsph",
    "eq:spher_eqb",
    "eq:reacdiff_spherical",
    "eq:mu_spec",
    "eq:cauchy_stress_spec",
)


def build_stability(params: Mapping[str, Any] = STABILITY_PARAMETERS) -> FigureData:
    """Compute the stability map (onset time and critical degree of the spherical state).

    Parameters
    ----------
    params
        Parameter values, by default :data:`STABILITY_PARAMETERS`; smaller grids give a
        quick map (the tests use one).

    Returns
    -------
    FigureData
        Panels (a) ``tau_g/tau_d``, (b) ``eta``, (c) ``P_b/P_h``, (d) capsule ``G_c/G``,
        (e) tumor cases A-D against days, (f) biofilms against ``G_c/G``; tables
        ``stability_tau``, ``stability_eta``, ``stability_pressure``, ``stability_shell``,
        ``stability_cases_margin``, ``stability_cases``, ``stability_biofilm``.
    """
    p = params
    if float(p["dt"]) <= 0 or float(p["t_end"]) <= 0:
        raise ParameterError("stability map: t_end and dt must be > 0")
    ps, grp = tumor_groups("tumor")
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    nc, gr, ell_max = int(p["n_cells"]), float(p["grading"]), int(p["ell_max"])
    t_out = _times(float(p["t_end"]), float(p["dt"]))
    kind = "drained" if p["drained"] else "undrained"
    resolution = (
        f"resolution: {nc} cells (centre/surface size ratio {gr:g}), degrees l = 2..6 then "
        f"{int(p['per_decade'])} per decade up to {ell_max} ([stability] modes = 'auto'), "
        f"output every {float(p['dt']):g} tau_g; {kind} response, growth frozen"
    )
    base = (
        f"tumor case A (free growth), parameter set {ps.name!r}: chi = {grp.chi:g}, G/mu* = "
        f"{grp.G_over_mustar:.6g}, K/G = {grp.K_over_G:g}, eta = {grp.eta:.6g}, tau_g/tau_d = "
        f"{grp.tau_g_over_tau_d:.6g}, tau_g = {tau_day:.6g} day, unless the row's value "
        "replaces one of them",
        resolution,
    )
    material = {"chi": grp.chi, "G_over_mustar": grp.G_over_mustar, "K_over_G": grp.K_over_G}
    tumor_mat = {**material, "dmu0_bar": grp.dmu0_bar}

    def free(
        mat: Mapping[str, Any], tau: float, loading: Mapping[str, Any] | None = None
    ) -> dict[str, Any]:
        d = {
            "model": "spherical",
            "material": dict(mat),
            "diffusion": {"tau_g_over_tau_d": tau},
            "time": time_table(t_out),
            "mesh": {"n_cells": nc, "grading": gr},
        }
        if loading:
            d["loading"] = dict(loading)
        return d

    t_end = float(p["t_end"])
    tau_col = Column(
        "tau_g_over_tau_d", "growth over diffusion time, tau_g/tau_d", symbol=r"\tau_g/\tau_d"
    )
    eta_col = Column("eta", "conversion energy ratio Delta mu_0/Delta mu_0^c", symbol=r"\eta")
    pb_col = Column(
        "Pb_over_Ph", "constant pressure over the homeostatic one, P_b/P_h", symbol="P_b/P_h"
    )
    gc_col = Column(
        "Gc_over_G", "capsule (medium) shear modulus over the body's, G_c/G", symbol="G_c/G"
    )
    days = Column("t_c_days", "onset time in days (t_c tau_g)", unit="day")

    sweeps = []
    t_tau = _onset_table(
        "stability_tau",
        "a",
        tau_col,
        "onset of instability against tau_g/tau_d, tumor case A material, free growth",
        base,
        p,
        (days,),
    )
    for tau in p["tau_g_over_tau_d"]:
        res, note = _run(free(tumor_mat, float(tau)), p)
        o = onset_of(res) if res is not None else None
        x = (float(tau), o["t_c"] * tau_day if o else 0.0)
        _add_onset(t_tau, f"tau_g/tau_d = {tau:g}", x, res, note, t_end, ell_max)
    sweeps.append((t_tau, tau_col, "log", r"$\tau_g/\tau_d$"))

    t_eta = _onset_table(
        "stability_eta",
        "b",
        eta_col,
        "onset of instability against eta, tumor case A otherwise, free growth",
        base,
        p,
    )
    for eta in p["eta"]:
        res, note = _run(free({**material, "eta": float(eta)}, grp.tau_g_over_tau_d), p)
        _add_onset(t_eta, f"eta = {eta:g}", (float(eta),), res, note, t_end, ell_max)
    sweeps.append((t_eta, eta_col, "linear", r"$\eta$"))

    t_pb = _onset_table(
        "stability_pressure",
        "c",
        pb_col,
        "onset of instability against a constant pressure P_b/P_h, tumor case A otherwise",
        base,
        p,
    )
    for pb in p["Pb_over_Ph"]:
        loading = {"pressure_over_Ph": float(pb)} if pb else None
        res, note = _run(free(tumor_mat, grp.tau_g_over_tau_d, loading), p)
        _add_onset(t_pb, f"P_b/P_h = {pb:g}", (float(pb),), res, note, t_end, ell_max)
    sweeps.append((t_pb, pb_col, "linear", r"$P_b/P_h$"))

    case = ps.cases[p["shell_case"]]
    shell = {
        "B_over_A": float(case["B_over_A"]),
        "n": ps["n"],
        "Jc_over_J0": float(case["Jc_over_J0"]),
    }
    t_gc = _onset_table(
        "stability_shell",
        "d",
        gc_col,
        f"onset of instability against the capsule's G_c/G (capsule of case {p['shell_case']}: "
        f"B/A = {shell['B_over_A']:g}, n = {shell['n']:g}, J_c/J0 = {shell['Jc_over_J0']:g}, "
        "no burst), tumor material",
        base,
        p,
    )
    t_gc.notes.append(
        "the capsule enters the stability analysis through its pressure only (a follower load): "
        "its own stiffness against non-spherical modes is left out"
    )
    for gc in p["Gc_over_G"]:
        res, note = _run(
            free(tumor_mat, grp.tau_g_over_tau_d, {"shell": {**shell, "Gc_over_G": float(gc)}}), p
        )
        _add_onset(t_gc, f"G_c/G = {gc:g}", (float(gc),), res, note, t_end, ell_max)
    sweeps.append((t_gc, gc_col, "log", r"capsule $G_c/G$"))

    # tumor cases A-D over their own 20 days
    case_days = float(p["case_t_end_days"])
    c_out = _times(case_days / tau_day, float(p["dt"]))
    idx = Column("case", "tumor case, 1 to 4 for A to D")
    tday = Column("t_days", "time", unit="day")
    margin_rel = Column("margin_rel", "least stability margin over l, over its value at t = 0")
    margin = Column(
        "stability_margin", STABILITY_COLUMNS["stability_margin"], "dimensionless (units of G/R0^2)"
    )
    lmode = Column("critical_mode", STABILITY_COLUMNS["critical_mode"])
    cases_base = (
        f"tumor cases of Table 4 with the parameter set {ps.name!r} (as swellgrow reproduce "
        f"tumor): tau_g = {tau_day:.6g} day, {case_days:g} days",
        resolution,
    )
    t_margin = Table(
        stem="stability_cases_margin",
        figure="stability",
        panel="e",
        title="least stability margin over the degrees l against time in days, tumor cases A-D",
        columns=(idx, tday, margin_rel, margin, lmode),
        parameters=cases_base,
        equations=EQUATIONS,
        provenance=p["provenance"],
        notes=["margin_rel < 0: the spherical state is unstable against the mode critical_mode"],
    )
    t_cases = _onset_table(
        "stability_cases",
        "e",
        idx,
        "onset of instability of the tumor cases A-D (Table 4)",
        cases_base,
        p,
        (
            Column("t_c_days", "onset time in days", unit="day"),
            Column("zero", "the margin at the onset, 0 by definition"),
        ),
    )
    found: dict[str, dict[str, float] | None] = {}
    trusted: dict[str, float | None] = {}
    for k, name in enumerate(p["cases"], start=1):
        data = tumor_scenario(name, c_out, n_cells=nc, grading=gr)
        res, note = _run(data, p)
        o = onset_of(res) if res is not None else None
        found[name] = o
        trusted[name] = None if res is None else trusted_crossing(res, PRESSURE_LIMIT)
        if res is not None:
            m0 = res.stability_margin[0]
            for i in range(res.t.size):
                mi = res.stability_margin[i]
                if math.isfinite(mi):
                    t_margin.add_row(k, res.t[i] * tau_day, mi / m0, mi, res.critical_mode[i])
        x = (float(k), o["t_c"] * tau_day if o else 0.0, 0.0)
        _add_onset(t_cases, f"case {name}", x, res, note, c_out[-1], ell_max)
    for name, o in found.items():
        t_cases.notes.append(f"case {name}: {_verdict(o, tau_day, case_days, trusted[name])}")

    # biofilms in a neo-Hookean medium (Table 3): fast diffusion, incompressible
    bs = parameter_sets.load("biofilm")
    bg = groups_from_values(bs.values(), K=math.inf)
    tau_h = float(bg.tau_g) / SECONDS_PER_HOUR
    b_out = _times(float(p["biofilm_t_end_h"]) / tau_h, float(p["dt"]))
    b_mat = {
        "chi": bg.chi,
        "G_over_mustar": bg.G_over_mustar,
        "K_over_G": "inf",
        "dmu0_bar": bg.dmu0_bar,
    }
    t_bio = Table(
        stem="stability_biofilm",
        figure="stability",
        panel="f",
        title="least stability margin over the run and the degrees, biofilms (Table 3) in a "
        "neo-Hookean medium of G_c/G",
        columns=(
            gc_col,
            Column(
                "min_margin",
                "least stability margin over all output times and degrees",
                "dimensionless (units of G/R0^2)",
            ),
            lmode,
            Column("t_at_min", "time of that least margin", "dimensionless (units of tau_g)"),
        ),
        parameters=(
            f"parameter set {bs.name!r}: chi = {bg.chi:g}, G/mu* = {bg.G_over_mustar:.6g}, "
            f"Delta mu_0/mu* = {bg.dmu0_bar:.6g} (eta = {bg.eta:.4g}), K/G -> inf, tau_g/tau_d "
            f"-> inf, medium n = {bs['n']:g}, B/A = {bs['B_over_A']:g}, J_c/J0 = 1, "
            f"{float(p['biofilm_t_end_h']):g} h (tau_g = {tau_h:.4g} h)",
            resolution,
        ),
        equations=EQUATIONS,
        provenance=p["provenance"],
        notes=[
            "fast diffusion: growth is uniform and the body's state homogeneous and hydrostatic "
            "under the medium's pressure (a follower load); such a state keeps the margins of "
            "the unloaded sphere, in the exact problem and, to round-off, in the discrete one",
            PRESSURE_CAVEAT,
        ],
    )
    for gc in p["biofilm_Gc_over_G"]:
        shell_b = {"Gc_over_G": float(gc), "B_over_A": "inf", "n": bs["n"], "Jc_over_J0": 1.0}
        data = {
            "model": "spherical",
            "material": b_mat,
            "diffusion": {"tau_g_over_tau_d": "inf"},
            "loading": {"shell": shell_b},
            "time": time_table(b_out),
            "mesh": {"n_cells": nc, "grading": gr},
        }
        res, note = _run(data, p)
        if res is None:
            t_bio.skip(f"G_c/G = {gc:g}", note)
            continue
        i = int(np.nanargmin(res.stability_margin))
        t_bio.add_row(float(gc), res.stability_margin[i], res.critical_mode[i], res.t[i])
        if res.events.get("instability_time") is not None:
            t_bio.notes.append(
                f"G_c/G = {gc:g}: unstable from t = {res.events['instability_time']:.4g} tau_g"
            )
        if note:
            t_bio.notes.append(f"G_c/G = {gc:g}: {note}")

    if p["finer_check"]:
        _finer_check(p, found.get("A"), tau_day, c_out, (t_tau, t_eta, t_pb, t_gc, t_cases))

    panels = []
    for (table, col, scale, xlabel), tag in zip(sweeps, "abcd", strict=True):
        panels.append(
            Panel(
                tag=tag,
                layers=(
                    Layer(table, x=col.name, y="t_c", label=r"onset $t_c$", distinct=True),
                    Layer(
                        table,
                        x=col.name,
                        y="ell_c",
                        label=r"critical $\ell_c$ (right)",
                        distinct=True,
                        axis="right",
                    ),
                ),
                xlabel=xlabel,
                ylabel=r"onset time $t_c/\tau_g$",
                xscale=scale,
                ylabel_right=r"critical degree $\ell_c$",
                yscale_right="log",
            )
        )
    letters = "ABCD"
    panels.append(
        Panel(
            tag="e",
            layers=(
                Layer(
                    t_margin,
                    x="t_days",
                    y="margin_rel",
                    group_by=("case",),
                    legend=lambda key: f"case {letters[int(key[0]) - 1]}",
                ),
                Layer(t_cases, x="t_c_days", y="zero", style="points", label="onset"),
            ),
            xlabel=r"time $t$ [day]",
            ylabel="least margin / its value at $t = 0$",
            yscale="symlog",
            linthresh=1.0,
        )
    )
    panels.append(
        Panel(
            tag="f",
            layers=(
                Layer(
                    t_bio, x="Gc_over_G", y="min_margin", distinct=True, label="biofilm (Table 3)"
                ),
            ),
            xlabel=r"medium $G_c/G$",
            ylabel=r"least margin [$G/R_0^2$]",
            xscale="log",
            yscale="symlog",
            linthresh=10.0,
        )
    )
    return FigureData(
        name="stability",
        title="Linear stability of the spherical state: onset t_c and critical degree l_c",
        panels=tuple(panels),
        ncols=3,
    )


def _finer_check(p, coarse, tau_day, c_out, tables) -> None:
    """Tumor case A at twice the cells, three times the degrees per decade, half the step."""
    fine = dict(
        p,
        n_cells=2 * int(p["n_cells"]),
        per_decade=3 * int(p["per_decade"]),
        ell_max=2 * int(p["ell_max"]),
    )
    t_end = c_out[-1] if coarse is None else min(c_out[-1], coarse["t_c"] + 1.0)
    out = _times(t_end, float(p["dt"]) / 2)
    res, note = _run(
        tumor_scenario("A", out, n_cells=fine["n_cells"], grading=float(p["grading"])), fine
    )
    o = onset_of(res) if res is not None else None
    what = (
        f"finer check (tumor case A, {fine['n_cells']} cells, {fine['per_decade']} degrees per "
        f"decade up to {fine['ell_max']}, output every {float(p['dt']) / 2:g} tau_g): "
    )
    if o is None or coarse is None:
        line = (
            what
            + ("no onset" if o is None else f"t_c = {o['t_c']:.5g} tau_g")
            + ("" if coarse else "; the default resolution found none")
            + (f" ({note})" if note else "")
        )
    else:
        shift = o["t_c"] - coarse["t_c"]
        line = (
            what
            + f"t_c = {o['t_c']:.5g} tau_g ({o['t_c'] * tau_day:.4g} day), l_c = {o['ell_c']:g}; "
            f"the default resolution gives t_c = {coarse['t_c']:.5g} tau_g, "
            f"l_c = {coarse['ell_c']:g}: "
            f"t_c moved by {shift:+.2g} tau_g ({shift / o['t_c']:+.2%})"
        )
    for table in tables:
        table.notes.append(line)
