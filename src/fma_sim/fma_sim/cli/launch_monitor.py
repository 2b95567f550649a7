"""The launcher's own view of the graph: ``/fma/events`` (stop_on_event) and ``/clock`` (--duration).

Runs inside the ``fma launch`` process, in an rclpy context of its own without signal handlers
(the launcher owns SIGINT/SIGTERM). Nothing is dispatched by an executor: both topics are
polled subscriptions (:mod:`fma_msgs_py.polled`) read between the launcher's own ticks, so the
200 Hz ``/clock`` costs the launcher a DDS copy per message and no Python wake-up.
"""
from __future__ import annotations

import os
import threading

from fma_msgs_py.polled import PolledSubscription, create_taps_node


class LaunchMonitor:
    """Call :meth:`spin_once` from the launcher loop; read ``event_seen``, ``sim_elapsed_s``,
    ``wall_elapsed_s`` (between the first and the last ``/clock`` seen since
    :meth:`reset_clock`) and ``real_time_factor``."""

    def __init__(self, stop_on_event: str | None, stall_event: str | None = None) -> None:
        import rclpy
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock

        from fma_msgs_py.topics import CLOCK, EVENTS, message_class, qos_profile

        self._rclpy = rclpy
        self._context = rclpy.Context()
        rclpy.init(args=['fma_launch'], context=self._context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = create_taps_node(f'fma_launch_{os.getpid()}', context=self._context)
        self.stop_on_event = stop_on_event
        self.event_seen: str | None = None      # 'mission/done (cf1)' once the stop event came
        self.stall_event = stall_event
        self.stalled: str | None = None         # the stall event's message (lockstep)
        self.first_clock_ns: int | None = None
        self.last_clock_ns: int | None = None
        self._first_wall_ns = self._last_wall_ns = 0
        self._events = PolledSubscription(self.node, message_class(EVENTS.msg_type),
                                          EVENTS.name(), qos_profile(EVENTS.qos))
        self._clock = PolledSubscription(self.node, Clock, CLOCK.name(), qos_profile(CLOCK.qos))
        self._wake = threading.Event()

    def _poll(self) -> None:
        for taken in self._events.take_all():
            for status in taken.message.status:
                if self.stall_event and status.name == self.stall_event:
                    self.stalled = status.message
                if self.stop_on_event and status.name == self.stop_on_event \
                        and not self.event_seen:
                    who = f' ({status.hardware_id})' if status.hardware_id else ''
                    self.event_seen = f'{status.name}{who}'
        latest = self._clock.take_latest()
        if latest is not None:
            msg = latest.message
            ns = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
            if ns <= 0:
                return                 # the arena holds sim time at 0 until it starts
            if self.first_clock_ns is None:
                self.first_clock_ns, self._first_wall_ns = ns, latest.received_ns
            self.last_clock_ns, self._last_wall_ns = ns, latest.received_ns

    def reset_clock(self) -> None:
        """Forget the clock seen so far (sim time counts from the next /clock message)."""
        self._clock.take_latest()
        self.first_clock_ns = self.last_clock_ns = None

    @property
    def sim_elapsed_s(self) -> float | None:
        if self.first_clock_ns is None or self.last_clock_ns is None:
            return None
        return (self.last_clock_ns - self.first_clock_ns) * 1e-9

    @property
    def sim_time_s(self) -> float | None:
        """The newest sim time seen (None before the first /clock > 0)."""
        return None if self.last_clock_ns is None else self.last_clock_ns * 1e-9

    @property
    def wall_elapsed_s(self) -> float | None:
        if self.first_clock_ns is None:
            return None
        return (self._last_wall_ns - self._first_wall_ns) * 1e-9

    @property
    def real_time_factor(self) -> float | None:
        sim, wall = self.sim_elapsed_s, self.wall_elapsed_s
        if sim is None or not wall or wall < 0.5:
            return None
        return sim / wall

    def spin_once(self, timeout_s: float) -> None:
        """Wait ``timeout_s`` (or until :meth:`wake`), then take what has arrived."""
        self._wake.wait(timeout_s)
        self._wake.clear()
        self._poll()

    def wake(self) -> None:
        self._wake.set()

    def close(self) -> None:
        watchdog = threading.Timer(3.0, lambda: os._exit(1))
        watchdog.daemon = True
        watchdog.start()
        try:
            self.node.destroy_node()
            self._rclpy.try_shutdown(context=self._context)
        finally:
            watchdog.cancel()


__all__ = ['LaunchMonitor']
