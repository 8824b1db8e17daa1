"""Adaptive explicit integration with dense output, output times and events.

A thin, explicit loop around :class:`scipy.integrate.DOP853` so that the caller gets
honest statistics (accepted steps, right-hand-side evaluations) and a clean stop
at an event root located on the dense output.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from swellgrow.errors import ConvergenceError
from swellgrow.physics.roots import brentq

__all__ = ["Event", "Segment", "integrate"]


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
    armed = {ev.name: _event_value(ev, t0, y0, seg) for ev in events}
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
            g_now = _event_value(ev, t_hi, solver.y, seg)
            if armed[ev.name] < 0 <= g_now:
                dense = solver.dense_output() if dense is None else dense
                roots[ev.name] = (_locate(ev, dense, t_lo, t_hi, seg), ev.terminal)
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


def _event_value(ev: Event, t: float, y: np.ndarray, seg: Segment) -> float:
    """``ev.fun(t, y)``, checked: a NaN or infinite value cannot be bracketed."""
    value = float(ev.fun(t, y))
    if not np.isfinite(value):
        raise ConvergenceError(
            f"event {ev.name!r}: its function is {value} at t = {t:.10g}", time=t, partial=seg
        )
    return value


def _locate(ev: Event, dense, t_lo: float, t_hi: float, seg: Segment) -> float:
    """The root of ``ev`` in a step ``[t_lo, t_hi]`` in which its sign changed.

    The sign change was seen at the solver's nodes; on the dense output the two ends
    must show it again.  If they do not (an event function with round-off noise of its
    own, e.g. an inner solve resolved to a few ulps only), there is no bracket:
    a :class:`ConvergenceError` with the time, never brentq's ``ValueError``.
    """

    def f(t: float) -> float:
        return _event_value(ev, t, dense(t), seg)

    f_lo, f_hi = f(t_lo), f(t_hi)
    if f_hi == 0.0:  # a root exactly at the step's end (a terminal stop there)
        return t_hi
    if not (f_lo <= 0.0 < f_hi):
        raise ConvergenceError(
            f"event {ev.name!r}: changed sign in [{t_lo:.10g}, {t_hi:.10g}] but not on the dense "
            f"output ({f_lo:.3g} at the start, {f_hi:.3g} at the end); the event function is "
            "not resolved this finely",
            time=t_lo,
            partial=seg,
        )
    return float(brentq(f, t_lo, t_hi, xtol=1e-14, rtol=1e-15))
