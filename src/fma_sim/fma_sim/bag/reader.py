"""Reading fma bags: decoded messages per topic and the metadata (``ros2 bag info`` fields)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import yaml
from rosbags.rosbag2 import Reader

from fma_sim.bag import writer as w
from fma_sim.bag.types import ensure_type, typestore


class BagError(ValueError):
    """A bag that cannot be read; the message names the path and the problem."""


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


def _metadata(path: Path) -> dict[str, Any]:
    meta = path / 'metadata.yaml'
    if not meta.is_file():
        raise BagError(f'{path}: not a rosbag2 directory (no metadata.yaml)')
    try:
        data = yaml.safe_load(meta.read_text())
    except yaml.YAMLError as exc:
        raise BagError(f'{meta}: unreadable metadata: {exc}') from None
    info = data.get('rosbag2_bagfile_information') if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise BagError(f'{meta}: no rosbag2_bagfile_information section')
    return info


def bag_info(path: str | Path) -> BagInfo:
    """Parse a bag's ``metadata.yaml`` (raises :class:`BagError`)."""
    path = Path(path)
    info = _metadata(path)
    topics = {}
    for entry in info.get('topics_with_message_count') or []:
        meta = entry.get('topic_metadata', {})
        qos = meta.get('offered_qos_profiles') or []
        if isinstance(qos, str):                       # version <= 8 stores a YAML string
            qos = yaml.safe_load(qos) or []
        topics[meta['name']] = TopicInfo(meta['name'], meta['type'],
                                         int(entry.get('message_count', 0)), list(qos))
    return BagInfo(path=path, version=int(info.get('version', 0)),
                   storage=str(info.get('storage_identifier', '')),
                   start_ns=int(info.get('starting_time', {}).get('nanoseconds_since_epoch', 0)),
                   duration_ns=int(info.get('duration', {}).get('nanoseconds', 0)),
                   message_count=int(info.get('message_count', 0)), topics=topics,
                   custom_data={str(k): str(v) for k, v in (info.get('custom_data') or {}).items()})


def read_messages(path: str | Path, topics: Iterable[str] | None = None
                  ) -> dict[str, list[tuple[int, Any]]]:
    """Decoded messages per topic as ``(log_time_ns, message)`` in log-time order.

    ``topics`` restricts the topics read (None = all). Messages are rosbags dataclasses
    with the same field names as the ROS messages.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f'{path}: no such bag')
    wanted = None if topics is None else set(topics)
    out: dict[str, list[tuple[int, Any]]] = {}
    store = typestore()
    try:
        with Reader(path) as reader:
            conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
            for c in conns:
                ensure_type(c.msgtype)
                out.setdefault(c.topic, [])
            if not conns:            # an empty filter would mean "all" to rosbags
                return out
            for conn, stamp, raw in reader.messages(connections=conns):
                out[conn.topic].append((stamp, store.deserialize_cdr(raw, conn.msgtype)))
    except (KeyError, OSError) as exc:
        raise BagError(f'{path}: {exc}') from None
    except Exception as exc:   # rosbags' ReaderError and friends
        if type(exc).__module__.startswith('rosbags'):
            raise BagError(f'{path}: {exc}') from None
        raise
    for msgs in out.values():
        msgs.sort(key=lambda item: item[0])
    return out
