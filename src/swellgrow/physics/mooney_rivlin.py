"""Mooney-Rivlin solid for the growing body, in the elastic-swelling invariants.

The analogue of the neo-Hookean eq:freeenergyspec, with ``I1 = tr X``,
``I2 = ((tr X)^2 - tr X^2)/2`` of ``X = Ces`` and ``0 <= n < 1``::

    W/G = ((1 - n)(I1 - 3) + n (I2 - 3))/2 - (1 + n) ln Jes

Derivation (``dI1/dX = I``, ``dI2/dX = I1 I - X``, ``d ln Jes/dX = X^-1 / 2``):

* ``mandel = 2 X dW/dX / G = (1 - n) X + n (I1 X - X^2) - (1 + n) I``; it vanishes at
  ``X = I`` (the log coefficient ``1 + n`` is what keeps the reference stress free), and
  its linearisation there has shear modulus ``G`` (``C10 + C01 = G/2``);
* ``tr(mandel) = (1 - n) I1 + 2 n I2 - 3 (1 + n)``, so with eq:fgbreakup
  ``f_g^mech/G = tr(mandel)/3 - W/G = (1 + n) ln Jes - ((1 - n)(I1 - 3) - n (I2 - 3))/6``.

``n = 0`` is the neo-Hookean solid term by term.  The bulk term ``K/2 (ln Je)^2``, the
mixing energy and everything else of the law are unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

from swellgrow.errors import ParameterError

__all__ = ["MooneyRivlin"]


@dataclass(frozen=True)
class MooneyRivlin:
    """Mooney-Rivlin solid energy with the weight ``n`` of ``I2`` (``n = 0``: neo-Hookean)."""

    n: float = 0.0
    name: ClassVar[str] = "mooney_rivlin"

    def __post_init__(self) -> None:
        n = self.n
        if isinstance(n, bool) or not isinstance(n, int | float) or not math.isfinite(n):
            raise ParameterError(f"the Mooney-Rivlin n must be a number in [0, 1), got {n!r}")
        if not 0.0 <= n < 1.0:
            raise ParameterError(f"the Mooney-Rivlin n must lie in [0, 1), got {n!r}")

    @property
    def ln_jes_weight(self) -> float:
        """``1 + n``: for ``K = inf`` the hydrostatic stress is ``(1 + n) G - P``."""
        return 1.0 + self.n

    def _i2(self, ops: Any, X: Any) -> Any:
        i1 = ops.tr(X)
        return 0.5 * (i1 * i1 - ops.tr(ops.dot(X, X)))

    def energy(self, ops: Any, X: Any, ln_jes: Any) -> Any:
        """``W / G``."""
        n = self.n
        return (
            0.5 * ((1.0 - n) * (ops.tr(X) - 3.0) + n * (self._i2(ops, X) - 3.0))
            - (1.0 + n) * ln_jes
        )

    def mandel(self, ops: Any, X: Any) -> Any:
        """``2 X dW/dX / G = (1 - n) X + n (I1 X - X^2) - (1 + n) I``."""
        n = self.n
        m = ops.scale(X, (1.0 - n) + n * ops.tr(X)) - ops.dot(X, X) * n
        return ops.shift(m, -(1.0 + n))

    def dev_mandel(self, ops: Any, X: Any) -> Any:
        """``dev(mandel)``."""
        return ops.dev(self.mandel(ops, X))

    def fg_mech(self, ops: Any, X: Any, ln_jes: Any) -> Any:
        """``(1 + n) ln Jes - ((1 - n)(I1 - 3) - n (I2 - 3))/6``."""
        n = self.n
        i1, i2 = ops.tr(X), self._i2(ops, X)
        return (1.0 + n) * ln_jes - ((1.0 - n) * (i1 - 3.0) - n * (i2 - 3.0)) / 6.0
