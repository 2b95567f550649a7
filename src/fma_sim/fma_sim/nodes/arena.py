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
from sensor_msgs.msg import Joy
from std_srvs.srv import Trigger

from fma_msgs_py import topics
from fma_msgs_py.config import ConfigError, load_world
from fma_msgs_py.cdr_codec import clock_bytes
from fma_msgs_py.conversions import (MessageError, imu_to_bytes, imu_writer, joy_to_command,
                                     odometry_writer, rotors_to_bytes, rotors_writer,
                                     state_to_odometry_bytes)
from fma_msgs_py.node_process import (ParameterError, declare, run_node, runtime_parameters,
                                      string_list)
from fma_sim.core.balls import BallPhase
from fma_sim.core.pacing import RealTimePacer
from fma_sim.core.simulation import ArenaSimulation
from fma_sim.nodes.arena_lockstep import ArenaLockstep
from fma_sim.nodes.arena_propellers import ArenaPropellers
from fma_sim.nodes.arena_reports import ArenaReports
from fma_sim.nodes.arena_thrower import THROW_PARAMS, ArenaThrowing

def _every(rate_hz: float, physics_hz: float, name: str) -> int:
    if rate_hz <= 0 or rate_hz > physics_hz:
        raise ParameterError(f'{name} must be in (0, {physics_hz:g}] Hz, got {rate_hz:g}')
    return max(1, round(physics_hz / rate_hz))


class ArenaNode(ArenaThrowing, ArenaPropellers, ArenaReports, Node):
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
        self.catch_up = declare(self, 'catch_up_s', 0.1,
                                'live mode: sim seconds owed after a late tick that the arena '
                                'makes up (at up to twice the rate) before sim time slips',
                                minimum=0.0, maximum=10.0)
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
        self.pubs: dict[str, tuple] = {}
        # serialised messages refilled in place (fma_msgs_py.cdr_codec): IMU every step,
        # truth at the truth rate
        self.imu_writers = {name: imu_writer(name) for name in self.sim.vehicle_names}
        self.rotors_writers = {name: rotors_writer(name, len(self.sim.rotors(name).speeds))
                               for name in self.sim.vehicle_names}
        self.truth_writers = {name: odometry_writer(name)
                              for name in (*self.sim.vehicle_names, *self.sim.balls.names)}
        self.bad_commands = {name: 0 for name in self.sim.vehicle_names}
        for name in self.sim.vehicle_names:
            odom = topics.create_publisher(self, topics.TRUTH_ODOM, body=name)
            imu = topics.create_publisher(self, topics.IMU, vehicle=name)
            rotors = topics.create_publisher(self, topics.ROTORS, vehicle=name)
            self.pubs[name] = (odom, imu, rotors)
            topics.create_subscription(self, command_spec,
                                       lambda msg, n=name: self._on_command(n, msg), vehicle=name)
        self.ball_pubs = {b: topics.create_publisher(self, topics.TRUTH_ODOM, body=b)
                          for b in self.sim.balls.names}
        self._count_readers()
        self.create_service(Trigger, '~/throw', self._on_throw)

        self._declare_propellers(failures)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        runtime_parameters(self, (*THROW_PARAMS, 'propeller_failures',
                                  'propeller_failure_windows'))
        self.wall_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self.started = False
        self.wall_start = time.monotonic() + self.start_delay
        self.pacer = RealTimePacer(self.rate, self.tick_period, self.sim.dt, self.catch_up)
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

    def _on_set_parameters(self, params) -> SetParametersResult:
        try:
            self.thrower.check({p.name: p.value for p in params if p.name in THROW_PARAMS})
        except (TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return self._on_set_propellers(params) or SetParametersResult(successful=True)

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
        self.clock_pub.publish(clock_bytes(self.sim.time))      # as bytes: no message object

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
        if (k - 1) % self.clock_every == 0:       # the first step of a /clock period
            self._count_readers()
        truth_due = k % self.truth_every == 0
        # a volatile topic nobody subscribes to is not built at all: publishing it would
        # deliver nothing to anyone (readers counted once per /clock period, _count_readers)
        for name, (odom, imu, rotors) in self.pubs.items():
            has_truth, has_imu, has_rotors = self._readers[name]
            if has_imu:
                imu.publish(imu_to_bytes(sim.imu(name), self.imu_writers[name]))
            if truth_due:
                if has_truth:
                    odom.publish(state_to_odometry_bytes(sim.truth(name),
                                                         self.truth_writers[name]))
                if has_rotors:
                    rotors.publish(rotors_to_bytes(sim.rotors(name), self.rotors_writers[name]))
        if self.ball_pubs:
            balls = sim.balls
            if balls.events:
                self._publish_ball_events()
            if truth_due:
                for name, pub in self.ball_pubs.items():
                    if balls.phase(name) is not BallPhase.PARKED and self._ball_readers[name]:
                        pub.publish(state_to_odometry_bytes(balls.truth(name),
                                                            self.truth_writers[name]))
        if k % self.clock_every == 0:
            self._publish_clock()

    def _count_readers(self) -> None:
        """Which streams have a reader, for the /clock period that begins (counted at its first
        step, in sim time: the same in every lockstep run): get_subscription_count (~1 us) once
        per period and stream instead of at every 800 Hz step."""
        self._readers = {name: (odom.get_subscription_count() > 0,
                                self.publish_imu and imu.get_subscription_count() > 0,
                                rotors.get_subscription_count() > 0)
                         for name, (odom, imu, rotors) in self.pubs.items()}
        self._ball_readers = {name: pub.get_subscription_count() > 0
                              for name, pub in self.ball_pubs.items()}


def main(args: list[str] | None = None) -> int:
    return run_node(ArenaNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
