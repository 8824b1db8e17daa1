"""Bracketed scalar root finding, with SciPy's optimiser imported on first use.

``scipy.optimize`` takes about 0.3 s to import, longer than a typical uniform or
spherical solve; the command line and ``import swellgrow`` pay it only when a root is
actually searched for.
"""

from __future__ import annotations

from typing import Any

__all__ = ["brentq"]


def brentq(f: Any, a: float, b: float, *args: Any, **kwargs: Any) -> Any:
    """:func:`scipy.optimize.brentq` (same arguments and result)."""
    from scipy.optimize import brentq as _brentq

    return _brentq(f, a, b, *args, **kwargs)
