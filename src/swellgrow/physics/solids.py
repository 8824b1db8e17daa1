"""Solid free energies of the growing body: the mechanical part of psi_g (eq:freeenergyspec).

A solid energy is written in the elastic-swelling right Cauchy-Green tensor
``X = Ces = Js^(2/3) Ce`` (eq:Cedef3) and ``ln Jes = ln det(Ces)/2``, per unit grown
reference volume and per unit shear modulus ``G``; the bulk term ``K/2 (ln Je)^2`` is
added by :class:`~swellgrow.physics.law.Law`.  Each energy ``W`` provides

* ``energy(ops, X, ln_jes)``: ``W / G``;
* ``mandel(ops, X)``: ``2 X dW/dX / G``, the solid part of ``Mes`` (eq:energetic_constit).
  It is an isotropic tensor polynomial in ``X``, so the same expression evaluated on
  ``Bes`` gives the solid part of ``Jes T`` (eq:stressdefs);
* ``dev_mandel(ops, X)``: its deviator (the direction of growth, eq:spec_gr_direc);
* ``fg_mech(ops, X, ln_jes)``: the solid part of ``f_g^mech / G`` (eq:fgmechspec);
* ``ln_jes_weight``: the coefficient ``w`` of ``-ln Jes`` in ``W/G``.  For ``K = inf``
  the constrained energy has no ``ln Je`` term and the hydrostatic stress is
  ``q G = w G - P`` (appendix B: ``K ln Je -> G - P`` for the neo-Hookean ``w = 1``).
  Since ``X = Js^(2/3) Ce``, ``Js dW/dJs`` at fixed ``Ce`` is ``tr(mandel)/3``, and
  eq:fgbreakup with eq:dpsigmechdJs gives ``f_g^mech = Js dW/dJs - W = tr(mandel)/3 - W``.

``ops`` is a namespace of :mod:`swellgrow.physics.ops`, so one definition serves numpy
tensors (real or complex), the spherical principal form and UFL.  A new energy is a
class with these four methods plus one line in :data:`swellgrow.physics.law.SOLIDS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

__all__ = ["NEO_HOOKEAN", "NeoHookean", "SolidEnergy"]


class SolidEnergy(Protocol):
    """What :class:`~swellgrow.physics.law.Law` needs of a solid free energy."""

    name: ClassVar[str]

    @property
    def ln_jes_weight(self) -> float: ...

    def energy(self, ops: Any, X: Any, ln_jes: Any) -> Any: ...
    def mandel(self, ops: Any, X: Any) -> Any: ...
    def dev_mandel(self, ops: Any, X: Any) -> Any: ...
    def fg_mech(self, ops: Any, X: Any, ln_jes: Any) -> Any: ...


@dataclass(frozen=True)
class NeoHookean:
    """The paper's neo-Hookean solid (eq:freeenergyspec): ``W/G = (tr X - 3 - 2 ln Jes)/2``.

    ``mandel = X - I`` (eq:cauchy_stress_spec), ``dev_mandel = dev X`` and
    ``f_g^mech/G = ln Jes - (tr X - 3)/6`` (eq:fgmechspec).
    """

    name: ClassVar[str] = "neo_hookean"
    ln_jes_weight: ClassVar[float] = 1.0

    def energy(self, ops: Any, X: Any, ln_jes: Any) -> Any:
        """``W / G`` (eq:freeenergyspec without the bulk term)."""
        return 0.5 * (ops.tr(X) - 3.0 - 2.0 * ln_jes)

    def mandel(self, ops: Any, X: Any) -> Any:
        """``2 X dW/dX / G = X - I``."""
        return ops.shift(X, -1.0)

    def dev_mandel(self, ops: Any, X: Any) -> Any:
        """``dev(X - I) = dev X``."""
        return ops.dev(X)

    def fg_mech(self, ops: Any, X: Any, ln_jes: Any) -> Any:
        """``tr(X - I)/3 - W/G = ln Jes - (tr X - 3)/6`` (eq:fgmechspec)."""
        return ln_jes - (ops.tr(X) - 3.0) / 6.0


NEO_HOOKEAN = NeoHookean()
"""The paper's solid energy, the default everywhere."""
