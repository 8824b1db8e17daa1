"""Growth and transport kinetics as separate, swappable objects (sections 3.6, 4.3-4.4).

* :class:`PositivePartGrowth`: the volumetric growth law ``Gamma(f_g)`` (eq:vol_ev,
  eq:volgrowthlaw), ``k_g max(f_g, 0)``; dimensionless ``max(f_g, 0)/f_g^*``
  (eq:gammabar_dimlss).
* :class:`MandelDirection`: the growth-direction law ``dev(L^g) = k_dev/3 dev(Mes)``
  (eq:spec_gr_direc) with ``k_dev = ratio k_g``.
* :class:`MobilityLaw`: the swelling factor ``h(Js)`` of the mobility (eq:mstardef);
  :data:`MOBILITY` maps the scenario names to the laws.

Each is written against an ``ops`` namespace of :mod:`swellgrow.physics.ops`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "MOBILITY",
    "MandelDirection",
    "MobilityLaw",
    "PositivePartGrowth",
]


@dataclass(frozen=True)
class PositivePartGrowth:
    """Irreversible piecewise-linear growth ``Gamma = k max(f_g, 0)`` (eq:volgrowthlaw).

    Admissible in the sense of eq:vol_ev: ``Gamma f_g = k max(f_g, 0)^2 >= 0``.
    """

    name: str = "positive_part"

    def rate(self, ops: Any, fg: Any, f_star: Any) -> Any:
        """``max(f_g, 0) / f_star`` (``f_star = 1/k_g`` in the caller's units)."""
        return ops.positive_part(fg) / f_star


@dataclass(frozen=True)
class MandelDirection:
    """Growth along the Mandel stress deviator (eq:spec_gr_direc).

    ``dev(L^g) = (ratio k_g / 3) dev(Mes)``; the paper uses ``ratio = 1``.  In units
    of ``1/tau_g`` with ``Mes`` over ``G`` and ``k_g = 1/f_g^*`` over ``mu*``, the
    factor is ``ratio g / (3 f*)`` (eq:devLg_dimlss).  Admissible (eq:direc_ev):
    ``dev(L^g) : dev(Mes) >= 0`` for ``ratio >= 0``.
    """

    ratio: float = 1.0

    def rate(self, ops: Any, dev_mandel: Any, g: Any, f_star: Any) -> Any:
        """``ratio g / (3 f*) dev_mandel``."""
        num = g if self.ratio == 1.0 else self.ratio * g
        return ops.scale_dev(dev_mandel, num, f_star)


@dataclass(frozen=True)
class MobilityLaw:
    """Swelling factor ``h(Js)`` of the Eulerian mobility ``m = h(Js) m*`` (eq:mstardef)."""

    name: str
    h: Callable[[Any], Any]
    formula: str

    def factor(self, Js: Any) -> Any:
        """``h(Js)``."""
        return self.h(Js)


def _numeric(Js):
    """``Js`` as an array when it is numbers; a symbolic (UFL) expression as it is."""
    if isinstance(Js, int | float | complex | list | tuple | np.ndarray | np.generic):
        return np.asarray(Js)
    return Js


def _one(Js):
    Js = _numeric(Js)
    if isinstance(Js, np.ndarray):
        return np.ones_like(Js, dtype=np.result_type(Js, float))
    return 1.0 + 0.0 * Js  # a UFL expression: the constant 1 on the same domain


MOBILITY: dict[str, MobilityLaw] = {
    law.name: law
    for law in (
        MobilityLaw("one", _one, "h = 1 (the paper's choice)"),
        MobilityLaw("js_minus_1", lambda Js: _numeric(Js) - 1.0, "h = Js - 1"),
        MobilityLaw(
            "js_minus_1_over_js",
            lambda Js: (_numeric(Js) - 1.0) / _numeric(Js),
            "h = (Js - 1)/Js",
        ),
    )
}
"""The mobility laws by their scenario names (``[material] mobility``)."""
