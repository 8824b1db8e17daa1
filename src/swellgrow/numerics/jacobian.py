"""Exact Jacobians of banded residuals by complex-step differentiation with colouring.

For a residual ``F`` whose row ``i`` depends only on unknowns ``i - lower .. i + upper``,
columns that are ``lower + upper + 1`` apart never share a row, so one complex
evaluation ``F(x + i h sum_{j in colour} e_j)`` yields all of their columns at once.
The complex step ``Im F(x + i h e_j) / h`` with ``h = 1e-30`` has no subtractive
cancellation: the derivative is exact to round-off however badly scaled ``F`` is
(``K/G = 1e8`` included), unlike finite differences.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

__all__ = ["STEP", "banded_jacobian", "dense_from_banded"]

STEP = 1e-30


def banded_jacobian(
    fun: Callable[[np.ndarray], np.ndarray],
    x: np.ndarray,
    lower: int,
    upper: int,
    *,
    batched: bool = False,
) -> np.ndarray:
    """Jacobian of ``fun`` at ``x`` in LAPACK band storage ``ab[upper + i - j, j]``.

    ``fun`` must accept complex input and be analytic in it (no ``abs``, no
    comparisons on the imaginary part).  With ``batched = True`` it must also map an
    array of states of shape ``(m, n)`` to residuals of shape ``(m, n)``; all colours
    are then evaluated in one call, which matters when ``fun`` is dominated by
    per-call overhead rather than arithmetic.
    """
    n = x.size
    perturb, src, dst = _colouring(n, lower, upper)
    xc = x[None, :] + 1j * STEP * perturb
    if batched:
        dF = np.imag(fun(xc)) / STEP
    else:
        dF = np.stack([np.imag(fun(xc[c])) / STEP for c in range(perturb.shape[0])])
    ab = np.zeros((lower + upper + 1, n))
    ab.flat[dst] = dF.flat[src]
    return ab


@functools.lru_cache(maxsize=16)
def _colouring(n: int, lower: int, upper: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Colour masks ``(width, n)`` and the flat scatter ``ab.flat[dst] = dF.flat[src]``.

    Row ``i`` of colour ``c`` belongs to the unique column ``j = c (mod width)`` with
    ``i - lower <= j <= i + upper``.  The arrays are read-only: they are shared.
    """
    width = lower + upper + 1
    rows = np.arange(n)
    colours = np.arange(width)
    perturb = (rows[None, :] % width) == colours[:, None]
    src, dst = [], []
    for colour in colours:
        # the smallest j >= i - lower with j = colour (mod width)
        j = colour - width * np.floor_divide(colour + lower - rows, width)
        ok = (j >= 0) & (j < n) & (j <= rows + upper)
        src.append(colour * n + rows[ok])
        dst.append((upper + rows[ok] - j[ok]) * n + j[ok])
    out = (perturb, np.concatenate(src), np.concatenate(dst))
    for a in out:
        a.setflags(write=False)
    return out


def dense_from_banded(ab: np.ndarray, lower: int, upper: int) -> np.ndarray:
    """Expand band storage to a dense matrix (for tests and diagnostics)."""
    n = ab.shape[1]
    A = np.zeros((n, n))
    for j in range(n):
        for i in range(max(0, j - upper), min(n, j + lower + 1)):
            A[i, j] = ab[upper + i - j, j]
    return A
