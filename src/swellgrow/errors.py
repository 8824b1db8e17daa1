"""Exceptions raised by swellgrow.

Every error a user can trigger derives from :class:`SwellgrowError`, so a caller
(and the command line) can tell a modelling problem from a programming bug.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "ConvergenceError",
    "GrowthInfeasibleError",
    "NoEquilibriumError",
    "ParameterError",
    "RunInterrupted",
    "SwellgrowError",
]


class SwellgrowError(Exception):
    """Base class of all errors raised deliberately by swellgrow."""


class ParameterError(SwellgrowError, ValueError):
    """A parameter is missing, of the wrong type, or outside its admissible range."""


class GrowthInfeasibleError(SwellgrowError):
    """No swelling state allows growth: the conversion energy ratio is ``eta >= 1``.

    Then ``f_g <= 0`` for every swelling ratio (section 5.1 of the paper) and
    quantities normalised by the free growth driving stress do not exist.
    """


class NoEquilibriumError(SwellgrowError):
    """No diffusion (swelling) equilibrium exists for the requested loading.

    Typically a tensile (negative) pressure larger than the mixing free energy can
    sustain, see the discussion below eq:eqb_sol_incomp.
    """


class ConvergenceError(SwellgrowError):
    """A numerical solver failed.

    Attributes
    ----------
    time
        Time (in the solver's units) at which the failure occurred, if known.
    residual
        Last residual norm, if known.
    partial
        Whatever was computed before the failure (a result object or ``None``), so
        that nothing is lost.
    """

    def __init__(
        self,
        message: str,
        *,
        time: float | None = None,
        residual: float | None = None,
        partial: Any = None,
    ) -> None:
        super().__init__(message)
        self.time = time
        self.residual = residual
        self.partial = partial


class RunInterrupted(SwellgrowError):
    """A run was stopped (Ctrl-C or SIGTERM); ``partial`` holds what was computed."""

    def __init__(self, message: str, *, time: float | None = None, partial: Any = None) -> None:
        super().__init__(message)
        self.time = time
        self.partial = partial
