"""One throw of ``fma experiment catch`` in one process (no DDS): the arena, mocap, radio,
mocap estimator and controller of ``config/launch/catch.yaml`` on the closed-loop harness
(:mod:`fma_sim.closed_loop`), plus the catcher's
supervisor at its 50 Hz, as the node graph runs them. The vehicle starts hovering at the
catcher's home point, hovers ``SETTLE`` s, the arena's thrower launches a ball from the same
distribution and seed as ``fma throw --seed``, and the loop runs to the catch or
landing plus ``EXCURSION_AFTER`` s of the stop.
"""
from __future__ import annotations

import numpy as np

from fma_msgs_py.dataclass_params import dataclass_from_params
from fma_msgs_py.quaternion import yaw_from_quaternion_xyzw
from fma_planner.experiments.catch_report import EXCURSION_AFTER, throw_result
from fma_sim.campaign import Trial

VEHICLE, BALL = 'cf1', 'ball1'
SETTLE = 1.5                     # s of hover before the throw
THROW_TIMEOUT = 6.0              # s after the throw without catch or landing: outcome 'none'


class CatcherPart:
    """The ``catcher`` node's work: ball points and estimates into the supervisor, one cycle at
    ``rate_hz``, new plans as trajectories (and home setpoints) to the flight manager."""

    def __init__(self, params: dict, manager) -> None:
        from fma_planner.core.catcher import BallEstimatorConfig, CatcherConfig
        from fma_planner.core.catcher.catch_supervisor import CatcherSupervisor, SupervisorParams
        config = dataclass_from_params(CatcherConfig, params)
        ball = dataclass_from_params(BallEstimatorConfig, params, prefix='ball_',
                                     gravity=config.gravity)
        sup = dataclass_from_params(SupervisorParams,
                                    {k: v for k, v in params.items() if k != 'home'},
                                    home=tuple(params['home']) if params.get('fly_home', True) else None)
        self.sup = CatcherSupervisor(config, ball, sup)
        self.manager = manager
        self.rate_hz = float(params.get('rate_hz', 50.0))
        self.traj_rate = float(params.get('trajectory_rate_hz', 50.0))
        self.stop_rate = float(params.get('stop_rate_hz', 20.0))
        self.status: list[tuple[float, dict]] = []

    def on_estimate(self, t: float, est) -> None:
        self.sup.set_vehicle(t, est.stamp, est.position, est.velocity,
                             yaw_from_quaternion_xyzw(est.quaternion))

    def on_point(self, t: float, sample) -> None:
        self.sup.add_ball_point(sample.stamp, sample.position, t)

    def on_event(self, e) -> None:
        if e.kind == 'throw' and e.ball == BALL:
            self.sup.on_throw(e.time)
        elif e.kind == 'catch' and e.body == VEHICLE and e.ball == BALL:
            self.sup.on_catch()

    def cycle(self, t: float) -> None:
        from fma_planner.core.catcher.reference import plan_to_trajectory
        if t <= 0.0:
            return
        try:
            out = self.sup.step(t)
        except ValueError:               # a degenerate prediction: the node warns and goes on
            return
        if out.new_plan is not None:
            self.manager.set_trajectory(t, plan_to_trajectory(
                out.new_plan, self.traj_rate, yaw=self.sup.yaw, stop_rate_hz=self.stop_rate))
        if out.home is not None:
            self.manager.set_setpoint(t, out.home, self.sup.yaw)
        row = {'_': out.status, 'mode': out.mode.value}
        if out.stats is not None:
            row |= {'compute_ms': out.stats.compute_ms, 'evaluated': out.stats.evaluated,
                    'stop_primitives': out.stats.stop_primitives}
        self.status.append((t, row))


def run_throw(trial: Trial) -> dict:
    """Campaign trial: params ``throw`` (1-based), ``throw_seed``, ``launch``, ``workdir``,
    ``catcher_params`` (overrides); ``trial.seed`` draws the sensor and radio noise."""
    from fma_sim.closed_loop.parts import harness_from_launch, hover_rotor_speeds
    from fma_sim.core.throws import ThrowDistribution, plan_throw
    p = trial.params
    loop, params = harness_from_launch(p['launch'], trial.seed, VEHICLE, p['workdir'])
    sim = loop.sim
    catcher = CatcherPart(params.get('catcher', {}) | p.get('catcher_params', {}),
                          loop.controller.manager)
    loop.estimate_listeners.append(catcher.on_estimate)
    loop.point_listeners.append(catcher.on_point)
    loop.every(catcher.rate_hz, catcher.cycle)
    vehicle, ball, thrust, outcome = [], [], [], []

    def record(t: float) -> None:
        s = sim.truth(VEHICLE)
        vehicle.append((t, s.position, s.quaternion, s.velocity))
        if sim.balls.phase(BALL).value != 'parked':
            ball.append((t, sim.balls.truth(BALL).position))

    def on_event(e) -> None:
        catcher.on_event(e)
        if e.kind in ('catch', 'ball_landed') and e.ball == BALL and not outcome:
            outcome.append(e)
    loop.capture_listeners.append(record)
    loop.command_listeners.append(lambda t, c: thrust.append((t, c.thrust)))
    loop.event_listeners.append(on_event)

    home = np.asarray(params.get('catcher', {}).get('home', [0.0, 0.0, 1.5]), dtype=float)
    sim.set_state(VEHICLE, home, (0.0, 0.0, 0.0, 1.0),
                  rotor_speeds=hover_rotor_speeds(sim, VEHICLE))
    loop.run(SETTLE)
    arena = params.get('arena', {})
    world = sim.world
    throw = plan_throw('random', sim.truth(VEHICLE).position, world.ball(BALL).drag_per_mass,
                       seed=int(p['throw_seed']), gravity=world.gravity, arena_size=world.size,
                       distribution=ThrowDistribution(
                           launch_distance=tuple(arena.get('throw_launch_distance', (3.0, 4.0))),
                           launch_height=tuple(arena.get('throw_launch_height', (1.0, 1.6))),
                           target_radius=float(arena.get('throw_target_radius', 0.7)),
                           arena_size=tuple(world.size)))
    t_throw = sim.time
    sim.balls.throw(BALL, throw)
    loop.run(THROW_TIMEOUT, until=lambda: bool(outcome))
    event = outcome[0] if outcome else None
    t_end = event.time if event is not None else sim.time
    loop.run(EXCURSION_AFTER)
    thrown = {'time': t_throw, 'seed': throw.seed, 'position': list(throw.position),
              'velocity': list(throw.velocity)}
    return throw_result(int(p['throw']), thrown, _Outcome.of(event), t_end, vehicle, ball,
                        thrust, catcher.status)


class _Outcome:
    """A BallEvent as the report reads arena events (kind, stamp, values)."""

    def __init__(self, kind: str, stamp: float, values: dict) -> None:
        self.kind, self.stamp, self.values = kind, stamp, values

    @classmethod
    def of(cls, e):
        return None if e is None else cls(e.kind, e.time, dict(e.values))
