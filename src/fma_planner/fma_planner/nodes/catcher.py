"""catcher: the primitive-sampling ball catcher of P1 §9 for one vehicle and one ball.

Subscribes ``/mocap/<ball>/point`` (PointStamped, 200 Hz), ``/<v>/estimate/odom`` and
``/fma/events`` (``arena/throw`` of the ball, ``arena/catch`` by the vehicle). At ``rate_hz``
(50 Hz, sim time) it runs one cycle of :class:`fma_planner.core.catcher.catch_supervisor.CatcherSupervisor`
and publishes:

* ``/<v>/trajectory`` (MultiDOFJointTrajectory): catching primitive + stopping primitive of a
  new plan, starting now (``planner: primitive``, the default); with ``planner: mpc`` instead
  ``/<v>/planner/target``: the chosen catch end state (all components fixed, the velocity the
  chosen primitive arrives with) at the catch time, for the interception MPC;
* ``/<v>/catcher/status`` (DiagnosticArray, every cycle): mode, outcome, candidates,
  evaluated, survivors, stop searches, compute_ms, catch_time, cost, fitted drag;
* ``/<ball>/estimate/odom`` (every accepted point), ``/<ball>/prediction`` (Path, 10 Hz),
  ``/<v>/catcher/candidates`` (MarkerArray line strips of a thinned set, 5 Hz);
* ``/<v>/setpoint`` (with ``fly_home``): the ``home`` hover point once at start (take-off) and after each catch;
* ``catcher/<what>`` events on ``/fma/events``: ``tracking``, ``no_feasible_catch`` (once per
  throw, after ``infeasible_report_cycles`` cycles in a row without any plan), ``committed``.

NaN, stale or out-of-order ball points and NaN estimates are refused with a throttled
warning; the node keeps its state.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node

from fma_msgs_py import topics
from fma_msgs_py.conversions import (MessageError, event_to_msg, msg_to_events,
                                     odometry_to_state, seconds, setpoint_msg,
                                     state_to_odometry, target_to_msg, trajectory_to_msg,
                                     xyz)
from fma_msgs_py.dataclass_params import declare_dataclass, param
from fma_msgs_py.namespaces import declare_vehicle
from fma_msgs_py.node_process import ParameterError, WarningThrottle, declare, run_node
from fma_msgs_py.quaternion import yaw_from_quaternion_xyzw
from fma_msgs_py.records import ArenaEvent, BodyState, InterceptionTarget
from fma_msgs_py.validation import check_position, check_stamp_value
from fma_planner.catcher_messages import candidates_msg, prediction_msg, status_msg
from fma_planner.core.catcher import (BallEstimatorConfig, BallModel, CatcherConfig,
                                      plan_catch, predict_flight)
from fma_planner.core.catcher.announcer import CatchAnnouncer
from fma_planner.core.catcher.config import CatcherNodeSettings
from fma_planner.core.catcher.catch_supervisor import (CatcherSupervisor, SupervisorOutput,
                                                       SupervisorParams)
from fma_planner.core.catcher.reference import plan_to_trajectory

PLANNERS = ('primitive', 'mpc')


@dataclass(frozen=True)
class _Home:
    home: tuple[float, float, float] = param(
        (0.0, 0.0, 1.5), 'hover point (m): a setpoint at start and after each catch', length=3)


class CatcherNode(Node):
    """Thin adapter around :class:`CatcherSupervisor`."""

    def __init__(self) -> None:
        super().__init__('catcher')
        self.vehicle = declare_vehicle(self, 'vehicle that catches')
        self.ball_name = declare(self, 'ball', 'ball1', 'ball to catch (mocap point name)')
        self.planner = declare(self, 'planner', 'primitive',
                               "'primitive': publish the chosen trajectory; 'mpc': publish the "
                               'catch end state as an interception target')
        if self.planner not in PLANNERS:
            raise ParameterError(f'parameter catcher.planner: {self.planner!r} is not one of '
                                 f'{", ".join(PLANNERS)}')
        node = declare_dataclass(self, CatcherNodeSettings)
        rate_hz = node.rate_hz
        self.traj_rate, self.stop_rate = node.trajectory_rate_hz, node.stop_rate_hz
        self.viz_period, self.viz_paths = 1.0 / node.candidates_rate_hz, node.candidates_max
        self.pred_period = 1.0 / node.prediction_rate_hz
        config = declare_dataclass(self, CatcherConfig)
        ball = declare_dataclass(self, BallEstimatorConfig, 'ball_', gravity=config.gravity)
        home = declare_dataclass(self, _Home).home
        fly_home = declare(self, 'fly_home', True, 'send the home setpoints')
        params = declare_dataclass(self, SupervisorParams, home=home if fly_home else None)
        try:
            topics.TRAJECTORY.name(vehicle=self.vehicle)
            topics.MOCAP_POINT.name(body=self.ball_name)
        except ValueError as exc:
            raise ParameterError(f'parameter vehicle/ball: {exc}') from None
        self.sup = CatcherSupervisor(config, ball, params)
        self.announcer = CatchAnnouncer(self.ball_name, node.infeasible_report_cycles)
        self._warm_up(config)
        v, bn = self.vehicle, self.ball_name
        if self.planner == 'primitive':
            self.plan_pub = topics.create_publisher(self, topics.TRAJECTORY, vehicle=v)
        else:
            self.plan_pub = topics.create_publisher(self, topics.INTERCEPT_TARGET, vehicle=v)
        self.setpoint_pub = topics.create_publisher(self, topics.SETPOINT, vehicle=v)
        self.status_pub = topics.create_publisher(self, topics.CATCHER_STATUS, vehicle=v)
        self.cand_pub = topics.create_publisher(self, topics.CATCHER_CANDIDATES, vehicle=v)
        self.ball_pub = topics.create_publisher(self, topics.BALL_ESTIMATE, body=bn)
        self.pred_pub = topics.create_publisher(self, topics.BALL_PREDICTION, body=bn)
        self.event_pub = topics.create_publisher(self, topics.EVENTS)
        topics.create_subscription(self, topics.MOCAP_POINT, self._on_point, body=bn)
        topics.create_subscription(self, topics.ESTIMATE_ODOM, self._on_estimate, vehicle=v)
        topics.create_subscription(self, topics.EVENTS, self._on_events)
        self._warnings = WarningThrottle(self)
        self._last_viz = -math.inf
        self._last_pred = -math.inf
        self.create_timer(1.0 / rate_hz, self._tick)
        self.get_logger().info(
            f'catching {bn} with {v} at {rate_hz:g} Hz ({self.planner} planner, '
            f'{config.max_catch_times} x {config.normal_grid ** 2} x {config.thrust_count} '
            f'candidates, stops {list(config.stop_durations)} s)')

    # --- helpers --------------------------------------------------------------------------
    @staticmethod
    def _warm_up(config: CatcherConfig) -> None:
        """Compile (or load) the numba kernels before the first cycle needs them."""
        flight = predict_flight(BallModel(), 0.0, (3.0, 0.0, 1.2), (-4.0, 0.0, 4.0),
                                config.min_catch_height)
        plan_catch(0.0, np.array([0.0, 0.0, 1.5]), np.zeros(3), np.zeros(3), flight, config)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _event(self, kind: str, message: str, values: dict[str, str] | None = None,
               level: int = 0) -> None:
        self.event_pub.publish(event_to_msg(ArenaEvent(
            stamp=self._now(), source='catcher', kind=kind, body=self.vehicle, level=level,
            message=message, values={'ball': self.ball_name, **(values or {})})))

    # --- inputs ---------------------------------------------------------------------------
    def _on_point(self, msg: PointStamped) -> None:
        stamp = seconds(msg.header.stamp)
        p = xyz(msg.point)
        try:
            check_stamp_value('ball point stamp', stamp)
            check_position('ball point', p)
        except ValueError as exc:
            self._warnings.warn('ball invalid', f'{self.ball_name}: ignoring point: {exc}')
            return
        resets = self.sup.ball.resets
        problem = self.sup.add_ball_point(stamp, p, self._now())
        if self.sup.ball.resets != resets:
            self.get_logger().info(f'{self.ball_name}: new track at {stamp:.3f} s '
                                   f'({self.sup.ball.reset_reason})')
        if problem:
            self._warnings.warn(f'ball {problem.kind}', f'{self.ball_name}: {problem}')
            return
        est = self.sup.ball.estimate
        if est is not None:
            self.ball_pub.publish(state_to_odometry(BodyState(
                stamp=est.stamp, position=est.position, quaternion=np.array([0, 0, 0, 1.0]),
                velocity=est.velocity, angular_velocity=np.zeros(3)), self.ball_name))

    def _on_estimate(self, msg: Odometry) -> None:
        try:
            state = odometry_to_state(msg)
        except MessageError as exc:
            self._warnings.warn('estimate', f'ignoring {self.vehicle} estimate: {exc}')
            return
        problem = self.sup.set_vehicle(self._now(), state.stamp, state.position, state.velocity,
                                       yaw_from_quaternion_xyzw(state.quaternion))
        if problem:
            self._warnings.warn('estimate', problem)

    def _on_events(self, msg: DiagnosticArray) -> None:
        for e in msg_to_events(msg):
            if e.source != 'arena':
                continue
            if e.kind == 'throw' and e.values.get('ball', e.body) == self.ball_name:
                try:
                    thrown_at = float(e.values.get('time', e.stamp))
                except ValueError:
                    thrown_at = e.stamp
                self.sup.on_throw(thrown_at)
                self.announcer.on_throw()
            elif (e.kind == 'catch' and e.body == self.vehicle
                  and e.values.get('ball', self.ball_name) == self.ball_name):
                self.sup.on_catch()

    # --- the cycle ------------------------------------------------------------------------
    def _tick(self) -> None:
        now = self._now()
        if now <= 0.0:
            return
        try:
            out = self.sup.step(now)
        except ValueError as exc:        # a degenerate prediction/plan: report, keep running
            self._warnings.warn('cycle', f'planning cycle failed: {exc}')
            return
        if out.new_plan is not None:
            self._publish_plan(out)
        if out.home is not None:
            self.setpoint_pub.publish(setpoint_msg(now, out.home, self.sup.yaw))
            self.get_logger().info(f'flying home to {out.home.tolist()}')
        self._announce(out)
        self.status_pub.publish(status_msg(out, self.vehicle, self.sup.ball.drag, self.sup.throws))
        if out.flight is not None and now - self._last_pred >= self.pred_period:
            self._last_pred = now
            self.pred_pub.publish(prediction_msg(out.flight, out.time))
        if out.result is not None and now - self._last_viz >= self.viz_period:
            self._last_viz = now
            self.cand_pub.publish(candidates_msg(out.result, self.viz_paths, out.time))


    def _publish_plan(self, out: SupervisorOutput) -> None:
        plan = out.new_plan
        if self.planner == 'primitive':
            traj = plan_to_trajectory(plan, self.traj_rate, yaw=self.sup.yaw,
                                      stop_rate_hz=self.stop_rate)
            self.plan_pub.publish(trajectory_to_msg(traj, self.vehicle))
            return
        p, v, a = plan.catch_state()
        target = InterceptionTarget(stamp=plan.start, time=plan.catch_time,
                                    position=tuple(map(float, p)),
                                    velocity=tuple(map(float, v)),
                                    acceleration=tuple(map(float, a)))
        self.plan_pub.publish(target_to_msg(target, self.vehicle))

    def _announce(self, out: SupervisorOutput) -> None:
        for said in self.announcer.update(out, self.sup.plan, self.sup.why_not_in_flight):
            if said.warning:
                self.get_logger().warning(said.warning)
            if said.kind:
                self._event(said.kind, said.message, said.values, level=said.level)

def main(args: list[str] | None = None) -> int:
    return run_node(lambda: CatcherNode(), args)


if __name__ == '__main__':
    raise SystemExit(main())
