"""controller: offboard tracking controller of one vehicle (P4 §2.3: ground-station high-level loop).

Subscribes ``/<v>/estimate/odom``, ``/<v>/setpoint`` (PoseStamped: position + yaw) and
``/<v>/trajectory``; publishes ``/<v>/cmd`` (Joy: [c, p, q, r], [armed, mocap_lost]) at
``rate_hz`` on a sim-time timer, ``/<v>/controller/reference`` (Odometry of the reference),
``/diagnostics`` (1 Hz + on change) and every mode change as an ArenaEvent
``controller/mode`` on ``/fma/events``. Services: ``~/land`` (std_srvs/Trigger) and ``~/arm``
(std_srvs/SetBool; false = motors off at once). Logic: :mod:`fma_planner.core.flight_manager`.

Every input is validated (:mod:`fma_msgs_py.validation` ranges) and every setpoint and
trajectory is checked against the vehicle's safety envelope
(:mod:`fma_planner.core.safety_envelope`, ``envelope_*`` parameters) before it is flown; a
refused input keeps the last good one in use, is logged (throttled) and counted on
/diagnostics (``refused_<input>``). A command the controller cannot compute (non-finite) is
replaced by the level blind-hover command with ``mocap_lost`` set and counted
(``refused_command``): the node never exits on a message.
"""
from __future__ import annotations

import math

import numpy as np
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from fma_msgs_py import topics
from fma_msgs_py.conversions import (MessageError, command_to_joy, diagnostic_array, event_to_msg,
                                     msg_to_trajectory, odometry_to_state, setpoint_to_arrays,
                                     state_to_odometry)
from fma_msgs_py.namespaces import declare_vehicle
from fma_msgs_py.node_process import ParameterError, WarningThrottle, declare, run_node
from fma_msgs_py.quaternion import yaw_quaternion_xyzw
from fma_msgs_py.records import ArenaEvent, BodyState, RadioCommand, Trajectory, TrajectoryPoint
from fma_msgs_py.validation import RefusalCounter
from fma_planner.core.flight_manager import Command, FlightManager, FlightParams, Mode
from fma_planner.core.reference_shaper import ShaperLimits
from fma_planner.core.safety_envelope import SafetyEnvelope
from fma_planner.core.tracking_controller import ControllerGains, blind_hover_thrust

_LEVEL = {Mode.IDLE: 0, Mode.FLYING: 0, Mode.LANDING: 0}


class ControllerNode(Node):
    """Thin adapter around :class:`FlightManager`."""

    def __init__(self) -> None:
        super().__init__('controller')
        d = ControllerGains()
        s = ShaperLimits()
        f = FlightParams()
        self.vehicle = declare_vehicle(self, 'vehicle to control')
        rate_hz = float(declare(self, 'rate_hz', 50.0, 'command rate (Hz, sim time)',
                                minimum=1.0, maximum=1000.0))
        try:
            gains = ControllerGains(
                natural_frequency=declare(self, 'natural_frequency', d.natural_frequency,
                                          'position loop natural frequency omega_n (rad/s)',
                                          minimum=0.01),
                damping_ratio=declare(self, 'damping_ratio', d.damping_ratio,
                                      'position loop damping ratio zeta', minimum=0.01),
                integral_gain=declare(self, 'integral_gain', d.integral_gain,
                                      'integral gain on the z error (1/s^3), 0 = off', minimum=0.0),
                max_integral_accel=declare(self, 'max_integral_accel', d.max_integral_accel,
                                           'clamp of the integral acceleration (m/s^2)',
                                           minimum=0.0),
                integral_band=declare(self, 'integral_band', d.integral_band,
                                      'z error clipped to this before integrating (m)',
                                      minimum=1e-3),
                max_tilt=math.radians(declare(self, 'max_tilt_deg', math.degrees(d.max_tilt),
                                              'max tilt of the desired thrust axis (deg)',
                                              minimum=1.0, maximum=85.0)),
                min_thrust=declare(self, 'min_thrust', d.min_thrust,
                                   'c_min, mass-normalised collective (m/s^2)', minimum=0.0),
                max_thrust=declare(self, 'max_thrust', d.max_thrust,
                                   'c_max, mass-normalised collective (m/s^2)', minimum=1.0),
                tilt_time_constant=declare(self, 'tilt_time_constant', d.tilt_time_constant,
                                           'reduced-attitude (tilt) time constant (s)',
                                           minimum=0.005),
                yaw_time_constant=declare(self, 'yaw_time_constant', d.yaw_time_constant,
                                          'yaw time constant (s)', minimum=0.005),
                max_rate=declare(self, 'max_rate', d.max_rate,
                                 'clip of every commanded body rate (rad/s)', minimum=0.1),
                feedforward_rates=declare(self, 'feedforward_rates', d.feedforward_rates,
                                          'add body rates from the reference jerk'))
            limits = ShaperLimits(
                max_speed=declare(self, 'max_speed', s.max_speed,
                                  'speed limit of shaped setpoints (m/s)', minimum=0.01),
                max_accel=declare(self, 'max_accel', s.max_accel,
                                  'acceleration limit of shaped setpoints (m/s^2)', minimum=0.01),
                max_yaw_rate=declare(self, 'max_yaw_rate', s.max_yaw_rate,
                                     'yaw rate limit of shaped setpoints (rad/s)', minimum=0.01))
            params = FlightParams(
                estimate_timeout=declare(self, 'estimate_timeout', f.estimate_timeout,
                                         'no estimate for this long (s) = mocap lost',
                                         minimum=1e-3),
                auto_arm=declare(self, 'auto_arm', f.auto_arm,
                                 'the first setpoint/trajectory arms and takes off'),
                land_speed=declare(self, 'land_speed', f.land_speed,
                                   'descent speed when landing (m/s)', minimum=0.01),
                touchdown_height=declare(self, 'touchdown_height', f.touchdown_height,
                                         'below this height and nearly still = landed (m)',
                                         minimum=0.0, maximum=1.0))
            e = SafetyEnvelope()
            self.envelope = SafetyEnvelope(
                lower=tuple(declare(self, 'envelope_lower', list(e.lower),
                                    'safety envelope: lowest x, y, z of setpoints and '
                                    'trajectories (m; the arena minus 0.5 m, floor allowed)')),
                upper=tuple(declare(self, 'envelope_upper', list(e.upper),
                                    'safety envelope: highest x, y, z (m)')),
                max_speed=declare(self, 'envelope_max_speed', e.max_speed,
                                  'safety envelope: fastest trajectory sample (m/s)',
                                  minimum=0.01, maximum=30.0),
                max_tilt=math.radians(declare(
                    self, 'envelope_max_tilt_deg', math.degrees(e.max_tilt),
                    'safety envelope: largest thrust-axis tilt of a trajectory (deg)',
                    minimum=1.0, maximum=89.0)),
                min_thrust=declare(self, 'envelope_min_thrust', e.min_thrust,
                                   'P1 input test of trajectories: f_min (m/s^2)',
                                   minimum=0.0, maximum=50.0),
                max_thrust=declare(self, 'envelope_max_thrust', e.max_thrust,
                                   'P1 input test of trajectories: f_max (m/s^2)',
                                   minimum=0.1, maximum=100.0),
                max_body_rate=declare(self, 'envelope_max_body_rate', e.max_body_rate,
                                      'P1 input test of trajectories: w_max (rad/s)',
                                      minimum=0.1, maximum=100.0))
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        try:
            topics.COMMAND.name(vehicle=self.vehicle)          # validates the vehicle name
        except ValueError as exc:
            raise ParameterError(f'parameter vehicle: {exc}') from None
        # load the P1 test kernels now: the first trajectory must not stall the command loop
        self.envelope.check_trajectory(Trajectory(start=0.0, points=(
            TrajectoryPoint(0.0, (0.0, 0.0, 1.0)), TrajectoryPoint(0.5, (0.1, 0.0, 1.0)))))
        self.manager = FlightManager(gains, limits, params)
        v = self.vehicle
        self.cmd_pub = topics.create_publisher(self, topics.COMMAND, vehicle=v)
        self.ref_pub = topics.create_publisher(self, topics.REFERENCE, vehicle=v)
        self.diag_pub = topics.create_publisher(self, topics.DIAGNOSTICS)
        self.event_pub = topics.create_publisher(self, topics.EVENTS)
        source = declare(self, 'estimate_source', 'mocap',
                         'state estimate to fly on: mocap (/<v>/estimate/odom) or uwb (/<v>/uwb/odom, P6)')
        if source not in ('mocap', 'uwb'):
            raise ParameterError(f"parameter estimate_source: {source!r} is not 'mocap' or 'uwb'")
        topics.create_subscription(self, topics.UWB_ESTIMATE if source == 'uwb' else topics.ESTIMATE_ODOM,
                                   self._on_estimate, vehicle=v)
        topics.create_subscription(self, topics.SETPOINT, self._on_setpoint, vehicle=v)
        topics.create_subscription(self, topics.TRAJECTORY, self._on_trajectory, vehicle=v)
        self.create_service(Trigger, '~/land', self._on_land)
        self.create_service(SetBool, '~/arm', self._on_arm)
        self._warnings = WarningThrottle(self)
        self.refused = RefusalCounter()
        self._last_diag = -math.inf
        self._last_cmd: Command | None = None
        self._reported_lost = False
        self.create_timer(1.0 / rate_hz, self._tick)
        self.get_logger().info(f'controlling {self.vehicle} at {rate_hz:g} Hz '
                               f'(auto_arm={params.auto_arm})')

    # --- helpers --------------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _refuse(self, source: str, text: str) -> None:
        n = self.refused.refuse(source)
        self._warnings.warn(source, f'{text} ({n} {source} refused so far)')

    # --- inputs ---------------------------------------------------------------------------
    def _on_estimate(self, msg: Odometry) -> None:
        try:
            state = odometry_to_state(msg)
        except MessageError as exc:
            self._refuse('estimate', f'ignoring estimate: {exc}')
            return
        problem = self.manager.set_estimate(self._now(), state.position, state.velocity,
                                            state.quaternion, stamp=state.stamp)
        if problem:
            self._refuse('estimate', problem)

    def _on_setpoint(self, msg: PoseStamped) -> None:
        try:
            position, yaw = setpoint_to_arrays(msg)
        except MessageError as exc:
            self._refuse('setpoint', f'ignoring setpoint: {exc}')
            return
        problem = self.envelope.check_setpoint(position)
        if problem:
            self._refuse('setpoint', problem)
            return
        problem = self.manager.set_setpoint(self._now(), position, yaw)
        if problem:
            self._warnings.warn('setpoint', problem)
        self._publish_mode_events()

    def _on_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        try:
            traj = msg_to_trajectory(msg)
        except MessageError as exc:
            self._refuse('trajectory', f'ignoring trajectory: {exc}')
            return
        try:
            problem = self.envelope.check_trajectory(traj)
        except (ValueError, ArithmeticError) as exc:
            problem = f'trajectory cannot be checked ({exc}): refused'
        if problem:
            self._refuse('trajectory', problem)
            return
        problem = self.manager.set_trajectory(self._now(), traj)
        if problem:
            self._warnings.warn('trajectory', problem)
        self._publish_mode_events()

    def _on_land(self, _req: Trigger.Request, resp: Trigger.Response) -> Trigger.Response:
        resp.success, resp.message = self.manager.land(self._now())
        self.get_logger().info(f'land requested: {resp.message}')
        self._publish_mode_events()
        return resp

    def _on_arm(self, req: SetBool.Request, resp: SetBool.Response) -> SetBool.Response:
        resp.success, resp.message = self.manager.arm(self._now(), bool(req.data))
        self.get_logger().info(f'arm({req.data}) requested: {resp.message}')
        self._publish_mode_events()
        return resp

    # --- output ---------------------------------------------------------------------------
    def _safe_command(self, now: float, exc: Exception) -> tuple[Command, RadioCommand]:
        """The level blind-hover command (mocap_lost) when the controller's own fails."""
        self._refuse('command', f'controller produced an unusable command ({exc}): sending '
                     f'the level mocap_lost command and resetting the controller')
        self.manager.controller.reset()
        est = self.manager.estimate
        thrust = blind_hover_thrust(None if est is None else est.quaternion,
                                    self.manager.controller.gains.gravity)
        if not math.isfinite(thrust):
            thrust = self.manager.controller.gains.gravity
        armed = self.manager.mode is not Mode.IDLE
        cmd = Command(thrust if armed else 0.0, (0.0, 0.0, 0.0), armed, armed,
                      self.manager.mode, None, None)
        return cmd, RadioCommand(stamp=now, thrust=cmd.thrust, rates=cmd.rates,
                                 armed=cmd.armed, mocap_lost=cmd.mocap_lost)

    def _tick(self) -> None:
        now = self._now()
        try:
            cmd = self.manager.step(now)
            radio = RadioCommand(stamp=now, thrust=cmd.thrust, rates=cmd.rates,
                                 armed=cmd.armed, mocap_lost=cmd.mocap_lost)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            cmd, radio = self._safe_command(now, exc)
        self._last_cmd = cmd
        self.cmd_pub.publish(command_to_joy(radio))
        if cmd.reference is not None and np.all(np.isfinite(cmd.reference.position)):
            ref = cmd.reference
            self.ref_pub.publish(state_to_odometry(BodyState(
                stamp=now, position=ref.position, quaternion=yaw_quaternion_xyzw(ref.yaw),
                velocity=ref.velocity, angular_velocity=np.array([0.0, 0.0, ref.yaw_rate])),
                self.vehicle))
        if cmd.mocap_lost != self._reported_lost:
            self._reported_lost = cmd.mocap_lost
            if cmd.mocap_lost:
                self.get_logger().warning(
                    f'no estimate for {self.manager.params.estimate_timeout:g} s: sending '
                    f'mocap_lost commands (level, c = g / tilt), hand-over to the onboard failsafe')
            else:
                self.get_logger().info('estimate back: tracking again')
            self._publish_diagnostics(now)
        changed = self._publish_mode_events()
        if changed or now - self._last_diag >= 1.0 or now < self._last_diag:
            self._publish_diagnostics(now)

    def _publish_mode_events(self) -> bool:
        changes = self.manager.mode_changes
        if not changes:
            return False
        for t, old, new in changes:
            self.get_logger().info(f'mode {old.value} -> {new.value}')
            self.event_pub.publish(event_to_msg(ArenaEvent(
                stamp=t, source='controller', kind='mode', body=self.vehicle,
                message=f'{old.value} -> {new.value}',
                values={'from': old.value, 'to': new.value})))
        changes.clear()
        self._publish_diagnostics(self._now())
        return True

    def _publish_diagnostics(self, now: float) -> None:
        self._last_diag = now
        cmd = self._last_cmd
        mode = self.manager.mode
        lost = self.manager.mocap_lost
        values = [KeyValue(key='mode', value=mode.value),
                  KeyValue(key='mocap_lost', value=str(lost).lower()),
                  KeyValue(key='reference_source', value=self.manager.reference.source)]
        est = self.manager.estimate
        values.append(KeyValue(key='estimate_age_s',
                               value='' if est is None else f'{now - est.time:.3f}'))
        if cmd is not None and cmd.control is not None:
            err = cmd.control.position_error
            values += [KeyValue(key='position_error_m', value=f'{float(np.linalg.norm(err)):.4f}'),
                       KeyValue(key='tilt_error_deg',
                                value=f'{math.degrees(cmd.control.tilt_error):.2f}'),
                       KeyValue(key='yaw_error_deg',
                                value=f'{math.degrees(cmd.control.yaw_error):.2f}'),
                       KeyValue(key='saturated', value=str(cmd.control.saturated).lower())]
        values += [KeyValue(key=k, value=str(v)) for k, v in self.refused.values().items()]
        level = 1 if lost else _LEVEL[mode]
        self.diag_pub.publish(diagnostic_array(
            now, f'{self.get_name()}/{self.vehicle}', mode.value + (' (mocap lost)' if lost else ''),
            self.vehicle, level, values))


def main(args: list[str] | None = None) -> int:
    return run_node(lambda: ControllerNode(), args)


if __name__ == '__main__':
    raise SystemExit(main())
