"""Recorder: writes every (or the selected) topic to a rosbag2 v9 MCAP bag, like ``ros2 bag record``.

Topics are discovered every ``discovery_period`` seconds (wall clock) and subscribed raw, with
the QoS matched to their publishers (best effort if any publisher is, transient local if all
are) and a deep reader history. No executor dispatches them: every ``poll_period`` the
recorder takes what has arrived on each topic (:mod:`fma_msgs_py.polled`), in receive order,
with the DDS message info, so a busy graph costs it a batch of takes instead of a Python
wake-up per message.

* **Log time** = the receive time on the sim clock under ``use_sim_time``: the sim time of the
  newest ``/clock`` that had arrived when the message arrived (both receive times come from
  DDS, so the batching does not blur them). Messages that arrive before the first ``/clock``
  (sim time > 0) are held and stamped with its sim time, however long the graph takes to
  start; ``clock_wait`` > 0 gives up after that many wall seconds and records in wall time,
  with a warning. A bag never mixes time bases, and never falls back to wall time silently.
* **Loss**: the publication sequence numbers of every writer (:mod:`fma_sim.bag.loss`) count
  what the bag misses, per topic; the stop line and ``fma bag info`` print ``lost N``, the
  bag's ``custom_data`` keeps them (``fma.lost``).
* **Shutdown** drains what is queued before it closes the bag (until nothing has arrived for
  0.1 s). Composed (``fma launch --compose``), the recorder runs in the root nodes' process
  (:mod:`fma_sim.cli.launch_compose`), built before them and closed after them.

The bag is flushed every ``flush_period`` (with a checkpoint ``metadata.yaml`` at most once a
second, :class:`~fma_sim.bag.writer.BagWriter`), so a recorder killed with SIGKILL loses at most
that much; ``max_bag_size`` / ``max_bag_duration`` split
it into several files. The bag's ``custom_data`` keeps the wall and sim time span
(``fma.wall_start_ns`` ... ``fma.sim_end_ns``) so ``fma summary`` can give a real-time factor.
"""
from __future__ import annotations

import json
import re
import time
from datetime import datetime
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg

from fma_msgs_py.node_process import ParameterError, declare, run_node, string_list
from fma_msgs_py.polled import PolledSubscription, Taken, create_taps_node
from fma_msgs_py.topics import CLOCK, message_class
from fma_sim.bag.clock_map import ClockMap
from fma_sim.bag.loss import LossCounter
from fma_sim.bag.writer import BagWriter
from fma_sim.nodes.recording_qos import RECORD_DEPTH, matching_qos, offered_qos

LOST_KEY = 'fma.lost'    # custom_data: JSON {topic: messages lost}
PUBLISHERS_KEY = 'fma.publishers'   # custom_data: JSON {topic: [publisher nodes seen]}
DRAIN_QUIET_S, DRAIN_MAX_S = 0.1, 2.0   # shutdown: stop when quiet this long, or after max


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
        poll_period = declare(self, 'poll_period', 0.01, 'wall seconds between takes of what '
                              'has arrived (the reader histories hold RECORD_DEPTH messages '
                              'per topic meanwhile)', minimum=0.001, maximum=1.0)
        flush_period = declare(self, 'flush_period', 0.25, 'wall seconds between flushes of '
                               'the bag to disk (what a crash can lose at most)', minimum=0.01,
                               maximum=60.0)
        max_size = declare(self, 'max_bag_size', 0, 'split into a new file after this many '
                           'bytes (0 = never)', minimum=0)
        max_duration = declare(self, 'max_bag_duration', 0.0, 'split into a new file after '
                               'this many seconds of log time (0 = never)', minimum=0.0)
        self.clock_wait = declare(self, 'clock_wait', 0.0, 'under use_sim_time: wall seconds to '
                                  'wait for /clock before recording in wall time (with a '
                                  'warning); 0 = wait as long as it takes', minimum=0.0,
                                  maximum=3600.0)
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
        if self._use_sim_time:
            # the recorder reads sim time from its own polled /clock tap (with DDS receive
            # times); the node clock itself needs no /clock subscription
            self.set_parameters([Parameter('use_sim_time', value=False)])
        self._time_base: str | None = None if self._use_sim_time else 'wall'
        self._taps = create_taps_node('recorder', context=self.context)
        clock_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
                               reliability=ReliabilityPolicy.BEST_EFFORT)
        self._clock_tap = (PolledSubscription(self._taps, ClockMsg, CLOCK.name(), clock_qos)
                           if self._use_sim_time else None)
        self._clock = ClockMap()             # receive wall ns -> sim ns of the /clock seen
        self._held: list[tuple[str, Taken]] = []     # waiting for the first /clock
        self._held_warned_at = time.monotonic()
        self._started_ns = time.time_ns()
        self._recorded: dict[str, PolledSubscription] = {}
        self._skipped: set[str] = set()
        self._publishers_seen: dict[str, set[str]] = {}     # topic -> publisher nodes seen
        self._publisher_counts: dict[str, int] = {}         # topic -> publishers at last look
        self.loss = LossCounter()
        self._discover()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(period, self._discover, clock=steady)
        self.create_timer(poll_period, self._poll, clock=steady)
        self.create_timer(flush_period, self.bag.flush, clock=steady)
        self.get_logger().info(f'recording to {path} '
                               f'({", ".join(self.topics) if self.topics else "all topics"})')

    def _wanted(self, topic: str) -> bool:
        if self.topics and topic not in self.topics:
            return False
        return not (self.exclude and self.exclude.search(topic))

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._skipped or not self._wanted(topic):
                continue
            # rclpy builds a Python object per endpoint and QoS: ask again only when the
            # number of publishers changed (count_publishers is one rmw call)
            count = self.count_publishers(topic)
            if topic in self._recorded and self._publisher_counts.get(topic) == count:
                continue
            self._publisher_counts[topic] = count
            publishers = [p for p in self.get_publishers_info_by_topic(topic)
                          if not p.node_name.startswith('_')]   # hidden nodes: taps only
            names = self._publishers_seen.setdefault(topic, set())
            names.update(f'{p.node_namespace.rstrip("/")}/{p.node_name}' for p in publishers)
            if topic in self._recorded:
                continue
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
            self._recorded[topic] = PolledSubscription(self._taps, msg_class, topic,
                                                       matching_qos(offers), raw=True)
            self.get_logger().info(f'recording {topic} [{msgtype}]')

    # --- time --------------------------------------------------------------------------------
    def _take_clock(self) -> None:
        if self._clock_tap is None:
            return
        for taken in self._clock_tap.take_all():
            ns = taken.message.clock.sec * 1_000_000_000 + taken.message.clock.nanosec
            if ns <= 0:
                continue                       # the arena holds sim time 0 until it starts
            self._clock.add(taken.received_ns, ns)

    def _decide_time_base(self) -> None:
        if self._clock:
            self._time_base = 'sim'
            first, first_recv = self._clock.sim[0], self._clock.received[0]
            for topic, taken in self._held:
                self._write(topic, taken, first, max(taken.received_ns, first_recv))
            self._held.clear()
            return
        waited = (time.time_ns() - self._started_ns) * 1e-9
        if self.clock_wait > 0 and waited > self.clock_wait:
            self._time_base = 'wall'
            self.get_logger().warning(f'no /clock within clock_wait={self.clock_wait:g} s: '
                                      f'recording in WALL time')
            for topic, taken in self._held:
                self._write(topic, taken, taken.received_ns)
            self._held.clear()
        elif self._held and time.monotonic() - self._held_warned_at > 10.0:
            self._held_warned_at = time.monotonic()
            self.get_logger().info(f'waiting for /clock (sim time > 0): holding '
                                   f'{len(self._held)} messages so far')

    # --- recording ---------------------------------------------------------------------------
    def _write(self, topic: str, taken: Taken, log_ns: int, wall_ns: int | None = None) -> None:
        self.bag.write(topic, log_ns, taken.message)
        self.bag.span.add(taken.received_ns if wall_ns is None else wall_ns,
                          log_ns if self._time_base == 'sim' else None)

    def _poll(self) -> int:
        """Take and write everything that has arrived; returns how many messages."""
        self._take_clock()
        batch: list[tuple[int, str, Taken]] = []
        for topic, sub in self._recorded.items():
            for taken in sub.take_all():
                self.loss.add(topic, taken.sequence)
                batch.append((taken.received_ns, topic, taken))
        batch.sort(key=lambda item: item[0])
        if self._time_base is None:
            self._decide_time_base()
        for _, topic, taken in batch:
            if self._time_base is None:
                self._held.append((topic, taken))
            elif self._time_base == 'sim':
                self._write(topic, taken, self._clock.at(taken.received_ns))
            else:
                self._write(topic, taken, taken.received_ns)
        return len(batch)

    def close(self) -> None:
        """Drain what is queued (until nothing has come for :data:`DRAIN_QUIET_S`: composed,
        the other processes' last messages may still be on their way), finish the bag, print
        the count and loss per topic."""
        now = time.monotonic()
        deadline, quiet_since = now + DRAIN_MAX_S, now
        while (now := time.monotonic()) < deadline and now - quiet_since < DRAIN_QUIET_S:
            if self._poll():
                quiet_since = time.monotonic()
            else:
                time.sleep(0.01)
        if self._held:                                   # never saw /clock
            self.get_logger().warning(f'no /clock (sim time > 0) while recording: '
                                      f'{len(self._held)} messages written in WALL time')
            self._time_base = 'wall'
            for topic, taken in self._held:
                self._write(topic, taken, taken.received_ns)
            self._held.clear()
        self.bag.time_base = self._time_base or 'wall'
        lost = {t: n for t, n in self.loss.lost().items() if n}
        self.bag.custom_data[LOST_KEY] = json.dumps(lost, sort_keys=True)
        self.bag.custom_data[PUBLISHERS_KEY] = json.dumps(
            {t: sorted(n) for t, n in self._publishers_seen.items() if t in self._recorded},
            sort_keys=True)
        counts = self.bag.close()
        width = max([len(t) for t in counts] + [5])
        total_lost = sum(lost.values())
        lines = [f'bag {self.bag.path}: {sum(counts.values())} messages on {len(counts)} topics, '
                 f'lost {total_lost}' + ('' if self._time_base != 'wall' or not self._use_sim_time
                                         else ' (WALL time: no /clock)')]
        lines += [f'  {t:<{width}}  {n:>8}' + (
            f'  lost {lost[t]} (from {", ".join(sorted(self._publishers_seen.get(t, ())))})'
            if t in lost else '') for t, n in sorted(counts.items())]
        print('\n'.join(lines), flush=True)
        self._taps.destroy_node()


def main(args: list[str] | None = None) -> int:
    return run_node(Recorder, args)


if __name__ == '__main__':
    raise SystemExit(main())
