"""The geometry of rigid walls: a box whose edges and corners are rounded.

The walls are part of the boundary-value problem (they replace the traction condition
eq:traction_Bc where the body touches them); this module holds their geometry in numpy,
for the scenario checks, the figures and the post-processing: the gap of the rounded box
(:func:`rounded_gap_values`, the numpy side of :func:`swellgrow.fem.contact.rounded_gap`,
the UFL form the finite-element residual uses), the check that the walls make a box, and
the volume of the rounded box (the bound of a body that fills it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from swellgrow.errors import ParameterError

__all__ = ["check_wall_rounding", "rounded_box_volume", "rounded_gap_values"]


def check_wall_rounding(normals: Sequence[Any], rounding: float) -> float:
    """``rounding`` as a float, checked: finite, ``>= 0``, and for a rounding ``> 0`` the
    walls' ``normals`` pairwise orthogonal or opposite (a box or plates, where
    :func:`swellgrow.fem.contact.rounded_gap` is exact).

    Raises
    ------
    ParameterError
        Otherwise, saying which normals.
    """
    if not (isinstance(rounding, (int, float)) and math.isfinite(rounding) and rounding >= 0):
        raise ParameterError(f"wall rounding: must be finite and >= 0, got {rounding!r}")
    if rounding > 0.0:
        units = [np.asarray(n, dtype=float) / np.linalg.norm(n) for n in normals]
        for i, a in enumerate(units):
            for b in units[i + 1 :]:
                c = float(a @ b)
                if abs(c) > 1e-9 and abs(c + 1.0) > 1e-9:
                    raise ParameterError(
                        "wall rounding: needs walls whose normals are orthogonal or opposite "
                        f"(a box), got normals {tuple(a)} and {tuple(b)} (cosine {c:.6g})"
                    )
    return float(rounding)


def rounded_gap_values(
    x: np.ndarray, walls: Sequence[tuple[Any, Any]], rounding: float
) -> np.ndarray:
    """:func:`swellgrow.fem.contact.rounded_gap` at points ``x`` (shape ``(n, gdim)``), in numpy."""
    rho = check_wall_rounding([n for _, n in walls], rounding)
    x = np.asarray(x, dtype=float)
    q2 = np.zeros(len(x))
    for point, normal in walls:
        g = (x - np.asarray(point, dtype=float)) @ np.asarray(normal, dtype=float)
        q2 += np.maximum(rho - g, 0.0) ** 2
    return rho - np.sqrt(q2)


def rounded_box_volume(half_sides: Sequence[float], rounding: float) -> float:
    """Volume of a box of half-sides ``(a, b, c)`` with edges and corners rounded to ``rho``.

    Steiner's formula for the inner box of sides ``l_i = 2 (a_i - rho)`` dilated by
    ``rho``: ``l1 l2 l3 + 2 rho (l1 l2 + l2 l3 + l3 l1) + pi rho^2 (l1 + l2 + l3)
    + (4/3) pi rho^3``; ``rho = 0`` is the box, ``rho = a = b = c`` the ball.

    Raises
    ------
    ParameterError
        For ``rho`` outside ``[0, min(a_i)]`` or a half-side that is not positive.
    """
    a = [float(v) for v in half_sides]
    rho = float(rounding)
    if len(a) != 3 or not all(math.isfinite(v) and v > 0 for v in a):
        raise ParameterError(f"rounded_box_volume: three half-sides > 0, got {half_sides!r}")
    if not (math.isfinite(rho) and 0.0 <= rho <= min(a)):
        raise ParameterError(f"rounded_box_volume: rounding in [0, {min(a)}], got {rounding!r}")
    l1, l2, l3 = (2.0 * (v - rho) for v in a)
    return (
        l1 * l2 * l3
        + 2.0 * rho * (l1 * l2 + l2 * l3 + l3 * l1)
        + math.pi * rho**2 * (l1 + l2 + l3)
        + 4.0 / 3.0 * math.pi * rho**3
    )
