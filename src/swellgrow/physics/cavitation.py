"""Thresholds of a body in hydrostatic tension: cavitation, and pointwise positivity.

Both concern an incompressible neo-Hookean solid in a homogeneous isotropic state: its
network stretched by ``lambda`` in every direction from the state where it is stress
free, under the hydrostatic Cauchy tension ``T``.  Its shear modulus in that state
(per current volume) is ``mu = G/lambda`` for a network of modulus ``G`` per stress-free
volume (:func:`current_shear_modulus`); for the swollen, grown network of the theory the
stretch is ``(Je Js)^(1/3)`` (growth adds stress-free material; its network is
stretched by the swelling and the elastic deformation).

- **Cavitation** (Ball 1982, Phil. Trans. R. Soc. Lond. A 306, 557-611): a void of
  stretch ``lambda_a`` (current over initial radius) in an unbounded body is held open by
  the far-field tension ``T/mu = 5/2 - 2/lambda_a - 1/(2 lambda_a^4)``
  (:func:`cavity_tension`), which tends to ``5/2`` as ``lambda_a`` grows without bound (a
  void grown from a point has ``lambda_a`` infinite): past
  ``T = 5 mu/2`` (:func:`cavitation_tension`) a cavitated state branches off the
  homogeneous one.  A singular bifurcation (the void opens from a point), which no
  analysis of smooth modes, the spherical model's ``Y_l`` analysis included, can see.
- **Pointwise positivity** (:func:`isochoric_positivity_tension`): the second variation
  of the energy per current volume for an increment ``L = S + W`` of the velocity
  gradient (``S`` symmetric, ``W`` skew, ``tr L = 0``) is
  ``(2 mu - T) |S|^2 + T |W|^2``.  It stops being positive for every ``L`` at ``T = 2 mu``.
  The continuum does not lose stability there: for an isochoric increment field
  ``int |S|^2 - |W|^2 = int tr(L^2) = int (tr L)^2`` up to boundary terms, so the
  energy is ``2 mu int |S|^2``.  A mixed finite element whose increments are
  isochoric only in the weak sense of its pressure space keeps a ``-T int ((I - P) tr
  L)^2`` term (``P`` the projection on that space) and can soften spuriously past
  ``T = 2 mu`` (docs/fem.md, "Element pair and stability check").

Caveats of the cavitation estimate: it is the undrained (elastic, fixed solvent)
response, incompressible and neo-Hookean; a body whose solvent moves as the void opens
responds drained, which is not analysed here.  Applied to the centre of a sphere it takes
the local tension for the far field, as a small void there sees it.
"""

from __future__ import annotations

import math

__all__ = [
    "CAVITATION_TENSION",
    "ISOCHORIC_POSITIVITY_TENSION",
    "cavitation_tension",
    "cavity_tension",
    "current_shear_modulus",
    "isochoric_positivity_tension",
    "tension_over_threshold",
]

#: ``T/mu`` at which a cavity opens from a point in an incompressible neo-Hookean solid
#: (Ball 1982).
CAVITATION_TENSION = 2.5

#: ``T/mu`` past which the incremental energy of an isochoric increment is not positive
#: for every increment (pointwise; the continuum stays stable).
ISOCHORIC_POSITIVITY_TENSION = 2.0


def _check_stretch(network_stretch: float) -> float:
    lam = float(network_stretch)
    if not (math.isfinite(lam) and lam > 0.0):
        raise ValueError(f"network_stretch: a finite stretch > 0, got {network_stretch!r}")
    return lam


def current_shear_modulus(network_stretch: float) -> float:
    """``mu/G = 1/lambda``: the shear modulus of a network stretched isotropically by ``lambda``.

    Per current volume, ``G`` being the modulus per stress-free volume of the network.

    Raises
    ------
    ValueError
        For a stretch that is not finite and positive.
    """
    return 1.0 / _check_stretch(network_stretch)


def cavitation_tension(network_stretch: float) -> float:
    """``T/G = 5/(2 lambda)``: the cavitation estimate of :data:`CAVITATION_TENSION`."""
    return CAVITATION_TENSION * current_shear_modulus(network_stretch)


def isochoric_positivity_tension(network_stretch: float) -> float:
    """``T/G = 2/lambda``: where the pointwise incremental energy stops being positive."""
    return ISOCHORIC_POSITIVITY_TENSION * current_shear_modulus(network_stretch)


def cavity_tension(void_stretch: float) -> float:
    """``T/mu`` that holds a void of stretch ``lambda_a`` open in an unbounded body.

    ``5/2 - 2/lambda_a - 1/(2 lambda_a^4)`` (incompressible neo-Hookean, Ball 1982): 0 for
    ``lambda_a = 1``, rising to :data:`CAVITATION_TENSION` as ``lambda_a -> inf``.

    Raises
    ------
    ValueError
        For ``lambda_a < 1`` or not finite.
    """
    lam = float(void_stretch)
    if not (math.isfinite(lam) and lam >= 1.0):
        raise ValueError(f"void_stretch: a finite stretch >= 1, got {void_stretch!r}")
    return CAVITATION_TENSION - 2.0 / lam - 0.5 / lam**4


def tension_over_threshold(tension, Je, Js, threshold: float = CAVITATION_TENSION):
    """``T/(threshold mu)``, ``mu = G/(Je Js)^(1/3)``: how far a tension is past a threshold.

    ``tension`` is the hydrostatic Cauchy tension in units of ``G``; ``threshold`` is in
    units of ``mu`` (:data:`CAVITATION_TENSION`, :data:`ISOCHORIC_POSITIVITY_TENSION`).
    One expression for floats, numpy arrays and UFL, as the theory's laws are: no
    checks, the caller's arguments being fields.
    """
    return tension * (Je * Js) ** (1.0 / 3.0) / threshold
