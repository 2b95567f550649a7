"""relaxed_hover: propeller-loss failsafe of one vehicle (P3): detector, command mux, position loop.

Sits between the normal controller and the radio: the controller publishes on
``/<v>/nominal/cmd`` (launch remap, see config/launch/relaxed_hover.yaml) and this node forwards
every command unchanged to ``/<v>/cmd`` while the vehicle is healthy. The detector
(:mod:`fma_failsafe.core.failure_detector`, motor loads on ``/<v>/rotors``) latches the lost
propellers; from then on the node stops forwarding and sends relaxed-hover commands instead
(``buttons[2] = 1``; axes f_Sigma/m, n_des^E, the estimate's attitude; lost-propeller mask), from
the position loop (:mod:`fma_failsafe.core.position_loop`, omega_n 1.5, zeta 0.7, averaged over
one rotation) on ``/<v>/estimate/odom``. After a single loss it first flies the two-opposing
hover (entry, see :mod:`fma_failsafe.core.relaxed_hover_design`) until it spins, holding the controller's
last reference (or, without one, the position at detection). The vehicle's firmware runs the
attitude LQR on board. Events ``relaxed_hover/engaged`` and ``relaxed_hover/entry_done`` on
``/fma/events``; state on ``/<v>/failsafe/state`` (10 Hz).
"""
from __future__ import annotations

import threading

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState, Joy

from fma_failsafe.core.failure_detector import DetectorParams, PropellerLossDetector
from fma_failsafe.core.hover_solution import all_failure_sets
from fma_failsafe.core.multicopter import Multicopter
from fma_failsafe.core.position_loop import PositionLoopParams, RelaxedHoverPositionLoop
from fma_failsafe.core.relaxed_hover_design import RelaxedHoverPlanner, RelaxedHoverSequence
from fma_msgs_py import topics
from fma_msgs_py.config import ConfigError, load_world
from fma_msgs_py.conversions import (MessageError, command_to_joy, diagnostic_array, event_to_msg,
                                     joy_to_command, odometry_to_state)
from fma_msgs_py.dataclass_params import declare_dataclass
from fma_msgs_py.namespaces import declare_vehicle
from fma_msgs_py.node_process import ParameterError, declare, run_node
from fma_msgs_py.records import ArenaEvent, RadioCommand, RelaxedHoverCommand


class RelaxedHoverNode(Node):
    def __init__(self) -> None:
        super().__init__('relaxed_hover')
        self.vehicle = declare_vehicle(self, 'vehicle to protect')
        world_file = declare(self, 'world_file', 'config/worlds/single.yaml',
                             'world file: the vehicle model (mass, inertia, propellers)')
        rate_hz = declare(self, 'rate_hz', 50.0, 'relaxed-hover command rate (Hz, sim time)',
                          minimum=1.0, maximum=500.0)
        self.loop_params = declare_dataclass(self, PositionLoopParams)
        det = declare_dataclass(self, DetectorParams)
        self.use_entry = declare(self, 'entry', True,
                                 'single loss: enter through the two-opposing hover (odd '
                                 'propeller off until spinning), then the least-power one')
        precompute = declare(self, 'precompute', True,
                             'solve the hover solutions of every 1-3 propeller loss at start-up')
        try:
            world = load_world(world_file)
            model = world.vehicle(self.vehicle).model
        except ConfigError as exc:
            raise ParameterError(f'parameter relaxed_hover.world_file: {exc}') from None
        self.vehicle_model = Multicopter.from_vehicle_model(model, gravity=world.gravity)
        self.planner = RelaxedHoverPlanner(self.vehicle_model)
        if precompute:          # in the background: ready at once, solved before they are needed
            threading.Thread(target=self._precompute, daemon=True).start()
        self.detector = PropellerLossDetector(self.vehicle_model.num_propellers,
                                              model.mass * world.gravity, det)
        self.loop: RelaxedHoverPositionLoop | None = None
        self.sequence: RelaxedHoverSequence | None = None
        self.target: np.ndarray | None = None
        self.estimate = None
        self.reference: tuple[float, np.ndarray] | None = None
        self.forwarded = 0

        v = self.vehicle
        self.cmd_pub = topics.create_publisher(self, topics.COMMAND, vehicle=v)
        self.state_pub = topics.create_publisher(self, topics.FAILSAFE_STATE, vehicle=v)
        self.event_pub = topics.create_publisher(self, topics.EVENTS)
        topics.create_subscription(self, topics.NOMINAL_COMMAND, self._on_nominal, vehicle=v)
        topics.create_subscription(self, topics.ESTIMATE_ODOM, self._on_estimate, vehicle=v)
        topics.create_subscription(self, topics.ROTORS, self._on_rotors, vehicle=v)
        topics.create_subscription(self, topics.REFERENCE, self._on_reference, vehicle=v)
        self.create_timer(1.0 / rate_hz, self._tick)
        self.create_timer(0.1, self._publish_state)
        self.get_logger().info(f'relaxed_hover: guarding {self.vehicle} ({model.name}), '
                               f'forwarding {topics.NOMINAL_COMMAND.name(vehicle=v)} -> '
                               f'{topics.COMMAND.name(vehicle=v)}')

    def _precompute(self) -> None:
        n = self.vehicle_model.num_propellers
        sets = all_failure_sets(n, n - 1)
        for failed in sets:
            try:
                self.planner.design(failed)
            except ValueError as exc:
                self.get_logger().warning(f'no relaxed hover for lost {list(failed)}: {exc}')
        self.get_logger().info(f'relaxed hover solutions ready for all {len(sets)} failure sets')

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    @property
    def engaged(self) -> bool:
        return self.loop is not None

    # --- inputs ---------------------------------------------------------------------------
    def _on_nominal(self, msg: Joy) -> None:
        try:
            joy_to_command(msg)          # a malformed command is not forwarded
        except MessageError as exc:
            self.get_logger().warning(f'ignoring nominal command: {exc}',
                                      throttle_duration_sec=2.0)
            return
        if not self.engaged:
            self.cmd_pub.publish(msg)
            self.forwarded += 1

    def _on_estimate(self, msg: Odometry) -> None:
        try:
            state = odometry_to_state(msg)
        except MessageError as exc:
            self.get_logger().warning(f'ignoring estimate: {exc}', throttle_duration_sec=2.0)
            return
        self.estimate = state
        if self.loop is not None:
            if self.sequence.update(state.angular_velocity):
                self._new_loop()
                self.get_logger().info(f'{self.vehicle}: spinning, entry done: flying the '
                                       f'least-power relaxed hover')
                self._event('entry_done', 1, f'{self.vehicle}: relaxed-hover entry done')
            self.loop.add_estimate(state.stamp, state.position, state.velocity)

    def _on_reference(self, msg: Odometry) -> None:
        try:
            state = odometry_to_state(msg)
        except MessageError as exc:
            self.get_logger().warning(f'ignoring reference: {exc}', throttle_duration_sec=2.0)
            return
        self.reference = (self._now(), state.position)

    def _on_rotors(self, msg: JointState) -> None:
        try:
            off = (set(self.sequence.flying) - set(self.detector.failed)
                   if self.sequence is not None else ())
            grew = self.detector.update(self._now(), list(msg.effort), switched_off=off)
        except ValueError as exc:
            self.get_logger().warning(f'ignoring rotor state: {exc}', throttle_duration_sec=2.0)
            return
        if grew:
            self._engage()

    # --- switching ------------------------------------------------------------------------
    def _engage(self) -> None:
        failed = self.detector.failed
        now = self._now()
        try:
            design = self.planner.design(failed)
        except ValueError as exc:
            self.get_logger().error(f'lost propellers {list(failed)}: no relaxed hover ({exc})')
            return
        sol = design.model.solution
        first = self.loop is None
        self.sequence = RelaxedHoverSequence(self.planner, failed, use_entry=self.use_entry)
        self._new_loop()
        if first:
            fresh_ref = self.reference is not None and now - self.reference[0] < 0.5
            if fresh_ref:
                self.target = self.reference[1].copy()
            elif self.estimate is not None:
                self.target = self.estimate.position.copy()
        text = ','.join(map(str, failed))
        self.get_logger().warning(
            f'{self.vehicle}: lost propellers {text}: relaxed hover (omega '
            f'{np.round(sol.omega, 2).tolist()} rad/s, {sol.power:.1f} W), holding '
            f'{None if self.target is None else np.round(self.target, 3).tolist()}')
        self._event('engaged', 2, f'{self.vehicle}: lost propellers {text}, relaxed hover',
                    {'failed': text, 'spin_rate': f'{sol.spin_rate:.3f}',
                     'power_w': f'{sol.power:.2f}',
                     'entry': ','.join(map(str, self.sequence.flying))})
        self._tick()

    def _new_loop(self) -> None:
        sol = self.sequence.design.model.solution
        self.loop = RelaxedHoverPositionLoop(self.loop_params, sol.period, sol.thrust_axis_cosine)
        if self.estimate is not None:
            self.loop.add_estimate(self.estimate.stamp, self.estimate.position,
                                   self.estimate.velocity)

    def _event(self, kind: str, level: int, message: str,
               values: dict[str, str] | None = None) -> None:
        self.event_pub.publish(event_to_msg(ArenaEvent(
            stamp=self._now(), source='relaxed_hover', kind=kind, body=self.vehicle,
            level=level, message=message, values=values or {})))

    # --- output ---------------------------------------------------------------------------
    def _tick(self) -> None:
        if self.loop is None or self.estimate is None:
            return
        if self.target is None:
            self.target = self.estimate.position.copy()
        est = self.estimate
        try:
            accel, n_des = self.loop.command(self._now(), self.target)
            cmd = RadioCommand(
                stamp=est.stamp, thrust=float(accel), rates=(0.0, 0.0, 0.0),
                relaxed_hover=RelaxedHoverCommand(
                    failed=self.sequence.flying, direction=tuple(float(v) for v in n_des),
                    attitude=tuple(float(q) for q in est.quaternion)))
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            # never exit on a message: the firmware keeps the last command for this cycle
            self.get_logger().warning(f'no relaxed-hover command this cycle: {exc}',
                                      throttle_duration_sec=2.0)
            return
        self.cmd_pub.publish(command_to_joy(cmd))

    def _publish_state(self) -> None:
        now = self._now()
        values = {'mode': 'relaxed_hover' if self.engaged else 'monitoring',
                  'failed': ','.join(map(str, self.detector.failed)) or 'none',
                  'entering': str(self.sequence is not None and self.sequence.entering).lower(),
                  'forwarded_commands': str(self.forwarded)}
        if self.detector.detected_at is not None:
            values['detected_at'] = f'{self.detector.detected_at:.4f}'
        if self.target is not None:
            values['target'] = ','.join(f'{v:.3f}' for v in self.target)
        self.state_pub.publish(diagnostic_array(
            now, 'relaxed_hover', 'relaxed hover' if self.engaged else 'monitoring', self.vehicle,
            2 if self.engaged else 0, values))


def main(args: list[str] | None = None) -> int:
    return run_node(RelaxedHoverNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
