"""Math namespaces the constitutive law is written against (one law, several backends).

The law of :mod:`swellgrow.physics.law` never calls numpy or UFL directly: it takes
a namespace ``ops`` with scalar functions (``exp``, ``log``, ``log1m``,
``positive_part``) and second-order tensor operations (``tr``, ``dot``, ``shift``,
``dev``, ``scaled_identity``, ``scale_dev``).  Three namespaces are provided:

* :data:`TENSOR`: numpy arrays of 3x3 tensors of shape ``(..., 3, 3)``, real or complex;
* :data:`DIAGONAL`: tensors ``diag(r, t, t)`` of the spherical basis (eq:Fsph), held as
  :class:`Diag` pairs of arrays, so the spherical form is the same law evaluated on
  principal values;
* :func:`ufl_ops`: UFL expressions (imported lazily: UFL is an optional dependency).

Every numpy operation is complex-step safe: comparisons act on the real part only
and no ``abs``/``maximum`` touches a complex value.
"""

from __future__ import annotations

from functools import lru_cache
from types import SimpleNamespace
from typing import Any, NamedTuple

import numpy as np

from swellgrow.physics.tensors import IDENTITY, trace

__all__ = [
    "DIAGONAL",
    "TENSOR",
    "Diag",
    "DiagDev",
    "log1m_plus_x",
    "ufl_ops",
]

_SERIES_BELOW = 0.05
_SERIES_TERMS = 18  # 0.05**19 / 19 < 1e-26: far below double precision of phi^2


def _log1m(x):
    """``ln(1 - x)``; ``log1p`` for real input (accurate near 0), ``log`` for complex."""
    return np.log1p(-x) if not np.iscomplexobj(x) else np.log(1 - x)


def log1m_plus_x(x, log1m=None):
    """``ln(1 - x) + x``, accurate to round-off also for small ``x``.

    ``ln(1 - x) + x`` cancels to ``O(x^2)`` for small ``x`` (a highly swollen solid,
    ``x = phi``), so it is evaluated by its series there.  ``log1m``: ``ln(1 - x)``
    when the caller carries it more exactly than ``1 - x`` can (the logit state of the
    closed-form limits, where ``phi`` may round to 1); used where ``|x| >= 0.05``.
    Works for complex ``x`` (complex-step differentiation).
    """
    x = np.asarray(x)
    if log1m is not None:
        direct = log1m + x
    else:
        direct = np.log1p(-x) + x if not np.iscomplexobj(x) else np.log(1 - x) + x
    small = np.abs(x) < _SERIES_BELOW
    if not np.any(small):
        return direct
    series = np.zeros_like(x)
    term = x * x
    for k in range(2, _SERIES_TERMS + 2):
        series = series - term / k
        term = term * x
    return np.where(small, series, direct)


def _one_minus_log_one_minus(x):
    """``(1 - x) ln(1 - x)``, 0 at ``x = 1`` (the dry state)."""
    x = np.asarray(x)
    one_m = 1.0 - x
    safe = np.where(one_m == 0, 1.0, one_m)
    return np.where(one_m == 0, 0.0, one_m * np.log(safe))


def _positive_part(x):
    """``max(x, 0)`` with the branch decided on the real part (complex-step safe)."""
    x = np.asarray(x)
    return np.where(np.real(x) > 0, x, 0.0 * x)


def _positive_part_tensor(x):
    """``max(x, 0)``: exactly 0 for real ``x <= 0`` (also ``-inf``), complex-step safe."""
    x = np.asarray(x)
    return _positive_part(x) if np.iscomplexobj(x) else np.maximum(x, 0.0)


# ---------------------------------------------------------------------------
# numpy: full 3x3 tensors
# ---------------------------------------------------------------------------


def _t_shift(X, s):
    return X + s * IDENTITY


def _t_scaled_identity(s):
    return np.asarray(s)[..., None, None] * IDENTITY


def _t_dev(X):
    return X - trace(X)[..., None, None] / 3.0 * IDENTITY


def _t_scale_dev(D, num, den):
    return (num / (3.0 * den)) * D


#: The scalar functions both numpy namespaces share (complex-step safe).
_NUMPY_SCALAR = dict(
    exp=np.exp,
    log=np.log,
    sqrt=np.sqrt,
    log1m=_log1m,
    log1m_plus_x=log1m_plus_x,
    xlog1m=_one_minus_log_one_minus,
)

TENSOR = SimpleNamespace(
    name="numpy-tensor",
    **_NUMPY_SCALAR,
    positive_part=_positive_part_tensor,
    tr=trace,
    dot=lambda X, Y: X @ Y,
    shift=_t_shift,
    scaled_identity=_t_scaled_identity,
    dev=_t_dev,
    scale_dev=_t_scale_dev,
    over_scalar=lambda X, s: X / np.asarray(s)[..., None, None],
    scale=lambda X, s: X * np.asarray(s)[..., None, None],
)
"""numpy namespace for arrays of 3x3 tensors."""


# ---------------------------------------------------------------------------
# numpy: diagonal tensors diag(r, t, t) of the spherical basis
# ---------------------------------------------------------------------------


class Diag(NamedTuple):
    """The tensor ``diag(r, t, t)`` (radial and hoop components, spherical basis).

    A named tuple rather than a dataclass: the solver builds several per residual call,
    and tuple construction is the cheapest.
    """

    r: Any
    t: Any

    def __add__(self, other: Diag) -> Diag:  # type: ignore[override]
        return Diag(self.r + other.r, self.t + other.t)

    def __sub__(self, other: Diag) -> Diag:
        return Diag(self.r - other.r, self.t - other.t)

    def __mul__(self, s) -> Diag:  # type: ignore[override]
        return Diag(self.r * s, self.t * s)

    __rmul__ = __mul__  # type: ignore[assignment]


class DiagDev(NamedTuple):
    """The deviator of ``diag(r, t, t)``: ``gap/3 diag(-2, 1, 1)`` with ``gap = t - r``."""

    gap: Any


def _d_scale_dev(D: DiagDev, num, den) -> Diag:
    # num/(3 den) * gap/3 diag(-2, 1, 1), with the constant folded as num/(9 den)
    d = (num / (9.0 * den)) * D.gap
    return Diag(-2.0 * d, d)


DIAGONAL = SimpleNamespace(
    name="numpy-diagonal",
    **_NUMPY_SCALAR,
    positive_part=_positive_part,
    tr=lambda X: X.r + 2.0 * X.t,
    dot=lambda X, Y: Diag(X.r * Y.r, X.t * Y.t),
    shift=lambda X, s: Diag(X.r + s, X.t + s),
    scaled_identity=lambda s: Diag(s, s),
    dev=lambda X: DiagDev(X.t - X.r),
    scale_dev=_d_scale_dev,
    over_scalar=lambda X, s: Diag(X.r / s, X.t / s),
    scale=lambda X, s: Diag(X.r * s, X.t * s),
)
"""numpy namespace for :class:`Diag` tensors (the spherical form of the law)."""


# ---------------------------------------------------------------------------
# UFL (optional)
# ---------------------------------------------------------------------------


@lru_cache(maxsize=1)
def ufl_ops() -> SimpleNamespace:
    """The UFL namespace (``import ufl`` happens here, on first use).

    Raises
    ------
    ImportError
        When UFL is not installed.
    """
    import ufl  # optional dependency: the FEM backend

    eye = ufl.Identity(3)
    return SimpleNamespace(
        name="ufl",
        exp=ufl.exp,
        log=ufl.ln,
        sqrt=ufl.sqrt,
        log1m=lambda x: ufl.ln(1 - x),
        log1m_plus_x=lambda x, log1m=None: (ufl.ln(1 - x) if log1m is None else log1m) + x,
        xlog1m=lambda x: (1 - x) * ufl.ln(1 - x),
        positive_part=lambda x: ufl.conditional(ufl.gt(x, 0), x, 0),
        tr=ufl.tr,
        dot=ufl.dot,
        shift=lambda X, s: X + s * eye,
        scaled_identity=lambda s: s * eye,
        dev=ufl.dev,
        scale_dev=lambda D, num, den: (num / (3.0 * den)) * D,
        over_scalar=lambda X, s: X / s,
        scale=lambda X, s: s * X,
    )
