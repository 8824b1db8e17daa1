"""The stability map of the spherical solution: onset time and critical degree.

No physics lives here: every point is one run of the spherical model with a
``[stability]`` table (:class:`swellgrow.scenario.schema.StabilitySpec`), which reports the
least stability margin over the sampled degrees ``l`` at every output time, the event
``instability_time`` (the first zero crossing of a margin, interpolated linearly between
output times) and the degree ``instability_mode`` that crosses first
(:mod:`swellgrow.numerics.spherical_stability`: frozen growth, drained by default).  This
module chooses the parameter grids, collects the events in
:class:`~swellgrow.figures.output.Table` objects and describes the panels; the runs
themselves and the reading of their onsets live in :mod:`swellgrow.figures.stability_onsets`.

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
from dataclasses import dataclass
from typing import Any

import numpy as np

from swellgrow import parameters as parameter_sets
from swellgrow.errors import ParameterError
from swellgrow.figures.builders import time_table
from swellgrow.figures.output import Column, FigureData, Layer, Panel, Table
from swellgrow.figures.stability_onsets import (
    EQUATIONS,
    PRESSURE_CAVEAT,
    PRESSURE_LIMIT,
    _add_onset,
    _onset_table,
    _run,
    _times,
    _verdict,
    onset_of,
    trusted_crossing,
)
from swellgrow.figures.tumor import SECONDS_PER_DAY, tumor_groups, tumor_scenario
from swellgrow.models.spherical import STABILITY_COLUMNS, SphericalResult
from swellgrow.physics.groups import groups_from_values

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


#: The parameter each of panels (a)-(d) sweeps; G_c/G is the biofilm medium's too (f).
_TAU = Column(
    "tau_g_over_tau_d", "growth over diffusion time, tau_g/tau_d", symbol=r"\tau_g/\tau_d"
)
_ETA = Column("eta", "conversion energy ratio Delta mu_0/Delta mu_0^c", symbol=r"\eta")
_PB = Column("Pb_over_Ph", "constant pressure over the homeostatic one, P_b/P_h", symbol="P_b/P_h")
_GC = Column("Gc_over_G", "capsule (medium) shear modulus over the body's, G_c/G", symbol="G_c/G")

#: The degree of the least margin, as the spherical model's result columns say (e, f).
_MODE = Column("critical_mode", STABILITY_COLUMNS["critical_mode"])


@dataclass(frozen=True)
class _Setting:
    """What every run of the map shares: its parameters, tumor case A's groups and the
    resolution, with the header lines (``base``) that state them."""

    p: Mapping[str, Any]
    ps: Any  # the parameter set 'tumor'
    grp: Any  # its dimensionless groups (physics.groups.groups_from_values)
    tau_day: float  # tau_g in days
    t_out: list[float]  # output times of the sweeps, tau_g
    resolution: str
    base: tuple[str, ...]

    @property
    def n_cells(self) -> int:
        return int(self.p["n_cells"])

    @property
    def grading(self) -> float:
        return float(self.p["grading"])

    @property
    def ell_max(self) -> int:
        return int(self.p["ell_max"])

    @property
    def t_end(self) -> float:
        return float(self.p["t_end"])

    @property
    def material(self) -> dict[str, Any]:
        """Tumor case A's material without its conversion energy (the eta sweep's)."""
        g = self.grp
        return {"chi": g.chi, "G_over_mustar": g.G_over_mustar, "K_over_G": g.K_over_G}

    @property
    def tumor_material(self) -> dict[str, Any]:
        """Tumor case A's material."""
        return {**self.material, "dmu0_bar": self.grp.dmu0_bar}

    def free(
        self, mat: Mapping[str, Any], tau: float, loading: Mapping[str, Any] | None = None
    ) -> dict[str, Any]:
        """The scenario table of a sweep's run: material ``mat``, ``tau_g/tau_d = tau``,
        free growth unless ``loading`` is given."""
        d: dict[str, Any] = {
            "model": "spherical",
            "material": dict(mat),
            "diffusion": {"tau_g_over_tau_d": tau},
            "time": time_table(self.t_out),
            "mesh": {"n_cells": self.n_cells, "grading": self.grading},
        }
        if loading:
            d["loading"] = dict(loading)
        return d


def _setting(p: Mapping[str, Any]) -> _Setting:
    """The :class:`_Setting` of the parameters ``p`` (checked: t_end and dt > 0)."""
    if float(p["dt"]) <= 0 or float(p["t_end"]) <= 0:
        raise ParameterError("stability map: t_end and dt must be > 0")
    ps, grp = tumor_groups("tumor")
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    nc, gr, ell_max = int(p["n_cells"]), float(p["grading"]), int(p["ell_max"])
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
    t_out = _times(float(p["t_end"]), float(p["dt"]))
    return _Setting(p, ps, grp, tau_day, t_out, resolution, base)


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
    s = _setting(params)
    sweeps = (
        (_tau_sweep(s), _TAU, "log", r"$\tau_g/\tau_d$"),
        (_eta_sweep(s), _ETA, "linear", r"$\eta$"),
        (_pressure_sweep(s), _PB, "linear", r"$P_b/P_h$"),
        (_shell_sweep(s), _GC, "log", r"capsule $G_c/G$"),
    )
    cases = _tumor_cases(s)
    t_bio = _biofilms(s)
    if s.p["finer_check"]:
        onsets = (*(table for table, *_ in sweeps), cases.onsets)
        _finer_check(s.p, cases.found.get("A"), s.tau_day, cases.times, onsets)
    panels = [
        _sweep_panel(tag, table, col, scale, xlabel)
        for (table, col, scale, xlabel), tag in zip(sweeps, "abcd", strict=True)
    ]
    panels += [_cases_panel(cases.margin, cases.onsets), _biofilm_panel(t_bio)]
    return FigureData(
        name="stability",
        title="Linear stability of the spherical state: onset t_c and critical degree l_c",
        panels=tuple(panels),
        ncols=3,
    )


def _tau_sweep(s: _Setting) -> Table:
    """Panel (a): the onset against ``tau_g/tau_d``, tumor case A's material, free growth."""
    days = Column("t_c_days", "onset time in days (t_c tau_g)", unit="day")
    table = _onset_table(
        "stability_tau",
        "a",
        _TAU,
        "onset of instability against tau_g/tau_d, tumor case A material, free growth",
        s.base,
        s.p,
        (days,),
    )
    for tau in s.p["tau_g_over_tau_d"]:
        res, note = _run(s.free(s.tumor_material, float(tau)), s.p)
        o = onset_of(res) if res is not None else None
        x = (float(tau), o["t_c"] * s.tau_day if o else 0.0)
        _add_onset(table, f"tau_g/tau_d = {tau:g}", x, res, note, s.t_end, s.ell_max)
    return table


def _eta_sweep(s: _Setting) -> Table:
    """Panel (b): the onset against ``eta``, tumor case A otherwise, free growth."""
    table = _onset_table(
        "stability_eta",
        "b",
        _ETA,
        "onset of instability against eta, tumor case A otherwise, free growth",
        s.base,
        s.p,
    )
    for eta in s.p["eta"]:
        res, note = _run(s.free({**s.material, "eta": float(eta)}, s.grp.tau_g_over_tau_d), s.p)
        _add_onset(table, f"eta = {eta:g}", (float(eta),), res, note, s.t_end, s.ell_max)
    return table


def _pressure_sweep(s: _Setting) -> Table:
    """Panel (c): the onset against a constant pressure ``P_b/P_h``, tumor case A otherwise."""
    table = _onset_table(
        "stability_pressure",
        "c",
        _PB,
        "onset of instability against a constant pressure P_b/P_h, tumor case A otherwise",
        s.base,
        s.p,
    )
    for pb in s.p["Pb_over_Ph"]:
        loading = {"pressure_over_Ph": float(pb)} if pb else None
        res, note = _run(s.free(s.tumor_material, s.grp.tau_g_over_tau_d, loading), s.p)
        _add_onset(table, f"P_b/P_h = {pb:g}", (float(pb),), res, note, s.t_end, s.ell_max)
    return table


def _shell_sweep(s: _Setting) -> Table:
    """Panel (d): the onset against the capsule's ``G_c/G`` (the capsule of one tumor case)."""
    case = s.ps.cases[s.p["shell_case"]]
    shell = {
        "B_over_A": float(case["B_over_A"]),
        "n": s.ps["n"],
        "Jc_over_J0": float(case["Jc_over_J0"]),
    }
    table = _onset_table(
        "stability_shell",
        "d",
        _GC,
        f"onset of instability against the capsule's G_c/G (capsule of case "
        f"{s.p['shell_case']}: B/A = {shell['B_over_A']:g}, n = {shell['n']:g}, J_c/J0 = "
        f"{shell['Jc_over_J0']:g}, no burst), tumor material",
        s.base,
        s.p,
    )
    table.notes.append(
        "the capsule enters the stability analysis through its pressure only (a follower load): "
        "its own stiffness against non-spherical modes is left out"
    )
    for gc in s.p["Gc_over_G"]:
        loading = {"shell": {**shell, "Gc_over_G": float(gc)}}
        res, note = _run(s.free(s.tumor_material, s.grp.tau_g_over_tau_d, loading), s.p)
        _add_onset(table, f"G_c/G = {gc:g}", (float(gc),), res, note, s.t_end, s.ell_max)
    return table


@dataclass(frozen=True)
class _Cases:
    """The tumor cases' runs: the margins against time, the onsets, each case's onset (or
    ``None``) and the output times (``tau_g``)."""

    margin: Table
    onsets: Table
    found: dict[str, dict[str, float] | None]
    times: list[float]


def _tumor_cases(s: _Setting) -> _Cases:
    """Panel (e): the tumor cases A-D of Table 4 over their own days (``case_t_end_days``)."""
    case_days = float(s.p["case_t_end_days"])
    c_out = _times(case_days / s.tau_day, float(s.p["dt"]))
    idx = Column("case", "tumor case, 1 to 4 for A to D")
    cases_base = (
        f"tumor cases of Table 4 with the parameter set {s.ps.name!r} (as swellgrow reproduce "
        f"tumor): tau_g = {s.tau_day:.6g} day, {case_days:g} days",
        s.resolution,
    )
    t_margin = Table(
        stem="stability_cases_margin",
        figure="stability",
        panel="e",
        title="least stability margin over the degrees l against time in days, tumor cases A-D",
        columns=(
            idx,
            Column("t_days", "time", unit="day"),
            Column("margin_rel", "least stability margin over l, over its value at t = 0"),
            Column(
                "stability_margin",
                STABILITY_COLUMNS["stability_margin"],
                "dimensionless (units of G/R0^2)",
            ),
            _MODE,
        ),
        parameters=cases_base,
        equations=EQUATIONS,
        provenance=s.p["provenance"],
        notes=["margin_rel < 0: the spherical state is unstable against the mode critical_mode"],
    )
    t_cases = _onset_table(
        "stability_cases",
        "e",
        idx,
        "onset of instability of the tumor cases A-D (Table 4)",
        cases_base,
        s.p,
        (
            Column("t_c_days", "onset time in days", unit="day"),
            Column("zero", "the margin at the onset, 0 by definition"),
        ),
    )
    found: dict[str, dict[str, float] | None] = {}
    trusted: dict[str, float | None] = {}
    for k, name in enumerate(s.p["cases"], start=1):
        data = tumor_scenario(name, c_out, n_cells=s.n_cells, grading=s.grading)
        res, note = _run(data, s.p)
        o = onset_of(res) if res is not None else None
        found[name] = o
        trusted[name] = None if res is None else trusted_crossing(res, PRESSURE_LIMIT)
        if res is not None:
            _add_margins(t_margin, k, res, s.tau_day)
        x = (float(k), o["t_c"] * s.tau_day if o else 0.0, 0.0)
        _add_onset(t_cases, f"case {name}", x, res, note, c_out[-1], s.ell_max)
    for name, o in found.items():
        t_cases.notes.append(f"case {name}: {_verdict(o, s.tau_day, case_days, trusted[name])}")
    return _Cases(t_margin, t_cases, found, c_out)


def _add_margins(table: Table, k: int, res: SphericalResult, tau_day: float) -> None:
    """The least margin of case number ``k`` at each output time where it is finite."""
    m0 = res.stability_margin[0]
    for i in range(res.t.size):
        mi = res.stability_margin[i]
        if math.isfinite(mi):
            table.add_row(k, res.t[i] * tau_day, mi / m0, mi, res.critical_mode[i])


def _biofilms(s: _Setting) -> Table:
    """Panel (f): the biofilms of Table 3 in a neo-Hookean medium of ``G_c/G`` (fast
    diffusion, incompressible): the least margin over the run."""
    bs = parameter_sets.load("biofilm")
    bg = groups_from_values(bs.values(), K=math.inf)
    tau_h = float(bg.tau_g) / SECONDS_PER_HOUR
    b_out = _times(float(s.p["biofilm_t_end_h"]) / tau_h, float(s.p["dt"]))
    b_mat = {
        "chi": bg.chi,
        "G_over_mustar": bg.G_over_mustar,
        "K_over_G": "inf",
        "dmu0_bar": bg.dmu0_bar,
    }
    table = Table(
        stem="stability_biofilm",
        figure="stability",
        panel="f",
        title="least stability margin over the run and the degrees, biofilms (Table 3) in a "
        "neo-Hookean medium of G_c/G",
        columns=(
            _GC,
            Column(
                "min_margin",
                "least stability margin over all output times and degrees",
                "dimensionless (units of G/R0^2)",
            ),
            _MODE,
            Column("t_at_min", "time of that least margin", "dimensionless (units of tau_g)"),
        ),
        parameters=(
            f"parameter set {bs.name!r}: chi = {bg.chi:g}, G/mu* = {bg.G_over_mustar:.6g}, "
            f"Delta mu_0/mu* = {bg.dmu0_bar:.6g} (eta = {bg.eta:.4g}), K/G -> inf, tau_g/tau_d "
            f"-> inf, medium n = {bs['n']:g}, B/A = {bs['B_over_A']:g}, J_c/J0 = 1, "
            f"{float(s.p['biofilm_t_end_h']):g} h (tau_g = {tau_h:.4g} h)",
            s.resolution,
        ),
        equations=EQUATIONS,
        provenance=s.p["provenance"],
        notes=[
            "fast diffusion: growth is uniform and the body's state homogeneous and hydrostatic "
            "under the medium's pressure (a follower load); such a state keeps the margins of "
            "the unloaded sphere, in the exact problem and, to round-off, in the discrete one",
            PRESSURE_CAVEAT,
        ],
    )
    for gc in s.p["biofilm_Gc_over_G"]:
        shell_b = {"Gc_over_G": float(gc), "B_over_A": "inf", "n": bs["n"], "Jc_over_J0": 1.0}
        data = {
            "model": "spherical",
            "material": b_mat,
            "diffusion": {"tau_g_over_tau_d": "inf"},
            "loading": {"shell": shell_b},
            "time": time_table(b_out),
            "mesh": {"n_cells": s.n_cells, "grading": s.grading},
        }
        res, note = _run(data, s.p)
        if res is None:
            table.skip(f"G_c/G = {gc:g}", note)
            continue
        i = int(np.nanargmin(res.stability_margin))
        table.add_row(float(gc), res.stability_margin[i], res.critical_mode[i], res.t[i])
        if res.events.get("instability_time") is not None:
            table.notes.append(
                f"G_c/G = {gc:g}: unstable from t = {res.events['instability_time']:.4g} tau_g"
            )
        if note:
            table.notes.append(f"G_c/G = {gc:g}: {note}")
    return table


def _sweep_panel(tag: str, table: Table, col: Column, scale: str, xlabel: str) -> Panel:
    """A sweep's panel: the onset time (left axis) and critical degree (right) against it."""
    return Panel(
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


def _cases_panel(t_margin: Table, t_cases: Table) -> Panel:
    """Panel (e): each tumor case's relative least margin against days, and the onsets."""
    letters = "ABCD"
    return Panel(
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


def _biofilm_panel(t_bio: Table) -> Panel:
    """Panel (f): the biofilms' least margin against the medium's ``G_c/G``."""
    return Panel(
        tag="f",
        layers=(
            Layer(t_bio, x="Gc_over_G", y="min_margin", distinct=True, label="biofilm (Table 3)"),
        ),
        xlabel=r"medium $G_c/G$",
        ylabel=r"least margin [$G/R_0^2$]",
        xscale="log",
        yscale="symlog",
        linthresh=10.0,
    )


def _finer_check(
    p: Mapping[str, Any],
    coarse: dict[str, float] | None,
    tau_day: float,
    c_out: Sequence[float],
    tables: Sequence[Table],
) -> None:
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
