"""A one-line progress display on a terminal (silent otherwise)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressLine:
    """``progress(t)`` callback printing the simulated time reached and the step count."""

    def __init__(
        self,
        t_end: float,
        unit: str,
        scale: float = 1.0,
        stream: TextIO | None = None,
        interval: float = 0.2,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t_end, self.unit, self.scale, self.interval = t_end, unit, scale, interval
        self.steps = 0
        self._last = 0.0

    def __call__(self, t: float) -> None:
        self.steps += 1
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.interval:
            return
        self._last = now
        frac = min(1.0, t / self.t_end) if self.t_end > 0 else 1.0
        bar = "#" * int(30 * frac)
        self.stream.write(
            f"\r[{bar:<30}] t = {t * self.scale:.4g} / {self.t_end * self.scale:.4g} {self.unit}"
            f"  {self.steps} steps"
        )
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
