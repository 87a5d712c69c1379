"""The conserved totals over time, in bounded memory.

One row ``(t, values...)`` per recorded step in a preallocated array of
``capacity`` rows. Every step is recorded until the array is full; then
every other row is dropped and only every second step is recorded from
then on (the stride doubles each time it fills), so a run of any length
keeps between ``capacity / 2`` and ``capacity`` rows, evenly spaced in
steps, with the first one; :meth:`finish` adds the last step if it was not
recorded, so the final totals (what the drift checks use) are always there.
"""

from __future__ import annotations

import numpy as np

CAPACITY = 1 << 14  # rows: a plot needs no more; Euler's 7 columns take 0.9 MB


class History:
    def __init__(self, width: int, capacity: int = CAPACITY):
        if capacity < 2 or capacity % 2:
            raise ValueError("the capacity of a history is an even number >= 2")
        self.data = np.empty((capacity, 1 + width))
        self.rows = 0
        self.stride = 1
        self.step = 0          # index of the next step offered to record()
        self.last_step = -1    # step of the last row kept

    def record(self, t: float, values: np.ndarray) -> None:
        """Offer the totals after step ``self.step`` (t = 0: the initial ones)."""
        step = self.step
        self.step += 1
        if step % self.stride:
            return
        if self.rows == len(self.data):
            kept = self.data[::2].copy()
            self.rows = len(kept)
            self.data[:self.rows] = kept
            self.stride *= 2
            if step % self.stride:
                return
        self.data[self.rows, 0] = t
        self.data[self.rows, 1:] = values
        self.rows += 1
        self.last_step = step

    def finish(self, t: float, values: np.ndarray) -> np.ndarray:
        """The rows kept, ending with the last step offered (its ``t`` and ``values``)."""
        if self.step and self.last_step != self.step - 1:
            if self.rows == len(self.data):
                self.rows -= 1  # the last row gives way to the final state
            self.data[self.rows, 0] = t
            self.data[self.rows, 1:] = values
            self.rows += 1
            self.last_step = self.step - 1
        return self.data[:self.rows]
