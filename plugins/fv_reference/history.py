"""The conserved totals over time, in bounded memory.

Rows ``(t, values...)``, one per step (step 0 is the initial state), kept in
a preallocated array of ``capacity`` rows. Every step is kept until the
array is full; then every other row is dropped and only every second step is
kept from then on (the stride doubles each time it fills), so a run of any
length keeps between ``capacity / 2`` and ``capacity`` rows, evenly spaced
in steps and starting with step 0; :meth:`rows` ends with the last step
offered even if the stride skipped it, so the final totals (what the drift
checks use) are always there.
"""

from __future__ import annotations

import numpy as np

CAPACITY = 1 << 14  # rows: a plot needs no more; Euler's 7 columns take 0.9 MB


class History:
    def __init__(self, width: int, capacity: int = CAPACITY):
        if capacity < 2 or capacity % 2:
            raise ValueError("the capacity of a history is an even number >= 2")
        self.data = np.empty((capacity, 1 + width))
        self.kept = 0          # rows of data in use
        self.stride = 1        # steps between kept rows
        self.offered = 0       # steps offered so far (the next one is step `offered`)
        self.last = None       # the last row offered
        self.last_kept = -1    # its step, if it was kept

    def extend(self, block: np.ndarray) -> None:
        """Offer the rows of the next ``len(block)`` steps."""
        if len(block) == 0:
            return
        first = self.offered
        self.offered += len(block)
        self.last = block[-1].copy()
        steps = np.arange(first, self.offered)
        while True:
            take = np.nonzero(steps % self.stride == 0)[0]
            room = len(self.data) - self.kept
            n = min(len(take), room)
            self.data[self.kept:self.kept + n] = block[take[:n]]
            self.kept += n
            if n:
                self.last_kept = int(steps[take[n - 1]])
            if n == len(take):
                return
            self.data[:len(self.data) // 2] = self.data[::2].copy()
            self.kept = len(self.data) // 2
            self.stride *= 2
            steps, block = steps[take[n]:], block[take[n]:]

    def rows(self) -> np.ndarray:
        """The rows kept, ending with the last step offered."""
        if self.last is not None and self.last_kept != self.offered - 1:
            if self.kept == len(self.data):
                self.kept -= 1  # the last row kept gives way to the final state
            self.data[self.kept] = self.last
            self.kept += 1
            self.last_kept = self.offered - 1
        return self.data[:self.kept]
