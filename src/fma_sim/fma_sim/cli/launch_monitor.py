"""The launcher's own rclpy node: watches ``/fma/events`` (stop_on_event) and ``/clock`` (--duration).

Runs inside the ``fma launch`` process with the clean-exit pattern of the project: no rclpy
signal handlers (the launcher owns SIGINT/SIGTERM), ``spin_once`` from the launcher's loop.
"""
from __future__ import annotations

import os
import threading


class LaunchMonitor:
    """Spin with :meth:`spin_once`; read ``events_seen``, ``first_clock_ns``/``last_clock_ns``."""

    def __init__(self, stop_on_event: str | None) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock

        from fma_msgs_py.topics import CLOCK, EVENTS, message_class, qos_profile

        self._rclpy = rclpy
        self._context = rclpy.Context()
        rclpy.init(args=['fma_launch'], context=self._context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(f'fma_launch_{os.getpid()}', context=self._context,
                                      start_parameter_services=False)
        self.stop_on_event = stop_on_event
        self.event_seen: str | None = None      # 'mission/done (cf1)' once the stop event came
        self.first_clock_ns: int | None = None
        self.last_clock_ns: int | None = None
        self.node.create_subscription(message_class(EVENTS.msg_type), EVENTS.name(),
                                      self._on_events, qos_profile(EVENTS.qos))
        self.node.create_subscription(Clock, CLOCK.name(), self._on_clock, qos_profile(CLOCK.qos))
        self.executor = SingleThreadedExecutor(context=self._context)
        self.executor.add_node(self.node)

    def _on_events(self, msg) -> None:
        for status in msg.status:
            if self.stop_on_event and status.name == self.stop_on_event and not self.event_seen:
                who = f' ({status.hardware_id})' if status.hardware_id else ''
                self.event_seen = f'{status.name}{who}'

    def _on_clock(self, msg) -> None:
        ns = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
        if self.first_clock_ns is None:
            self.first_clock_ns = ns
        self.last_clock_ns = ns

    def reset_clock(self) -> None:
        """Forget the clock seen so far (sim time counts from the next /clock message)."""
        self.first_clock_ns = self.last_clock_ns = None

    @property
    def sim_elapsed_s(self) -> float | None:
        if self.first_clock_ns is None or self.last_clock_ns is None:
            return None
        return (self.last_clock_ns - self.first_clock_ns) * 1e-9

    def spin_once(self, timeout_s: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def close(self) -> None:
        watchdog = threading.Timer(3.0, lambda: os._exit(1))
        watchdog.daemon = True
        watchdog.start()
        try:
            self.executor.shutdown()
            self.node.destroy_node()
            self._rclpy.try_shutdown(context=self._context)
        finally:
            watchdog.cancel()
