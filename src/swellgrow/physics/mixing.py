"""Flory-Huggins mixing functions of the solid volume fraction ``phi``.

Scalar functions of ``phi`` (and ``chi``) shared by the tensorial constitutive
laws and the closed-form limits, all per unit ``mu*`` (the barred quantities of
section 4.5).  ``ln(1 - phi) + phi`` cancels to ``O(phi^2)`` for a highly swollen
solid, so it is evaluated by its series there to keep round-off accuracy.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "fg_mix_bar",
    "log1m_plus_x",
    "mu_mix_bar",
    "psi_mix_bar",
]

_SERIES_BELOW = 0.05
_SERIES_TERMS = 18  # 0.05**19 / 19 < 1e-26: far below double precision of phi^2


def log1m_plus_x(phi: ArrayLike) -> NDArray:
    """``ln(1 - phi) + phi``, accurate to round-off also for small ``phi``.

    Works for complex ``phi`` (complex-step differentiation).
    """
    phi = np.asarray(phi)
    direct = np.log1p(-phi) + phi if not np.iscomplexobj(phi) else np.log(1 - phi) + phi
    small = np.abs(phi) < _SERIES_BELOW
    if not np.any(small):
        return direct
    series = np.zeros_like(phi)
    term = phi * phi
    for k in range(2, _SERIES_TERMS + 2):
        series = series - term / k
        term = term * phi
    return np.where(small, series, direct)


def psi_mix_bar(phi: ArrayLike, chi: float) -> NDArray:
    """Mixing free energy per grown reference volume over ``mu*`` (eq:psig_mix).

    ``psi_mix / mu* = ((1 - phi) ln(1 - phi) + chi phi (1 - phi)) / phi``, which
    tends to 0 in the dry state ``phi -> 1``.
    """
    phi = np.asarray(phi)
    one_m = 1.0 - phi
    safe = np.where(one_m == 0, 1.0, one_m)
    lnterm = np.where(one_m == 0, 0.0, one_m * np.log(safe))
    return (lnterm + chi * phi * one_m) / phi


def mu_mix_bar(phi: ArrayLike, chi: float) -> NDArray:
    """``mu^mix / mu* = ln(1 - phi) + phi + chi phi^2`` (eq:dpsigmixdJs)."""
    phi = np.asarray(phi)
    return log1m_plus_x(phi) + chi * phi * phi


def fg_mix_bar(phi: ArrayLike, chi: float) -> NDArray:
    """Mixing part of the growth driving stress over ``mu*`` (eq:fgbarmix, eq:fgmixspec).

    ``f_g^mix / mu* = 1 + ln(1 - phi) + chi (2 phi - 1)``.
    """
    phi = np.asarray(phi)
    lg = np.log1p(-phi) if not np.iscomplexobj(phi) else np.log(1 - phi)
    return 1.0 + lg + chi * (2.0 * phi - 1.0)
