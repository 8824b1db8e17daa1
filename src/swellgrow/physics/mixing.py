"""Flory-Huggins mixing, written once: :class:`FloryHuggins`.

Its terms are functions of the solid volume fraction ``phi`` and ``chi``, per unit
``mu*`` (the barred quantities of section 4.5), written against an ``ops`` namespace
(:mod:`swellgrow.physics.ops`) so that the one implementation serves numpy arrays,
complex steps and UFL alike: the constitutive law (:class:`swellgrow.physics.law.Law`),
the closed-form limits (:mod:`swellgrow.physics.limits`, which pass ``ln(1 - phi)`` of
their logit state) and the numpy functions below all evaluate it.
``ln(1 - phi) + phi`` cancels to ``O(phi^2)`` for a highly swollen solid, so
``ops.log1m_plus_x`` evaluates it by its series there to keep round-off accuracy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from swellgrow.physics.ops import TENSOR, log1m_plus_x

__all__ = [
    "MIXING",
    "FloryHuggins",
    "fg_mix_bar",
    "log1m_plus_x",
    "mu_mix_bar",
    "psi_mix_bar",
]


@dataclass(frozen=True)
class FloryHuggins:
    """Flory-Huggins mixing per ``mu*`` (eq:psig_mix, eq:dpsigmixdJs, eq:fgmixspec).

    ``log1m`` (of :meth:`mu`, :meth:`fg`): ``ln(1 - phi)`` when the caller carries it
    more exactly than ``1 - phi`` can, as the logit state of the closed-form limits
    does where ``phi`` rounds to 1; ``None``: ``ops.log1m(phi)``.
    """

    def psi(self, ops: Any, phi: Any, chi: float) -> Any:
        """``((1 - phi) ln(1 - phi) + chi phi (1 - phi)) / phi``, 0 when dry."""
        return (ops.xlog1m(phi) + chi * phi * (1.0 - phi)) / phi

    def mu(self, ops: Any, phi: Any, chi: float, log1m: Any = None) -> Any:
        """``ln(1 - phi) + phi + chi phi^2``."""
        return ops.log1m_plus_x(phi, log1m) + chi * phi * phi

    def fg(self, ops: Any, phi: Any, chi: float, log1m: Any = None) -> Any:
        """``1 + ln(1 - phi) + chi (2 phi - 1)``."""
        lg = ops.log1m(phi) if log1m is None else log1m
        return 1.0 + lg + chi * (2.0 * phi - 1.0)

    def fg_with_mu(self, ops: Any, phi: Any, chi: float, alpha: float) -> Any:
        """``fg + (alpha - 1) mu`` with ``ln(1 - phi)`` gathered into one term.

        ``1 + alpha ln(1 - phi) + chi (2 phi - 1) + (alpha - 1) phi (1 + chi phi)``, the
        mixing part of ``f_g`` for ``alpha = Omega^f/Omega^m != 1`` (appendix A): free of
        the finite-minus-infinite of the sum in the dry state ``phi = 1``.
        """
        mix = 1.0 + alpha * ops.log1m(phi) + chi * (2.0 * phi - 1.0)
        return mix + (alpha - 1.0) * phi * (1.0 + chi * phi)

    def js_max(self, chi: float) -> float:
        """The swelling ``Js = 1/phi`` maximising :meth:`fg`: ``2 chi/(2 chi - 1)``, or inf.

        ``inf`` for ``chi <= 1/2``, where ``fg`` increases all the way to ``Js -> inf``.
        """
        return 2.0 * chi / (2.0 * chi - 1.0) if chi > 0.5 else math.inf

    def max_fg(self, chi: float) -> float:
        """The maximum of :meth:`fg` over ``1 <= Js < inf`` (eq:maxfg): ``chi - ln(2 chi)``.

        ``1 - chi`` for ``chi <= 1/2`` is the supremum as ``Js -> inf``.
        """
        return chi - math.log(2.0 * chi) if chi > 0.5 else 1.0 - chi


#: The mixing of every law (:class:`swellgrow.physics.law.Law`'s default).
MIXING = FloryHuggins()


def psi_mix_bar(phi: ArrayLike, chi: float) -> NDArray:
    """Mixing free energy per grown reference volume over ``mu*`` (eq:psig_mix).

    ``psi_mix / mu* = ((1 - phi) ln(1 - phi) + chi phi (1 - phi)) / phi``, which
    tends to 0 in the dry state ``phi -> 1``: :meth:`FloryHuggins.psi` on numpy arrays.
    """
    return MIXING.psi(TENSOR, np.asarray(phi), chi)


def mu_mix_bar(phi: ArrayLike, chi: float) -> NDArray:
    """``mu^mix / mu* = ln(1 - phi) + phi + chi phi^2`` (eq:dpsigmixdJs).

    :meth:`FloryHuggins.mu` on numpy arrays.
    """
    return MIXING.mu(TENSOR, np.asarray(phi), chi)


def fg_mix_bar(phi: ArrayLike, chi: float) -> NDArray:
    """Mixing part of the growth driving stress over ``mu*`` (eq:fgbarmix, eq:fgmixspec).

    ``f_g^mix / mu* = 1 + ln(1 - phi) + chi (2 phi - 1)``: :meth:`FloryHuggins.fg`.
    """
    return MIXING.fg(TENSOR, np.asarray(phi), chi)
