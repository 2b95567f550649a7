"""The closed loop of one vehicle in one process, step by physics step: the node graph's parts
without DDS (RotorPy's ``simulate`` loop, with fma's parts).

One call of :meth:`ClosedLoopHarness.step` senses and acts at the current time ``t`` and runs one
physics step (800 Hz = one firmware cycle); ``physics_first=True`` runs the physics step first
and then senses at its end (the loops that start from the state after one step). The stages, at
rates in Hz that the caller takes from the node graph's parameter files (:mod:`.parameters`):

1. ``'before'`` tasks (events at given times: a setpoint, a propeller cut);
2. at ``mocap_rate_hz`` the mocap model captures the vehicle and the balls in play, then the
   capture listeners run (truth logs, a failure detector on the rotor loads);
3. ``'sense'`` tasks (an IMU-driven estimator, ranging);
4. mocap captures due after their latency: the vehicle's to the estimator
   (``update(sample) -> estimate | None``), the balls' to the point listeners; each estimate goes
   to the controller (``on_estimate(t, estimate)``), into the data link and to the estimate
   listeners (:meth:`deliver_estimate`, also for estimators of the ``'sense'`` stage);
5. data-link arrivals to the onboard part (``on_offboard_state(t, estimate)``);
6. ``'plan'`` tasks (a catcher's planning cycle);
7. at ``controller_rate_hz`` (or at once after :meth:`command_now`) ``controller.command(t)``
   (None: nothing to send) into the command link;
8. command-link arrivals through the onboard part (``on_command(t, command) -> command | None``)
   to the firmware, then the onboard part's own cycle (``step(t) -> command | None``);
9. ``'physics'`` tasks (forces applied to the body), the physics step, arena events (throws,
   catches, landings) to the event listeners.

Any part can be None (no mocap, no controller, no onboard part: commands go straight to the
firmware). An onboard controller of the firmware itself is installed with
``sim.install_onboard_controller`` as in the arena.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

from fma_msgs_py.records import RadioCommand
from fma_sim.core.balls import BallPhase
from fma_sim.core.mocap_model import MocapModel, MocapSample
from fma_sim.core.radio_link import RadioChannel
from fma_sim.core.simulation import ArenaSimulation

STAGES = ('before', 'sense', 'plan', 'physics')


class Estimator(Protocol):
    def update(self, sample: MocapSample) -> Any | None: ...


class Controller(Protocol):
    def on_estimate(self, t: float, estimate: Any) -> None: ...

    def command(self, t: float) -> RadioCommand | None: ...


class OnboardPart(Protocol):
    """Software on the vehicle between the radio and the firmware (a watchdog)."""

    def on_command(self, t: float, command: RadioCommand) -> RadioCommand | None: ...

    def on_offboard_state(self, t: float, estimate: Any) -> None: ...

    def step(self, t: float) -> RadioCommand | None: ...


def steps_per(sim: ArenaSimulation, rate_hz: float) -> int:
    """Physics steps per period of ``rate_hz`` (at least one)."""
    return max(1, int(round(1.0 / (rate_hz * sim.dt))))


class ClosedLoopHarness:
    """Arena simulation + mocap + command radio + estimator + controller (+ onboard part, data
    link, tasks at their rates); see the module docstring for the order within a step."""

    def __init__(self, sim: ArenaSimulation, vehicle: str, mocap: MocapModel | None,
                 command_link: RadioChannel, estimator: Estimator | None,
                 controller: Controller | None, *, mocap_rate_hz: float = 200.0,
                 controller_rate_hz: float = 50.0, points: tuple[str, ...] = (),
                 onboard: OnboardPart | None = None, data_link: RadioChannel | None = None,
                 physics_first: bool = False) -> None:
        self.sim, self.vehicle = sim, vehicle
        self.mocap, self.command_link, self.data_link = mocap, command_link, data_link
        self.estimator, self.controller, self.onboard = estimator, controller, onboard
        self.points = tuple(points)
        self.physics_first = physics_first
        self.mocap_every = steps_per(sim, mocap_rate_hz)
        self.controller_every = steps_per(sim, controller_rate_hz)
        self.tasks: dict[str, list[tuple[int, Callable[[float], None]]]] = {s: [] for s in STAGES}
        self.estimate_listeners: list[Callable[[float, Any], None]] = []
        self.point_listeners: list[Callable[[float, MocapSample], None]] = []
        self.event_listeners: list[Callable[[Any], None]] = []
        self.capture_listeners: list[Callable[[float], None]] = []   # at the mocap rate
        self.command_listeners: list[Callable[[float, RadioCommand], None]] = []
        self.estimate = None
        self.k = 0
        self._command_now = False

    def every(self, rate_hz: float, fn: Callable[[float], None], stage: str = 'plan') -> None:
        """Run ``fn(t)`` at ``rate_hz`` (sim time) in ``stage`` (module docstring), after the
        tasks added before it."""
        if stage not in STAGES:
            raise ValueError(f'stage must be one of {", ".join(STAGES)}, got {stage!r}')
        self.tasks[stage].append((steps_per(self.sim, rate_hz), fn))

    def command_now(self) -> None:
        """Ask the controller for a command in this step, off its rate (a failsafe engaging)."""
        self._command_now = True

    @property
    def time(self) -> float:
        return self.sim.time

    def deliver_estimate(self, t: float, estimate: Any) -> None:
        """A new estimate: to the controller, into the data link, to the estimate listeners."""
        self.estimate = estimate
        if self.controller is not None:
            self.controller.on_estimate(t, estimate)
        if self.data_link is not None:
            self.data_link.offer(estimate)
        for fn in self.estimate_listeners:
            fn(t, estimate)

    def step(self) -> None:
        if self.physics_first:
            self._physics()
            self._sense_and_act()
        else:
            self._sense_and_act()
            self._physics()

    def _run(self, stage: str, k: int, t: float) -> None:
        for every, fn in self.tasks[stage]:
            if k % every == 0:
                fn(t)

    def _sense_and_act(self) -> None:
        sim, k, t = self.sim, self.k, self.sim.time
        self._run('before', k, t)
        mocap = self.mocap
        if mocap is not None and k % self.mocap_every == 0:
            s = sim.truth(self.vehicle)
            mocap.capture(self.vehicle, t, s.position, s.quaternion)
            for name in self.points:
                if sim.balls.phase(name) is not BallPhase.PARKED:
                    mocap.capture(name, t, sim.balls.truth(name).position, None)
            for fn in self.capture_listeners:
                fn(t)
        self._run('sense', k, t)
        if mocap is not None:
            for sample in mocap.due(t):
                if sample.body == self.vehicle:
                    est = self.estimator.update(sample)
                    if est is not None:
                        self.deliver_estimate(t, est)
                else:
                    for fn in self.point_listeners:
                        fn(t, sample)
        if self.data_link is not None:
            for est in self.data_link.update(t):
                self.onboard.on_offboard_state(t, est)
        self._run('plan', k, t)
        if self.controller is not None and (k % self.controller_every == 0 or self._command_now):
            self._command_now = False
            cmd = self.controller.command(t)
            if cmd is not None:
                self.command_link.offer(cmd)
                for fn in self.command_listeners:
                    fn(t, cmd)
        onboard = self.onboard
        for delivered in self.command_link.update(t):
            out = delivered if onboard is None else onboard.on_command(t, delivered)
            if out is not None:
                sim.send_command(self.vehicle, out)
        if onboard is not None:
            out = onboard.step(t)
            if out is not None:
                sim.send_command(self.vehicle, out)

    def _physics(self) -> None:
        sim = self.sim
        self._run('physics', self.k, sim.time)
        sim.step(1)
        self.k += 1
        if sim.balls.events:
            for event in sim.balls.pop_events():
                for fn in self.event_listeners:
                    fn(event)

    def run(self, seconds: float, until: Callable[[], bool] | None = None) -> None:
        """Step for ``seconds`` of sim time, or until ``until()`` turns true."""
        end = self.sim.time + seconds - 0.5 * self.sim.dt
        while self.sim.time < end:
            self.step()
            if until is not None and until():
                return
