"""A small text progress bar for long operations, shown only when asked (``progress=True``).

It writes one line to standard error and rewrites it in place (``\\r``), which terminals and
Jupyter both render as a moving bar. No dependency: moro's long loops are few and coarse
(chunks of samples, IK targets, links of a symbolic derivation).
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

from moro._model.checks import flag
from moro.errors import InvalidTypeError


class ProgressBar:
    """``with ProgressBar(total, "label", enabled) as bar: ... bar.update()``.

    Disabled bars cost one attribute test per update. Redraws at most ten times a second, and
    always at the end, with the elapsed time.
    """

    WIDTH = 30

    def __init__(
        self, total: int, label: str, enabled: bool = True, stream: TextIO | None = None
    ) -> None:
        try:
            self.enabled = flag(enabled, "progress")
        except InvalidTypeError:
            raise InvalidTypeError(
                "progress",
                enabled,
                "True or False",
                f"progress must be True or False, got {enabled!r}",
            ) from None
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.done = 0
        self._started = time.perf_counter()
        self._drawn_at = -1.0

    def __enter__(self) -> ProgressBar:
        self._draw(force=True)
        return self

    def __exit__(self, exc_type, *exc_info) -> None:
        if exc_type is None:
            self.done = self.total  # work that was already cached completes at once
        if self.enabled:
            self._draw(force=True)
            self.stream.write("\n")
            self.stream.flush()

    def update(self, steps: int = 1) -> None:
        """Mark ``steps`` more units of work done."""
        self.done = min(self.done + steps, self.total)
        self._draw(force=self.done == self.total)

    def _draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._drawn_at < 0.1:
            return
        self._drawn_at = now
        filled = round(self.WIDTH * self.done / self.total)
        bar = "#" * filled + "-" * (self.WIDTH - filled)
        elapsed = now - self._started
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total} {elapsed:.1f} s")
        self.stream.flush()
