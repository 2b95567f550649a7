"""Replay: publishes the messages of a bag with their recorded QoS and timing (``ros2 bag play``).

Raw CDR is published as recorded (no per-type code). With ``clock`` it also publishes
``/clock`` (bag time, ``clock_rate_hz``) so nodes under ``use_sim_time`` run on bag time: a
recorded flight replayed into the estimator reproduces its estimate. The recorded ``/clock``
is then not replayed. The node stops itself at the end of the bag (unless ``loop``).
"""
from __future__ import annotations

import signal
import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg

from fma_msgs_py import topics
from fma_msgs_py.node_process import ParameterError, declare, run_node, string_list
from fma_sim.bag.playback import (Playback, PlaybackError, PlaybackOptions, parse_remaps,
                                  publisher_qos)
from fma_sim.bag.source import BagError, BagSource


def _qos(offered: list[dict]) -> QoSProfile:
    q = publisher_qos(offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=q.depth,
                      reliability=ReliabilityPolicy.RELIABLE if q.reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if q.transient_local
                      else DurabilityPolicy.VOLATILE)


class Replay(Node):
    def __init__(self) -> None:
        super().__init__('replay')
        bag = declare(self, 'bag', '', 'bag directory to replay')
        rate = declare(self, 'rate', 1.0, 'replay speed (2.0 = twice as fast)', minimum=1e-3,
                       maximum=1000.0)
        self.loop = declare(self, 'loop', False, 'start again at the end')
        self.clock = declare(self, 'clock', False, 'publish /clock from the bag time')
        clock_hz = declare(self, 'clock_rate_hz', 200.0, '/clock rate with clock: true',
                           minimum=1.0, maximum=10000.0)
        chosen = string_list(self, 'topics', [], 'topics to replay; empty = all')
        exclude = declare(self, 'exclude', '', 'regex of topics not to replay')
        start = declare(self, 'start_offset', 0.0, 'skip the first S seconds of the bag',
                        minimum=0.0)
        remaps = string_list(self, 'remap', [], "rename topics: '/old:=/new'")
        self.wait_subscribers = declare(self, 'wait_for_subscribers', 0.0, 'wall seconds to '
                                        'wait for a subscriber on every topic before starting',
                                        minimum=0.0, maximum=60.0)
        if not bag:
            raise ParameterError('parameter replay.bag: give the bag directory')
        try:
            self.source = BagSource(bag, verify=True)
            options = PlaybackOptions(rate=rate, topics=chosen or None, exclude=exclude,
                                      start_offset_s=start, remap=parse_remaps(remaps),
                                      loop=self.loop,
                                      skip=(topics.CLOCK.pattern,) if self.clock else ())
            self.playback = Playback(self.source, options)
        except (BagError, PlaybackError) as exc:
            raise ParameterError(f'replay: {exc}') from None
        if self.source.recovery is not None:
            self.get_logger().warn(f'unfinished bag: {self.source.recovery.describe()}')
        self.pubs = {}
        for name, out in self.playback.topics.items():
            t = self.source.topics[name]
            try:
                cls = topics.message_class(t.msgtype)
            except ValueError as exc:
                raise ParameterError(f'replay: cannot publish {name}: {exc}') from None
            self.pubs[out] = self.create_publisher(cls, out, _qos(t.offered_qos))
        self.clock_pub = self.create_publisher(ClockMsg, topics.CLOCK.pattern,
                                               topics.qos_profile(topics.CLOCK.qos)) \
            if self.clock else None
        self.clock_period = 1.0 / clock_hz
        self.clock_msg = ClockMsg()
        self.messages = iter(self.playback)
        self.pending = next(self.messages, None)
        self.sent = 0
        self.t0: float | None = None
        self.last_clock = -1.0
        self.created = time.monotonic()
        self.done = False
        self.create_timer(0.001, self._tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'replaying {bag}: {len(self.pubs)} topics, '
                               f'x{rate:g}{" with /clock" if self.clock else ""}'
                               f'{" in a loop" if self.loop else ""}')

    def _ready_to_start(self) -> bool:
        if self.wait_subscribers <= 0:
            return True
        waited = time.monotonic() - self.created
        return waited > self.wait_subscribers or \
            all(p.get_subscription_count() > 0 for p in self.pubs.values())

    def _publish_clock(self, elapsed: float) -> None:
        ns = self.playback.bag_time_ns(elapsed)
        self.clock_msg.clock.sec, self.clock_msg.clock.nanosec = divmod(ns, 1_000_000_000)
        self.clock_pub.publish(self.clock_msg)
        self.last_clock = elapsed

    def _tick(self) -> None:
        if self.done:
            return
        if self.t0 is None:
            if not self._ready_to_start():
                return
            self.t0 = time.monotonic()
        elapsed = time.monotonic() - self.t0
        if self.clock_pub is not None and elapsed - self.last_clock >= self.clock_period:
            self._publish_clock(elapsed)
        while self.pending is not None and self.pending[0] <= elapsed:
            due, log_ns, out, data = self.pending
            if self.clock_pub is not None:        # bag time never lags a message's log time
                ns = self.clock_msg.clock.sec * 1_000_000_000 + self.clock_msg.clock.nanosec
                if log_ns > ns:
                    self.clock_msg.clock.sec, self.clock_msg.clock.nanosec = divmod(
                        log_ns, 1_000_000_000)
                    self.clock_pub.publish(self.clock_msg)
            self.pubs[out].publish(data)
            self.sent += 1
            self.pending = next(self.messages, None)
        if self.pending is None:
            self.done = True
            self.get_logger().info(f'replayed {self.sent} messages in {elapsed:.2f} s')
            print(f'replay done: {self.sent} messages', flush=True)
            signal.raise_signal(signal.SIGINT)     # run_node's clean shutdown

    def close(self) -> None:
        deadline = time.monotonic() + 1.0             # let reliable subscribers catch up
        for p in self.pubs.values():
            p.wait_for_all_acked(rclpy_duration(max(deadline - time.monotonic(), 0.0)))


def rclpy_duration(seconds: float):
    from rclpy.duration import Duration
    return Duration(seconds=seconds)


def main(args: list[str] | None = None) -> int:
    return run_node(Replay, args)


if __name__ == '__main__':
    raise SystemExit(main())
