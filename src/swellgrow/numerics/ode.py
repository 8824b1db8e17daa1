"""Adaptive explicit integration with dense output, output times and events.

A thin, explicit loop around :class:`scipy.integrate.DOP853` so that the caller gets
honest statistics (accepted steps, right-hand-side evaluations) and a clean stop
at an event root located on the dense output (by :mod:`swellgrow.numerics.events`,
the locator every model uses; :class:`Event` is that module's).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from swellgrow.errors import ConvergenceError
from swellgrow.numerics.events import (
    Crossing,
    Event,
    crossed,
    evaluate,
    locate,
    on_interpolant,
    ordered,
)

__all__ = ["Event", "Segment", "integrate"]


@dataclass
class Segment:
    """What one call of :func:`integrate` produced."""

    t: list[float] = field(default_factory=list)
    y: list[np.ndarray] = field(default_factory=list)
    t_final: float = 0.0
    y_final: np.ndarray | None = None
    event_time: float | None = None
    event_times: dict[str, float] = field(default_factory=dict)
    steps: int = 0
    nfev: int = 0


def integrate(
    fun: Callable[[float, np.ndarray], np.ndarray],
    t0: float,
    y0: np.ndarray,
    t1: float,
    *,
    rtol: float,
    atol: float,
    t_out: np.ndarray,
    events: tuple[Event, ...] = (),
    max_steps: int = 1_000_000,
) -> Segment:
    """Integrate ``y' = fun(t, y)`` from ``t0`` to ``t1`` (or to the first event root).

    ``t_out`` values inside ``[t0, t_stop]`` are recorded from the dense output.
    The first root of each event is located on the dense output to round-off and
    stored in ``event_times``; a terminal one stops the integration there.
    Raises :class:`ConvergenceError` if the step size collapses, or if an event
    function is not finite or cannot be bracketed on the dense output (a noisy
    function whose sign change in a step is not seen again at the step's ends);
    ``partial`` is the :class:`Segment` so far.
    """
    seg = Segment()
    y0 = np.atleast_1d(np.asarray(y0, dtype=float))
    t_out = np.asarray(t_out, dtype=float)
    pending = list(t_out[(t_out >= t0) & (t_out <= t1)])
    if pending and pending[0] == t0:
        seg.t.append(t0)
        seg.y.append(y0.copy())
        pending.pop(0)
    if t1 <= t0:
        seg.t_final, seg.y_final = t0, y0
        return seg
    from scipy.integrate import DOP853  # imported here: scipy.integrate is slow to import

    solver = DOP853(fun, t0, y0, t1, rtol=rtol, atol=atol)
    try:
        _march(solver, seg, pending, events, t0, y0, max_steps)
    except ConvergenceError as exc:
        if exc.time is not None:
            raise
        # raised by fun or an event function (an inner solve): give it the time
        raise ConvergenceError(
            f"{exc} (in the step from t = {solver.t:.10g})",
            time=solver.t,
            residual=exc.residual,
            partial=seg if exc.partial is None else exc.partial,
        ) from exc
    seg.nfev = solver.nfev
    return seg


def _march(solver, seg: Segment, pending: list, events, t0: float, y0, max_steps: int) -> None:
    """The step loop of :func:`integrate`: fills ``seg`` up to the end or a terminal root."""
    armed = {ev.name: evaluate(ev, t0, y0, partial=seg) for ev in events}
    while solver.status == "running":
        if seg.steps >= max_steps:
            raise ConvergenceError(f"more than {max_steps} steps", time=solver.t, partial=seg)
        msg = solver.step()
        if solver.status == "failed":
            raise ConvergenceError(f"time integration failed: {msg}", time=solver.t, partial=seg)
        seg.steps += 1
        t_lo, t_hi = solver.t_old, solver.t
        t_stop = t_hi
        # DOP853's interpolant costs three extra evaluations of fun: build it only for
        # steps that hold an output time or an event root.  Each event is evaluated and
        # located before the next one is evaluated (the event functions share the
        # equilibrium solver's last root as their guess: this order is part of the result)
        dense = None
        found: list[Crossing] = []
        for ev in events:
            if ev.name not in armed:
                continue
            g_now = evaluate(ev, t_hi, solver.y, partial=seg)
            if crossed(ev, armed[ev.name], g_now):
                dense = solver.dense_output() if dense is None else dense
                value = on_interpolant(ev, dense, partial=seg)
                root = locate(ev, t_lo, t_hi, armed[ev.name], g_now, value, partial=seg)
                found.append(Crossing(ev.name, root, ev.terminal))
            else:
                armed[ev.name] = g_now
        found = ordered(found)  # those beyond a terminal root lie outside this segment
        stops = [crossing.t for crossing in found if crossing.terminal]
        if stops:  # the earliest terminal root ends the segment, even at the step's end
            t_stop = seg.event_time = stops[0]
        for crossing in found:
            seg.event_times[crossing.name] = crossing.t
            del armed[crossing.name]
        while pending and pending[0] <= t_stop:
            tp = pending.pop(0)
            seg.t.append(tp)
            if tp == t_hi:
                seg.y.append(solver.y.copy())
            else:
                dense = solver.dense_output() if dense is None else dense
                seg.y.append(dense(tp))
        if seg.event_time is not None:
            if t_stop == t_hi:
                seg.t_final, seg.y_final = t_stop, solver.y.copy()
            else:
                dense = solver.dense_output() if dense is None else dense
                seg.t_final, seg.y_final = t_stop, dense(t_stop)
            break
    else:
        seg.t_final, seg.y_final = solver.t, solver.y.copy()
