"""Names of what a sweep keeps: its methods, its time series and scalar outputs.

The bottom of the sweep and sensitivity modules: :mod:`~swellgrow.analysis.sweep_config`
validates ``[sensitivity] outputs`` with :func:`parse_output_spec` and
:mod:`~swellgrow.analysis.sensitivity` evaluates them, so neither imports the other's
caller (no import cycle).  The spec syntax is described in
:mod:`swellgrow.analysis.sensitivity`.
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = [
    "SWEEP_METHODS",
    "SWEEP_SERIES",
    "OutputSpec",
    "parse_output_spec",
]

#: Sweep methods.
SWEEP_METHODS = ("grid", "latin_hypercube", "sobol", "sobol_sensitivity")
#: Time series a sweep can keep (common to both models).
SWEEP_SERIES = ("J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")


def _records_arrest(model: str) -> bool:
    # asked of the model (an unknown name is reported where the model is checked)
    from swellgrow.models.registry import MODELS

    return model in MODELS and "arrest_time" in MODELS[model].event_names


class OutputSpec(NamedTuple):
    """A scalar output: ``kind`` ``"series"`` (``series`` at ``time``) or ``"arrest_time"``."""

    spec: str
    kind: str
    series: str | None
    time: float | None


def parse_output_spec(spec: str, *, model: str, t_end: float) -> OutputSpec:
    """Parse ``SERIES@TIME``, ``SERIES@end`` or ``arrest_time`` (``ValueError`` if invalid)."""
    if spec == "arrest_time":
        if not _records_arrest(model):
            raise ValueError("arrest_time is recorded by the uniform model only")
        return OutputSpec(spec, "arrest_time", None, None)
    if "@" not in spec:
        raise ValueError(
            f"{spec!r}: expected SERIES@TIME, SERIES@end or arrest_time "
            f"(SERIES one of {', '.join(SWEEP_SERIES)})"
        )
    series, _, when = spec.partition("@")
    if series not in SWEEP_SERIES:
        raise ValueError(f"{spec!r}: {series!r} is not one of {', '.join(SWEEP_SERIES)}")
    if when == "end":
        return OutputSpec(spec, "series", series, float(t_end))
    try:
        t = float(when)
    except ValueError:
        raise ValueError(f"{spec!r}: {when!r} is not a time (a number or 'end')") from None
    if not 0 <= t <= t_end:
        raise ValueError(f"{spec!r}: time {t:g} is outside [0, t_end = {t_end:g}]")
    return OutputSpec(spec, "series", series, t)
