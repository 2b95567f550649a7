"""Receive time -> sim time for a recorder under ``use_sim_time``: the sim time of the newest
``/clock`` that had arrived when a message arrived (both receive times from DDS)."""
from __future__ import annotations

import bisect


class ClockMap:
    """The recent ``/clock`` samples by receive time (the last few thousand are kept)."""

    def __init__(self, keep: int = 4096) -> None:
        self._keep = keep
        self.received: list[int] = []     # receive wall ns, in receive order
        self.sim: list[int] = []          # their sim ns

    def add(self, received_ns: int, sim_ns: int) -> None:
        self.received.append(received_ns)
        self.sim.append(sim_ns)
        if len(self.received) > self._keep:
            cut = self._keep // 4
            del self.received[:-cut], self.sim[:-cut]

    def __bool__(self) -> bool:
        return bool(self.sim)

    def at(self, received_ns: int) -> int | None:
        """Sim time of the newest /clock received at or before ``received_ns`` (the oldest one
        kept for a message older than all of them; None before the first)."""
        i = bisect.bisect_right(self.received, received_ns)
        if i == 0:
            return self.sim[0] if self.sim else None
        return self.sim[i - 1]
