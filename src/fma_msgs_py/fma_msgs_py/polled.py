"""Subscriptions that no executor dispatches: the owner takes what has arrived when it wants.

An executor wakes its process and runs Python for every message of every subscription. A
reader that only needs the newest value at its own pace (the launcher's view of ``/clock``)
or that takes everything in batches with the DDS message info (the recorder: sequence
numbers for loss counting, receive times for log times) does better to leave the samples in
the DDS reader's history and take them itself. The samples still arrive (the history holds
up to the QoS depth), only the per-message wake-up of the Python thread is gone.

The subscriptions live on a *taps* node that is never added to an executor (a node in an
executor would dispatch them); its name starts with ``_`` so ``ros2 node list`` hides it
like any hidden node (``--all`` shows it).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Taken:
    """One message taken from a reader, with what DDS says about it."""

    message: Any                 # the message (bytes for a raw subscription)
    received_ns: int             # wall time the sample reached this process (source clock)
    source_ns: int               # wall time the publisher wrote it
    sequence: int | None         # the publisher's sequence number (counts every write)


def _never_called(_msg: Any) -> None:   # pragma: no cover - nothing spins the taps node
    raise RuntimeError('a polled subscription was dispatched by an executor')


def create_taps_node(owner: str, context: Any = None) -> Any:
    """The hidden, never-spun node ``_<owner>_taps`` that holds polled subscriptions."""
    import rclpy

    return rclpy.create_node(f'_{owner}_taps', context=context, start_parameter_services=False,
                             enable_rosout=False, use_global_arguments=False)


class PolledSubscription:
    """A subscription on a never-spun node; :meth:`take_all` / :meth:`take_latest` read it."""

    def __init__(self, taps_node: Any, msg_type: type, topic: str, qos: Any,
                 raw: bool = False) -> None:
        self.topic = topic
        self._sub = taps_node.create_subscription(msg_type, topic, _never_called, qos, raw=raw)

    def take(self) -> Taken | None:
        """The oldest message not taken yet, or None."""
        sub = self._sub
        with sub.handle:
            got = sub.handle.take_message(sub.msg_type, sub.raw)
        if got is None:
            return None
        msg, info = got
        return Taken(msg, int(info['received_timestamp']), int(info['source_timestamp']),
                     info.get('publication_sequence_number'))

    def take_all(self, limit: int = 100_000) -> list[Taken]:
        """Every message that has arrived since the last take (oldest first)."""
        out: list[Taken] = []
        while len(out) < limit:
            item = self.take()
            if item is None:
                break
            out.append(item)
        return out

    def take_latest(self) -> Taken | None:
        """The newest message that has arrived since the last take (older ones are dropped)."""
        latest = None
        while (item := self.take()) is not None:
            latest = item
        return latest

    def publisher_count(self) -> int:
        """Publishers matched right now (DDS discovery)."""
        with self._sub.handle:
            return int(self._sub.handle.get_publisher_count())

    def destroy(self, taps_node: Any) -> None:
        taps_node.destroy_subscription(self._sub)
