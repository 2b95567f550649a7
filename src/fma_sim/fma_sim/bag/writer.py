"""Writing rosbag2 (version 9, MCAP storage) bags of raw CDR messages, as Jazzy's rosbag2 does.

The recorder node feeds :class:`BagWriter` with serialised messages as they arrive;
QoS and time information are plain values here so this module never imports rclpy.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.rosbag2.storage_mcap import McapWriter  # noqa: F401  (fails early if mcap missing)

from fma_sim.bag.types import ensure_type, typestore

BAG_VERSION = 9
INFINITE_NS = 2**63 - 1

# custom_data keys written by the recorder (values are decimal integer strings, ns)
WALL_START, WALL_END = 'fma.wall_start_ns', 'fma.wall_end_ns'
SIM_START, SIM_END = 'fma.sim_start_ns', 'fma.sim_end_ns'
TIME_BASE = 'fma.time_base'          # 'sim' or 'wall': clock of the log time stamps


@dataclass(frozen=True)
class QosSpec:
    """One offered QoS profile, with rclpy's enum values as plain ints.

    reliability 1 reliable / 2 best effort, durability 1 transient local / 2 volatile,
    history 1 keep last / 2 keep all / 3 unknown, liveliness 1 automatic, durations in ns.
    """

    reliability: int = 1
    durability: int = 2
    history: int = 3
    depth: int = 0
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness: int = 1
    liveliness_lease_ns: int = INFINITE_NS

    def to_rosbags(self) -> Qos:
        def enum(cls, value: int, unknown):
            try:
                return cls(value)
            except ValueError:
                return unknown

        def time(ns: int) -> QosTime:
            ns = min(max(int(ns), 0), INFINITE_NS)
            return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)

        return Qos(enum(QosHistory, self.history, QosHistory.UNKNOWN), int(self.depth),
                   enum(QosReliability, self.reliability, QosReliability.UNKNOWN),
                   enum(QosDurability, self.durability, QosDurability.UNKNOWN),
                   time(self.deadline_ns), time(self.lifespan_ns),
                   enum(QosLiveliness, self.liveliness, QosLiveliness.UNKNOWN),
                   time(self.liveliness_lease_ns), False)


@dataclass
class TimeSpan:
    """Wall-clock and sim-time span of a recording (ns), for the real-time factor."""

    wall_start: int | None = None
    wall_end: int | None = None
    sim_start: int | None = None
    sim_end: int | None = None

    def add(self, wall_ns: int, sim_ns: int | None) -> None:
        """Note one message received at ``wall_ns`` (and ``sim_ns`` if sim time is running)."""
        if sim_ns is None:
            return
        if self.sim_start is None:
            self.wall_start, self.sim_start = wall_ns, sim_ns
        self.wall_end, self.sim_end = wall_ns, sim_ns


class BagWriter:
    """A rosbag2 v9 MCAP bag being written: topics are added on first sight, counts kept."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'bag output {self.path} exists already (choose a new directory)')
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self.types: dict[str, str] = {}
        self.span = TimeSpan()
        self.time_base = 'sim'
        self._closed = False

    def add_topic(self, topic: str, msgtype: str, offered_qos: list[QosSpec] | tuple = ()) -> None:
        """Register a topic (``pkg/msg/Name``); raises ``KeyError`` for an unknown type."""
        if topic in self._connections:
            return
        ensure_type(msgtype)
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=typestore(),
            offered_qos_profiles=[q.to_rosbags() for q in offered_qos])
        self.counts[topic] = 0
        self.types[topic] = msgtype

    def has_topic(self, topic: str) -> bool:
        return topic in self._connections

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Append one serialised (CDR) message of a registered topic."""
        self._writer.write(self._connections[topic], int(log_time_ns), data)
        self.counts[topic] += 1

    def close(self) -> dict[str, int]:
        """Write index and ``metadata.yaml`` (with the time span in custom_data); idempotent."""
        if self._closed:
            return dict(self.counts)
        self._closed = True
        span = self.span
        for key, value in ((WALL_START, span.wall_start), (WALL_END, span.wall_end),
                           (SIM_START, span.sim_start), (SIM_END, span.sim_end)):
            if value is not None:
                self._writer.set_custom_data(key, str(int(value)))
        self._writer.set_custom_data(TIME_BASE, self.time_base)
        try:
            self._writer.close()
        except WriterError as exc:
            raise OSError(f'cannot close bag {self.path}: {exc}') from None
        return dict(self.counts)
