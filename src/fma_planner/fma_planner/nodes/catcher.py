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

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, KeyValue
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from visualization_msgs.msg import Marker, MarkerArray

from fma_msgs_py import frames, topics
from fma_msgs_py.conversions import (MessageError, diagnostic_array, event_to_msg, msg_to_events,
                                     odometry_to_state, point, seconds, setpoint_msg,
                                     state_to_odometry, target_to_msg, time_msg, trajectory_to_msg,
                                     xyz)
from fma_msgs_py.namespaces import declare_vehicle
from fma_msgs_py.node_process import ParameterError, WarningThrottle, declare, run_node
from fma_msgs_py.quaternion import yaw_from_quaternion_xyzw
from fma_msgs_py.records import ArenaEvent, BodyState, InterceptionTarget
from fma_msgs_py.validation import check_position, check_stamp_value
from fma_planner.core.catcher import (BallEstimatorConfig, BallModel, CatcherConfig,
                                      plan_catch, predict_flight)
from fma_planner.core.catcher.reference import candidate_paths, plan_to_trajectory
from fma_planner.core.catcher.catch_supervisor import (CatcherSupervisor, SupervisorOutput, Mode,
                                                 SupervisorParams)

PLANNERS = ('primitive', 'mpc')
_COLOURS = {'chosen': (0.1, 0.9, 0.1, 1.0), 'feasible': (0.2, 0.4, 1.0, 0.5),
            'rejected': (0.9, 0.2, 0.2, 0.3)}


def _floats(node: Node, name: str, default: list[float], description: str,
            length: int | None = None) -> tuple[float, ...]:
    value = declare(node, name, default, description)
    values = tuple(float(v) for v in value)
    if (length is not None and len(values) != length) or not all(map(math.isfinite, values)):
        raise ParameterError(f'parameter {node.get_name()}.{name}: expected '
                             f'{length or "some"} finite numbers, got {list(value)}')
    return values


class CatcherNode(Node):
    """Thin adapter around :class:`CatcherSupervisor`."""

    def __init__(self) -> None:
        super().__init__('catcher')
        d, b, s = CatcherConfig(), BallEstimatorConfig(), SupervisorParams()
        self.vehicle = declare_vehicle(self, 'vehicle that catches')
        self.ball_name = declare(self, 'ball', 'ball1', 'ball to catch (mocap point name)')
        self.planner = declare(self, 'planner', 'primitive',
                               "'primitive': publish the chosen trajectory; 'mpc': publish the "
                               'catch end state as an interception target')
        if self.planner not in PLANNERS:
            raise ParameterError(f'parameter catcher.planner: {self.planner!r} is not one of '
                                 f'{", ".join(PLANNERS)}')
        rate_hz = float(declare(self, 'rate_hz', 50.0, 'planning rate (Hz, sim time)',
                                minimum=1.0, maximum=500.0))
        self.traj_rate = float(declare(self, 'trajectory_rate_hz', 50.0,
                                       'samples per second of the catching part of the '
                                       'published trajectory', minimum=10.0, maximum=1000.0))
        self.stop_rate = float(declare(self, 'stop_rate_hz', 20.0,
                                       'samples per second of its stopping part',
                                       minimum=5.0, maximum=1000.0))
        self.viz_period = 1.0 / float(declare(self, 'candidates_rate_hz', 5.0,
                                              'rate of the candidate markers (Hz)',
                                              minimum=0.1, maximum=5.0))
        self.viz_paths = int(declare(self, 'candidates_max', 60,
                                     'candidate primitives per marker message', minimum=1,
                                     maximum=1000))
        self.infeasible_report = int(declare(
            self, 'infeasible_report_cycles', 5, "cycles in a row without any plan before "
            "'no feasible catch' is logged and announced (once per throw)", minimum=1))
        self.pred_period = 1.0 / float(declare(self, 'prediction_rate_hz', 10.0,
                                               'rate of the ball prediction path (Hz)',
                                               minimum=0.1, maximum=50.0))
        try:
            config = CatcherConfig(
                f_min=declare(self, 'f_min', d.f_min, 'min mass-normalised thrust (m/s^2)'),
                f_max=declare(self, 'f_max', d.f_max, 'max mass-normalised thrust (m/s^2)'),
                w_max=declare(self, 'w_max', d.w_max, 'max body rate (rad/s)'),
                min_section=declare(self, 'min_section', d.min_section,
                                    'smallest section of the input test (s)'),
                net_offset=declare(self, 'net_offset', d.net_offset,
                                   'net centre above the centre of mass (m)'),
                max_catch_times=declare(self, 'max_catch_times', d.max_catch_times,
                                        'catch times per cycle (at most)'),
                min_time_step=declare(self, 'min_time_step', d.min_time_step,
                                      'smallest spacing of catch times (s)'),
                min_catch_time=declare(self, 'min_catch_time', d.min_catch_time,
                                       'earliest catch after now (s); closer = commit'),
                min_catch_height=declare(self, 'min_catch_height', d.min_catch_height,
                                         'lowest ball height of a catch (m)'),
                normal_grid=declare(self, 'normal_grid', d.normal_grid,
                                    'end normals per direction (grid^2 normals)'),
                normal_spread_deg=declare(self, 'normal_spread_deg', d.normal_spread_deg,
                                          'half-width of the normal grid (deg)'),
                max_end_tilt_deg=declare(self, 'max_end_tilt_deg', d.max_end_tilt_deg,
                                         'steepest end normal from vertical (deg)'),
                thrust_count=declare(self, 'thrust_count', d.thrust_count,
                                     'end thrusts in [f_min, f_max]'),
                stop_durations=_floats(self, 'stop_durations', list(d.stop_durations),
                                       'stopping primitive durations, tried in order (s)'),
                stop_search=declare(self, 'stop_search', d.stop_search,
                                    "'lazy' (cost order) or 'all' survivors"),
                stop_chunk=declare(self, 'stop_chunk', d.stop_chunk,
                                   'survivors per lazy stopping batch'),
                stop_max_distance=declare(self, 'stop_max_distance', d.stop_max_distance,
                                          'farthest a stop may travel from the catch (m); '
                                          '0 = no limit'),
                box_lower=_floats(self, 'box_lower', list(d.box_lower),
                                  'safe box lower corner (m)', 3),
                box_upper=_floats(self, 'box_upper', list(d.box_upper),
                                  'safe box upper corner (m)', 3))
            ball = BallEstimatorConfig(
                window=declare(self, 'ball_window', b.window, 'ball fit window (s)'),
                min_points=declare(self, 'ball_min_points', b.min_points,
                                   'points before a ball estimate'),
                stale_after=declare(self, 'ball_stale_after', b.stale_after,
                                    'refuse ball points older than this on arrival (s)'),
                reset_gap=declare(self, 'ball_reset_gap', b.reset_gap,
                                  'gap that starts a new fit window (s)'),
                max_jump=declare(self, 'ball_max_jump', b.max_jump,
                                 'outlier distance from the fit (m)'),
                drag_prior=declare(self, 'ball_drag_prior', b.drag_prior,
                                   'prior drag coefficient k (1/m)'),
                drag_prior_weight=declare(self, 'ball_drag_prior_weight', b.drag_prior_weight,
                                          'weight of the prior (m^2/s^4)'),
                free_flight_tolerance=declare(self, 'ball_free_flight_tolerance',
                                              b.free_flight_tolerance,
                                              'fit vs model acceleration for free flight '
                                              '(m/s^2)'),
                gravity=config.gravity)
            home = _floats(self, 'home', [0.0, 0.0, 1.5],
                           'hover point (m): a setpoint at start and after each catch', 3)
            fly_home = declare(self, 'fly_home', True, 'send the home setpoints')
            params = SupervisorParams(
                home=home if fly_home else None,
                home_delay=declare(self, 'home_delay', s.home_delay,
                                   'wait after a stop before flying home (s)'),
                ball_timeout=declare(self, 'ball_timeout', s.ball_timeout,
                                     'no ball point for this long: ball lost (s)'),
                vehicle_timeout=declare(self, 'vehicle_timeout', s.vehicle_timeout,
                                        'no vehicle estimate for this long: no planning (s)'))
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        try:
            topics.TRAJECTORY.name(vehicle=self.vehicle)
            topics.MOCAP_POINT.name(body=self.ball_name)
        except ValueError as exc:
            raise ParameterError(f'parameter vehicle/ball: {exc}') from None
        self.sup = CatcherSupervisor(config, ball, params)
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
        self._reported_infeasible = False
        self._infeasible_cycles = 0
        self._last_mode = Mode.WAITING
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
                self._reported_infeasible = False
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
        self._publish_status(out)
        if out.flight is not None and now - self._last_pred >= self.pred_period:
            self._last_pred = now
            self._publish_prediction(out)
        if out.result is not None and now - self._last_viz >= self.viz_period:
            self._last_viz = now
            self._publish_candidates(out)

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
        if out.mode is not self._last_mode:
            if out.mode is Mode.TRACKING:
                self._reported_infeasible = False
                self._event('tracking', f'{self.ball_name} in flight: planning catches')
            elif out.mode is Mode.COMMITTED:
                plan = self.sup.plan
                values = {} if plan is None else {
                    'catch_time': f'{plan.catch_time:.4f}', 'end_time': f'{plan.end_time:.4f}'}
                self._event('committed', f'flying the plan to the end ({out.status})', values)
            self._last_mode = out.mode
        if out.status == 'ball_lost':
            self.get_logger().warning(f'{self.ball_name} lost during the catch: '
                                      f'{self.sup.why_not_in_flight(out.time)}; flying the plan')
        self._infeasible_cycles = (self._infeasible_cycles + 1
                                   if out.status == 'no_feasible_catch' else 0)
        if self._infeasible_cycles == self.infeasible_report and not self._reported_infeasible:
            self._reported_infeasible = True
            stats = out.stats
            self.get_logger().warning(
                f'no feasible catch for {self.ball_name}: {stats.evaluated} candidates, '
                f'{stats.survivors} survive; holding the current reference')
            self._event('no_feasible_catch', 'no feasible catch: holding hover',
                        {'evaluated': str(stats.evaluated)}, level=1)

    def _publish_status(self, out: SupervisorOutput) -> None:
        s = out.stats
        values = [KeyValue(key='mode', value=out.mode.value),
                  KeyValue(key='outcome', value=out.status),
                  KeyValue(key='drag', value=f'{self.sup.ball.drag:.5f}'),
                  KeyValue(key='throws', value=str(self.sup.throws))]
        if s is not None:
            values += [KeyValue(key='candidates', value=str(s.enumerated)),
                       KeyValue(key='evaluated', value=str(s.evaluated)),
                       KeyValue(key='input_feasible', value=str(s.input_feasible)),
                       KeyValue(key='survivors', value=str(s.survivors)),
                       KeyValue(key='stop_searched', value=str(s.stop_searched)),
                       KeyValue(key='stop_primitives', value=str(s.stop_primitives)),
                       KeyValue(key='compute_ms', value=f'{s.compute_ms:.3f}'),
                       KeyValue(key='catch_time', value=f'{s.catch_time:.4f}'),
                       KeyValue(key='cost', value=f'{s.cost:.3f}')]
        level = 1 if out.status == 'no_feasible_catch' else 0
        self.status_pub.publish(diagnostic_array(out.time, f'catcher/{self.vehicle}', out.status,
                                                 self.vehicle, level, values))

    def _publish_prediction(self, out: SupervisorOutput) -> None:
        path = Path()
        path.header.stamp = time_msg(out.time)
        path.header.frame_id = frames.WORLD
        flight = out.flight
        step = max(1, len(flight.times) // 50)
        for i in list(range(0, len(flight.times), step)) + [len(flight.times) - 1]:
            pose = PoseStamped()
            pose.header.stamp = time_msg(float(flight.times[i]))
            pose.header.frame_id = frames.WORLD
            pose.pose.position = point(flight.positions[i])
            pose.pose.orientation.w = 1.0
            path.poses.append(pose)
        self.pred_pub.publish(path)

    def _publish_candidates(self, out: SupervisorOutput) -> None:
        msg = MarkerArray()
        clear = Marker(action=Marker.DELETEALL)
        clear.header.frame_id = frames.WORLD
        msg.markers.append(clear)
        for i, path in enumerate(candidate_paths(out.result, self.viz_paths)):
            m = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, id=i,
                       ns=f'catcher/{path.kind}')
            m.header.stamp = time_msg(out.time)
            m.header.frame_id = frames.WORLD
            m.pose.orientation.w = 1.0
            m.scale.x = 0.02 if path.kind == 'chosen' else 0.005
            m.color.r, m.color.g, m.color.b, m.color.a = _COLOURS[path.kind]
            m.points = [point(p) for p in path.positions]
            msg.markers.append(m)
        self.cand_pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    return run_node(lambda: CatcherNode(), args)


if __name__ == '__main__':
    raise SystemExit(main())
