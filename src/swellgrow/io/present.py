"""A result as the user asked for it: times in the scenario's unit, derived groups added."""

from __future__ import annotations

from typing import Any

import numpy as np


def result_dict(result: Any, scenario: Any, *, profiles: bool = True) -> dict[str, Any]:
    """``result.to_dict()`` with ``t`` in the scenario's time unit (``t_unit``).

    Dimensionless scenarios report ``t`` in units of ``tau_g``.  Physical ones report
    it in the unit of their ``time.t_end`` and add ``t_over_tau_g`` and the derived
    groups ``G_over_mustar``, ``K_over_G``, ``eta``, ``tau_g_over_tau_d`` and ``J0``.
    """
    d = result.to_dict(profiles=profiles) if _takes_profiles(result) else result.to_dict()
    par = d.get("parameters", {})
    units = getattr(scenario, "units", None)
    if units is None:
        d["t_unit"] = "tau_g"
    else:
        t_bar = np.asarray(d["t"], dtype=float)
        d["t_over_tau_g"] = t_bar.tolist()
        d["t"] = units.to_user_time(t_bar).tolist()
        d["t_unit"] = units.time_unit
        d["units"] = {"tau_g_seconds": units.tau_g_seconds, **units.groups}
    for key in ("G_over_mustar", "K_over_G", "eta", "tau_g_over_tau_d", "J0"):
        if key in par:
            d[key] = par[key]
    return d


def _takes_profiles(result: Any) -> bool:
    return hasattr(result, "profiles")
