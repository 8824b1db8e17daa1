"""The ``[stability]`` check of a spherical run: its degrees, margins and onset.

A spherical scenario with a ``[stability]`` table has the state saved at each output
time analysed against non-spherical modes ``Y_l`` with the growth frozen
(:mod:`swellgrow.numerics.spherical_stability`, imported only when a run checks
stability).  :class:`swellgrow.models.spherical.SphericalDriver` records the states and
calls these helpers: the degrees analysed, the margins of each state, the lowest margin
and its degree at each output time, the first time a margin crosses zero, and the first
time the surface passes the creasing estimate
(:func:`~swellgrow.physics.surface_instability.crease_equibiaxial_stretch`), and the
first time the centre's tension passes the cavitation estimate
(:func:`~swellgrow.physics.cavitation.cavitation_tension`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable

import numpy as np

from swellgrow.errors import ConvergenceError
from swellgrow.models.blas_threads import one_blas_thread
from swellgrow.numerics import spherical_fv as fv
from swellgrow.physics.cavitation import tension_over_threshold
from swellgrow.physics.solids import NEO_HOOKEAN, SolidEnergy
from swellgrow.physics.surface_instability import CREASE_STRETCH_RATIO, crease_equibiaxial_stretch
from swellgrow.scenario.schema import StabilitySpec

__all__ = [
    "cavitation_note",
    "cavitation_time",
    "central_cavitation_margin",
    "crease_note",
    "crease_time",
    "estimate_events",
    "first_crossing",
    "instability_note",
    "lowest_margins",
    "state_margins",
    "stability_modes",
    "surface_hoop_stretch",
]


def stability_modes(spec: StabilitySpec) -> np.ndarray:
    """The degrees ``l`` of a ``[stability]`` table (its list, or those of ``"auto"``).

    ``"auto"``: 2 to 6, then about ``per_decade`` degrees per decade, log-spaced from 7 to
    ``ell_max`` (short waves: the critical band of a compressed rim is broad, so a coarse
    logarithmic sampling finds the onset to within the band, see docs/stability.md).
    """
    if spec.modes is not None:
        return np.array(spec.modes, dtype=int)
    ell_max = int(spec.ell_max)
    low = np.arange(2, min(6, ell_max) + 1)
    if ell_max <= 6:
        return low.astype(int)
    n = max(2, int(round(spec.per_decade * math.log10(ell_max / 7.0))) + 1)
    high = np.round(np.geomspace(7, ell_max, n)).astype(int)
    return np.unique(np.concatenate([low, high])).astype(int)


def state_margins(
    model: fv.SphericalFV,
    states: Iterable[tuple[float, np.ndarray, float]],
    ells: np.ndarray,
    *,
    drained: bool,
) -> list[np.ndarray]:
    """The margins of the degrees ``ells`` of each state, one row per state.

    Parameters
    ----------
    model : swellgrow.numerics.spherical_fv.SphericalFV
        The run's discretisation, whose unknowns the states are.
    states : iterable of (float, numpy.ndarray, float)
        ``(t, x, pressure)``: the time, the solver's state and the pressure ``P_b/G``
        recorded at that output time (the loading's state, a shell's contact or its
        burst, may have moved on since, or be a checkpoint's).
    ells : numpy.ndarray
        The degrees ``l``, as :func:`stability_modes` gives them.
    drained : bool
        The drained (swelling re-equilibrated) or undrained analysis.

    Returns
    -------
    list of numpy.ndarray
        One row of ``ells.size`` margins per state, in ``G/R0^2``; ``NaN`` where the
        eigen-solve of a degree failed (the other degrees still say where the state
        stands).  The eigenproblems are small and dense: they run on one BLAS thread
        (:func:`~swellgrow.models.blas_threads.one_blas_thread`).
    """
    states = list(states)
    if not states:
        return []
    # imported here, not with the module: only a run with a [stability] check needs it
    from swellgrow.numerics import spherical_stability as stab

    rows = []
    with one_blas_thread():
        for t, x, pressure in states:
            base = stab.BaseState.from_solver(model, x, t)
            base = dataclasses.replace(base, pressure=pressure)
            ms = stab.ModeStiffness.of(base, drained=drained)
            row = np.full(ells.size, np.nan)
            for k, ell in enumerate(ells):
                try:
                    row[k] = stab.margin(ms, int(ell))
                except ConvergenceError:
                    pass  # left NaN: the other degrees still say where the state stands
            rows.append(row)
    return rows


def lowest_margins(values: np.ndarray, ells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The smallest margin at each output time, and its degree.

    Parameters
    ----------
    values : numpy.ndarray
        Margins, shape ``(n_times, ells.size)``; ``NaN`` for a failed eigen-solve.
    ells : numpy.ndarray
        The degrees of the columns of ``values``.

    Returns
    -------
    stability_margin, critical_mode : numpy.ndarray
        Shape ``(n_times,)`` each: the least finite margin and its degree (as a float),
        both ``NaN`` at a time whose every margin is ``NaN``.
    """
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(values).any(axis=1)
        low = np.where(
            finite, np.nanmin(np.where(np.isfinite(values), values, np.inf), axis=1), np.nan
        )
        j = np.argmin(np.where(np.isfinite(values), values, np.inf), axis=1)
    return low, np.where(finite, ells[j].astype(float), np.nan)


def first_crossing(t: np.ndarray, values: np.ndarray, ells: np.ndarray):
    """The first zero crossing of any column of ``values`` (margins at times ``t``).

    Linear interpolation between the output times that bracket it.  Returns
    ``(t_c, ell_c)``, or ``(None, None)`` when every margin stays positive (NaN margins,
    of a mode whose eigen-solve failed, are ignored).
    """
    best_t, best_ell = math.inf, None
    for j in range(values.shape[1]):
        v = values[:, j]
        neg = np.nonzero(v <= 0.0)[0]
        if neg.size == 0:
            continue
        i = int(neg[0])
        if i == 0:
            tc = float(t[0])
        elif not np.isfinite(v[i - 1]):
            continue
        else:
            tc = float(t[i - 1] + (t[i] - t[i - 1]) * v[i - 1] / (v[i - 1] - v[i]))
        if tc < best_t:
            best_t, best_ell = tc, int(ells[j])
    return (None, None) if best_ell is None else (best_t, best_ell)


def instability_note(
    t_c: float, ell_c: int, t: np.ndarray, r_surface: np.ndarray, *, drained: bool
) -> str:
    """What a result's message says of the loss of stability at ``t_c`` in mode ``ell_c``.

    ``t`` and ``r_surface`` are the output times and the surface radius ``r/R0`` there
    (interpolated at ``t_c`` for the wavelength).
    """
    r_s = float(np.interp(t_c, t, r_surface)) if t.size else math.nan
    kind = "drained" if drained else "undrained"
    return (
        f"the spherical state loses stability at t = {t_c:.4g} tau_g ({kind}, frozen growth; "
        f"first mode l = {ell_c} of those analysed, wavelength 2 pi r/l = "
        f"{2 * math.pi * r_s / ell_c:.3g} R0): results beyond t = {t_c:.4g} follow the "
        "symmetric branch, which a non-spherical perturbation would leave"
    )


def surface_hoop_stretch(profiles: dict[str, np.ndarray], R: np.ndarray) -> np.ndarray:
    """The surface hoop elastic stretch relative to the swollen state, per output time.

    ``r/(R Js^(1/3) lt^g)`` of the outer cell, with ``lt^g = (Jg/(1 + a))^(1/3)`` the
    growth's hoop stretch (``a`` the growth anisotropy).

    Parameters
    ----------
    profiles : dict of numpy.ndarray
        A spherical result's profiles (``r``, ``Js``, ``Jg``, ``anisotropy``), each of shape
        ``(n_times, n_cells)``.
    R : numpy.ndarray
        The reference cell centres (``R0``).
    """
    lt_g = np.cbrt(profiles["Jg"][:, -1] / (1.0 + profiles["anisotropy"][:, -1]))
    return profiles["r"][:, -1] / (R[-1] * np.cbrt(profiles["Js"][:, -1]) * lt_g)


def _first_fall(t: np.ndarray, values: np.ndarray, level: float) -> float | None:
    """The first time ``values`` falls to ``level``, interpolated linearly between the
    output times ``t`` that bracket it; ``t[0]`` if it starts there, ``None`` if never
    (NaN entries are skipped)."""
    below = np.nonzero(np.isfinite(values) & (values <= level))[0]
    if below.size == 0:
        return None
    i = int(below[0])
    if i == 0 or not np.isfinite(values[i - 1]):
        return float(t[i])
    return float(
        t[i - 1] + (t[i] - t[i - 1]) * (values[i - 1] - level) / (values[i - 1] - values[i])
    )


def crease_time(t: np.ndarray, hoop: np.ndarray) -> float | None:
    """The first time the surface hoop stretch ``hoop`` falls to the creasing estimate.

    Linear interpolation between the output times ``t`` that bracket the passage;
    ``None`` when ``hoop`` stays above :func:`crease_equibiaxial_stretch` (NaN entries
    are skipped).
    """
    return _first_fall(t, hoop, crease_equibiaxial_stretch())


def central_cavitation_margin(profiles: dict[str, np.ndarray]) -> np.ndarray:
    """``1 - T/T_cav`` at the centre, per output time (below 0: past the estimate).

    ``T`` is the hydrostatic Cauchy tension ``(T_r + 2 T_theta)/3`` of the innermost
    cell, ``T_cav`` the cavitation estimate
    :func:`~swellgrow.physics.cavitation.cavitation_tension` of its network stretch
    ``(Je Js)^(1/3)``, both in units of ``G``.

    Parameters
    ----------
    profiles : dict of numpy.ndarray
        A spherical result's profiles (``T_r``, ``T_theta``, ``Je``, ``Js``), each of shape
        ``(n_times, n_cells)``.
    """
    tension = (profiles["T_r"][:, 0] + 2.0 * profiles["T_theta"][:, 0]) / 3.0
    return 1.0 - tension_over_threshold(tension, profiles["Je"][:, 0], profiles["Js"][:, 0])


def cavitation_time(t: np.ndarray, margin: np.ndarray) -> float | None:
    """The first time :func:`central_cavitation_margin` ``margin`` falls to 0 (or ``None``)."""
    return _first_fall(t, margin, 0.0)


def cavitation_note(t_cavitation: float) -> str:
    """What a result's message says when the centre passes the cavitation estimate."""
    return (
        f"the centre's hydrostatic tension passes the cavitation estimate 5 mu/2 at t = "
        f"{t_cavitation:.4g} tau_g (incompressible neo-Hookean, undrained, Ball 1982; mu the "
        "network's current shear modulus): a void may open there, which the Y_l analysis "
        "of smooth modes cannot see"
    )


def estimate_events(
    t: np.ndarray, profiles: dict[str, np.ndarray], R: np.ndarray, solid: SolidEnergy
) -> tuple[dict[str, float | None], list[str]]:
    """The creasing and cavitation estimates of a spherical result: events and notes.

    ``crease_time`` (:func:`crease_time` of :func:`surface_hoop_stretch`) and
    ``cavitation_time`` (:func:`cavitation_time` of :func:`central_cavitation_margin`),
    with the notes of those reached.  Both estimates are those of the neo-Hookean solid
    (Hong, Zhao & Suo 2009; Ball 1982): for another ``solid`` neither is evaluated, both
    events are ``None`` and one note says so.
    """
    if solid.name != NEO_HOOKEAN.name:
        note = (
            f"the creasing and cavitation estimates are those of the neo-Hookean solid: not "
            f"evaluated for solid {solid.name!r}"
        )
        return dict(crease_time=None, cavitation_time=None), [note]
    t_cr = crease_time(t, surface_hoop_stretch(profiles, R))
    t_cav = cavitation_time(t, central_cavitation_margin(profiles))
    notes = [crease_note(t_cr)] if t_cr is not None else []
    if t_cav is not None:
        notes.append(cavitation_note(t_cav))
    return dict(crease_time=t_cr, cavitation_time=t_cav), notes


def crease_note(t_crease: float) -> str:
    """What a result's message says when the surface passes the creasing estimate."""
    return (
        f"the surface hoop elastic stretch passes the creasing estimate "
        f"{crease_equibiaxial_stretch():.3f} at t = {t_crease:.4g} tau_g (neo-Hookean energy "
        f"estimate, lambda_normal/lambda_hoop = {CREASE_STRETCH_RATIO:g}, Hong, Zhao & Suo 2009): "
        "from here on a defect may nucleate creases, although the smooth surface is linearly "
        "stable until Biot's threshold"
    )
