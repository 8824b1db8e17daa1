"""Coordinates of the mode problems of :mod:`swellgrow.numerics.spherical_stability`.

The constraint rows ``B`` of a mode (one per cell: ``F^-T : dF`` against ``P_l``) are
solved outwards from the centre for the radial dofs ``U``, so that the constraint's
values ``p`` become coordinates (condensed exactly with their ``1/c``) and the rest are
the free tangential ``V``: :func:`constraint_basis` (``l >= 2``, centre fixed),
:func:`constraint_basis_centre` (``l = 1``, the centre moves) and :func:`radial_basis`
(``l = 0``: no ``V``, every coordinate a ``p``); :func:`translation` and
:func:`translation_complement` deflate the rigid translation of ``l = 1``.
"""

from __future__ import annotations

import numpy as np

from swellgrow.errors import ConvergenceError

__all__ = [
    "constraint_basis",
    "constraint_basis_centre",
    "radial_basis",
    "translation",
    "translation_complement",
]


def translation(n_cells: int) -> np.ndarray:
    """The rigid translation ``u = e_z`` of mode ``l = 1`` in the coordinates of ``assemble``.

    The coordinates of :func:`~swellgrow.numerics.spherical_stability.assemble`.

    ``U = V = 1`` at every node (``P_1 e_R + dP_1/dT e_T = e_z``), ``p = 0``: ``c = 1`` and
    every ``V_e = 1`` (``deflate=False``).
    """
    t = np.zeros(2 * n_cells + 1)
    t[: n_cells + 1] = 1.0
    return t


def translation_complement(K: np.ndarray, M: np.ndarray, n_p: int) -> np.ndarray:
    """``Y`` spanning ``{x : t^T M x = 0}``, ``t`` the translation; one free coordinate less.

    ``Grad du = 0`` exactly for the translation (every cell, every angle: ``P_1 + d2P_1/dT2 =
    P_1 + cot T dP_1/dT = 0``) and its enclosed volumes do not change, so ``K t = 0`` up to
    round-off; the other eigenvectors are ``M``-orthogonal to it, so the restricted pencil has
    exactly the other eigenvalues.  The coordinate eliminated is the free one with the largest
    ``|M t|`` (well conditioned); ``p`` stays in place (its ``1/c`` still applies to it).
    """
    n = K.shape[0]
    t = translation(n_p)
    kt = np.abs(K @ t).max()
    if not kt <= 1e-9 * np.abs(K).max() * max(1.0, np.abs(t).sum()):
        raise ConvergenceError(  # not user input: the discretisation lost its invariance
            f"l = 1: the rigid translation is not a zero-energy mode (|K t| = {kt:.3e})",
            partial=kt,
        )
    w = M @ t
    n_free = n - n_p
    j = int(np.argmax(np.abs(w[:n_free])))
    keep = np.delete(np.arange(n), j)
    Y = np.zeros((n, n - 1))
    Y[keep, np.arange(n - 1)] = 1.0
    Y[j] = -w[keep] / w[j]
    return Y


def constraint_basis_centre(B: np.ndarray) -> np.ndarray:
    """:func:`constraint_basis` for ``l = 1``: dofs ``[c, U_1, V_1, ..., U_N, V_N]``.

    Coordinates ``(c, V_1, ..., V_N, p_1, ..., p_N)``; cell 0's row couples ``c``, ``U_1``
    and ``V_1``, so the recursion starts from the moving centre instead of a fixed one.
    """
    n = B.shape[0]
    T = np.zeros((2 * n + 1, 2 * n + 1))
    T[0, 0] = 1.0  # c
    T[2::2, 1 : n + 1] = np.eye(n)  # V_{e+1} is coordinate e + 1
    for e in range(n):
        row = B[e]
        iu = 2 * e + 1  # U_{e+1}
        acc = np.zeros(2 * n + 1)
        acc[n + 1 + e] = 1.0  # the value p_e of the constraint
        for j in (2 * e - 1, 2 * e, 2 * e + 2) if e else (0, 2):  # U_e, V_e, V_{e+1}
            if row[j] != 0.0:
                acc -= row[j] * T[j]
        T[iu] = acc / row[iu]
    return T


def constraint_basis(B: np.ndarray) -> np.ndarray:
    """``T`` with ``u = T (V, p)`` and ``B u = p`` (dofs ``[U_1, V_1, ..., U_N, V_N]``).

    Row ``e`` of ``B`` couples ``U_e, V_e, U_e+1, V_e+1``; ``U_e+1`` follows from it and the
    inner nodes: a recursion outwards from the fixed centre.  It is stable: its homogeneous
    part integrates ``d(R^2 U)/dR = 0``, whose solutions decay outwards.
    """
    n = B.shape[0]
    T = np.zeros((2 * n, 2 * n))
    T[1::2, :n] = np.eye(n)  # V_{e+1} is coordinate e
    for e in range(n):
        row = B[e]
        iu = 2 * e  # U_{e+1}
        acc = np.zeros(2 * n)
        acc[n + e] = 1.0  # the value p_e of the constraint
        for j in (2 * e - 2, 2 * e - 1, 2 * e + 1):  # U_e, V_e, V_{e+1}
            if j >= 0 and row[j] != 0.0:
                acc -= row[j] * T[j]
        T[iu] = acc / row[iu]
    return T


def radial_basis(B: np.ndarray) -> np.ndarray:
    """``T`` with ``U = T p`` and ``B U = p`` for ``l = 0`` (dofs ``[U_1, ..., U_N]``).

    Row ``e`` of ``B`` couples ``U_e`` and ``U_e+1``; the recursion of
    :func:`constraint_basis` without the ``V``.
    """
    n = B.shape[0]
    T = np.zeros((n, n))
    for e in range(n):
        acc = np.zeros(n)
        acc[e] = 1.0
        if e:
            acc -= B[e, e - 1] * T[e - 1]
        T[e] = acc / B[e, e]
    return T
