"""Bracketed scalar root finding: SciPy's Brent method without importing ``scipy.optimize``.

``scipy.optimize`` takes about 0.15 s to import once ``scipy.linalg`` is loaded (0.3 s
from nothing), as long as the whole spherical solve of tumor case A, and every scenario
pays for it: reading one checks its growth against :func:`swellgrow.physics.limits.dmu0_crit`,
a Brent root.  Its Brent method is the compiled function ``_brentq`` of the extension
module ``scipy.optimize._zeros``, which depends on nothing else: :func:`brentq` loads
that file alone (about 5 ms) and does what :func:`scipy.optimize.brentq` does around it
(the checks of ``xtol``, ``rtol`` and ``maxiter``, a ``ValueError`` for a NaN value of
``f``), so that the roots are the same to the last bit and the errors the same.  It
falls back to :func:`scipy.optimize.brentq` itself where the compiled function is not
found or does not answer a test problem as expected (another SciPy), and for
``full_output=True``, whose record is a class of ``scipy.optimize``.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import operator
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["brentq"]

#: The defaults of :func:`scipy.optimize.brentq`.
_XTOL = 2e-12
_RTOL = 4 * 2.220446049250313e-16  # 4 * np.finfo(float).eps
_MAXITER = 100

#: ``scipy.optimize._zeros._brentq`` once looked for: the function, or ``False`` when
#: it could not be used (then :func:`scipy.optimize.brentq` is called); ``None`` before.
_COMPILED: Any = None


def _load_compiled() -> Any:
    """``_brentq`` of the file of ``scipy.optimize._zeros``, loaded without its package,
    or ``False`` when that fails or gives a wrong answer to a test problem."""
    try:
        spec = importlib.util.find_spec("scipy")
        if spec is None or not spec.submodule_search_locations:
            return False
        folder = Path(next(iter(spec.submodule_search_locations))) / "optimize"
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            path = folder / f"_zeros{suffix}"
            if path.is_file():
                break
        else:
            return False
        name = "scipy.optimize._zeros"
        # not entered in sys.modules: scipy.optimize, when imported, loads its own
        loader = importlib.machinery.ExtensionFileLoader(name, str(path))
        module = importlib.util.module_from_spec(
            importlib.util.spec_from_file_location(name, path, loader=loader)
        )
        loader.exec_module(module)
        func = module._brentq
        # the signature scipy.optimize.brentq calls it with (SciPy 1.x): a known root
        root = func(lambda x: x * x - 2.0, 0.0, 2.0, _XTOL, _RTOL, _MAXITER, (), False, True)
        if not abs(root - 1.4142135623730951) < 1e-11:
            return False
        return func
    except Exception:  # any trouble: scipy.optimize.brentq itself is used instead
        return False


def _nan_raising(f: Callable[..., Any]) -> Callable[..., Any]:
    """``f`` raising the ``ValueError`` :func:`scipy.optimize.brentq` raises on a NaN."""
    calls = 0

    def checked(x: float, *args: Any) -> Any:
        nonlocal calls
        fx = f(x, *args)
        calls += 1
        if np.isnan(fx):
            err = ValueError(f"The function value at x={x} is NaN; solver cannot continue.")
            err._x = x  # type: ignore[attr-defined]  # as SciPy's error carries them
            err._function_calls = calls  # type: ignore[attr-defined]
            raise err
        return fx

    return checked


def brentq(
    f: Callable[..., Any],
    a: float,
    b: float,
    args: Any = (),
    xtol: float = _XTOL,
    rtol: float = _RTOL,
    maxiter: int = _MAXITER,
    full_output: bool = False,
    disp: bool = True,
) -> Any:
    """:func:`scipy.optimize.brentq` (same arguments, result and errors).

    Parameters
    ----------
    f : callable
        ``f(x, *args)``, a float; ``f(a)`` and ``f(b)`` of opposite signs.
    a, b : float
        The bracket.
    args : tuple, optional
        Further arguments of ``f`` (one that is not a tuple is one argument).
    xtol, rtol : float, optional
        The absolute and relative tolerances of the root.
    maxiter : int, optional
        The largest number of iterations.
    full_output : bool, optional
        Also return SciPy's ``RootResults`` (this imports ``scipy.optimize``).
    disp : bool, optional
        Raise ``RuntimeError`` when the method does not converge.

    Returns
    -------
    float or tuple
        The root (and the record for ``full_output=True``).
    """
    global _COMPILED
    if _COMPILED is None:
        _COMPILED = _load_compiled()
    if _COMPILED is False or full_output:
        from scipy.optimize import brentq as scipy_brentq

        return scipy_brentq(f, a, b, args, xtol, rtol, maxiter, full_output, disp)
    if not isinstance(args, tuple):
        args = (args,)
    maxiter = operator.index(maxiter)
    if xtol <= 0:
        raise ValueError(f"xtol too small ({xtol:g} <= 0)")
    if rtol < _RTOL:
        raise ValueError(f"rtol too small ({rtol:g} < {_RTOL:g})")
    return _COMPILED(_nan_raising(f), a, b, xtol, rtol, maxiter, args, False, disp)
