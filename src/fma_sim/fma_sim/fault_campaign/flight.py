"""One blind-hover flight under a stream of faults (the probe side of ``fma campaign faults``).

The graph of ``config/launch/blind_hover.yaml`` (arena, mocap, radio, mocap_estimator,
controller, blind_hover_watchdog; recorder on) takes off to 1 m and hovers while the campaign
cycles through :data:`KINDS`, one fault every ``spacing`` sim seconds:

* bad messages into every input: an estimate at x = 1e308 and one with NaN (controller), a
  mocap pose stamped 10^6 s in the future (estimator), setpoints below the floor and at
  (50, 0, 1), a trajectory jumping 3 m in 20 ms (controller envelope), commands with no buttons
  and at 3.4e38 (radio), an IMU sample stamped 10^6 s ahead (watchdog);
* a flood: 300 malformed commands in a burst;
* bad runtime parameters: NaN / -1 / 1e300 / unknown names / bad windows on every node (each
  must be refused);
* arena faults as ``fma inject`` makes them, owner-timed windows: radio command-channel dropouts
  of 0.25 s (the watchdog takes over after ``command_timeout`` and hands back), mocap dropouts
  of 0.1 s and 0.2 s of 30 % command loss.
"""
from __future__ import annotations

import math
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml

from fma_sim.fault_campaign.figures import Flight, figures

HOVER = np.array([0.0, 0.0, 1.0])
KINDS = ('estimate_huge', 'radio_dropout', 'estimate_nan', 'pose_future',
         'setpoint_below_floor', 'setpoint_far', 'trajectory_jump', 'mocap_dropout',
         'command_no_buttons', 'command_huge', 'imu_future', 'flood', 'parameter', 'radio_loss')
# the input each bad message is aimed at (its node counts the refusal on /diagnostics)
TARGET = {'estimate_huge': 'controller', 'estimate_nan': 'controller',
          'pose_future': 'mocap_estimator', 'setpoint_below_floor': 'controller',
          'setpoint_far': 'controller', 'trajectory_jump': 'controller',
          'command_no_buttons': 'radio', 'command_huge': 'radio', 'imu_future': 'watchdog',
          'flood': 'radio'}
FLOOD = 300
BAD_PARAMETERS = [('arena', 'rate', math.nan), ('arena', 'world_file', '/no/such/world.yaml'),
                  ('mocap', 'latency', -1.0), ('mocap', 'occluded', ['cf9']),
                  ('mocap', 'dropout_probability', math.inf), ('radio', 'command_latency', 1e300),
                  ('radio', 'vehicles', ['cf9']), ('mocap_estimator', 'timeout', math.nan),
                  ('controller', 'touchdown_height', math.nan), ('controller', 'vehicle', 'cf 9'),
                  ('blind_hover_watchdog', 'switching.command_timeout', -1.0),
                  ('mocap', 'outage_windows', ['cf1@13..12']),
                  ('radio', 'command_down_windows', ['cf1@nan..1']),
                  ('arena', 'propeller_failure_windows', ['cf1:1@-1..2'])]
NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'blind_hover_watchdog']


def _launch_file(launch: Path, tmp: Path, output: Path) -> Path:
    data = yaml.safe_load(launch.read_text())
    data['params'] = [str((launch.parent / p).resolve()) for p in data['params']]
    data['ready_timeout'] = 120
    data['record'] = {'output': str(output.resolve()), 'topics': 'all',
                      'exclude': '^/(rosout|parameter_events)$'}
    path = tmp / 'fault_campaign.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def _parameter(name: str, value):
    from rcl_interfaces.msg import Parameter

    from fma_sim.cli.param_client import to_parameter_value
    return Parameter(name=name, value=to_parameter_value(value))


class Probe:
    """The campaign's side of the graph: publishers, parameter clients, what it saw."""

    def __init__(self, node) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rcl_interfaces.srv import SetParameters

        from fma_msgs_py import topics
        from fma_msgs_py.conversions import msg_to_events, seconds

        self.node = node
        pub = lambda spec: node.create_publisher(topics.message_class(spec.msg_type),  # noqa
                                                 spec.name(vehicle='cf1'),
                                                 topics.qos_profile(spec.qos))
        self.pub = {'estimate': pub(topics.ESTIMATE_ODOM), 'pose': pub(topics.MOCAP_POSE),
                    'setpoint': pub(topics.SETPOINT), 'trajectory': pub(topics.TRAJECTORY),
                    'command': pub(topics.COMMAND), 'imu': pub(topics.IMU)}
        self.params = {n: node.create_client(SetParameters, f'/{n}/set_parameters')
                       for n in {p[0] for p in BAD_PARAMETERS} | {'radio', 'mocap'}}
        self.flight = Flight()
        node.create_subscription(
            topics.message_class(topics.RADIO_COMMAND.msg_type),
            topics.RADIO_COMMAND.name(vehicle='cf1'),
            lambda m: self.flight.radio_commands.append(seconds(m.header.stamp)),
            topics.qos_profile(topics.RADIO_COMMAND.qos))
        self.clock = 0.0
        node.create_subscription(topics.message_class(topics.TRUTH_ODOM.msg_type),
                                 topics.TRUTH_ODOM.name(body='cf1'), self._on_truth,
                                 topics.qos_profile(topics.TRUTH_ODOM.qos))
        node.create_subscription(DiagnosticArray, topics.EVENTS.pattern,
                                 lambda m: self.flight.events.extend(msg_to_events(m)),
                                 topics.qos_profile(topics.EVENTS.qos))
        for spec, topic in ((topics.DIAGNOSTICS, topics.DIAGNOSTICS.pattern),
                            (topics.FAILSAFE_STATE, topics.FAILSAFE_STATE.name(vehicle='cf1'))):
            node.create_subscription(DiagnosticArray, topic, self._on_diagnostics,
                                     topics.qos_profile(spec.qos))

    def _on_truth(self, msg) -> None:
        p = msg.pose.pose.position
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        self.clock = max(self.clock, t)
        self.flight.truth.append((t, np.array([p.x, p.y, p.z])))

    def _on_diagnostics(self, msg) -> None:
        counted = self.flight.counted
        for s in msg.status:
            for kv in s.values:
                if kv.key.startswith('refused_') or kv.key == 'bad_inputs':
                    key = f'{s.name}:{kv.key}'
                    counted[key] = max(counted.get(key, 0), int(kv.value))

    def wait_sim(self, dt: float, wall_limit: float = 30.0) -> None:
        end, deadline = self.clock + dt, time.monotonic() + wall_limit
        while self.clock < end and time.monotonic() < deadline:
            time.sleep(0.005)

    def set_parameter(self, node: str, name: str, value) -> bool | None:
        """True accepted, False refused, None no answer."""
        from rcl_interfaces.srv import SetParameters
        client = self.params[node]
        if not client.wait_for_service(timeout_sec=5.0):
            return None
        future = client.call_async(SetParameters.Request(parameters=[_parameter(name, value)]))
        deadline = time.monotonic() + 10.0
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.005)
        return future.result().results[0].successful if future.done() else None

    def window(self, node: str, name: str, target: str, seconds: float, value: str = '') -> None:
        """An owner-timed fault window from 0.1 s ahead (what ``fma inject --duration`` sends);
        a window the owner refuses (or does not answer) is listed in ``windows_refused``."""
        start = self.clock + 0.1
        ok = self.set_parameter(node, name,
                                [f'{target}@{start:.4f}..{start + seconds:.4f}{value}'])
        if not ok:
            self.flight.windows_refused.append(f'{node}.{name}')


def _odometry(x: float):
    from nav_msgs.msg import Odometry

    from fma_msgs_py.conversions import time_msg
    m = Odometry()
    m.header.stamp = time_msg(1.0)
    m.pose.pose.position.x, m.pose.pose.position.z = x, 1.0
    m.pose.pose.orientation.w = 1.0
    return m


def _throw(c: Probe, kind: str, i: int) -> None:
    """Fault ``i`` of kind ``kind``, now."""
    from sensor_msgs.msg import Imu, Joy

    from fma_msgs_py.conversions import pose_stamped, setpoint_msg, time_msg, trajectory_to_msg
    from fma_msgs_py.records import Trajectory, TrajectoryPoint

    now, f = c.clock, c.flight
    if kind in TARGET:
        f.bad_sent[TARGET[kind]] = f.bad_sent.get(TARGET[kind], 0) + (FLOOD if kind == 'flood'
                                                                       else 1)
    if kind == 'estimate_huge':
        c.pub['estimate'].publish(_odometry(1e308))
    elif kind == 'estimate_nan':
        c.pub['estimate'].publish(_odometry(math.nan))
    elif kind == 'pose_future':
        c.pub['pose'].publish(pose_stamped(now + 1e6, HOVER, (0, 0, 0, 1)))
    elif kind == 'setpoint_below_floor':
        c.pub['setpoint'].publish(setpoint_msg(now, (0.0, 0.0, -3.0)))
    elif kind == 'setpoint_far':
        c.pub['setpoint'].publish(setpoint_msg(now, (50.0, 0.0, 1.0)))
    elif kind == 'trajectory_jump':
        traj = Trajectory(start=now, points=(TrajectoryPoint(0.0, tuple(HOVER)),
                                             TrajectoryPoint(0.02, (3.0, 0.0, 1.0))))
        c.pub['trajectory'].publish(trajectory_to_msg(traj, 'cf1'))
    elif kind == 'command_no_buttons':
        c.pub['command'].publish(Joy(axes=[9.81, 0.0, 0.0, 0.0]))
    elif kind == 'command_huge':
        c.pub['command'].publish(Joy(axes=[3.4e38, 0.0, 0.0, 0.0], buttons=[1, 0]))
    elif kind == 'imu_future':
        m = Imu()
        m.header.stamp = time_msg(now + 1e6)
        m.linear_acceleration.z = 9.81
        c.pub['imu'].publish(m)
    elif kind == 'flood':
        for _ in range(FLOOD):
            c.pub['command'].publish(Joy(axes=[9.81, math.nan, 0.0, 0.0], buttons=[1, 0]))
    elif kind == 'parameter':
        target, name, value = BAD_PARAMETERS[(i // len(KINDS)) % len(BAD_PARAMETERS)]
        ok = c.set_parameter(target, name, value)
        if ok is None:
            f.params_unanswered += 1
        elif ok:
            f.params_accepted.append(f'{target}.{name}={value!r}')
    elif kind == 'radio_dropout':
        c.window('radio', 'command_down_windows', '*', 0.25)
        c.wait_sim(0.35)
    elif kind == 'mocap_dropout':
        c.window('mocap', 'outage_windows', 'cf1', 0.1)
        c.wait_sim(0.2)
    elif kind == 'radio_loss':
        c.window('radio', 'command_loss_windows', '*', 0.2, '=0.3')
        c.wait_sim(0.3)


def run_campaign(n_faults: int, spacing: float, output: Path,
                 launch: Path = Path('config/launch/blind_hover.yaml'),
                 watchdog_params: Path = Path('config/params/failsafe_blind_hover.yaml'),
                 progress: Callable[[int, int, float], None] | None = None) -> dict:
    """Fly the campaign; the figures of :func:`.figures.figures` (a JSON-ready dict).
    ``progress(done, total, sim_time)`` after every fault."""
    from fma_sim.graph import NodeGraph, spinning_node
    from fma_msgs_py.conversions import setpoint_msg

    for path in (launch, watchdog_params):
        if not path.is_file():
            raise FileNotFoundError(f'{path} not found (run from the repository root)')
    tmp = Path(tempfile.mkdtemp(prefix='fma_fault_campaign_'))
    t_wall = time.monotonic()
    with NodeGraph.from_launch_file(_launch_file(launch.resolve(), tmp, output), NODES,
                                    ready_timeout=120, workdir=Path.cwd()) as graph, \
            spinning_node('fault_campaign') as node:
        c = Probe(node)
        f = c.flight
        deadline = time.monotonic() + 60
        while c.clock < 1.0 and time.monotonic() < deadline:
            time.sleep(0.05)
        for _ in range(40):                                   # take off
            c.pub['setpoint'].publish(setpoint_msg(c.clock, HOVER))
            c.wait_sim(0.1)
        c.wait_sim(4.0)
        f.takeoff_done = c.clock
        for i in range(n_faults):
            kind = KINDS[i % len(KINDS)]
            f.sent[kind] = f.sent.get(kind, 0) + 1
            _throw(c, kind, i)
            c.wait_sim(spacing)
            if graph.proc.poll() is not None:
                print(f'graph ended after fault {i} ({kind})', file=sys.stderr)
                break
            if progress:
                progress(i + 1, n_faults, c.clock)
        c.wait_sim(2.5)                       # the nodes' 1 Hz diagnostics catch up
        f.alive = graph.proc.poll() is None
        f.end = c.clock
        f.output_text = graph.output()
    wd = yaml.safe_load(watchdog_params.read_text())
    wd = (wd.get('/**/blind_hover_watchdog') or wd['blind_hover_watchdog'])['ros__parameters']
    out = figures(f, HOVER, cycle=float(wd.get('estimator.dt', 0.00125)),
                  command_timeout=float(wd.get('switching.command_timeout', 0.1)))
    out['wall_s'] = round(time.monotonic() - t_wall, 1)
    out['bag'] = str(output)
    return out
