"""Recorder: writes every (or the selected) topic to a rosbag2 v9 MCAP bag, like ``ros2 bag record``.

Topics are discovered every ``discovery_period`` seconds (wall clock) and subscribed raw, with
the QoS matched to their publishers (best effort if any publisher is, transient local if all
are). Log time = receive time on the node clock: sim time under ``use_sim_time`` once ``/clock``
runs. Under ``use_sim_time``, messages that arrive before the first ``/clock`` are held
(at most ``clock_wait`` wall seconds) and stamped with the first sim time, so a bag never mixes
time bases; without any ``/clock`` in that time the whole bag falls back to wall time. The
bag is flushed every ``flush_period`` (with a checkpoint ``metadata.yaml``), so a recorder
killed with SIGKILL loses at most that much; ``max_bag_size`` / ``max_bag_duration`` split
it into several files. The bag's ``custom_data`` keeps the wall and sim time span
(``fma.wall_start_ns`` ... ``fma.sim_end_ns``) so ``fma summary`` can give a real-time factor.
"""
from __future__ import annotations

import re
import time
from datetime import datetime
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from fma_msgs_py.node_process import ParameterError, declare, run_node, string_list
from fma_msgs_py.topics import message_class
from fma_sim.bag.writer import BagWriter, QosSpec

RECORD_DEPTH = 1000      # deep reader queues: a busy recorder catches up instead of losing


def _nanoseconds(duration) -> int:
    return int(getattr(duration, 'nanoseconds', 0))


def offered_qos(endpoint) -> QosSpec:
    """QoS of one publisher (rclpy ``TopicEndpointInfo``) as plain values."""
    q = endpoint.qos_profile
    return QosSpec(reliability=int(q.reliability), durability=int(q.durability),
                   history=int(q.history), depth=int(q.depth),
                   deadline_ns=_nanoseconds(q.deadline), lifespan_ns=_nanoseconds(q.lifespan),
                   liveliness=int(q.liveliness),
                   liveliness_lease_ns=_nanoseconds(q.liveliness_lease_duration))


def matching_qos(offers: list[QosSpec]) -> QoSProfile:
    """Subscription QoS compatible with every publisher that receives everything it can."""
    best_effort = any(o.reliability == int(ReliabilityPolicy.BEST_EFFORT) for o in offers)
    latched = bool(offers) and all(o.durability == int(DurabilityPolicy.TRANSIENT_LOCAL)
                                   for o in offers)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
                      reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
                      else ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


class Recorder(Node):
    def __init__(self) -> None:
        super().__init__('recorder')
        stamp = datetime.now().strftime('%Y%m%d-%H%M%S')
        output = declare(self, 'output', '', 'bag directory to create (must not exist); '
                         "'' = out/bag-<timestamp>")
        self.topics = string_list(self, 'topics', [], 'topics to record; empty = all')
        exclude = declare(self, 'exclude', '', 'regular expression: matching topics are not '
                          "recorded ('' = none)")
        period = declare(self, 'discovery_period', 0.5, 'seconds between topic discoveries '
                         '(wall clock)', minimum=0.01, maximum=60.0)
        flush_period = declare(self, 'flush_period', 0.25, 'wall seconds between flushes of '
                               'the bag to disk (what a crash can lose at most)', minimum=0.01,
                               maximum=60.0)
        max_size = declare(self, 'max_bag_size', 0, 'split into a new file after this many '
                           'bytes (0 = never)', minimum=0)
        max_duration = declare(self, 'max_bag_duration', 0.0, 'split into a new file after '
                               'this many seconds of log time (0 = never)', minimum=0.0)
        self.clock_wait = declare(self, 'clock_wait', 5.0, 'under use_sim_time: wall seconds to '
                                  'wait for /clock before recording in wall time', minimum=0.0,
                                  maximum=600.0)
        try:
            self.exclude = re.compile(exclude) if exclude else None
        except re.error as exc:
            raise ParameterError(f'parameter recorder.exclude: invalid regex {exclude!r}: '
                                 f'{exc}') from None
        path = Path(output or f'out/bag-{stamp}')
        try:
            self.bag = BagWriter(path, max_bytes=max_size,
                                 max_duration_ns=int(max_duration * 1e9))
        except (FileExistsError, OSError) as exc:
            raise ParameterError(f'parameter {self.get_name()}.output: {exc}') from None
        self._use_sim_time = bool(self.get_parameter('use_sim_time').value)
        self._time_base: str | None = None if self._use_sim_time else 'wall'
        self._held: list[tuple[str, int, bytes]] = []     # waiting for the first /clock
        self._started_ns = time.time_ns()
        self._recorded: dict[str, object] = {}
        self._skipped: set[str] = set()
        self._discover()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(period, self._discover, clock=steady)
        self.create_timer(flush_period, self.bag.flush, clock=steady)
        self.get_logger().info(f'recording to {path} '
                               f'({", ".join(self.topics) if self.topics else "all topics"})')

    def _wanted(self, topic: str) -> bool:
        if self.topics and topic not in self.topics:
            return False
        return not (self.exclude and self.exclude.search(topic))

    def _discover(self) -> None:
        if self._time_base is None:
            self._decide_time_base(time.time_ns(), self.get_clock().now().nanoseconds)
        for topic, types in self.get_topic_names_and_types():
            if topic in self._recorded or topic in self._skipped or not self._wanted(topic):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue          # only subscribers so far: the offered QoS is unknown
            msgtype = types[0]
            if len(types) > 1:
                self.get_logger().warning(f'{topic} has several types {types}: recording {msgtype}')
            try:
                msg_class = message_class(msgtype)
                offers = [offered_qos(p) for p in publishers]
                self.bag.add_topic(topic, msgtype, offers)
            except (ValueError, KeyError) as exc:
                self.get_logger().warning(f'not recording {topic}: {exc}')
                self._skipped.add(topic)
                continue
            self._recorded[topic] = self.create_subscription(
                msg_class, topic, lambda data, t=topic: self._on_message(t, data),
                matching_qos(offers), raw=True)
            self.get_logger().info(f'recording {topic} [{msgtype}]')

    def _decide_time_base(self, wall: int, sim: int) -> None:
        if sim > 0:
            self._time_base = 'sim'
            for topic, _, data in self._held:
                self.bag.write(topic, sim, data)
        elif wall - self._started_ns > self.clock_wait * 1e9:
            self._time_base = 'wall'
            self.get_logger().warning(f'no /clock within {self.clock_wait:g} s: recording in '
                                      f'wall time')
            for topic, held_wall, data in self._held:
                self.bag.write(topic, held_wall, data)
        else:
            return
        self._held.clear()

    def _on_message(self, topic: str, data: bytes) -> None:
        wall = time.time_ns()
        sim = self.get_clock().now().nanoseconds if self._use_sim_time else 0
        if self._time_base is None:
            self._decide_time_base(wall, sim)
            if self._time_base is None:
                self._held.append((topic, wall, data))
                return
        on_sim = self._time_base == 'sim'
        self.bag.write(topic, sim if on_sim else wall, data)
        self.bag.span.add(wall, sim if on_sim else None)

    def close(self) -> None:
        """Finish the bag and print the message count per topic."""
        for topic, held_wall, data in self._held:      # never saw /clock
            self.bag.write(topic, held_wall, data)
        self._held.clear()
        self.bag.time_base = self._time_base or 'wall'
        counts = self.bag.close()
        width = max([len(t) for t in counts] + [5])
        lines = [f'bag {self.bag.path}: {sum(counts.values())} messages on {len(counts)} topics']
        lines += [f'  {t:<{width}}  {n:>8}' for t, n in sorted(counts.items())]
        print('\n'.join(lines), flush=True)


def main(args: list[str] | None = None) -> int:
    return run_node(Recorder, args)


if __name__ == '__main__':
    raise SystemExit(main())
