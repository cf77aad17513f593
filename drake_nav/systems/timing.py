"""Wall-clock timing of a system's updates, kept outside the Context (docs/design.md)."""

from __future__ import annotations

import numpy as np


class UpdateTimes:
    """A log of update wall times: rows [t (s, the context's time), wall time (ms)].

    A diagnostic for benchmarks, not state: no output and no update reads it, so the
    same seed gives the same run however long the updates take. Every context of the
    system appends to the same log (a simulation uses one context; :meth:`clear`
    between runs on one diagram).
    """

    def __init__(self):
        self._rows: list[tuple[float, float]] = []

    def record(self, time: float, milliseconds: float) -> None:
        self._rows.append((float(time), float(milliseconds)))

    def clear(self) -> None:
        self._rows.clear()

    def __len__(self) -> int:
        return len(self._rows)

    def rows(self) -> np.ndarray:
        """(N, 2): [t (s), wall time (ms)] per update, in the order they ran."""
        return np.array(self._rows, float).reshape(-1, 2)

    def milliseconds(self) -> np.ndarray:
        """(N,) the updates' wall times (ms)."""
        return self.rows()[:, 1]
