"""Sleeping while there is nothing to do: the controller node stops its command loop, its
estimate subscription and its /clock use after ``sleep_when_idle`` sim seconds with motors off and
nothing to fly, and wakes before an input that may arm (:class:`SleepWhenIdle`, a mixin of the
node; :class:`IdleTimer` is the decision, ROS-free)."""
from __future__ import annotations

from fma_msgs_py import topics
from fma_msgs_py.sim_clock import pause_clock, resume_clock


class IdleTimer:
    """True once ``idle`` has held for ``sleep_after`` s (0 = never); a clock that jumps back
    restarts the count."""

    def __init__(self, sleep_after: float) -> None:
        self.sleep_after = sleep_after
        self.idle_since: float | None = None

    def update(self, now: float, idle: bool) -> bool:
        if not self.sleep_after or not idle:
            self.idle_since = None
            return False
        if self.idle_since is None or now < self.idle_since:
            self.idle_since = now
        return now - self.idle_since >= self.sleep_after


class SleepWhenIdle:
    """The node side (needs ``idle``, ``manager``, ``vehicle``, ``_estimate_spec``,
    ``_estimate_sub``, ``_estimates`` (a :class:`~fma_msgs_py.newest_first.NewestFirst`),
    ``_timer`` and ``_publish_diagnostics``)."""

    asleep = False

    def _maybe_sleep(self, now: float) -> None:
        if not self.idle.update(now, self.manager.has_nothing_to_do):
            return
        self.asleep = True
        self.destroy_subscription(self._estimate_sub)
        self.manager.forget_estimate()           # it would be stale when the node wakes
        self._estimates.clear()
        self._timer.cancel()
        pause_clock(self)
        self._publish_diagnostics(now)           # says asleep: no more until it wakes
        self.get_logger().info(f'idle for {self.idle.sleep_after:g} s: asleep until a setpoint, '
                               f'trajectory or ~/arm')

    def _wake(self) -> bool:
        """Before an input that may arm: clock, estimate and the command loop back. The
        setpoint or trajectory then waits, as after start-up, for a fresh estimate to arm (an
        estimate that arrives before the first new /clock counts as old and is replaced
        within 5 ms). True if the node was asleep."""
        if not self.asleep:
            return False
        self.asleep = False
        resume_clock(self)
        self._estimate_sub = topics.create_subscription(self, self._estimate_spec,
                                                        self._estimates.keep, raw=True,
                                                        vehicle=self.vehicle)
        self.idle.idle_since = None
        self._timer.reset()
        self.get_logger().info('awake')
        return True
