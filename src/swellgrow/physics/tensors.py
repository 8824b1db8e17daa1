"""Small tensor helpers for arrays of 3x3 tensors of shape ``(..., 3, 3)``.

They use only operations that accept complex input, so the constitutive laws
built on them can be differentiated by the complex-step method in the tests.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "IDENTITY",
    "ddot",
    "det",
    "dev",
    "inv",
    "matmul",
    "scalar_times_identity",
    "trace",
    "transpose",
]

IDENTITY = np.eye(3)


def transpose(A: NDArray) -> NDArray:
    """Transpose of each tensor."""
    return np.swapaxes(A, -1, -2)


def trace(A: NDArray) -> NDArray:
    """Trace of each tensor."""
    return np.trace(A, axis1=-2, axis2=-1)


def det(A: NDArray) -> NDArray:
    """Determinant of each tensor."""
    return np.linalg.det(A)


def inv(A: NDArray) -> NDArray:
    """Inverse of each tensor."""
    return np.linalg.inv(A)


def dev(A: NDArray) -> NDArray:
    """Deviatoric part ``A - tr(A) I / 3``."""
    return A - trace(A)[..., None, None] / 3.0 * IDENTITY


def ddot(A: NDArray, B: NDArray) -> NDArray:
    """Double contraction ``A : B = A_ij B_ij``."""
    return np.einsum("...ij,...ij->...", A, B)


def matmul(*tensors: NDArray) -> NDArray:
    """Product of a chain of tensors, left to right."""
    out = tensors[0]
    for t in tensors[1:]:
        out = out @ t
    return out


def scalar_times_identity(s: ArrayLike) -> NDArray:
    """``s I`` for an array of scalars ``s``."""
    return np.asarray(s)[..., None, None] * IDENTITY
