"""The closed loop of one vehicle in one process, step by physics step.

Per physics step (``world.physics_rate_hz``, 800 Hz): every ``mocap_every``-th step the mocap
model captures the vehicle's pose and the point bodies (balls in play); captures due after their
latency go to the estimator (vehicle) or to the point listeners (balls); a fresh estimate goes
to the controller and the estimate listeners; periodic parts run at their rates; the controller
commands at its rate through the command radio; the step runs; arena events (throws, catches,
landings) go to the event listeners. The parts are those of the node graph, pluggable:

* estimator: ``update(sample: MocapSample) -> estimate | None`` (e.g. the mocap filter);
* controller: ``on_estimate(t, estimate)`` and ``command(t) -> RadioCommand``;
* periodic parts ``fn(t)``, added with :meth:`ClosedLoopHarness.every`;
* an onboard controller via ``sim.install_onboard_controller`` as in the arena.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

from fma_msgs_py.records import RadioCommand
from fma_sim.core.balls import BallPhase
from fma_sim.core.mocap_model import MocapModel, MocapSample
from fma_sim.core.radio_link import RadioChannel
from fma_sim.core.simulation import ArenaSimulation


class Estimator(Protocol):
    def update(self, sample: MocapSample) -> Any | None: ...


class Controller(Protocol):
    def on_estimate(self, t: float, estimate: Any) -> None: ...

    def command(self, t: float) -> RadioCommand: ...


def steps_per(sim: ArenaSimulation, rate_hz: float) -> int:
    """Physics steps per period of ``rate_hz`` (at least one)."""
    return max(1, int(round(1.0 / (rate_hz * sim.dt))))


class ClosedLoopHarness:
    """Arena simulation + mocap + command radio + estimator + controller (+ periodic parts)."""

    def __init__(self, sim: ArenaSimulation, vehicle: str, mocap: MocapModel,
                 command_link: RadioChannel, estimator: Estimator, controller: Controller, *,
                 mocap_rate_hz: float = 200.0, controller_rate_hz: float = 50.0,
                 points: tuple[str, ...] = ()) -> None:
        self.sim, self.vehicle = sim, vehicle
        self.mocap, self.command_link = mocap, command_link
        self.estimator, self.controller = estimator, controller
        self.points = tuple(points)
        self.mocap_every = steps_per(sim, mocap_rate_hz)
        self.controller_every = steps_per(sim, controller_rate_hz)
        self.periodic: list[tuple[int, Callable[[float], None]]] = []
        self.estimate_listeners: list[Callable[[float, Any], None]] = []
        self.point_listeners: list[Callable[[float, MocapSample], None]] = []
        self.event_listeners: list[Callable[[Any], None]] = []
        self.capture_listeners: list[Callable[[float], None]] = []   # at the mocap rate
        self.command_listeners: list[Callable[[float, RadioCommand], None]] = []
        self.estimate = None
        self.k = 0

    def every(self, rate_hz: float, fn: Callable[[float], None]) -> None:
        """Run ``fn(t)`` at ``rate_hz`` (sim time), before the controller in the same step."""
        self.periodic.append((steps_per(self.sim, rate_hz), fn))

    @property
    def time(self) -> float:
        return self.sim.time

    def step(self) -> None:
        sim, k, t = self.sim, self.k, self.sim.time
        if k % self.mocap_every == 0:
            s = sim.truth(self.vehicle)
            self.mocap.capture(self.vehicle, t, s.position, s.quaternion)
            for name in self.points:
                if sim.balls.phase(name) is not BallPhase.PARKED:
                    self.mocap.capture(name, t, sim.balls.truth(name).position, None)
            for fn in self.capture_listeners:
                fn(t)
        for sample in self.mocap.due(t):
            if sample.body == self.vehicle:
                est = self.estimator.update(sample)
                if est is not None:
                    self.estimate = est
                    self.controller.on_estimate(t, est)
                    for fn in self.estimate_listeners:
                        fn(t, est)
            else:
                for fn in self.point_listeners:
                    fn(t, sample)
        for every, fn in self.periodic:
            if k % every == 0:
                fn(t)
        if k % self.controller_every == 0:
            cmd = self.controller.command(t)
            self.command_link.offer(cmd)
            for fn in self.command_listeners:
                fn(t, cmd)
        for delivered in self.command_link.update(t):
            sim.send_command(self.vehicle, delivered)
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
