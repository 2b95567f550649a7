"""Counting the messages a recorder missed, from the DDS publication sequence numbers.

Every DDS writer numbers its samples 1, 2, 3, ... (rclpy hands the number over with the
message info). A reader that sees 41 after 38 from the same writer missed 39 and 40, whatever
dropped them: a best-effort sample overwritten in a full queue, a shared-memory port that was
full while the recorder was stopped, a keep-last history that overflowed. rclpy does not say
*which* writer sent a sample, so the writers of a topic are told apart by their numbering:
each writer is a *stream* whose numbers rise; a sample continues the stream whose last number
is the largest below its own (the gap, if any, is what that writer lost). With one publisher
per topic, which is every sensor stream of fma, the count is exact; with several the total is
exact as long as the numbers of different writers do not interleave within one gap.

A stream first seen at a number above 1 started before the recorder subscribed: those samples
are reported apart, as ``before_start``, not as lost (a transient-local topic delivers its
history; a volatile one never offered them to this reader).
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass, field


@dataclass
class SequenceTracker:
    """Sequence numbers of one topic; :attr:`lost` counts the gaps."""

    lost: int = 0
    received: int = 0
    before_start: int = 0
    _lasts: list[int] = field(default_factory=list)     # sorted last number of each stream

    def add(self, sequence: int | None) -> int:
        """Note one sample; returns how many samples it shows lost (0 when none)."""
        self.received += 1
        if sequence is None or sequence <= 0:
            return 0
        lasts = self._lasts
        i = bisect.bisect_left(lasts, sequence)     # lasts[i - 1] < sequence <= lasts[i]
        if i == 0:
            # below every stream's last number: a writer not seen before
            lasts.insert(0, sequence)
            self.before_start += sequence - 1
            return 0
        gap = sequence - lasts[i - 1] - 1
        lasts[i - 1] = sequence                     # still sorted: lasts[i-1] < seq <= lasts[i]
        self.lost += gap
        return gap

    @property
    def streams(self) -> int:
        """Writers seen so far."""
        return len(self._lasts)


class LossCounter:
    """A :class:`SequenceTracker` per topic."""

    def __init__(self) -> None:
        self.topics: dict[str, SequenceTracker] = {}

    def add(self, topic: str, sequence: int | None) -> int:
        tracker = self.topics.get(topic)
        if tracker is None:
            tracker = self.topics[topic] = SequenceTracker()
        return tracker.add(sequence)

    def lost(self) -> dict[str, int]:
        return {t: s.lost for t, s in self.topics.items()}

    @property
    def total_lost(self) -> int:
        return sum(s.lost for s in self.topics.values())
