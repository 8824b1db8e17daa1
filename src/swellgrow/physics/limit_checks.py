"""Argument checks of the closed-form limits, and their broadcasting over arrays.

The limits of :mod:`swellgrow.physics.limits` and the roots of
:mod:`swellgrow.physics.uniform_logit` are scalar functions of the dimensionless
material (``chi``, ``g = G/mu*``, ``k = K/G``, ``dmu0_bar``, ``pb``, ``phi``).  The
``check_*`` functions refuse what they do not cover with a :class:`ParameterError`
naming the parameter and its range (:data:`CHI_RANGE`, :data:`K_MIN`);
:func:`broadcasts` lets a scalar function take numpy arrays, called once per element
of the broadcast shape, an element's error prefixed by its index and values.
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from numbers import Real
from typing import Any

import numpy as np

from swellgrow.errors import ParameterError, SwellgrowError

__all__ = [
    "CHI_RANGE",
    "INF",
    "K_MIN",
    "as_scalar",
    "broadcasts",
    "check_chi",
    "check_dmu0",
    "check_g",
    "check_k",
    "check_pb",
    "check_phi",
    "is_array",
    "is_real",
]

INF = math.inf

# ---------------------------------------------------------------------------
# argument checks
# ---------------------------------------------------------------------------


def is_real(x: object) -> bool:
    """Whether ``x`` is a real number (``bool`` is not)."""
    return isinstance(x, Real) and not isinstance(x, bool)


#: the ``chi`` the limits accept: physical values lie in 0..1.5; beyond this nothing is validated
CHI_RANGE = (-10.0, 10.0)


def check_chi(chi: float) -> None:
    """Refuse a ``chi`` outside :data:`CHI_RANGE` (or not a finite number)."""
    if not is_real(chi) or not math.isfinite(chi) or not CHI_RANGE[0] <= chi <= CHI_RANGE[1]:
        raise ParameterError(
            f"chi must be a number from {CHI_RANGE[0]:g} to {CHI_RANGE[1]:g}, got {chi!r}"
        )


def check_g(g: float, *, allow_zero: bool) -> None:
    """Refuse a ``G/mu*`` that is not finite and positive (or zero, with ``allow_zero``)."""
    ok = is_real(g) and math.isfinite(g)
    if not ok or g < 0 or (g == 0 and not allow_zero):
        allowed = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"G/mu* must be a finite number {allowed}, got {g!r}")


#: the least ``K/G`` the limits accept (the validated range): a softer bulk lets
#: ``Je = exp(mu_mix/(g k phi))`` overflow
K_MIN = 10.0


def check_k(k: float) -> None:
    """Refuse a ``K/G`` below :data:`K_MIN` (``inf``, incompressible, is accepted)."""
    ok = is_real(k) and not math.isnan(k)
    if not ok or k < K_MIN:
        raise ParameterError(f"K/G must be at least {K_MIN:g} (or inf), got {k!r}")


def check_phi(phi) -> np.ndarray:
    """``phi`` as a float array, refused unless every element lies in ``(0, 1]``."""
    phi = np.asarray(phi, dtype=float)
    if not np.all((phi > 0) & (phi <= 1)):
        raise ParameterError("the solid volume fraction phi must lie in (0, 1]")
    return phi


def check_pb(pb: float) -> None:
    """Refuse a pressure ``P_b/G`` that is not a finite number."""
    if not is_real(pb) or not math.isfinite(pb):
        raise ParameterError(f"the pressure P_b/G must be a finite number, got {pb!r}")


def check_dmu0(dmu0_bar: float) -> None:
    """Refuse a conversion energy ``Delta mu_0/mu*`` that is NaN or ``-inf``."""
    if not is_real(dmu0_bar) or math.isnan(dmu0_bar) or dmu0_bar == -INF:
        raise ParameterError(
            f"the conversion energy Delta mu_0/mu* must be a number or +inf, got {dmu0_bar!r}"
        )


# ---------------------------------------------------------------------------
# arrays: the closed forms are scalar functions, broadcast element by element
# ---------------------------------------------------------------------------


def is_array(x: object) -> bool:
    """Whether ``x`` is given as an array (a numpy array, list or tuple)."""
    return isinstance(x, np.ndarray | list | tuple)


def as_scalar(x: Any) -> Any:
    """A numpy scalar or 0-d array as the Python number it holds (checked as a scalar)."""
    if isinstance(x, np.ndarray | np.generic) and np.ndim(x) == 0:
        return x.item()
    return x


def broadcasts(
    *names: str, vectorised: tuple[str, ...] = (), outputs: int = 1, name: str | None = None
) -> Callable:
    """Let a scalar closed form take arrays for its arguments ``names``.

    Array arguments are broadcast together (numpy rules) and the function is called
    once per element; its float (or tuple of floats) becomes arrays of the broadcast
    shape.  Arguments in ``vectorised`` (``phi``) the function already takes as
    arrays: when only they are arrays it is called once, directly.  The roots behind
    these functions are bracketed one parameter set at a time, so the loop is the
    computation, not an overhead.  ``outputs``: how many floats the function returns
    (the arrays of an empty broadcast shape); ``name`` the function's name in the errors
    (its own by default).
    """

    def wrap(func: Callable) -> Callable:
        sig = inspect.signature(func)
        label = name or func.__name__
        looped = set(names)
        every = (*names, *vectorised)

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if not any(map(is_array, args)) and not any(map(is_array, kwargs.values())):
                return func(*map(as_scalar, args), **{k: as_scalar(v) for k, v in kwargs.items()})
            bound = sig.bind(*args, **kwargs)
            call = {k: as_scalar(v) for k, v in bound.arguments.items()}
            arrays = [k for k in every if k in call and is_array(call[k])]
            if not looped.intersection(arrays):
                return func(**call)
            try:
                values = np.broadcast_arrays(*(np.asarray(call[k]) for k in arrays))
            except ValueError:
                shapes = ", ".join(f"{k} {np.shape(call[k])}" for k in arrays)
                raise ParameterError(
                    f"{label}: the array arguments do not broadcast together ({shapes})"
                ) from None
            shape = values[0].shape
            outs: list[np.ndarray] | None = None
            for idx in np.ndindex(shape):
                for k, v in zip(arrays, values, strict=True):
                    call[k] = as_scalar(v[idx])
                try:
                    res = func(**call)
                except SwellgrowError as exc:
                    where = ", ".join(f"{k} = {call[k]!r}" for k in arrays)
                    raise type(exc)(f"{label} at index {idx} ({where}): {exc}") from None
                res = res if isinstance(res, tuple) else (res,)
                if outs is None:
                    outs = [np.empty(shape) for _ in res]
                for out, r in zip(outs, res, strict=True):
                    out[idx] = r
            if outs is None:  # an empty broadcast shape: no element to call
                outs = [np.empty(shape) for _ in range(outputs)]
            return tuple(outs) if len(outs) > 1 else outs[0]

        return wrapper

    return wrap
