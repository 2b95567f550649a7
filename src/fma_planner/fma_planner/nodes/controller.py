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
from dataclasses import replace

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from std_srvs.srv import SetBool, Trigger

from fma_msgs_py import topics
from fma_msgs_py.conversions import (MessageError, command_to_joy, event_to_msg,
                                     odometry_bytes_to_state, odometry_writer,
                                     setpoint_to_arrays, state_to_odometry_bytes,
                                     trajectory_bytes_to_trajectory)
from fma_msgs_py.dataclass_params import declare_dataclass
from fma_msgs_py.namespaces import declare_vehicle
from fma_msgs_py.newest_first import NewestFirst
from fma_msgs_py.node_process import (ParameterError, WarningThrottle, declare, run_node,
                                      runtime_parameters)
from fma_msgs_py.records import ArenaEvent, RadioCommand, Trajectory
from fma_msgs_py.validation import RefusalCounter
from fma_planner.controller_messages import diagnostics_msg, reference_state
from fma_planner.core.flight_manager import Command, FlightManager, FlightParams
from fma_planner.core.reference_shaper import ShaperLimits
from fma_planner.core.safety_envelope import SafetyEnvelope
from fma_planner.idle_sleep import IdleTimer, SleepWhenIdle
from fma_planner.core.tracking_controller import ControllerGains



class ControllerNode(SleepWhenIdle, Node):
    """Thin adapter around :class:`FlightManager`."""

    def __init__(self) -> None:
        super().__init__('controller')
        self.vehicle = declare_vehicle(self, 'vehicle to control')
        rate_hz = float(declare(self, 'rate_hz', 50.0, 'command rate (Hz, sim time)',
                                minimum=1.0, maximum=1000.0))
        gains = declare_dataclass(self, ControllerGains)
        limits = declare_dataclass(self, ShaperLimits)
        params = declare_dataclass(self, FlightParams)
        self.envelope = declare_dataclass(self, SafetyEnvelope, 'envelope_')
        try:
            topics.COMMAND.name(vehicle=self.vehicle)          # validates the vehicle name
        except ValueError as exc:
            raise ParameterError(f'parameter vehicle: {exc}') from None
        self.envelope.warm_up()                 # the P1 test kernels, before the first trajectory
        self.manager = FlightManager(gains, limits, params)
        v = self.vehicle
        self.cmd_pub = topics.create_publisher(self, topics.COMMAND, vehicle=v)
        self.ref_pub = topics.create_publisher(self, topics.REFERENCE, vehicle=v)
        self._ref_writer = odometry_writer(v)
        self.diag_pub = topics.create_publisher(self, topics.DIAGNOSTICS)
        self.event_pub = topics.create_publisher(self, topics.EVENTS)
        source = declare(self, 'estimate_source', 'mocap',
                         'state estimate to fly on: mocap (/<v>/estimate/odom) or uwb (/<v>/uwb/odom, P6)')
        if source not in ('mocap', 'uwb'):
            raise ParameterError(f"parameter estimate_source: {source!r} is not 'mocap' or 'uwb'")
        self._estimate_spec = topics.UWB_ESTIMATE if source == 'uwb' else topics.ESTIMATE_ODOM
        self._estimates = NewestFirst(self._now)         # raw, decoded at the next tick
        self._estimate_sub = topics.create_subscription(self, self._estimate_spec,
                                                        self._estimates.keep, raw=True, vehicle=v)
        self.idle = IdleTimer(float(declare(
            self, 'sleep_when_idle', 1.0, 'sim seconds with motors off and nothing to fly after '
            'which the node sleeps (no commands, no /clock, no estimate: ~0 CPU) until '
            'a setpoint, trajectory or ~/arm; 0 = never', minimum=0.0, maximum=3600.0)))
        # applied while running (`ros2 param set /<v>/controller land_speed 0.3`); the declared
        # ranges are checked by rclpy, the post-set callback applies them
        runtime_parameters(self, ('land_speed', 'sleep_when_idle'))
        self.add_post_set_parameters_callback(self._apply_parameters)
        topics.create_subscription(self, topics.SETPOINT, self._on_setpoint, vehicle=v)
        # raw: a catcher's trajectory of a hundred points is read as arrays (~0.7 ms, not ~7)
        topics.create_subscription(self, topics.TRAJECTORY, self._on_trajectory, raw=True,
                                   vehicle=v)
        self.create_service(Trigger, '~/land', self._on_land)
        self.create_service(SetBool, '~/arm', self._on_arm)
        self._warnings = WarningThrottle(self)
        self.refused = RefusalCounter()
        self._last_diag = -math.inf
        self._last_cmd: Command | None = None
        self._reported_lost = False
        self._timer = self.create_timer(1.0 / rate_hz, self._tick)
        self.get_logger().info(f'controlling {self.vehicle} at {rate_hz:g} Hz '
                               f'(auto_arm={params.auto_arm})')

    # --- helpers --------------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _refuse(self, source: str, text: str) -> None:
        n = self.refused.refuse(source)
        self._warnings.warn(source, f'{text} ({n} {source} refused so far)')

    # --- inputs ---------------------------------------------------------------------------
    def _on_estimate(self, data: bytes, received: float | None = None) -> bool:
        try:
            state = odometry_bytes_to_state(data)
        except MessageError as exc:
            self._refuse('estimate', f'ignoring estimate: {exc}')
            return False
        problem = self.manager.set_estimate(self._now() if received is None else received,
                                            state.position, state.velocity,
                                            state.quaternion, stamp=state.stamp)
        if problem:
            self._refuse('estimate', problem)
            return False
        return True

    def _apply_parameters(self, params) -> None:
        for p in params:
            if p.name == 'land_speed':
                self.manager.params = replace(self.manager.params, land_speed=float(p.value))
            elif p.name == 'sleep_when_idle':
                self.idle.sleep_after = float(p.value)
            else:
                continue
            self.get_logger().info(f'{p.name} = {p.value:g}')

    def _on_setpoint(self, msg: PoseStamped) -> None:
        self._accept('setpoint', lambda: setpoint_to_arrays(msg),
                     lambda sp: self.envelope.check_setpoint(sp[0]),
                     lambda sp: self.manager.set_setpoint(self._now(), *sp))

    def _on_trajectory(self, data: bytes) -> None:
        self._accept('trajectory', lambda: trajectory_bytes_to_trajectory(data),
                     self._check_trajectory,
                     lambda traj: self.manager.set_trajectory(self._now(), traj))

    def _check_trajectory(self, traj: Trajectory) -> str | None:
        try:
            return self.envelope.check_trajectory(traj)
        except (ValueError, ArithmeticError) as exc:
            return f'trajectory cannot be checked ({exc}): refused'

    def _accept(self, kind: str, decode, check, apply) -> None:
        """Wake, decode, check against the envelope (refused: counted), hand to the manager."""
        self._wake()
        try:
            value = decode()
        except MessageError as exc:
            self._refuse(kind, f'ignoring {kind}: {exc}')
            return
        problem = check(value)
        if problem:
            self._refuse(kind, problem)
            return
        problem = apply(value)
        if problem:
            self._warnings.warn(kind, problem)
        self._publish_mode_events()

    def _on_land(self, _req: Trigger.Request, resp: Trigger.Response) -> Trigger.Response:
        resp.success, resp.message = self.manager.land(self._now())
        self.get_logger().info(f'land requested: {resp.message}')
        self._publish_mode_events()
        return resp

    def _on_arm(self, req: SetBool.Request, resp: SetBool.Response) -> SetBool.Response:
        if req.data and self._wake():
            # asleep, the node kept no estimate: arm on the first fresh one (ms away)
            resp.success, resp.message = self.manager.request_arm(self._now())
        else:
            resp.success, resp.message = self.manager.arm(self._now(), bool(req.data))
        self.get_logger().info(f'arm({req.data}) requested: {resp.message}')
        self._publish_mode_events()
        return resp

    # --- output ---------------------------------------------------------------------------
    def _tick(self) -> None:
        self._estimates.take(self._on_estimate)
        now = self._now()
        try:
            cmd = self.manager.step(now)
            radio = RadioCommand(stamp=now, thrust=cmd.thrust, rates=cmd.rates,
                                 armed=cmd.armed, mocap_lost=cmd.mocap_lost)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            self._refuse('command', f'controller produced an unusable command ({exc}): sending '
                         f'the level mocap_lost command and resetting the controller')
            cmd = self.manager.fallback_command()
            radio = RadioCommand(stamp=now, thrust=cmd.thrust, rates=cmd.rates,
                                 armed=cmd.armed, mocap_lost=cmd.mocap_lost)
        self._last_cmd = cmd
        self.cmd_pub.publish(command_to_joy(radio))
        if cmd.reference is not None and self.ref_pub.get_subscription_count() and \
                np.all(np.isfinite(cmd.reference.position)):     # for a viewer / recorder
            self.ref_pub.publish(state_to_odometry_bytes(reference_state(cmd.reference, now),
                                                         self._ref_writer))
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
        self._maybe_sleep(now)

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
        self.diag_pub.publish(diagnostics_msg(self.get_name(), self.vehicle, now, self.manager,
                                              self._last_cmd, self.asleep, self.refused.values()))


def main(args: list[str] | None = None) -> int:
    return run_node(lambda: ControllerNode(), args)


if __name__ == '__main__':
    raise SystemExit(main())
