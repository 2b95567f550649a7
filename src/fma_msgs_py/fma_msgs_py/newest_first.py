"""Raw messages of a fast stream kept for a slower loop (a 50 Hz controller on 200 Hz estimates):
each is only kept, as bytes with its receive time, and decoded at the loop's next tick newest
first until one is accepted; older ones are never looked at (the newest would replace them)."""
from __future__ import annotations

from collections.abc import Callable


class NewestFirst:
    """At most ``depth`` raw messages, handed out newest first by :meth:`take`."""

    def __init__(self, now: Callable[[], float], depth: int = 16) -> None:
        self._now, self._depth = now, depth
        self._kept: list[tuple[bytes, float]] = []

    def keep(self, data: bytes) -> None:
        """Subscription callback (raw): keep ``data`` with the time it arrived."""
        self._kept.append((data, self._now()))
        if len(self._kept) > self._depth:
            del self._kept[:-self._depth]

    def take(self, accept: Callable[[bytes, float], bool]) -> None:
        """``accept(data, received)`` newest first until it returns True; empties the buffer."""
        batch, self._kept = self._kept, []
        for data, received in reversed(batch):
            if accept(data, received):
                return

    def clear(self) -> None:
        self._kept.clear()
