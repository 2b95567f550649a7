"""Dormancy: a node with nothing to do costs (almost) nothing while the arena runs.

A node on sim time is woken by every ``/clock`` sample (200 Hz) and by every message of its
inputs, even when it only waits (a disarmed controller waiting for a setpoint). A dormant node
drops what it does not need while it waits (its timers, its high-rate inputs: the node decides)
and stops following ``/clock``. It keeps a *polled* ``/clock`` tap (:mod:`fma_msgs_py.polled`,
no Python wake-up per sample), so :meth:`Dormancy.wake` first brings the node's clocks to the
newest sim time the tap holds: the callback that woke the node (a setpoint, a service call)
sees the current time, not the time the node fell asleep.
"""
from __future__ import annotations

from typing import Any

from fma_msgs_py.polled import PolledSubscription, create_taps_node
from fma_msgs_py.sim_clock import LeanTimeSource, pause_clock, resume_clock


class Dormancy:
    """Put ``node`` to sleep (:meth:`sleep`) and wake it (:meth:`wake`); see the module doc."""

    def __init__(self, node: Any) -> None:
        self.node = node
        self.dormant = False
        self._taps: Any = None
        self._clock: PolledSubscription | None = None

    @property
    def on_sim_time(self) -> bool:
        source = getattr(self.node, '_time_source', None)
        return isinstance(source, LeanTimeSource) and source.ros_time_is_active

    def sleep(self) -> None:
        """Stop following /clock (the caller drops its own timers and inputs)."""
        if self.dormant:
            return
        self.dormant = True
        if not self.on_sim_time:
            return
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        if self._taps is None:
            self._taps = create_taps_node(self.node.get_name(), context=self.node.context)
        self._clock = PolledSubscription(self._taps, Clock, '/clock', QoSProfile(
            depth=1, reliability=ReliabilityPolicy.BEST_EFFORT), raw=True)
        pause_clock(self.node)

    def wake(self) -> None:
        """Follow /clock again, starting from the newest sample the tap holds."""
        if not self.dormant:
            return
        self.dormant = False
        if self._clock is None:
            return
        latest = self._clock.take_latest()
        self._clock.destroy(self._taps)
        self._clock = None
        source = self.node._time_source
        if latest is not None and isinstance(source, LeanTimeSource):
            source._on_raw_clock(latest.message)
        resume_clock(self.node)

    def close(self) -> None:
        if self._taps is not None:
            self._taps.destroy_node()
            self._taps = None
