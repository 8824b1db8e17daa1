"""Multiplicative kinematics ``F = Fe Fs Fg`` with isotropic swelling (eq:Fdecomp).

Given the deformation gradient ``F``, the growth tensor ``Fg`` and the swelling
ratio ``Js`` (``Fs = Js^(1/3) I``), :func:`decompose` returns every derived
kinematic quantity of section 3.1: the elastic and elasto-swelling parts, the
volume ratios (eq:determinants_combined, eq:determinants_combined2), the solid
volume fraction ``phi = 1/Js`` (eq:solidvolfrac) and the deformation tensors of
eq:Cedef3.  Everything is vectorised over leading axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from swellgrow.physics.tensors import det, inv, transpose

__all__ = ["Kinematics", "decompose"]


@dataclass(frozen=True)
class Kinematics:
    """Kinematic state of material points; arrays of shape ``(...)`` or ``(..., 3, 3)``."""

    F: NDArray
    Fg: NDArray
    Js: NDArray
    Fe: NDArray
    Fes: NDArray
    J: NDArray
    Jg: NDArray
    Je: NDArray
    Jes: NDArray
    phi: NDArray
    Ce: NDArray
    Ces: NDArray
    Be: NDArray
    Bes: NDArray


def decompose(F: ArrayLike, Fg: ArrayLike, Js: ArrayLike) -> Kinematics:
    """Split ``F = Fe Fs Fg`` with ``Fs = Js^(1/3) I`` (eq:Fdecomp).

    Parameters
    ----------
    F, Fg
        Deformation gradient and growth tensor, shape ``(..., 3, 3)``.
    Js
        Swelling ratio ``det Fs >= 1``, shape ``(...)``.

    Returns
    -------
    Kinematics
        ``Fes = F Fg^-1``, ``Fe = Fes / lambda_s``, ``J = det F = Jg Js Je``,
        ``phi = 1/Js``, ``Ce = Fe^T Fe``, ``Ces = Js^(2/3) Ce``, ``Be = Fe Fe^T``,
        ``Bes = Js^(2/3) Be``.
    """
    F = np.asarray(F)
    Fg = np.asarray(Fg)
    Js = np.asarray(Js)
    lam_s = Js ** (1.0 / 3.0)
    Fes = F @ inv(Fg)
    Fe = Fes / lam_s[..., None, None]
    Jg = det(Fg)
    Je = det(Fe)
    Ce = transpose(Fe) @ Fe
    Be = Fe @ transpose(Fe)
    s23 = (Js ** (2.0 / 3.0))[..., None, None]
    return Kinematics(
        F=F,
        Fg=Fg,
        Js=Js,
        Fe=Fe,
        Fes=Fes,
        J=det(F),
        Jg=Jg,
        Je=Je,
        Jes=Je * Js,
        phi=1.0 / Js,
        Ce=Ce,
        Ces=s23 * Ce,
        Be=Be,
        Bes=s23 * Be,
    )
