"""Reading fma bags: decoded messages per topic and the metadata (``ros2 bag info`` fields)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from fma_sim.bag import writer as w
from fma_sim.bag.source import BagError, BagSource, Recovery
from fma_sim.bag.types import ensure_type, typestore

__all__ = ['BagError', 'BagInfo', 'TopicInfo', 'bag_info', 'read_messages']


@dataclass(frozen=True)
class TopicInfo:
    name: str
    msgtype: str
    count: int
    offered_qos: list[dict] = field(default_factory=list)


@dataclass(frozen=True)
class BagInfo:
    """What ``metadata.yaml`` says about a bag."""

    path: Path
    version: int
    storage: str
    start_ns: int
    duration_ns: int
    message_count: int
    topics: dict[str, TopicInfo]
    custom_data: dict[str, str]
    files: tuple[Path, ...] = ()
    recovery: Recovery | None = None       # set when the bag was not finished (recovered)

    @property
    def size_bytes(self) -> int:
        return sum(f.stat().st_size for f in self.files if f.is_file())

    def _custom_ns(self, key: str) -> int | None:
        value = self.custom_data.get(key)
        try:
            return int(value) if value is not None else None
        except ValueError:
            return None

    @property
    def sim_duration_s(self) -> float | None:
        a, b = self._custom_ns(w.SIM_START), self._custom_ns(w.SIM_END)
        return None if a is None or b is None else (b - a) * 1e-9

    @property
    def wall_duration_s(self) -> float | None:
        a, b = self._custom_ns(w.WALL_START), self._custom_ns(w.WALL_END)
        return None if a is None or b is None else (b - a) * 1e-9

    @property
    def real_time_factor(self) -> float | None:
        """Sim duration / wall duration over the recording, None when unknown."""
        sim, wall = self.sim_duration_s, self.wall_duration_s
        if sim is None or wall is None or wall <= 0:
            return None
        return sim / wall


def bag_info(path: str | Path, verify: bool = False) -> BagInfo:
    """What a bag holds (raises :class:`BagError`); unfinished bags are scanned (``recovery``).

    ``verify`` also reads every file of a finished bag (CRCs, message counts).
    """
    source = BagSource(path, verify=verify)
    info = source.metadata or {}
    topics = {name: TopicInfo(name, t.msgtype, t.count, list(t.offered_qos))
              for name, t in source.topics.items()}
    custom = {str(k): str(v) for k, v in (info.get('custom_data') or {}).items()}
    if source.scanned:
        scans = [f for f in source.scan_results if f.start_ns is not None]
        start = min((f.start_ns for f in scans), default=0)
        end = max((f.end_ns for f in scans), default=0)
        return BagInfo(path=source.path, version=int(info.get('version', 9)), storage='mcap',
                       start_ns=start, duration_ns=end - start,
                       message_count=source.message_count(), topics=topics,
                       custom_data=custom, files=tuple(source.files), recovery=source.recovery)
    return BagInfo(path=source.path, version=int(info.get('version', 0)),
                   storage=str(info.get('storage_identifier', '')),
                   start_ns=int(info.get('starting_time', {}).get('nanoseconds_since_epoch', 0)),
                   duration_ns=int(info.get('duration', {}).get('nanoseconds', 0)),
                   message_count=int(info.get('message_count', 0)), topics=topics,
                   custom_data=custom, files=tuple(source.files))


def read_messages(path: str | Path, topics: Iterable[str] | None = None
                  ) -> dict[str, list[tuple[int, Any]]]:
    """Decoded messages per topic as ``(log_time_ns, message)`` in log-time order.

    ``topics`` restricts the topics read (None = all). Messages are rosbags dataclasses
    with the same field names as the ROS messages.
    """
    source = BagSource(path)
    wanted = None if topics is None else set(topics)
    out: dict[str, list[tuple[int, Any]]] = {}
    store = typestore()
    types = {}
    for name, t in source.topics.items():
        if wanted is None or name in wanted:
            try:
                ensure_type(t.msgtype)
            except KeyError as exc:
                raise BagError(f'{source.path}: {exc}') from None
            out[name] = []
            types[name] = t.msgtype
    if not out:
        return out
    for topic, stamp, raw in source.messages(list(out)):
        try:
            out[topic].append((stamp, store.deserialize_cdr(raw, types[topic])))
        except Exception as exc:      # a damaged payload
            raise BagError(f'{source.path}: cannot decode a {types[topic]} message on '
                           f'{topic} at {stamp} ns: {exc}') from None
    for msgs in out.values():
        msgs.sort(key=lambda item: item[0])
    return out
