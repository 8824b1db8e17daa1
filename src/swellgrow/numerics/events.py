"""Events of a time integration: declared as functions ``g(t, y)``, located between steps.

An :class:`Event` is a zero of ``g`` crossed in its ``direction``; a ``terminal`` one
ends the integration (or the segment) at its root.  After each accepted step from
``t_lo`` to ``t_hi`` the integrator evaluates every event at the step's end, and
:func:`find_crossings` tells which events were crossed in the step and where, as
:func:`scipy.integrate.solve_ivp` does (its ``find_active_events`` and
``solve_event_equation``):

* with an interpolant of the step (a stepper's dense output, ``t -> y``), the root of
  ``g(t, y(t))`` is found by ``brentq`` to round-off;
* without one, ``g`` is interpolated linearly between its values at the step's ends
  (the secant root), which is exact when ``g`` is linear in ``t`` over the step.

A root at the step's end (``g(t_hi) = 0`` exactly) is ``t_hi`` itself: an event at a
time the stepper lands on (a burst at a prescribed time) is located there exactly.
The crossings of one step come in the order of their times, up to and including the
first terminal one (those after it lie beyond where the integration stops).

This module knows nothing of models or loadings: the loading of a model declares its
events (:meth:`swellgrow.models.loading.Loading.pending_events`), the model maps its
state to the event functions' argument and records what is found.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from swellgrow.errors import ConvergenceError
from swellgrow.physics.roots import brentq

__all__ = [
    "Crossing",
    "Event",
    "crossed",
    "evaluate",
    "find_crossings",
    "locate",
    "on_interpolant",
    "ordered",
]

#: ``brentq``'s tolerances on a dense interpolant: the root to round-off.
XTOL, RTOL = 1e-14, 1e-15


@dataclass(frozen=True)
class Event:
    """A zero of ``fun(t, y)`` crossed in ``direction``.

    ``direction`` ``+1``: from negative to non-negative (``g_lo < 0 <= g_hi``); ``-1``:
    from positive to non-positive; ``0``: either.  ``terminal``: the integration stops
    at the root.  ``at``: the event is a function of ``t`` alone with its zero at this
    time (a prescribed time), on which a stepper can land instead of locating it.
    """

    name: str
    fun: Callable[[float, Any], float]
    terminal: bool = False
    direction: int = 1
    at: float | None = None


@dataclass(frozen=True)
class Crossing:
    """An event located in a step: its name, the time of its root and whether it is terminal."""

    name: str
    t: float
    terminal: bool


def evaluate(event: Event, t: float, y: Any, *, partial: Any = None) -> float:
    """``event.fun(t, y)`` as a float, checked: a NaN or an infinity cannot be bracketed.

    Raises
    ------
    ConvergenceError
        With ``time = t`` and ``partial`` when the value is not finite.
    """
    value = float(event.fun(t, y))
    if not math.isfinite(value):
        raise ConvergenceError(
            f"event {event.name!r}: its function is {value} at t = {t:.10g}",
            time=t,
            partial=partial,
        )
    return value


def _in_direction(event: Event, up: bool, down: bool) -> bool:
    """``up``, ``down`` or either, as ``event.direction`` (+1, -1, 0) asks."""
    if event.direction > 0:
        return up
    if event.direction < 0:
        return down
    return up or down


def crossed(event: Event, g_lo: float, g_hi: float) -> bool:
    """Whether ``event`` was crossed between the values ``g_lo`` and ``g_hi`` at a step's ends."""
    return _in_direction(event, g_lo < 0.0 <= g_hi, g_lo > 0.0 >= g_hi)


def locate(
    event: Event,
    t_lo: float,
    t_hi: float,
    g_lo: float,
    g_hi: float,
    value: Callable[[float], float] | None = None,
    *,
    partial: Any = None,
) -> float:
    """The root of ``event`` in a step ``[t_lo, t_hi]`` in which it was crossed.

    Parameters
    ----------
    event : Event
        The event (its ``direction`` says which bracket to expect).
    t_lo, t_hi : float
        The step's ends.
    g_lo, g_hi : float
        The event's values there (at the stepper's nodes).
    value : callable, optional
        ``t -> g(t, y(t))`` on the step's interpolant; ``None``: ``g`` linear in ``t``
        between ``g_lo`` and ``g_hi`` (the root in closed form).
    partial : optional
        Handed to a :class:`ConvergenceError` (the integration's result so far).

    Returns
    -------
    float
        The root, in ``[t_lo, t_hi]``; ``t_hi`` when ``g`` is zero there exactly.

    Raises
    ------
    ConvergenceError
        When the interpolant does not show the sign change the nodes showed (an event
        function with round-off noise of its own, e.g. an inner solve resolved to a
        few ulps only): there is no bracket, and the error says so with ``time = t_lo``.
    """
    if value is None:
        if g_hi == 0.0:
            return t_hi
        frac = (-g_lo) / (g_hi - g_lo) if g_hi != g_lo else 1.0
        return t_lo + min(max(frac, 0.0), 1.0) * (t_hi - t_lo)
    f_lo, f_hi = value(t_lo), value(t_hi)
    if f_hi == 0.0:  # a root exactly at the step's end (a terminal stop there)
        return t_hi
    if not _bracketed(event, f_lo, f_hi):
        raise ConvergenceError(
            f"event {event.name!r}: changed sign in [{t_lo:.10g}, {t_hi:.10g}] but not on the "
            f"dense output ({f_lo:.3g} at the start, {f_hi:.3g} at the end); the event "
            "function is not resolved this finely",
            time=t_lo,
            partial=partial,
        )
    return float(brentq(value, t_lo, t_hi, xtol=XTOL, rtol=RTOL))


def _bracketed(event: Event, f_lo: float, f_hi: float) -> bool:
    """Whether the interpolant's values at a step's ends bracket the root (``f_hi != 0``)."""
    return _in_direction(event, f_lo <= 0.0 < f_hi, f_lo >= 0.0 > f_hi)


def find_crossings(
    events: Sequence[Event],
    t_lo: float,
    t_hi: float,
    g_lo: Sequence[float],
    g_hi: Sequence[float],
    interpolant: Callable[[], Callable[[float], Any]] | None = None,
    *,
    partial: Any = None,
) -> list[Crossing]:
    """The events crossed in a step from ``t_lo`` to ``t_hi``, located, in time order.

    Parameters
    ----------
    events : sequence of Event
        The events watched in the step.
    t_lo, t_hi : float
        The step's ends.
    g_lo, g_hi : sequence of float
        Each event's value at the step's ends (same order as ``events``).
    interpolant : callable, optional
        Called (once, and only when some event was crossed) for the step's
        interpolant ``t -> y``: the roots are then found on ``g(t, y(t))`` to
        round-off.  ``None``: each ``g`` linear between its two values.
    partial : optional
        Handed to a :class:`ConvergenceError` (see :func:`locate`, :func:`evaluate`).

    Returns
    -------
    list of Crossing
        Sorted by time (ties in the order of ``events``), ending with the first
        terminal crossing if there is one.
    """
    found: list[Crossing] = []
    dense = None
    for ev, lo, hi in zip(events, g_lo, g_hi, strict=True):
        if not crossed(ev, lo, hi):
            continue
        value = None
        if interpolant is not None:
            dense = interpolant() if dense is None else dense
            value = on_interpolant(ev, dense, partial=partial)
        root = locate(ev, t_lo, t_hi, lo, hi, value, partial=partial)
        found.append(Crossing(ev.name, root, ev.terminal))
    return ordered(found)


def ordered(found: Sequence[Crossing]) -> list[Crossing]:
    """Crossings of one step by time (stable), up to and including the first terminal one."""
    out = sorted(found, key=lambda c: c.t)
    stops = [c.t for c in out if c.terminal]
    if stops:
        out = [c for c in out if c.t <= stops[0]]
    return out


def on_interpolant(
    event: Event, dense: Callable[[float], Any], *, partial: Any = None
) -> Callable[[float], float]:
    """``t -> g(t, y(t))`` on a step's interpolant ``dense``, checked for finite values."""
    return lambda t: evaluate(event, t, dense(t), partial=partial)
