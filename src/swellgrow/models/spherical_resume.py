"""Whether a checkpoint of a spherical run continues this very run.

:class:`swellgrow.models.spherical.SphericalDriver` resumes from a checkpoint only when
the result would be, bit for bit, that of the run never stopped: same mesh, same
numerics (defaults included), the same output times recorded so far, in the same layout.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from swellgrow.errors import ParameterError
from swellgrow.numerics import spherical_fv as fv

__all__ = ["check_resume"]


def check_resume(
    resume: dict[str, Any],
    n: int,
    numerics: dict[str, Any],
    t_out: np.ndarray,
    t_end: float,
    *,
    series: Sequence[str],
    profiles: Sequence[str],
) -> None:
    """Refuse a checkpoint that would not continue this very run.

    One written with another mesh or other solver settings would give a result that
    is neither the uninterrupted one nor says so.  Defaults count too (they may change
    between versions), so the settings in effect are compared, not the scenario text.
    The recorded outputs must be exactly this scenario's output times up to the
    checkpoint, in the layout this version records.

    Parameters
    ----------
    resume : dict
        The checkpoint's state (see :func:`swellgrow.models.spherical.solve_spherical`).
    n : int
        The number of unknowns of this run's discretisation.
    numerics : dict
        This run's mesh and solver settings in effect.
    t_out : numpy.ndarray
        This scenario's output times.
    t_end : float
        This scenario's end time.
    series, profiles : sequence of str
        The names of the scalars and of the profiles recorded at each output time, in
        the order this version records them.

    Raises
    ------
    ParameterError
        For a checkpoint of another mesh, other numerics, a time outside ``(0, t_end)``,
        other output times or another layout of the recorded outputs.
    """
    width = np.shape(resume["hist_x"])[-1]
    if width != n:
        raise ParameterError(
            f"resume: the checkpoint has {width} unknowns, this scenario {n} "
            f"({n // fv.NVAR} cells): it was written with another mesh"
        )
    # a state without numerics continues with the scenario's settings: a caller's
    # deliberate choice (e.g. fixed steps from an accurate history); the checkpoint
    # files always record them (swellgrow.io.checkpoint refuses one that does not)
    saved = resume.get("numerics")
    if saved is not None and not isinstance(saved, dict):
        raise ParameterError(f"resume: the checkpoint's numerics are not a dict: {saved!r}")
    diff = [
        f"{key} {saved.get(key)!r} -> {value!r}"
        for key, value in numerics.items()
        if saved is not None and saved.get(key) != value
    ]
    if diff:
        raise ParameterError(
            "resume: the checkpoint was written with other numerics (" + ", ".join(diff) + "), "
            "e.g. by a swellgrow with other defaults: continuing would not give that run's "
            "result; run the scenario again from the start"
        )
    hist_t = np.asarray(resume["hist_t"], dtype=float)
    t_ck = float(hist_t[-1]) if hist_t.ndim == 1 and hist_t.size else math.nan
    if not 0.0 < t_ck < t_end:
        raise ParameterError(
            f"resume: the checkpoint time {t_ck!r} is not inside this run (0, {t_end:g})"
        )
    expected = sorted({float(t) for t in t_out if 0.0 <= t <= t_ck})
    out_t = [float(t) for t in resume["out_t"]]
    if out_t != expected:
        raise ParameterError(
            f"resume: the checkpoint at t = {t_ck:.6g} holds outputs at {out_t}, this "
            f"scenario has {expected} up to then"
        )
    layout = dict(series=list(series), profiles=list(profiles))
    if resume.get("out_fields") != layout:
        raise ParameterError(
            f"resume: the checkpoint records the fields {resume.get('out_fields')!r}, "
            f"this version {layout!r}"
        )
    n_cells = n // fv.NVAR
    shapes = {
        "out_x": (len(out_t), n),
        "out_series": (len(out_t), len(series)),
        "out_profiles": (len(out_t), len(profiles), n_cells),
    }
    for key, shape in shapes.items():
        got = np.shape(resume[key])
        if got != shape:
            raise ParameterError(f"resume: the checkpoint's {key} has shape {got}, not {shape}")
