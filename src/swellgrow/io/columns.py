"""What every column of a result file means, and its unit (shared by CSV and NetCDF)."""

from __future__ import annotations

__all__ = ["PROFILE_COLUMNS", "TIMESERIES_COLUMNS"]

#: Column descriptions of the time series, per model (all dimensionless).
TIMESERIES_COLUMNS: dict[str, dict[str, str]] = {
    "uniform": {
        "t": "time / tau_g",
        "J_over_J0": "body volume / initial volume",
        "Js_mean": "swelling ratio Js",
        "Jg_mean": "growth volume ratio Jg",
        "Je": "elastic volume ratio Je",
        "phi": "solid volume fraction 1/Js",
        "pressure": "applied pressure P_b / G",
        "growth_rate_mean": "growth rate Gamma_bar = tau_g dlnJg/dt",
    },
    "spherical": {
        "t": "time / tau_g",
        "J_bar": "volume averaged J = body volume / dry reference volume (eq:spatialaverage)",
        "J_over_J0": "J_bar / J_bar(t = 0)",
        "Js_mean": "volume averaged swelling ratio Js over the dry reference sphere",
        "Jg_mean": "volume averaged growth volume ratio Jg",
        "pressure": "applied pressure P_b / G",
        "growth_rate_mean": "growth rate of the total grown volume, tau_g dln(Jg_bar)/dt",
        "mass_balance": "|surface influx - consumption| / consumption at Gamma_bar = 1, "
        "the algebraic residual of the conservative scheme "
        "(nan for transient or infinitely fast diffusion)",
    },
}

#: Column descriptions of the spherical profiles.
PROFILE_COLUMNS: dict[str, str] = {
    "t": "time / tau_g",
    "R": "dry reference radius / R0 (cell centre)",
    "r": "current radius / R0",
    "Jg": "growth volume ratio",
    "Js": "swelling ratio",
    "Je": "elastic volume ratio",
    "T_r": "radial Cauchy stress / G",
    "T_theta": "hoop Cauchy stress / G",
    "anisotropy": "lambda_r^g / lambda_theta^g - 1",
    "mu": "(mu - mu_0^f) / mu*",
    "Gamma": "growth rate Gamma_bar",
}
