"""Special functions of :mod:`scipy.special`, imported on first use.

``scipy.special`` takes about 0.06 s to import once ``scipy.linalg`` is loaded (0.3 s
from nothing), which every command paid with swellgrow's modules even when no special
function is evaluated; here it is imported on the first call, and the
very same ufunc is then called (same results to the last bit).
"""

from __future__ import annotations

from typing import Any

__all__ = ["expit"]

#: :func:`scipy.special.expit` once it has been imported (``None`` before).
_EXPIT: Any = None


def expit(x: Any) -> Any:
    """:func:`scipy.special.expit` of ``x``: ``1 / (1 + exp(-x))``, elementwise.

    Parameters
    ----------
    x : array_like
        The logit(s).

    Returns
    -------
    float or numpy.ndarray
        What :func:`scipy.special.expit` returns (a numpy scalar for a scalar).
    """
    global _EXPIT
    if _EXPIT is None:  # the first call; later calls cost one global look-up (~50 ns)
        from scipy.special import expit as loaded

        _EXPIT = loaded
    return _EXPIT(x)
