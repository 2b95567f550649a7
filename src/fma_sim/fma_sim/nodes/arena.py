"""arena: the MuJoCo world of the arena, the onboard firmware of every vehicle, and /clock.

The only /clock publisher. Physics runs at the world's rate (800 Hz = one firmware
cycle per step), paced to wall time x ``rate`` (``rate`` <= 0: as fast as possible).
Publishes per vehicle ``/<v>/truth/odom``, ``/<v>/imu`` (every step), ``/<v>/rotors``;
takes commands from ``/<v>/radio/cmd``. Balls of the world (``balls:``) are thrown by the
``~/throw`` service (std_srvs/Trigger; the throw is set by the ``throw_*`` parameters first,
see ``fma throw``); a ball in play publishes ``/<b>/truth/odom``; throws, catches, landings
are ``arena/throw``, ``arena/catch``, ``arena/ball_landed`` events on /fma/events; two
vehicles touching is an ``arena/collision`` event (hardware_id ``cf1,cf2``, values
``relative_speed``, ``normal_speed``, ``position``, ``time``). Scheduled propeller failures
``propeller_failure_windows: ['cf1:2@12.0..13.0']`` (sim s, :mod:`fma_sim.core.fault_windows`)
take effect at the physics step of their start and end, beside the ``propeller_failures`` set.
"""
from __future__ import annotations

import time
from pathlib import Path


from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, Joy
from std_srvs.srv import Trigger

from fma_msgs_py import topics
from fma_msgs_py.config import ConfigError, load_world
from fma_msgs_py.conversions import (MessageError, diagnostic_array, event_to_msg, imu_to_msg,
                                     joy_to_command, rotors_to_msg, state_to_odometry, time_msg)
from fma_msgs_py.node_process import (ParameterError, declare, run_node, runtime_parameters,
                                      string_list)
from fma_msgs_py.records import ArenaEvent
from fma_sim.core.balls import BallPhase
from fma_sim.core.pacing import RealTimePacer
from fma_sim.nodes.arena_lockstep import ArenaLockstep
from fma_sim.core.ball_bodies import BallEvent
from fma_sim.core.fault_windows import window_events
from fma_sim.core.propeller_faults import PropellerSchedule, parse_propeller_failures
from fma_sim.core.simulation import ArenaSimulation
from fma_sim.core.thrower import Thrower
from fma_sim.core.throws import ThrowDistribution

_THROW_PARAMS = ('throw_ball', 'throw_vehicle', 'throw_mode', 'throw_position', 'throw_velocity',
                 'throw_seed', 'throw_launch_distance', 'throw_launch_height',
                 'throw_target_radius')


def _every(rate_hz: float, physics_hz: float, name: str) -> int:
    if rate_hz <= 0 or rate_hz > physics_hz:
        raise ParameterError(f'{name} must be in (0, {physics_hz:g}] Hz, got {rate_hz:g}')
    return max(1, round(physics_hz / rate_hz))


class ArenaNode(Node):
    def __init__(self) -> None:
        super().__init__('arena')
        if self.get_parameter('use_sim_time').value:
            # the clock source cannot run on its own clock
            self.set_parameters([Parameter('use_sim_time', value=False)])
        self.lockstep = declare(self, 'lockstep', False,
                                'lockstep sim time: advance only when every node of the graph '
                                'has handled everything due (docs/lockstep.md); every other '
                                'node process needs FMA_LOCKSTEP=1 in its environment '
                                '(fma launch --lockstep sets both)', read_only=True)
        if self.lockstep:
            from fma_msgs_py import lockstep_member
            lockstep_member.install()      # before any subscription/publisher of this node
        world_file = declare(self, 'world_file', 'config/worlds/single.yaml',
                             'world file: arena size and vehicles (see config/worlds/)')
        self.rate = declare(self, 'rate', 1.0, 'target real-time factor; <= 0 runs as fast as '
                            'possible', minimum=-1.0, maximum=1000.0)
        clock_hz = declare(self, 'clock_rate_hz', 200.0,
                           '/clock publication rate (sim time); every sim-time timer of the '
                           'graph fires on a /clock update, so this is their time resolution '
                           '(200 Hz = 5 ms, a multiple of every default period and latency)')
        truth_hz = declare(self, 'truth_rate_hz', 200.0, 'ground truth and rotor state rate')
        self.publish_imu = declare(self, 'publish_imu', True, 'publish /<v>/imu every step')
        seed = declare(self, 'seed', 0, 'random seed (IMU noise)', minimum=0)
        profile = declare(self, 'profile', '', "realism profile (config/profiles/, e.g. "
                          "'fma_lab'); '' = the world's (ideal)")
        command_input = declare(self, 'command_input', 'radio',
                                "where the firmware takes its commands: 'radio' = /<v>/radio/cmd, "
                                "'onboard' = /<v>/onboard/cmd (an onboard failsafe node such as "
                                "the blind-hover watchdog sits between radio and firmware)")
        inputs = {'radio': topics.RADIO_COMMAND, 'onboard': topics.ONBOARD_COMMAND}
        if command_input not in inputs:
            raise ParameterError(f"parameter arena.command_input: {command_input!r} is not one of "
                                 f"{', '.join(inputs)}")
        command_spec = inputs[command_input]
        self.start_delay = declare(self, 'start_delay', 2.0,
                                   'wall seconds to hold sim time at 0 after start-up, so that '
                                   'the other nodes and a recorder are connected before the '
                                   'physics runs', minimum=0.0, maximum=60.0)
        self.tick_period = declare(self, 'tick_period', 0.005,
                                   'wall-clock period of the stepping loop (s)',
                                   minimum=1e-4, maximum=0.1)
        failures = string_list(self, 'propeller_failures', [],
                               "lost propellers as '<vehicle>:<propeller>' (1 front, 2 left, "
                               "3 rear, 4 right); the whole set, [] restores all")
        path = Path(world_file)
        if not path.is_file():
            raise ConfigError(f'world_file {world_file!r} not found (cwd {Path.cwd()})')
        self.world = load_world(path)
        self.world_path = path
        self.sim = ArenaSimulation(self.world, seed=seed, profile=profile or None)
        self._declare_thrower(seed)
        hz = self.world.physics_rate_hz
        self.clock_every = _every(clock_hz, hz, 'clock_rate_hz')
        self.truth_every = _every(truth_hz, hz, 'truth_rate_hz')

        self.clock_pub = topics.create_publisher(self, topics.CLOCK)
        self.event_pub = topics.create_publisher(self, topics.EVENTS)
        self.diag_pub = topics.create_publisher(self, topics.DIAGNOSTICS)
        self.clock_msg = ClockMsg()
        self.pubs: dict[str, tuple] = {}
        self.imu_msgs: dict[str, Imu] = {}        # refilled in place every step
        self.truth_msgs: dict[str, Odometry] = {}  # refilled in place at the truth rate
        self.bad_commands = {name: 0 for name in self.sim.vehicle_names}
        for name in self.sim.vehicle_names:
            odom = topics.create_publisher(self, topics.TRUTH_ODOM, body=name)
            imu = topics.create_publisher(self, topics.IMU, vehicle=name)
            rotors = topics.create_publisher(self, topics.ROTORS, vehicle=name)
            self.pubs[name] = (odom, imu, rotors)
            self.imu_msgs[name] = imu_to_msg(self.sim.imu(name), name)
            self.truth_msgs[name] = state_to_odometry(self.sim.truth(name), name)
            topics.create_subscription(self, command_spec,
                                       lambda msg, n=name: self._on_command(n, msg), vehicle=name)
        self.ball_pubs = {b: topics.create_publisher(self, topics.TRUTH_ODOM, body=b)
                          for b in self.sim.balls.names}
        self.create_service(Trigger, '~/throw', self._on_throw)

        windows = string_list(self, 'propeller_failure_windows', [],
                              "scheduled propeller failures "
                              "'<vehicle>:<propeller>@<from>..<until>' "
                              '(sim s), beside propeller_failures')
        self.propellers = PropellerSchedule(self.sim.propeller_counts())
        try:
            self.propellers.set(failures, windows)
            self._apply_propeller_failures(self.propellers.entries(self.sim.time))
        except ValueError as exc:
            raise ParameterError(f'parameter arena.{exc}') from None
        self.add_on_set_parameters_callback(self._on_set_parameters)
        runtime_parameters(self, (*_THROW_PARAMS, 'propeller_failures',
                                  'propeller_failure_windows'))
        self.wall_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self.started = False
        self.wall_start = time.monotonic() + self.start_delay
        self.pacer = RealTimePacer(self.rate, self.tick_period, self.sim.dt)
        self._next_slip_warning = 0.0
        self._publish_clock()
        if self.lockstep:
            self.stepper = ArenaLockstep(self, hz)
        else:
            self.stepper = None
            self.create_timer(self.tick_period, self._tick, clock=self.wall_clock)
            self.create_timer(1.0, self._diagnostics, clock=self.wall_clock)
        self._event('start', message=f'world {path.name}',
                    values={'vehicles': ','.join(self.sim.vehicle_names),
                            'physics_rate_hz': f'{hz:g}', 'rate': f'{self.rate:g}'})
        self.get_logger().info(f'arena: {len(self.sim.vehicle_names)} vehicle(s) '
                               f'({", ".join(self.sim.vehicle_names)}), physics {hz:g} Hz, '
                               + ('lockstep' + (f' (at most x{self.rate:g})' if self.rate > 0
                                                else ' (as fast as it goes)')
                                  if self.lockstep else f'rate x{self.rate:g}'))

    # --- the thrower ----------------------------------------------------------------------
    def _declare_thrower(self, seed: int) -> None:
        declare(self, 'throw_ball', '', "ball the next ~/throw launches ('' = the world's first)")
        declare(self, 'throw_vehicle', '', "vehicle a random throw is aimed at ('' = the first)")
        declare(self, 'throw_mode', 'random', "'random': the default throw distribution "
                "(fma_sim/core/throws.py); 'explicit': throw_position + throw_velocity")
        declare(self, 'throw_position', [4.0, 0.0, 1.2], 'explicit launch position (m, map)')
        declare(self, 'throw_velocity', [-4.0, 0.0, 4.0], 'explicit launch velocity (m/s, map)')
        declare(self, 'throw_seed', -1, 'seed of a random throw; -1 = the next of the '
                'arena seed\'s sequence (the throw event reports the seed used)', minimum=-1)
        default = ThrowDistribution()
        declare(self, 'throw_launch_distance', list(default.launch_distance),
                'random throw: [min, max] horizontal launch distance from the vehicle (m)')
        declare(self, 'throw_launch_height', list(default.launch_height),
                'random throw: [min, max] launch height above the floor (m)')
        declare(self, 'throw_target_radius', default.target_radius,
                'random throw: horizontal spread of the aim point about the hovering net (m)',
                minimum=0.0)
        self.thrower = Thrower(self.sim, self.world, str(self.world_path), seed)
        try:
            self.thrower.check({n: self.get_parameter(n).value for n in _THROW_PARAMS})
        except ValueError as exc:
            raise ParameterError(f'parameter arena.{exc}') from None

    def _on_throw(self, _request, response):
        """~/throw: launch a ball as the throw_* parameters say (:class:`Thrower`)."""
        response.success, response.message = self.thrower.throw(
            {n: self.get_parameter(n).value for n in _THROW_PARAMS})
        if response.success:
            ball, vehicle = self.thrower.last
            self.get_logger().info(f'throw {ball} at {vehicle}: {response.message}')
        elif response.message.startswith('throw refused'):
            self.get_logger().warn(response.message)
        return response

    def _publish_ball_events(self) -> None:
        for e in self.sim.balls.pop_events():
            self._ball_event(e)

    def _ball_event(self, e: BallEvent) -> None:
        text = {'throw': f'{e.ball} thrown at {e.values.get("speed")} m/s',
                'catch': f'{e.body} caught {e.ball} at {e.values.get("relative_speed")} m/s '
                         f'relative',
                'ball_landed': f'{e.ball} landed at {e.values.get("position")}',
                'net_too_fast': f'{e.ball} hit the net of {e.body} too fast '
                                f'({e.values.get("relative_speed")} m/s > '
                                f'{e.values.get("limit")})'}.get(e.kind, e.kind)
        body = e.body if e.kind in ('catch', 'net_too_fast') else e.ball
        values = {'ball': e.ball, 'time': f'{e.time:.4f}',
                  **{k: str(v) for k, v in e.values.items()}}
        self._event(e.kind, body=body, level=1 if e.kind == 'net_too_fast' else 0,
                    message=text, values=values)
        self.get_logger().info(text)

    def _publish_collisions(self) -> None:
        for c in self.sim.contacts.pop_events():
            text = (f'{c.vehicles[0]} and {c.vehicles[1]} collided at {c.relative_speed:.2f} m/s '
                    f'(normal {c.normal_speed:.2f} m/s)')
            self._event('collision', body=','.join(c.vehicles), level=1, message=text,
                        values=c.as_values())
            self.get_logger().warn(text)

    def _event(self, kind: str, body: str = '', level: int = 0, message: str = '',
               values: dict[str, str] | None = None) -> None:
        self.event_pub.publish(event_to_msg(ArenaEvent(
            stamp=self.sim.time, source='arena', kind=kind, body=body, level=level,
            message=message, values=values or {})))

    def _apply_propeller_failures(self, entries: list[str]) -> list[str]:
        """Set the failed propellers of every vehicle; returns the vehicles that changed."""
        failed = parse_propeller_failures(entries, self.sim.propeller_counts())
        changed = []
        for name, lost in failed.items():
            if set(self.sim.failed_propellers(name)) != lost:
                self.sim.set_failed_propellers(name, lost)
                changed.append(name)
        return changed

    def _on_set_parameters(self, params) -> SetParametersResult:
        try:
            self.thrower.check({p.name: p.value for p in params
                                        if p.name in _THROW_PARAMS})
        except (TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        new = {p.name: list(p.value or []) for p in params
               if p.name in ('propeller_failures', 'propeller_failure_windows')}
        if new:
            try:
                self.propellers.set(new.get('propeller_failures', self.propellers.static),
                                    new.get('propeller_failure_windows'))
                changed = self._apply_propeller_failures(self.propellers.entries(self.sim.time))
            except (TypeError, ValueError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            self._announce_propellers(changed)
        return SetParametersResult(successful=True)

    def _scheduled_propellers(self) -> None:
        """A propeller window started or ended at this step: apply and announce it."""
        events = window_events('arena', 'propeller_failure_windows', self.propellers.windows,
                               self.sim.time)
        for e in events:
            self.event_pub.publish(event_to_msg(e))
        if events:
            self._announce_propellers(self._apply_propeller_failures(
                self.propellers.entries(self.sim.time)))

    def _announce_propellers(self, changed: list[str]) -> None:
        for name in changed:
            lost = self.sim.failed_propellers(name)
            text = ','.join(map(str, lost)) or 'none'
            self._event('propeller_failure', body=name, level=2 if lost else 0,
                        message=f'{name}: lost propellers {text}', values={'failed': text})
            self.get_logger().warn(f'{name}: lost propellers {text}')

    def _on_command(self, name: str, msg: Joy) -> None:
        try:
            command = joy_to_command(msg)
        except MessageError as exc:
            self.bad_commands[name] += 1
            self.get_logger().warn(f'{name}: ignoring command: {exc}',
                                   throttle_duration_sec=1.0)
            return
        self.sim.send_command(name, command)

    def _publish_clock(self) -> None:
        self.clock_msg.clock = time_msg(self.sim.time)
        self.clock_pub.publish(self.clock_msg)

    def _tick(self) -> None:
        """Live mode: the steps that wall time x ``rate`` asks for (fma_sim.core.pacing)."""
        if not self.started:
            if time.monotonic() < self.wall_start:
                self._publish_clock()          # sim time 0 for every node that joins meanwhile
                return
            self.started = True
            self.wall_start = time.monotonic()
            self.pacer.start(self.wall_start, self.sim.time)
            self._event('running', message=f'physics running at x{self.rate:g}')
        if self.rate <= 0:                # as fast as possible, in slices of wall time
            deadline = time.monotonic() + self.tick_period
            while time.monotonic() < deadline:
                for _ in range(4):
                    self._step_and_publish()
            return
        steps, slipped = self.pacer.steps_due(time.monotonic(), self.sim.time)
        if slipped:
            now = time.monotonic()
            if now >= self._next_slip_warning:     # checked here: rclpy's own throttle
                self._next_slip_warning = now + 5.0  # inspects the caller's frame every call
                self.get_logger().warn(f'behind the x{self.rate:g} schedule by '
                                       f'{self.pacer.slipped_s:.2f} s of sim time so far '
                                       f'(CPU busy?)')
        for _ in range(steps):
            self._step_and_publish()

    def _step_and_publish(self) -> None:
        """One physics/firmware step and whatever is due for publication after it."""
        sim = self.sim
        sim.step(1)
        k = sim.steps
        if self.propellers.windows.watching:
            self._scheduled_propellers()
        if sim.contacts.events:
            self._publish_collisions()
        truth_due = k % self.truth_every == 0
        # a volatile topic nobody subscribes to is not built at all: publishing it would
        # deliver nothing to anyone (get_subscription_count costs ~1 us)
        for name, (odom, imu, rotors) in self.pubs.items():
            if self.publish_imu and imu.get_subscription_count():
                imu.publish(imu_to_msg(sim.imu(name), name, self.imu_msgs[name]))
            if truth_due:
                if odom.get_subscription_count():
                    odom.publish(state_to_odometry(sim.truth(name), name, self.truth_msgs[name]))
                if rotors.get_subscription_count():
                    rotors.publish(rotors_to_msg(sim.rotors(name), name))
        if self.ball_pubs:
            balls = sim.balls
            if balls.events:
                self._publish_ball_events()
            if truth_due:
                for name, pub in self.ball_pubs.items():
                    if balls.phase(name) is not BallPhase.PARKED and pub.get_subscription_count():
                        pub.publish(state_to_odometry(balls.truth(name), name))
        if k % self.clock_every == 0:
            self._publish_clock()

    def _diagnostics(self) -> None:
        wall = max(time.monotonic() - self.wall_start, 0.0)
        factor = (self.sim.time - 0.0) / wall if wall > 0 else 0.0
        values = {'sim_time': f'{self.sim.time:.3f}', 'real_time_factor': f'{factor:.3f}',
                  'steps': self.sim.steps, 'slipped_sim_time': f'{self.pacer.slipped_s:.3f}'}
        if self.stepper is not None:
            values.update(self.stepper.stats())
        for name in self.sim.vehicle_names:
            values[f'{name}.motors_on'] = str(self.sim.motors_on(name)).lower()
            values[f'{name}.bad_commands'] = self.bad_commands[name]
            values[f'{name}.failed_propellers'] = (
                ','.join(map(str, self.sim.failed_propellers(name))) or 'none')
        for name in self.sim.balls.names:
            values[f'{name}.phase'] = self.sim.balls.phase(name).value
        self.diag_pub.publish(diagnostic_array(
            self.sim.time, 'arena/physics', f'sim {self.sim.time:.2f} s, x{factor:.2f} real time',
            'arena', 0, values))


def main(args: list[str] | None = None) -> int:
    return run_node(ArenaNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
