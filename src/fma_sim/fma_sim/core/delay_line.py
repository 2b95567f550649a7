"""A transport delay: items go in with a release time and come out, in order, once it has passed."""
from __future__ import annotations

import heapq
import itertools
from typing import Generic, TypeVar

T = TypeVar('T')


class DelayLine(Generic[T]):
    """Priority queue on release time; ties keep insertion order."""

    def __init__(self, max_items: int = 10_000) -> None:
        self._heap: list[tuple[float, int, T]] = []
        self._count = itertools.count()
        self.max_items = max_items
        self.dropped_overflow = 0

    def push(self, release_time: float, item: T) -> None:
        if len(self._heap) >= self.max_items:
            heapq.heappop(self._heap)        # never grow without bound; oldest goes first
            self.dropped_overflow += 1
        heapq.heappush(self._heap, (release_time, next(self._count), item))

    def pop_due(self, now: float) -> list[T]:
        """Every item whose release time is at or before ``now``, oldest first."""
        out = []
        while self._heap and self._heap[0][0] <= now + 1e-12:
            out.append(heapq.heappop(self._heap)[2])
        return out

    def clear(self) -> None:
        self._heap.clear()

    def __len__(self) -> int:
        return len(self._heap)
