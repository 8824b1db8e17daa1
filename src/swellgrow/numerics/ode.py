"""Adaptive explicit integration with dense output, output times and events.

A thin, explicit loop around :class:`scipy.integrate.DOP853` so that the caller gets
honest statistics (accepted steps, right-hand-side evaluations) and a clean stop
at an event root located on the dense output.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import DOP853
from scipy.optimize import brentq

from swellgrow.errors import ConvergenceError


@dataclass(frozen=True)
class Event:
    """A root of ``fun(t, y)`` crossed from negative to non-negative.

    A ``terminal`` event ends the integration at its root; others are only recorded.
    """

    name: str
    fun: Callable[[float, np.ndarray], float]
    terminal: bool = False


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
    Raises :class:`ConvergenceError` if the step size collapses; ``partial`` is the
    :class:`Segment` so far.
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
    solver = DOP853(fun, t0, y0, t1, rtol=rtol, atol=atol)
    armed = {ev.name: ev.fun(t0, y0) for ev in events}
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
        # steps that hold an output time or an event root
        dense = None
        roots: dict[str, tuple[float, bool]] = {}
        for ev in events:
            if ev.name not in armed:
                continue
            g_now = ev.fun(t_hi, solver.y)
            if armed[ev.name] < 0 <= g_now:
                dense = solver.dense_output() if dense is None else dense
                root = float(
                    brentq(
                        lambda t, f=ev.fun, d=dense: f(t, d(t)), t_lo, t_hi, xtol=1e-14, rtol=1e-15
                    )
                )
                roots[ev.name] = (root, ev.terminal)
            else:
                armed[ev.name] = g_now
        terminal = [root for root, is_terminal in roots.values() if is_terminal]
        if terminal:  # the earliest terminal root ends the segment, even at the step's end
            t_stop = seg.event_time = min(terminal)
        for name, (root, _) in roots.items():
            if root <= t_stop:  # a root beyond the stop lies outside this segment
                seg.event_times[name] = root
                del armed[name]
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
    seg.nfev = solver.nfev
    return seg
