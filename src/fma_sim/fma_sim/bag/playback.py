"""The schedule of a bag replay (pure Python): which messages, under which names, when.

A message logged at ``t`` is due ``(t - t_first - start_offset) / rate`` wall seconds after
the replay starts; messages before ``start_offset`` are skipped. ``loop`` repeats the bag
(each pass starts where the previous one ended). Topic selection: ``topics`` (None = all),
``exclude`` regex; ``remap`` renames (``old:=new``). Recorded QoS profiles (rosbag2 v9 dicts)
map to a publisher profile with :func:`publisher_qos`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Iterator

from fma_sim.bag.source import BagSource


class PlaybackError(ValueError):
    """Options that cannot be played (bad remap, unknown topic, rate <= 0 ...)."""


def parse_remaps(items: list[str]) -> dict[str, str]:
    """``['/a:=/b']`` -> ``{'/a': '/b'}`` (raises :class:`PlaybackError`)."""
    out = {}
    for item in items:
        old, sep, new = item.partition(':=')
        if not sep or not old.startswith('/') or not new.startswith('/'):
            raise PlaybackError(f'remap {item!r}: expected /old/topic:=/new/topic')
        out[old] = new
    return out


@dataclass(frozen=True)
class PublisherQos:
    reliable: bool = True
    transient_local: bool = False
    depth: int = 10


def publisher_qos(offered: list[dict]) -> PublisherQos:
    """The recorded offer: reliable / transient local only when every publisher was."""
    if not offered:
        return PublisherQos()
    reliable = all(str(q.get('reliability', 'reliable')) == 'reliable' for q in offered)
    latched = all(str(q.get('durability', 'volatile')) == 'transient_local' for q in offered)
    depth = max([int(q.get('depth', 0) or 0) for q in offered] + [10])
    return PublisherQos(reliable, latched, min(depth, 1000))


@dataclass
class PlaybackOptions:
    rate: float = 1.0
    topics: list[str] | None = None
    exclude: str = ''
    start_offset_s: float = 0.0
    remap: dict[str, str] = field(default_factory=dict)
    loop: bool = False
    skip: tuple[str, ...] = ()          # never replayed (e.g. /clock when we drive it)


class Playback:
    """Iterates ``(due_s, log_ns, out_topic, cdr)`` over a bag (see module doc)."""

    def __init__(self, source: BagSource, options: PlaybackOptions) -> None:
        if not options.rate > 0:
            raise PlaybackError(f'rate must be > 0, got {options.rate:g}')
        if not options.start_offset_s >= 0:
            raise PlaybackError(f'start offset must be >= 0, got {options.start_offset_s:g}')
        self.source, self.options = source, options
        try:
            exclude = re.compile(options.exclude) if options.exclude else None
        except re.error as exc:
            raise PlaybackError(f'exclude: invalid regular expression: {exc}') from None
        if options.topics:
            unknown = [t for t in options.topics if t not in source.topics]
            if unknown:
                raise PlaybackError(f'topic(s) not in the bag: {", ".join(unknown)} '
                                    f'(the bag has: {", ".join(sorted(source.topics))})')
        bad = [t for t in options.remap if t not in source.topics]
        if bad:
            raise PlaybackError(f'remapped topic(s) not in the bag: {", ".join(bad)}')
        self.topics: dict[str, str] = {}          # bag topic -> published name
        for name in source.topics:
            if options.topics and name not in options.topics:
                continue
            if (exclude and exclude.search(name)) or name in options.skip:
                continue
            self.topics[name] = options.remap.get(name, name)
        scans = [f for f in (source.scan_results if source.scanned else [])
                 if f.start_ns is not None]
        meta = source.metadata or {}
        if scans:
            self.start_ns = min(f.start_ns for f in scans)
            self.duration_ns = max(f.end_ns for f in scans) - self.start_ns
        else:
            self.start_ns = int(meta.get('starting_time', {}).get('nanoseconds_since_epoch', 0))
            self.duration_ns = int(meta.get('duration', {}).get('nanoseconds', 0))

    def bag_time_ns(self, elapsed_s: float) -> int:
        """Bag (log) time corresponding to ``elapsed_s`` wall seconds into the current pass."""
        return int(self.start_ns + self.options.start_offset_s * 1e9
                   + elapsed_s * self.options.rate * 1e9)

    def __iter__(self) -> Iterator[tuple[float, int, str, bytes]]:
        o = self.options
        begin = self.start_ns + int(o.start_offset_s * 1e9)
        pass_s = max(self.duration_ns - o.start_offset_s * 1e9, 0) / 1e9 / o.rate
        offset = 0.0
        while True:
            sent = 0
            for topic, log_ns, data in self.source.messages(list(self.topics)):
                if log_ns < begin:
                    continue
                sent += 1
                yield offset + (log_ns - begin) / 1e9 / o.rate, log_ns, self.topics[topic], data
            if not o.loop or sent == 0:
                return
            offset += pass_s + 1e-3
