"""A one-line progress display on a terminal (silent otherwise), with an ETA."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

__all__ = ["ProgressLine", "format_duration"]


def format_duration(seconds: float) -> str:
    """``seconds`` as ``0.4s``, ``12s``, ``3:04`` or ``1:02:03``; ``?`` if unknown."""
    if not seconds >= 0 or seconds == float("inf"):
        return "?"
    if seconds < 9.95:
        return f"{seconds:.1f}s"
    s = int(round(seconds))
    if s < 60:
        return f"{s}s"
    h, rest = divmod(s, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class ProgressLine:
    """``progress(t)`` callback showing the simulated time reached, the steps and an ETA.

    Redrawn in place (a carriage return) at most every ``interval`` seconds, and only
    when ``stream`` is a terminal.  The ETA extrapolates the wall time spent so far
    over the simulated time still to go (the cost per unit of simulated time is
    taken as constant: a guess that the run refines as it goes; ``?`` before
    :attr:`ETA_AFTER` of the run, where it would be noise).  :meth:`close` leaves a
    final frame: the time reached and the steps, followed by ``done`` (or what
    stopped the run) and the wall time taken.
    """

    #: The fraction of the simulated time after which an ETA is shown.
    ETA_AFTER = 0.01

    def __init__(
        self,
        t_end: float,
        unit: str,
        scale: float = 1.0,
        stream: TextIO | None = None,
        interval: float = 0.2,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t_end, self.unit, self.scale, self.interval = t_end, unit, scale, interval
        self.steps = 0
        self.t: float | None = None
        self._clock = clock
        self._start = clock()
        self._last = -float("inf")
        self._drawn: tuple[float, int] | None = None  # (t, steps) of the frame on screen
        self._closed = False

    def _fraction(self, t: float) -> float:
        return min(1.0, max(0.0, t / self.t_end)) if self.t_end > 0 else 1.0

    def frame(self, t: float, now: float, final: bool = False) -> str:
        """The line at simulated time ``t`` and clock ``now`` (no ``\\r``).

        Before the end: the wall time so far and the ETA; ``final`` (or at ``t_end``)
        neither, :meth:`close` adds the status and the time taken.
        """
        frac = self._fraction(t)
        text = (
            f"[{'#' * int(30 * frac):<30}] t = {t * self.scale:.4g} / "
            f"{self.t_end * self.scale:.4g} {self.unit}  {self.steps} steps"
        )
        if final or frac >= 1.0:
            return text
        elapsed = now - self._start
        eta = elapsed * (1.0 - frac) / frac if frac >= self.ETA_AFTER else float("inf")
        return f"{text}  {format_duration(elapsed)}, ETA {format_duration(eta)}"

    def _draw(self, text: str) -> None:
        # ESC[K clears what a longer previous frame left to the right of this one
        self.stream.write(f"\r{text}\x1b[K")
        self.stream.flush()

    def __call__(self, t: float) -> None:
        self.steps += 1
        self.t = t
        if not self.enabled:
            return
        now = self._clock()
        if now - self._last < self.interval:
            return
        self._last = now
        self._draw(self.frame(t, now))
        self._drawn = (t, self.steps)

    def close(self, status: str = "done") -> None:
        """End the line with a final frame, ``status`` (``done``, ``failed``, ...) and the time.

        The final frame is drawn only if the line does not show it already (steps came
        after the last redraw, or it still shows an ETA), so a line that shows the end
        is completed rather than drawn again.
        """
        if not self.enabled or self._closed:
            return
        self._closed = True
        now = self._clock()
        if self.t is None:
            self._draw(f"t = 0 / {self.t_end * self.scale:.4g} {self.unit}  0 steps")
        elif self._drawn != (self.t, self.steps) or self._fraction(self.t) < 1.0:
            self._draw(self.frame(self.t, now, final=True))
        self.stream.write(f"  {status} in {format_duration(now - self._start)}\n")
        self.stream.flush()
