"""A result as the user asked for it: times in the scenario's unit, derived groups added."""

from __future__ import annotations

from typing import Any

from swellgrow.models.base import presented

__all__ = ["result_dict"]


def result_dict(result: Any, scenario: Any, *, profiles: bool = True) -> dict[str, Any]:
    """``result.to_dict(profiles)`` with ``t`` in the scenario's time unit (``t_unit``).

    Dimensionless scenarios report ``t`` in units of ``tau_g``.  Physical ones report
    it in the unit of their ``time.t_end`` and add ``t_over_tau_g`` and the derived
    groups ``G_over_mustar``, ``K_over_G``, ``eta``, ``tau_g_over_tau_d`` and ``J0``
    (:func:`swellgrow.models.base.presented`).
    """
    return presented(result.to_dict(profiles=profiles), scenario)
