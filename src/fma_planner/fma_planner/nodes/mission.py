"""mission: take off, hover, fly waypoints and land one vehicle (core: fma_planner.core.mission).

Subscribes ``/<v>/estimate/odom`` and ``/fma/events`` (the controller's ``controller/mode``
events for the vehicle); publishes ``/<v>/setpoint`` (at each phase start and again every
second) and the phase events ``mission/<kind>`` (takeoff, hover, waypoint, land, done;
``aborted`` when it gives up, see :mod:`fma_planner.core.mission`) on ``/fma/events``; calls
``<controller_node>/land`` (std_srvs/Trigger, resolved in the node's namespace:
``/cf2/controller/land`` for ``/cf2/mission``) to land.
"""
from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_srvs.srv import Trigger

from fma_msgs_py import topics
from fma_msgs_py.conversions import (MessageError, event_to_msg, msg_to_events,
                                     odometry_bytes_to_state, setpoint_msg)
from fma_msgs_py.namespaces import declare_vehicle
from fma_msgs_py.node_process import ParameterError, declare, run_node
from fma_msgs_py.quaternion import yaw_from_quaternion_xyzw
from fma_msgs_py.records import ArenaEvent
from fma_msgs_py.sim_clock import pause_clock
from fma_planner.core.mission import (Actions, MissionParams, MissionRunner, Phase,
                                      waypoints_from_flat)

_DEFAULT_WAYPOINTS = [1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0,
                      0.0, 0.0, 1.0, 0.0]


class MissionNode(Node):
    """Thin adapter around :class:`MissionRunner`."""

    def __init__(self) -> None:
        super().__init__('mission')
        self.vehicle = declare_vehicle(self, 'vehicle flown by the mission')
        flat = declare(self, 'waypoints', _DEFAULT_WAYPOINTS,
                       'flattened x,y,z,yaw per waypoint (m, m, m, rad)')
        controller = declare(self, 'controller_node', 'controller',
                             'controller node whose ~/land service is called (relative names '
                             'resolve in this node\'s namespace: /cf2/controller for /cf2/mission)')
        try:
            params = MissionParams(
                takeoff_height=declare(self, 'takeoff_height', 1.0,
                                       'take-off height above the start (m)', minimum=0.05),
                hover_time=declare(self, 'hover_time', 5.0,
                                   'hover after take-off (s)', minimum=0.0),
                waypoints=waypoints_from_flat(flat),
                hold_time=declare(self, 'hold_time', 1.0,
                                  'hold at each waypoint once reached (s)', minimum=0.0),
                tolerance=declare(self, 'tolerance', 0.1,
                                  'distance counting as reached (m)', minimum=1e-3),
                land=declare(self, 'land', True, 'land after the last waypoint'),
                start_delay=declare(self, 'start_delay', 1.0,
                                    'wait after the first estimate (s, sim time)', minimum=0.0),
                waypoints_from_start=declare(self, 'waypoints_from_start', False,
                                             'waypoint x, y are offsets from the start x, y '
                                             '(z stays a height)'),
                phase_timeout=declare(self, 'phase_timeout', 60.0,
                                      'give up when a take-off, waypoint or landing takes longer '
                                      '(s, sim time; 0 = never)', minimum=0.0))
            pose_topic = topics.ESTIMATE_ODOM.name(vehicle=self.vehicle)
            setpoint_topic = topics.SETPOINT.name(vehicle=self.vehicle)
            service = f'{controller.rstrip("/")}/land'
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        self.runner = MissionRunner(params)
        self.position = None
        self._estimate_raw: bytes | None = None
        self.yaw = 0.0
        self.setpoint_pub = self.create_publisher(PoseStamped, setpoint_topic,
                                                  topics.qos_profile(topics.SETPOINT.qos))
        self.event_pub = self.create_publisher(DiagnosticArray, topics.EVENTS.name(),
                                               topics.qos_profile(topics.EVENTS.qos))
        self._inputs = [
            # raw: the 20 Hz tick decodes only the newest of the 200 Hz estimates
            self.create_subscription(Odometry, pose_topic, self._on_estimate,
                                     topics.qos_profile(topics.ESTIMATE_ODOM.qos), raw=True),
            self.create_subscription(DiagnosticArray, topics.EVENTS.name(), self._on_events,
                                     topics.qos_profile(topics.EVENTS.qos))]
        try:
            self.land_client = self.create_client(Trigger, service)
        except Exception as exc:        # rclpy's InvalidServiceNameException
            raise ParameterError(f'parameter controller_node: {controller!r} gives no valid '
                                 f'service name ({exc})'.splitlines()[0]) from None
        self.service = service = self.resolve_service_name(service)
        self._land_future = None
        self._last_repeat = -math.inf
        self._last_warn = -math.inf
        self._timer = self.create_timer(0.05, self._tick)
        self.get_logger().info(f'mission for {self.vehicle}: {len(params.waypoints)} waypoints, '
                               f'land via {service}')

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_estimate(self, data: bytes) -> None:
        self._estimate_raw = data

    def _take_estimate(self) -> None:
        """Decode the newest estimate received since the last tick (if any)."""
        data, self._estimate_raw = self._estimate_raw, None
        if data is None:
            return
        try:
            state = odometry_bytes_to_state(data)
        except MessageError as exc:
            now = self._now()
            if now - self._last_warn > 2.0 or now < self._last_warn:
                self._last_warn = now
                self.get_logger().warning(f'ignoring estimate: {exc}')
            return
        self.position, self.yaw = state.position, yaw_from_quaternion_xyzw(state.quaternion)

    def _on_events(self, msg: DiagnosticArray) -> None:
        for event in msg_to_events(msg):
            if event.source == 'controller' and event.kind == 'mode' and event.body == self.vehicle:
                self.runner.on_controller_mode(event.values.get('to', ''))

    def _tick(self) -> None:
        now = self._now()
        if self.runner.done:
            return
        self._take_estimate()
        actions: Actions = self.runner.step(now, self.position, self.yaw)
        for ev in actions.events:
            if ev.kind == 'aborted':
                self.get_logger().error(f'mission aborted: {ev.values["reason"]}')
            else:
                self.get_logger().info(f'phase {ev.kind} {ev.values}')
            self.event_pub.publish(event_to_msg(ArenaEvent(
                stamp=now, source='mission', kind=ev.kind, body=self.vehicle,
                message=(f'aborted: {ev.values["reason"]}' if ev.kind == 'aborted' else
                         f'{ev.kind} {ev.values.get("target", "")}'), values=ev.values)))
        setpoint = actions.setpoint
        if setpoint is None and now - self._last_repeat >= 1.0:
            setpoint = self.runner.current_setpoint()     # repeat for late subscribers
        if setpoint is not None:
            self._last_repeat = now
            self.setpoint_pub.publish(setpoint_msg(now, setpoint[0], setpoint[1]))
        if actions.request_land:
            self._request_land()
        if self.runner.phase is Phase.DONE:
            self.get_logger().info(f'mission done ({self.runner.outcome})')
            self._go_idle()

    def _go_idle(self) -> None:
        """Nothing left to do: drop the inputs, the timer and the /clock subscription, so a
        finished mission costs no CPU (a land request still in flight completes: service
        replies do not need them)."""
        for sub in self._inputs:
            self.destroy_subscription(sub)
        self._inputs = []
        self.destroy_timer(self._timer)
        pause_clock(self)

    def _request_land(self) -> None:
        if self._land_future is not None and not self._land_future.done():
            return
        if not self.land_client.service_is_ready():
            self.get_logger().warning(f'land service {self.service} not available yet; retrying')
            self.runner.on_land_response(False)
            return
        self._land_future = self.land_client.call_async(Trigger.Request())
        self._land_future.add_done_callback(self._on_land_done)

    def _on_land_done(self, future) -> None:
        try:
            resp = future.result()
        except Exception as exc:          # service went away mid-call
            self.get_logger().warning(f'land call failed: {exc}')
            self.runner.on_land_response(False)
            return
        self.get_logger().info(f'land: {resp.success} ({resp.message})')
        self.runner.on_land_response(resp.success, controller_idle=resp.message == 'not flying')


def main(args: list[str] | None = None) -> int:
    return run_node(lambda: MissionNode(), args)


if __name__ == '__main__':
    raise SystemExit(main())
