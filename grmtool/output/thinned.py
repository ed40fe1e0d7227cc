"""A thinned copy of a stream of Results for the plots (:class:`Thinned`): bounded memory
whatever the run's length."""
from __future__ import annotations

import numpy as np

from ..analysis.results import Results, concatenate

PLOT_POINTS = 20_000


class Thinned:
    """Keeps every k-th chunk sample, doubling k whenever more than 2 * points are kept."""

    def __init__(self, points: int = PLOT_POINTS):
        self.points = points
        self.stride = 1
        self.offset = 0
        self.parts: list[Results] = []
        self.kept = 0

    def add(self, r: Results) -> None:
        from ..analysis.results import take
        # a long chunk: thin what is kept so far first, so as not to copy all of this one
        while r.samples > 2 * self.points * self.stride:
            if self.parts:
                merged = concatenate(self.parts)
                self.parts = [take(merged, np.arange(0, merged.samples, 2))]
                self.kept = self.parts[0].samples
            self.stride *= 2
        first = (-self.offset) % self.stride
        idx = np.arange(first, r.samples, self.stride)
        self.offset += r.samples
        if idx.size:
            self.parts.append(take(r, idx))
            self.kept += idx.size
        if self.kept > 2 * self.points:
            merged = concatenate(self.parts)
            self.parts = [take(merged, np.arange(0, merged.samples, 2))]
            self.kept = self.parts[0].samples
            self.stride *= 2

    def result(self) -> Results | None:
        return concatenate(self.parts) if self.parts else None
