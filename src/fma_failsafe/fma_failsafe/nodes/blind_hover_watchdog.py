"""blind_hover_watchdog: the onboard failsafe of P4 between the radio and the firmware.

Run the arena with ``command_input: onboard``: this node is then the vehicle's command path.
It takes ``/<v>/radio/cmd`` (offboard commands), ``/<v>/imu`` (800 Hz: the onboard clock
tick and the gyro), ``/<v>/radio/data`` (offboard estimate, 10 Hz) and ``/<v>/rotors``
(propeller thrusts), and publishes what the firmware executes on ``/<v>/onboard/cmd``:
offboard commands pass through, emergency commands (P4 §4.2) replace them when the switching
logic of §4.3 says so. State on ``/<v>/failsafe/state`` (10 Hz and on every transition),
transitions on ``/fma/events`` (source ``blind_hover``). The algorithm is
:mod:`fma_failsafe.core.blind_hover`.

The IMU stamps are the onboard clock, so they are checked before they tick it: on sim time a
sample stamped more than ``max_stamp_future`` ahead of the node's clock is refused, and
stamps must increase by at most ``max_stamp_jump`` per sample
(:class:`fma_msgs_py.validation.StampSequence`). Without that, one sample stamped 10^6 s
ahead would make every later command look 10^6 s old (or new) and blind the command timeout.
If a bad first stamp got in (before any clock), the genuine samples after it are refused for
at most ``switching.command_timeout``; then the watchdog starts afresh on them. Offboard
estimates stamped in the future of the onboard clock are refused too. Refusals are counted
(``bad_inputs``, ``refused_*``) on the state topic.
"""
from __future__ import annotations

from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState, Joy

from fma_failsafe.core.blind_hover.lateral_estimator import VehicleConstants
from fma_failsafe.core.blind_hover.params import BlindHoverParams
from fma_failsafe.core.blind_hover.switching import EMERGENCY_MODES, Mode
from fma_failsafe.core.blind_hover.watchdog import BlindHoverWatchdog
from fma_msgs_py import topics
from fma_msgs_py.config import ConfigError, load_world
from fma_msgs_py.conversions import (MessageError, command_to_joy, diagnostic_array, event_to_msg,
                                     joy_to_command, msg_to_imu, odometry_to_state)
from fma_msgs_py.namespaces import declare_vehicle
from fma_msgs_py.node_process import ParameterError, declare, run_node
from fma_msgs_py.records import ArenaEvent
from fma_msgs_py.validation import RefusalCounter, StampSequence, check_stamp

_DESCRIPTIONS = {
    'estimator.dt': 'onboard cycle (s), P4: 1.25 ms',
    'estimator.delay_cycles': 'N: age of an offboard update in onboard cycles (P4 §5.1: 21)',
    'estimator.model_weight': 'lambda of (4.18): weight of the thrust-model rate prediction',
    'estimator.replay': "(4.22) replay with the 'stored' angles (P4) or 'rebased' ones",
    'estimator.delay_source': "'fixed' = N cycles (P4); 'stamp' = age from the update stamp",
    'estimator.max_delay_cycles': 'cycles of history kept for stamp ages',
    'estimator.gravity': 'g (m/s^2)',
    'controller.damping_ratio': 'zeta of (4.24) (P4: 0.7)',
    'controller.natural_frequency': 'omega_n of (4.24), rad/s (P4: 2)',
    'controller.max_angle_deg': 'angle limit of the emergency controller (P4: 60 deg)',
    'controller.max_rate': 'clip of the emergency body-rate commands (rad/s)',
    'controller.gravity': 'g (m/s^2)',
    'switching.command_timeout': 's without a radio command = command channel lost',
    'switching.hover_duration': 's of emergency hover before the crash landing (P4: 2)',
    'switching.descent_accel': 'crash landing at c = g - this (m/s^2, P4: 1)',
    'switching.floor_height': 'floor height for the crash-landing time (m)',
    'switching.max_update_age': 'entry check: last offboard update younger than this (s, P4: 2)',
    'switching.max_entry_angle_deg': 'entry check: roll/pitch below this (P4: 60 deg)',
    'switching.max_entry_speed': 'entry check: speed below this (m/s, P4: 10)',
    'calibration.initial_window': 's of gyro averaging after power-on (P4: 2)',
    'calibration.hover_window': 's of stationary hover per in-flight calibration',
    'calibration.hover_max_speed': 'stationary hover: speed below this (m/s)',
    'calibration.hover_max_rate': 'stationary hover: body rate below this (rad/s)',
    'calibration.enabled': 'run the calibration of P4 §5.2',
}
_MIN = {'estimator.dt': 1e-5, 'estimator.delay_cycles': 0, 'estimator.max_delay_cycles': 1,
        'switching.command_timeout': 1e-3}


class BlindHoverWatchdogNode(Node):
    def __init__(self) -> None:
        super().__init__('blind_hover_watchdog')
        vehicle = declare_vehicle(self, 'vehicle whose command path this node is')
        world_file = declare(self, 'world_file', 'config/worlds/single_p4.yaml',
                             'world file: the vehicle model (mass, arm, inertia) comes from it')
        self.publish_every = declare(self, 'publish_every', 2,
                                     'emergency commands go to the firmware every this many '
                                     'onboard cycles', minimum=1, maximum=100)
        state_hz = declare(self, 'state_rate_hz', 10.0, 'rate of /<v>/failsafe/state',
                           minimum=0.1, maximum=100.0)
        values = {}
        for key, default in BlindHoverParams().flat().items():
            if isinstance(default, float):
                values[key] = declare(self, key, default, _DESCRIPTIONS[key],
                                      minimum=_MIN.get(key))
            else:
                values[key] = declare(self, key, default, _DESCRIPTIONS[key])
        try:
            params = BlindHoverParams.from_flat(values)
        except (ValueError, TypeError) as exc:
            raise ParameterError(str(exc)) from None
        path = Path(world_file)
        if not path.is_file():
            raise ConfigError(f'world_file {world_file!r} not found (cwd {Path.cwd()})')
        try:
            model = load_world(path).vehicle(vehicle).model
            names = {s: spec.name(vehicle=vehicle) for s, spec in (
                ('cmd', topics.RADIO_COMMAND), ('imu', topics.IMU), ('data', topics.RADIO_DATA),
                ('rotors', topics.ROTORS), ('out', topics.ONBOARD_COMMAND),
                ('state', topics.FAILSAFE_STATE))}
        except ValueError as exc:
            raise ParameterError(f'parameter vehicle: {exc}') from None
        self.vehicle = vehicle
        self.max_future = float(declare(self, 'max_stamp_future', 0.5,
                                        'IMU samples / estimates stamped further ahead of the '
                                        '(sim) clock are refused (s)', minimum=1e-3,
                                        maximum=60.0))
        self.imu_stamps = StampSequence(
            max_jump=float(declare(self, 'max_stamp_jump', 5.0,
                                   'an IMU sample stamped further after the last one is refused '
                                   'until the new stamps persist for switching.command_timeout '
                                   '(s)', minimum=1e-3, maximum=3600.0)),
            heal_after=params.switching.command_timeout)
        self.refused = RefusalCounter()
        self._make_core = lambda: BlindHoverWatchdog(VehicleConstants.from_model(model), params)
        self.core = self._make_core()
        self.now = 0.0                    # onboard clock: stamp of the last IMU sample
        self.cmd_pub = self.create_publisher(Joy, names['out'],
                                             topics.qos_profile(topics.ONBOARD_COMMAND.qos))
        self.state_pub = self.create_publisher(DiagnosticArray, names['state'],
                                               topics.qos_profile(topics.FAILSAFE_STATE.qos))
        self.event_pub = self.create_publisher(DiagnosticArray, topics.EVENTS.pattern,
                                               topics.qos_profile(topics.EVENTS.qos))
        self.create_subscription(Joy, names['cmd'], self._on_command,
                                 topics.qos_profile(topics.RADIO_COMMAND.qos))
        self.create_subscription(Imu, names['imu'], self._on_imu,
                                 topics.qos_profile(topics.IMU.qos))
        self.create_subscription(Odometry, names['data'], self._on_data,
                                 topics.qos_profile(topics.RADIO_DATA.qos))
        self.create_subscription(JointState, names['rotors'], self._on_rotors,
                                 topics.qos_profile(topics.ROTORS.qos))
        self.state_every = max(1, round(1.0 / (state_hz * params.estimator.dt)))
        self.bad_inputs = 0
        self.get_logger().info(f'{names["cmd"]} -> {names["out"]}; emergency after '
                               f'{params.switching.command_timeout:g} s without commands or on '
                               f'the mocap-lost flag')

    # --- inputs -----------------------------------------------------------------------------
    def _bad(self, what: str, exc: Exception | str) -> None:
        self.bad_inputs += 1
        self.refused.refuse(what.split()[-1].lower())
        self.get_logger().warn(f'{self.vehicle}: ignoring {what}: {exc}',
                               throttle_duration_sec=1.0)

    def _on_command(self, msg: Joy) -> None:
        try:
            cmd = joy_to_command(msg)
        except MessageError as exc:
            self._bad('malformed radio command', exc)
            return
        out = self.core.on_command(cmd, self.now)
        if out is not None:
            self.cmd_pub.publish(msg)
        self._report()

    def _on_data(self, msg: Odometry) -> None:
        try:
            s = odometry_to_state(msg)
        except MessageError as exc:
            self._bad('offboard estimate', exc)
            return
        if s.stamp > self.now + self.max_future and self.core.last_step is not None:
            self._bad('offboard estimate', f'stamped {s.stamp:.4f} s, {s.stamp - self.now:.3g} '
                      f's after the onboard clock')
            return
        self.core.on_offboard_state(s.position, s.velocity, s.quaternion, s.angular_velocity,
                                    s.stamp, self.now)

    def _on_rotors(self, msg: JointState) -> None:
        effort = list(msg.effort)
        if len(effort) > 8 or any(not abs(f) <= 1e3 for f in effort):     # also NaN
            self._bad('rotor thrusts', f'{effort} out of range (|f| <= 1000 N, <= 8 rotors)')
            return
        self.core.on_thrusts(effort)

    def _on_imu(self, msg: Imu) -> None:
        try:
            sample = msg_to_imu(msg)
        except MessageError as exc:
            self._bad('IMU sample', exc)
            return
        problem = ''
        clock = self.get_clock().now().nanoseconds * 1e-9
        if self.get_parameter('use_sim_time').value and clock > 0.0:
            problem = check_stamp(sample.stamp, clock, self.max_future, float('inf'))
        problem = problem or self.imu_stamps.check(sample.stamp)
        if problem:
            self._bad('IMU sample', problem)
            return
        if self.imu_stamps.restarted:
            self.get_logger().warn(f'{self.vehicle}: IMU stamps continue at '
                                   f'{sample.stamp:.4f} s after refused ones: watchdog restarted')
            self.core = self._make_core()
        self.now = sample.stamp
        out = self.core.step(self.now, sample.gyro)
        if out is not None and (self.core.cycles % self.publish_every == 0 or not out.armed):
            self.cmd_pub.publish(command_to_joy(out))
        changed = self._report()
        if changed or self.core.cycles % self.state_every == 0:
            self._publish_state()

    # --- outputs ----------------------------------------------------------------------------
    def _report(self) -> bool:
        transitions = self.core.drain_transitions()
        for tr in transitions:
            level = 0 if tr.new is Mode.NORMAL else (2 if tr.new is Mode.MOTORS_OFF else 1)
            self.event_pub.publish(event_to_msg(ArenaEvent(
                stamp=tr.time, source='blind_hover', kind=tr.new.value.lower(), body=self.vehicle,
                level=level, message=tr.reason,
                values={'from': tr.old.value, 'to': tr.new.value, 'reason': tr.reason})))
            text = f'{self.vehicle}: {tr.old.value} -> {tr.new.value} at {tr.time:.4f} s: ' \
                f'{tr.reason}'
            if tr.new is Mode.NORMAL:       # rclpy: one severity per logging call site
                self.get_logger().info(text)
            else:
                self.get_logger().warn(text)
        for text in self.core.calibrator.events:
            self.get_logger().info(f'{self.vehicle}: {text}')
        self.core.calibrator.events.clear()
        if transitions:
            self._publish_state()
        return bool(transitions)

    def _publish_state(self) -> None:
        mode = self.core.mode
        level = 0 if mode is Mode.NORMAL else (2 if mode is Mode.MOTORS_OFF else 1)
        values = self.core.status() | {'bad_inputs': str(self.bad_inputs),
                                       **{k: str(v) for k, v in self.refused.values().items()},
                                       'emergency': str(mode in EMERGENCY_MODES).lower()}
        self.state_pub.publish(diagnostic_array(self.now, f'blind_hover/{self.vehicle}', mode.value,
                                                self.vehicle, level, values))


def main(args: list[str] | None = None) -> int:
    return run_node(BlindHoverWatchdogNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
