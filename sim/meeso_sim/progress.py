"""A small stderr progress bar (no dependency); silent when disabled."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(
        self,
        label: str,
        total: float,
        *,
        enabled: bool = True,
        width: int = 30,
        unit: str | None = None,
    ) -> None:
        self.label = label
        self.unit = unit  # also print "done/total unit" (counts, e.g. tasks across a cluster)
        self.total = max(float(total), 1e-9)
        self.enabled = enabled
        self.width = width
        self.t0 = time.monotonic()
        self._last = -1.0

    def update(self, done: float) -> None:
        if not self.enabled:
            return
        frac = min(max(done / self.total, 0.0), 1.0)
        now = time.monotonic()
        if frac < 1.0 and now - self._last < 0.2:
            return  # redraw at most 5x a second: stderr writes are not free
        self._last = now
        filled = int(frac * self.width)
        bar = "#" * filled + "-" * (self.width - filled)
        count = "" if self.unit is None else f" {done:.0f}/{self.total:.0f} {self.unit}"
        sys.stderr.write(f"\r{self.label} [{bar}] {frac * 100:5.1f}%{count} {now - self.t0:6.1f}s")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            self._last = -1.0
            self.update(self.total)
            sys.stderr.write("\n")
            sys.stderr.flush()
