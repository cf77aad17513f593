"""Per-update diagnostics of a system (wall times), kept outside the Context (docs/design.md)."""

from __future__ import annotations

import numpy as np


class UpdateLog:
    """One row per update that ran: [t (s, the context's time), *``columns``].

    A diagnostic for benchmarks, not state: no output and no update reads it, so a
    wall time recorded here cannot make two runs of the same seed differ. Every
    context of the system appends to the same log (a simulation uses one context;
    :meth:`clear` between runs on one diagram).
    """

    def __init__(self, columns: tuple[str, ...]):
        self.columns = tuple(columns)
        self._rows: list[tuple[float, ...]] = []

    def record(self, time: float, *values: float) -> None:
        if len(values) != len(self.columns):
            raise ValueError(f"expected {len(self.columns)} values {self.columns}, "
                             f"got {len(values)}")
        self._rows.append((float(time), *map(float, values)))

    def clear(self) -> None:
        self._rows.clear()

    def __len__(self) -> int:
        return len(self._rows)

    def times(self) -> np.ndarray:
        """(N,) when each update ran (s)."""
        return self.rows()[:, 0]

    def values(self) -> np.ndarray:
        """(N, len(columns)): the rows without their time."""
        return self.rows()[:, 1:]

    def rows(self) -> np.ndarray:
        """(N, 1 + len(columns)), in the order the updates ran."""
        return np.array(self._rows, float).reshape(-1, 1 + len(self.columns))
