"""Writing rosbag2 (version 9, MCAP storage) bags of raw CDR messages, as Jazzy's rosbag2 does.

The recorder node feeds :class:`BagWriter` with serialised messages as they arrive;
QoS and time information are plain values here so this module never imports rclpy.

Storage goes through the ``mcap`` library (profile ``ros2``, schemas ``ros2msg``, channels
with ``offered_qos_profiles`` metadata, ``cdr`` messages, chunked and indexed). Crash safety:
:meth:`BagWriter.flush` (the recorder calls it a few times a second) writes the open chunk to
the file, and a checkpoint ``metadata.yaml`` marked ``fma.incomplete`` when a topic or a file
was added since the last one or a second has passed; a recorder killed with
SIGKILL therefore leaves complete chunks up to its last flush, which
:mod:`fma_sim.bag.recovery` finds by scanning. Splitting: a new ``<name>_<i>.mcap`` file
when the current one exceeds ``max_bytes`` or spans more than ``max_duration_ns``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer as McapFileWriter
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2.metadata import dump_qos_v9

from fma_sim.bag.metadata import INCOMPLETE, FileStats, TopicMeta, metadata_dict, write_metadata
from fma_sim.bag.types import ensure_type, typestore

BAG_VERSION = 9
INFINITE_NS = 2**63 - 1
CHUNK_BYTES = 256 * 1024
# flush() rewrites the checkpoint metadata.yaml at most this often (at once for a new topic or
# file): its YAML took a fifth of the recorder's Python time when written at every flush
CHECKPOINT_PERIOD_S = 1.0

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
    """Wall-clock and sim-time span of a recording (ns), for the real-time factor: from the
    first message in sim time to the first one at the latest sim time. Messages that come
    while sim time stands still at the end (the nodes' shutdown after the arena stopped) do
    not stretch the wall time."""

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
        if self.sim_end is None or sim_ns > self.sim_end:
            self.wall_end, self.sim_end = wall_ns, sim_ns


class BagWriter:
    """A rosbag2 v9 MCAP bag being written: topics are added on first sight, counts kept.

    ``max_bytes`` / ``max_duration_ns`` (0 = no limit) split the bag into several files.
    """

    def __init__(self, path: str | Path, max_bytes: int = 0, max_duration_ns: int = 0) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'bag output {self.path} exists already (choose a new directory)')
        self.path.mkdir(parents=True)
        self.max_bytes, self.max_duration_ns = int(max_bytes), int(max_duration_ns)
        self._topics: dict[str, TopicMeta] = {}
        self._msgdefs: dict[str, str] = {}
        self._channel_ids: dict[str, int] = {}
        self._files: list[FileStats] = []
        self._stream = None
        self._mcap: McapFileWriter | None = None
        self.counts: dict[str, int] = {}
        self.types: dict[str, str] = {}
        self.span = TimeSpan()
        self.time_base = 'sim'
        self.custom_data: dict[str, str] = {}     # more custom_data (e.g. the recorder's loss)
        self._closed = False
        self._checkpoint: tuple[int, int] | None = None     # (topics, files) it listed
        self._checkpoint_at = 0.0                           # time.monotonic() of it
        self._open_file()

    # -- storage files --------------------------------------------------------------------
    def _open_file(self) -> None:
        index = len(self._files)
        name = f'{self.path.name}.mcap' if index == 0 else f'{self.path.name}_{index}.mcap'
        self._stream = (self.path / name).open('xb')
        self._mcap = McapFileWriter(self._stream, chunk_size=CHUNK_BYTES,
                                    compression=CompressionType.NONE)
        self._mcap.start(profile='ros2', library='fma')
        self._files.append(FileStats(name))
        self._schema_ids: dict[str, int] = {}
        self._channel_ids = {}
        for topic in self._topics:
            self._register(topic)

    def _finish_file(self) -> None:
        assert self._mcap is not None and self._stream is not None
        self._mcap.finish()
        self._stream.close()
        self._mcap = self._stream = None

    def _register(self, topic: str) -> None:
        meta = self._topics[topic]
        if meta.msgtype not in self._schema_ids:
            self._schema_ids[meta.msgtype] = self._mcap.register_schema(
                meta.msgtype, 'ros2msg', self._msgdefs[meta.msgtype].encode())
        qos = yaml.safe_dump(dump_qos_v9(list(meta.qos)), default_flow_style=False).strip()
        self._channel_ids[topic] = self._mcap.register_channel(
            topic, 'cdr', self._schema_ids[meta.msgtype], {'offered_qos_profiles': qos})

    def _maybe_split(self, log_time_ns: int) -> None:
        current = self._files[-1]
        if not current.count:
            return
        too_big = self.max_bytes and self._stream.tell() >= self.max_bytes
        too_long = self.max_duration_ns and log_time_ns - current.start_ns >= self.max_duration_ns
        if too_big or too_long:
            self._finish_file()
            self._open_file()

    # -- public API -----------------------------------------------------------------------
    def add_topic(self, topic: str, msgtype: str, offered_qos: list[QosSpec] | tuple = ()) -> None:
        """Register a topic (``pkg/msg/Name``); raises ``KeyError`` for an unknown type."""
        if topic in self._topics:
            return
        ensure_type(msgtype)
        store = typestore()
        if msgtype not in self._msgdefs:
            self._msgdefs[msgtype] = store.generate_msgdef(msgtype, ros_version=2)[0]
        self._topics[topic] = TopicMeta(topic, msgtype, [q.to_rosbags() for q in offered_qos],
                                        store.hash_rihs01(msgtype))
        self._register(topic)
        self.counts[topic] = 0
        self.types[topic] = msgtype

    def has_topic(self, topic: str) -> bool:
        return topic in self._topics

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Append one serialised (CDR) message of a registered topic."""
        log_time_ns = int(log_time_ns)
        if self.max_bytes or self.max_duration_ns:
            self._maybe_split(log_time_ns)
        self._mcap.add_message(self._channel_ids[topic], log_time_ns, bytes(data), log_time_ns)
        self._files[-1].add(log_time_ns)
        self._topics[topic].count += 1
        self.counts[topic] += 1

    @property
    def files(self) -> list[str]:
        return [f.path for f in self._files]

    def _custom_data(self) -> dict[str, str]:
        data = {}
        span = self.span
        for key, value in ((WALL_START, span.wall_start), (WALL_END, span.wall_end),
                           (SIM_START, span.sim_start), (SIM_END, span.sim_end)):
            if value is not None:
                data[key] = str(int(value))
        data[TIME_BASE] = self.time_base
        data.update(self.custom_data)
        return data

    def flush(self) -> None:
        """Put everything written so far in the file; a checkpoint ``metadata.yaml`` too when a
        topic or file is new since the last one or :data:`CHECKPOINT_PERIOD_S` has passed."""
        if self._closed:
            return
        self._mcap.flush()
        shape, now = (len(self._topics), len(self._files)), time.monotonic()
        if shape == self._checkpoint and now - self._checkpoint_at < CHECKPOINT_PERIOD_S:
            return
        self._checkpoint, self._checkpoint_at = shape, now
        write_metadata(self.path, metadata_dict(list(self._topics.values()), self._files,
                                                {**self._custom_data(), INCOMPLETE: 'true'}),
                       checkpoint=True)

    def close(self) -> dict[str, int]:
        """Write index and ``metadata.yaml`` (with the time span in custom_data); idempotent."""
        if self._closed:
            return dict(self.counts)
        self._closed = True
        try:
            self._finish_file()
            write_metadata(self.path, metadata_dict(list(self._topics.values()), self._files,
                                                    self._custom_data()))
        except OSError as exc:
            raise OSError(f'cannot close bag {self.path}: {exc}') from None
        return dict(self.counts)
