"""What the figures of the spherical model (Figs. 7-10, 1(b)) share.

The columns of a spherical run's volume averages and profiles, the equation
labels of the spherical model, the header lines on the material and the numerics,
the scenario mapping of one run, and the note summarising a run.  No physics
lives here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from swellgrow.figures.builders import TBAR, add_series, scaled, scenario, solve_or_skip
from swellgrow.figures.output import Column, Table
from swellgrow.models.spherical import ATOL, ORDER, RTOL, SphericalResult

__all__ = [
    "ETA",
    "GAMMA",
    "JBAR",
    "JG",
    "JJ0",
    "JS",
    "MATERIAL_NAMED",
    "OUR_NUMERICS",
    "PBG",
    "PBPH",
    "R",
    "RCUR",
    "SHELL_EQUATIONS",
    "SPHERICAL_EQUATIONS",
    "TAU",
    "TBAR",
    "TDAY",
    "base_lines",
    "limit_marks",
    "material_table",
    "numerics_line",
    "run_averages",
    "run_note",
    "spherical_scenario",
    "time_grid",
]

MATERIAL_NAMED = (
    "chi = 0.55, G/mu* = 4e-5 and K/G = 1e6 (near incompressibility) of subsec:freegrowth"
)
OUR_NUMERICS = (
    "the mesh (finite volumes graded towards the surface) and the solver tolerances are "
    "swellgrow's defaults, not the paper's (200 equally spaced points, app:numerics)"
)


ETA = Column(
    "eta", "conversion energy ratio Delta mu_0/Delta mu_0^c (eq:exact_uniform)", symbol=r"\eta"
)
TAU = Column(
    "tau_g_over_tau_d",
    "growth over diffusion time scale ratio tau_g/tau_d",
    symbol=r"\tau_g/\tau_d",
)
JJ0 = Column(
    "J_over_J0",
    "total volume ratio over its initial equilibrium value J_bar/J_bar_0 (eq:spatialaverage)",
    symbol=r"\bar{J}/\bar{J}_0",
)
JBAR = Column(
    "J_bar", "volume ratio J_bar of the body to its dry reference volume (eq:spatialaverage)"
)
JS = Column(
    "Js_mean",
    "swelling ratio J^s averaged over the dry reference sphere (eq:spatialaverage)",
    symbol=r"\bar{J}^s",
)
JG = Column(
    "Jg_mean",
    "growth volume ratio J^g averaged over the dry reference sphere (eq:spatialaverage)",
    symbol=r"\bar{J}^g",
)
GAMMA = Column(
    "growth_rate_mean",
    "growth rate of the total grown volume d ln(Jg_mean)/d t_bar",
    symbol=r"\bar{\Gamma}",
)
PBPH = Column(
    "Pb_over_Ph",
    "applied over homeostatic pressure P_b/P_h (P_h of eq:Th_sol)",
    symbol="P_b/P_h",
)
PBG = scaled("Pb_over_G", "pressure P_b/G on the surface of the body", "G", r"\bar{P}_b")
R = Column("R", "dry reference radius R/R0 (cell centre of the mesh)", symbol=r"\bar{R}")
RCUR = Column("r", "current radius r/R0 of the cell centre", symbol=r"\bar{r}")
TDAY = Column("t_days", "time t = t_bar tau_g", unit="day", symbol="t")

SPHERICAL_EQUATIONS = (
    "eq:Fsph",
    "eq:spher_eqb",
    "eq:reacdiff_spherical",
    "eq:growthlawspher",
    "eq:gammabar_dimlss",
    "eq:mu_bc",
    "eq:spatialaverage",
)
SHELL_EQUATIONS = ("eq:Tb_shell", "eq:lama_confine")


def material_table(p: Mapping[str, Any], eta: float) -> dict[str, float]:
    """The ``[material]`` table of ``p`` at the conversion energy ratio ``eta``."""
    return {
        "chi": float(p["chi"]),
        "G_over_mustar": float(p["G_over_mustar"]),
        "K_over_G": float(p["K_over_G"]),
        "eta": float(eta),
    }


def base_lines(p: Mapping[str, Any]) -> tuple[str, ...]:
    """Header lines on the material and the numerics shared by Figs. 7-10."""
    return (
        f"chi = {float(p['chi']):g}, G/mu* = {float(p['G_over_mustar']):g}, "
        f"K/G = {float(p['K_over_G']):g}",
        numerics_line(p),
    )


def numerics_line(p: Mapping[str, Any]) -> str:
    """The header line on the mesh and the time integration of ``p``."""
    return (
        f"spherical model: {int(p['n_cells'])} finite-volume cells, size ratio centre/surface "
        f"{float(p['grading']):g}, BDF of order <= {ORDER} with rtol = {RTOL:g}, atol = {ATOL:g}, "
        "equilibrated "
        "diffusion-consumption (eq:reacdiff_spherical)"
    )


def spherical_scenario(
    material: Mapping[str, Any],
    tau: float,
    t_out: Sequence[float],
    p: Mapping[str, Any],
    loading: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The scenario mapping of one spherical run, with the mesh of ``p``."""
    return scenario("spherical", material, t_out, tau_g_over_tau_d=tau, loading=loading, mesh=p)


def run_note(what: str, res: SphericalResult) -> str:
    """A header line summarising one run: initial and final volume, steps, mass balance."""
    mb = res.mass_balance[np.isfinite(res.mass_balance)]
    mb_text = f"{mb.max():.2g}" if mb.size else "n/a"
    return (
        f"{what}: J_bar0 = {res.parameters['J0']:.10g}, J_bar/J_bar0(t_bar = {res.t[-1]:g}) = "
        f"{res.J_over_J0[-1]:.10g}, {res.stats.get('steps', '?')} time steps, largest mismatch "
        f"of surface influx and total consumption over the output times {mb_text} (relative to "
        "the consumption at Gamma_bar = 1, SphericalResult.mass_balance)"
    )


def time_grid(p: Mapping[str, Any]) -> np.ndarray:
    """Output times uniform from 0 to ``p["t_end"]``."""
    return np.linspace(0.0, float(p["t_end"]), int(p["n_out"]))


def limit_marks(p: Mapping[str, Any]) -> np.ndarray:
    """Times of the markers drawing a limit line."""
    return np.linspace(0.0, float(p["t_end"]), int(p["n_limit_marks"]))


def run_averages(
    table: Table,
    what: str,
    data: Mapping[str, Any],
    *keys: float,
    with_pressure: bool = False,
) -> SphericalResult | None:
    """Run ``data`` and add its volume averages to ``table``, one row per output time.

    The row is ``(*keys[, P_b/G], t_bar, J_bar/J_bar0, J_bar, Js_mean, Jg_mean,
    growth_rate_mean)``; a note summarises the run (:func:`run_note`).  A failed
    run is recorded as ``what`` skipped and gives ``None``.
    """
    res = solve_or_skip((table,), what, data)
    if res is None:
        return None
    pressure = (res.pressure,) if with_pressure else ()
    add_series(
        table,
        what,
        res.t,
        *keys,
        *pressure,
        res.t,
        res.J_over_J0,
        res.J_bar,
        res.Js_mean,
        res.Jg_mean,
        res.growth_rate_mean,
    )
    table.notes.append(run_note(what, res))
    return res
