"""A one-line progress display on a terminal (silent otherwise), with an ETA."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

__all__ = ["ProgressLine", "format_duration"]


def format_duration(seconds: float) -> str:
    """``seconds`` as ``12s``, ``3:04`` (minutes) or ``1:02:03`` (hours); ``?`` if unknown."""
    if not seconds >= 0 or seconds == float("inf"):
        return "?"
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
    taken as constant: a guess, shown as such by the ``ETA`` label, that the run
    refines as it goes).  :meth:`close` leaves a final frame: the time reached, the
    steps and the wall time taken, followed by ``done`` or what stopped the run.
    """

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
        self._drawn: tuple[float | None, int] | None = None  # (t, steps) on screen
        self._width = 0
        self._closed = False

    def _fraction(self, t: float) -> float:
        return min(1.0, max(0.0, t / self.t_end)) if self.t_end > 0 else 1.0

    def frame(self, t: float, now: float) -> str:
        """The text of the line at simulated time ``t`` and clock ``now`` (no ``\\r``)."""
        frac = self._fraction(t)
        elapsed = now - self._start
        text = (
            f"[{'#' * int(30 * frac):<30}] t = {t * self.scale:.4g} / "
            f"{self.t_end * self.scale:.4g} {self.unit}  {self.steps} steps  "
            f"{format_duration(elapsed)}"
        )
        if frac < 1.0:
            eta = elapsed * (1.0 - frac) / frac if frac > 0 else float("inf")
            text += f"  ETA {format_duration(eta)}"
        return text

    def _draw(self, text: str) -> None:
        # pad over a longer previous frame (an ETA that got shorter leaves no tail)
        self.stream.write("\r" + text.ljust(self._width))
        self._width = max(self._width, len(text))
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
        """End the line with a final frame and ``status`` (e.g. ``done``, ``stopped``).

        The last frame is redrawn only if steps came after it (or none was drawn),
        so a line already showing the end is completed rather than drawn again.
        """
        if not self.enabled or self._closed:
            return
        self._closed = True
        now = self._clock()
        if self.t is not None and self._drawn != (self.t, self.steps):
            self._draw(self.frame(self.t, now))
        elif self.t is None:
            self._draw(f"t = 0 / {self.t_end * self.scale:.4g} {self.unit}  0 steps")
        self.stream.write(f"  {status} in {format_duration(now - self._start)}\n")
        self.stream.flush()
