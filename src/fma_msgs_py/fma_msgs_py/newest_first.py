"""Raw messages of a fast stream kept for a slower loop (a 50 Hz controller on 200 Hz estimates):
each is only kept, as bytes with its receive time, and decoded at the loop's next tick newest
first until one is accepted; older ones are never looked at (the newest would replace them)."""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any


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


class NewestReader:
    """A fast stream read by a slower loop: raw messages handed out newest first by :meth:`take`
    at the loop's tick (the controller's 50 Hz loop, the mission's 20 Hz tick, the radio's 10 Hz
    data slots on the 200 Hz estimates).

    Live, the messages wait in the DDS reader's history (a polled subscription on a hidden,
    never-spun ``_<node>_taps`` node, :mod:`fma_msgs_py.polled`) until the tick takes them: no
    executor wake-up and no Python per message. Each message's arrival time in sim time is its
    DDS receive time carried over from the wall clock, kept between the previous take and now.
    In lockstep the subscription is the node's own (the member dispatches it round by round,
    which keeps runs deterministic) and the callback keeps the bytes in a :class:`NewestFirst`.
    """

    def __init__(self, node: Any, spec: Any, now: Callable[[], float], *, depth: int = 16,
                 **names: str) -> None:
        self._node, self._spec, self._names = node, spec, names
        self._now, self._depth = now, depth
        self._kept = NewestFirst(now, depth)
        self._taps: Any = None
        self._polled: Any = None
        self._sub: Any = None
        self._last_take = -math.inf
        self.open()

    @property
    def polled(self) -> bool:
        return self._polled is not None

    def open(self) -> None:
        """Subscribe (again, after :meth:`close`)."""
        if self._polled is not None or self._sub is not None:
            return
        from fma_msgs_py import lockstep_member, topics
        if lockstep_member.current() is not None:
            self._sub = topics.create_subscription(self._node, self._spec, self._kept.keep,
                                                   raw=True, **self._names)
            return
        from rclpy.qos import HistoryPolicy

        from fma_msgs_py.polled import PolledSubscription, create_taps_node
        if self._taps is None:
            self._taps = create_taps_node(self._node.get_name(), context=self._node.context,
                                          namespace=self._node.get_namespace())
        qos = topics.qos_profile(self._spec.qos)
        qos.history, qos.depth = HistoryPolicy.KEEP_LAST, self._depth
        self._polled = PolledSubscription(
            self._taps, topics.message_class(self._spec.msg_type),
            self._node.resolve_topic_name(self._spec.name(**self._names)), qos, raw=True)
        self._last_take = self._now()

    def take(self, accept: Callable[[bytes, float], bool]) -> None:
        """``accept(data, received)`` newest first until it returns True; the rest is dropped."""
        if self._polled is None:
            self._kept.take(accept)
            return
        taken = self._polled.take_all(self._depth)
        while self._polled.take() is not None:      # more than the depth: older, dropped
            pass
        now, wall_ns = self._now(), time.time_ns()
        since, self._last_take = self._last_take, now
        for item in reversed(taken):
            received = now - max(0, wall_ns - item.received_ns) * 1e-9
            if accept(item.message, min(now, max(since, received))):
                return

    def clear(self) -> None:
        """Drop what has arrived."""
        self._kept.clear()
        if self._polled is not None:
            self._polled.take_all()
        self._last_take = self._now()

    def close(self) -> None:
        """Unsubscribe (nothing arrives until :meth:`open`)."""
        self._kept.clear()
        if self._polled is not None:
            self._polled.destroy(self._taps)
            self._polled = None
        if self._sub is not None:
            self._node.destroy_subscription(self._sub)
            self._sub = None
