"""Shared behaviour of results sampled in time (trajectories, simulations)."""

from __future__ import annotations

from moro._display.html import fields_table


class TimeSampled:
    """Mixin for results with a 1-D time array ``t`` (seconds): ``samples``, ``duration``, display.

    ``_display_fields`` names the attributes shown in the notebook table.
    """

    _display_fields: tuple[str, ...] = ("samples", "duration")

    @property
    def samples(self) -> int:
        """Number of time samples N."""
        return int(self.t.size)

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` in seconds."""
        return float(self.t[-1] - self.t[0])

    def _repr_html_(self) -> str:
        return fields_table(self, self._display_fields)
