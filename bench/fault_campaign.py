"""Fault campaign: >= 200 faults of every kind thrown at one recorded blind-hover flight.

The graph of ``config/launch/blind_hover.yaml`` (arena, mocap, radio, mocap_estimator,
controller, blind_hover_watchdog; recorder on) takes off to 1 m and hovers while the campaign
cycles through the fault kinds below, one every ``--spacing`` sim seconds:

* bad messages into every input: an estimate at x = 1e308 and one with NaN (controller, radio
  data -> watchdog), a mocap pose stamped 10^6 s in the future (estimator), setpoints below the
  floor and at (50, 0, 1), a trajectory jumping 3 m in 20 ms (controller envelope), commands
  with no buttons and at 3.4e38 (radio), an IMU sample stamped 10^6 s ahead (watchdog clock);
* floods: 300 malformed commands in a burst;
* bad runtime parameters: NaN / -1 / 1e300 / unknown names on arena, mocap, radio, estimator,
  controller, watchdog (each must be refused);
* arena faults as ``fma inject`` makes them: radio command-channel dropouts of 0.25 s (the
  watchdog must take over after ``command_timeout`` and hand back) and mocap dropouts of 0.1 s.

Printed (JSON): node crashes (a node that exited, a traceback), unintended floor contacts
(truth below 5 cm after take-off), the largest distance from the hover point, refused inputs
counted by the nodes (their /diagnostics and failsafe state) against bad messages sent
(``uncounted`` = sent - counted: dropped by DDS queues before any node saw them, e.g. in a
flood on the keep-last-1 command topic), accepted bad parameters, and the watchdog's switch
latency per radio dropout in onboard cycles past ``command_timeout``.

    python bench/fault_campaign.py                 # 240 faults, ~3-5 min wall
    python bench/fault_campaign.py --faults 60 --output out/fault_campaign
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
HOVER = np.array([0.0, 0.0, 1.0])
KINDS = ('estimate_huge', 'radio_dropout', 'estimate_nan', 'pose_future',
         'setpoint_below_floor', 'setpoint_far', 'trajectory_jump', 'mocap_dropout',
         'command_no_buttons', 'command_huge', 'imu_future', 'flood', 'parameter')
RADIO_LATENCY = 0.005          # s, config/params/sim.yaml radio command_latency
BAD_PARAMETERS = [('arena', 'rate', math.nan), ('arena', 'world_file', '/no/such/world.yaml'),
                  ('mocap', 'latency', -1.0), ('mocap', 'occluded', ['cf9']),
                  ('mocap', 'dropout_probability', math.inf), ('radio', 'command_latency', 1e300),
                  ('radio', 'vehicles', ['cf9']), ('mocap_estimator', 'timeout', math.nan),
                  ('controller', 'touchdown_height', math.nan), ('controller', 'vehicle', 'cf 9'),
                  ('blind_hover_watchdog', 'switching.command_timeout', -1.0)]


def _launch_file(tmp: Path, output: Path) -> Path:
    data = yaml.safe_load((ROOT / 'config/launch/blind_hover.yaml').read_text())
    data['params'] = [str((ROOT / 'config/launch' / p).resolve()) for p in data['params']]
    data['ready_timeout'] = 120
    data['record'] = {'output': str(output.resolve()), 'topics': 'all',
                      'exclude': '^/(rosout|parameter_events)$'}
    path = tmp / 'fault_campaign.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def _parameter(name: str, value):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    T = ParameterType
    if isinstance(value, list):
        v = ParameterValue(type=T.PARAMETER_STRING_ARRAY, string_array_value=value)
    elif isinstance(value, str):
        v = ParameterValue(type=T.PARAMETER_STRING, string_value=value)
    else:
        v = ParameterValue(type=T.PARAMETER_DOUBLE, double_value=float(value))
    return Parameter(name=name, value=v)


class Campaign:
    """The probe side: publishers, service clients, what it saw."""

    def __init__(self, node) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rcl_interfaces.srv import SetParameters

        from fma_msgs_py import topics
        from fma_msgs_py.conversions import msg_to_events

        self.node, self.topics, self.to_events = node, topics, msg_to_events
        pub = lambda spec: node.create_publisher(topics.message_class(spec.msg_type),  # noqa
                                                 spec.name(vehicle='cf1'),
                                                 topics.qos_profile(spec.qos))
        self.pub = {'estimate': pub(topics.ESTIMATE_ODOM), 'pose': pub(topics.MOCAP_POSE),
                    'setpoint': pub(topics.SETPOINT), 'trajectory': pub(topics.TRAJECTORY),
                    'command': pub(topics.COMMAND), 'imu': pub(topics.IMU)}
        self.params = {n: node.create_client(SetParameters, f'/{n}/set_parameters')
                       for n in {p[0] for p in BAD_PARAMETERS} | {'radio', 'mocap'}}
        self.truth: list[tuple[float, np.ndarray]] = []
        self.radio_commands: list[float] = []          # stamps of what the radio delivered
        node.create_subscription(topics.message_class(topics.RADIO_COMMAND.msg_type),
                                 topics.RADIO_COMMAND.name(vehicle='cf1'),
                                 lambda m: self.radio_commands.append(
                                     m.header.stamp.sec + m.header.stamp.nanosec * 1e-9),
                                 topics.qos_profile(topics.RADIO_COMMAND.qos))
        self.events: list = []
        self.counted: dict[str, int] = {}
        self.clock = 0.0
        node.create_subscription(topics.message_class(topics.TRUTH_ODOM.msg_type),
                                 topics.TRUTH_ODOM.name(body='cf1'), self._on_truth,
                                 topics.qos_profile(topics.TRUTH_ODOM.qos))
        node.create_subscription(DiagnosticArray, topics.EVENTS.pattern,
                                 lambda m: self.events.extend(msg_to_events(m)),
                                 topics.qos_profile(topics.EVENTS.qos))
        for spec, topic in ((topics.DIAGNOSTICS, topics.DIAGNOSTICS.pattern),
                            (topics.FAILSAFE_STATE, topics.FAILSAFE_STATE.name(vehicle='cf1'))):
            node.create_subscription(DiagnosticArray, topic, self._on_diagnostics,
                                     topics.qos_profile(spec.qos))

    def _on_truth(self, msg) -> None:
        p = msg.pose.pose.position
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        self.clock = max(self.clock, t)
        self.truth.append((t, np.array([p.x, p.y, p.z])))

    def _on_diagnostics(self, msg) -> None:
        for s in msg.status:
            for kv in s.values:
                if kv.key.startswith('refused_') or kv.key == 'bad_inputs':
                    key = f'{s.name}:{kv.key}'
                    self.counted[key] = max(self.counted.get(key, 0), int(kv.value))

    # --- helpers --------------------------------------------------------------------------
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

    def set_bool(self, node: str, name: str, value: bool) -> None:
        from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
        from rcl_interfaces.srv import SetParameters
        req = SetParameters.Request(parameters=[Parameter(name=name, value=ParameterValue(
            type=ParameterType.PARAMETER_BOOL, bool_value=value))])
        self.params[node].call_async(req)

    def set_strings(self, node: str, name: str, value: list[str]) -> None:
        from rcl_interfaces.srv import SetParameters
        self.params[node].call_async(SetParameters.Request(parameters=[_parameter(name, value)]))


def _odometry(x: float):
    from fma_msgs_py.conversions import time_msg
    from nav_msgs.msg import Odometry
    m = Odometry()
    m.header.stamp = time_msg(1.0)
    m.pose.pose.position.x, m.pose.pose.position.z = x, 1.0
    m.pose.pose.orientation.w = 1.0
    return m


def run(n_faults: int, spacing: float, output: Path) -> dict:
    from sensor_msgs.msg import Imu, Joy

    from fma_msgs_py.conversions import (pose_stamped, setpoint_msg, time_msg,
                                         trajectory_to_msg)
    from fma_msgs_py.records import Trajectory, TrajectoryPoint
    from fma_sim.graph import NodeGraph, spinning_node

    tmp = Path(tempfile.mkdtemp(prefix='fma_fault_campaign_'))
    launch = _launch_file(tmp, output)
    nodes = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'blind_hover_watchdog']
    sent = {k: 0 for k in KINDS}
    bad_sent = {'controller': 0, 'mocap_estimator': 0, 'radio': 0, 'watchdog': 0}
    params_accepted, params_unanswered = [], 0
    dropouts: list[float] = []
    t_wall = time.monotonic()
    with NodeGraph.from_launch_file(launch, nodes, ready_timeout=120, workdir=ROOT) as graph, \
            spinning_node('fault_campaign') as node:
        c = Campaign(node)
        deadline = time.monotonic() + 60
        while c.clock < 1.0 and time.monotonic() < deadline:
            time.sleep(0.05)
        for _ in range(40):                                   # take off
            c.pub['setpoint'].publish(setpoint_msg(c.clock, HOVER))
            c.wait_sim(0.1)
        c.wait_sim(4.0)
        takeoff_done = c.clock
        print(f'hovering at t = {takeoff_done:.1f} s; {n_faults} faults', file=sys.stderr,
              flush=True)
        for i in range(n_faults):
            kind = KINDS[i % len(KINDS)]
            sent[kind] += 1
            now = c.clock
            if kind == 'estimate_huge':
                c.pub['estimate'].publish(_odometry(1e308))
                bad_sent['controller'] += 1
            elif kind == 'estimate_nan':
                c.pub['estimate'].publish(_odometry(math.nan))
                bad_sent['controller'] += 1
            elif kind == 'pose_future':
                c.pub['pose'].publish(pose_stamped(now + 1e6, HOVER, (0, 0, 0, 1)))
                bad_sent['mocap_estimator'] += 1
            elif kind == 'setpoint_below_floor':
                c.pub['setpoint'].publish(setpoint_msg(now, (0.0, 0.0, -3.0)))
                bad_sent['controller'] += 1
            elif kind == 'setpoint_far':
                c.pub['setpoint'].publish(setpoint_msg(now, (50.0, 0.0, 1.0)))
                bad_sent['controller'] += 1
            elif kind == 'trajectory_jump':
                traj = Trajectory(start=now, points=(TrajectoryPoint(0.0, tuple(HOVER)),
                                                     TrajectoryPoint(0.02, (3.0, 0.0, 1.0))))
                c.pub['trajectory'].publish(trajectory_to_msg(traj, 'cf1'))
                bad_sent['controller'] += 1
            elif kind == 'command_no_buttons':
                c.pub['command'].publish(Joy(axes=[9.81, 0.0, 0.0, 0.0]))
                bad_sent['radio'] += 1
            elif kind == 'command_huge':
                c.pub['command'].publish(Joy(axes=[3.4e38, 0.0, 0.0, 0.0], buttons=[1, 0]))
                bad_sent['radio'] += 1
            elif kind == 'imu_future':
                m = Imu()
                m.header.stamp = time_msg(now + 1e6)
                m.linear_acceleration.z = 9.81
                c.pub['imu'].publish(m)
                bad_sent['watchdog'] += 1
            elif kind == 'flood':
                for _ in range(300):
                    c.pub['command'].publish(Joy(axes=[9.81, math.nan, 0.0, 0.0], buttons=[1, 0]))
                bad_sent['radio'] += 300
            elif kind == 'parameter':
                target, name, value = BAD_PARAMETERS[(i // len(KINDS)) % len(BAD_PARAMETERS)]
                ok = c.set_parameter(target, name, value)
                if ok is None:
                    params_unanswered += 1
                elif ok:
                    params_accepted.append(f'{target}.{name}={value!r}')
            elif kind == 'radio_dropout':
                dropouts.append(now)
                c.set_bool('radio', 'command_down', True)
                c.wait_sim(0.25)
                c.set_bool('radio', 'command_down', False)
            elif kind == 'mocap_dropout':
                c.set_strings('mocap', 'occluded', ['cf1'])
                c.wait_sim(0.1)
                c.set_strings('mocap', 'occluded', [''])
            c.wait_sim(spacing)
            if graph.proc.poll() is not None:
                print(f'graph ended after fault {i} ({kind})', file=sys.stderr)
                break
            if i % 20 == 19:
                print(f'{i + 1}/{n_faults} faults, t = {c.clock:.1f} s', file=sys.stderr,
                      flush=True)
        c.wait_sim(2.5)                       # the nodes' 1 Hz diagnostics catch up
        alive = graph.proc.poll() is None
        delivered = sorted(c.radio_commands)
        end = c.clock
        truth = [(t, p) for t, p in c.truth if takeoff_done <= t <= end]
        output_text = graph.output()
        events = list(c.events)
        counted = dict(c.counted)
    # --- figures --------------------------------------------------------------------------
    z = np.array([p[2] for _, p in truth])
    dist = np.array([np.linalg.norm(p - HOVER) for _, p in truth])
    contacts, below = 0, False
    for h in z:
        if h < 0.05 and not below:
            contacts += 1
        below = h < 0.05
    wd = yaml.safe_load((ROOT / 'config/params/failsafe_blind_hover.yaml').read_text())
    wd = (wd.get('/**/blind_hover_watchdog') or wd['blind_hover_watchdog'])['ros__parameters']
    cycle = float(wd.get('estimator.dt', 0.00125))
    timeout = float(wd.get('switching.command_timeout', 0.1))
    latencies = []
    switch_events = [e for e in events if e.source == 'blind_hover'
                     and e.kind == 'emergency_hover' and e.values.get('reason') ==
                     'command_timeout']
    onboard = [round((float(e.values['command_age_s']) - timeout) / cycle, 1)
               for e in switch_events if 'command_age_s' in e.values]
    switches = sorted(e.stamp for e in events if e.source == 'blind_hover'
                      and e.kind == 'emergency_hover')
    downs = sorted(e.stamp for e in events if e.source == 'radio' and e.kind == 'command_down'
                   and e.values.get('command_down', '').lower() == 'true')
    for t_down in downs:
        # end to end: from the stamp of the last command that got through (+ radio latency)
        after = [s for s in switches if t_down <= s <= t_down + 1.0]
        last = [t for t in delivered if after and t < after[0]]
        if after and last:
            received = last[-1] + RADIO_LATENCY
            latencies.append(round((after[0] - received - timeout) / cycle, 1))
    crashes = output_text.count('Traceback') + (0 if alive else 1)
    counted_total = {
        'controller': sum(v for k, v in counted.items() if k.startswith('controller/')),
        'mocap_estimator': sum(v for k, v in counted.items()
                               if k.startswith('mocap_estimator/')),
        'watchdog': sum(v for k, v in counted.items() if k.startswith('blind_hover/')
                        and k.endswith('refused_sample')),
    }
    lost = {k: {'sent': bad_sent[k], 'counted': counted_total.get(k),
                'uncounted': None if counted_total.get(k) is None
                else max(bad_sent[k] - counted_total[k], 0)} for k in bad_sent}
    return {
        'faults': int(sum(sent.values())), 'faults_by_kind': sent,
        'sim_s': round(end - takeoff_done, 1), 'wall_s': round(time.monotonic() - t_wall, 1),
        'node_crashes': crashes, 'graph_alive_at_end': alive,
        'unintended_floor_contacts': contacts,
        'max_distance_from_hover_m': round(float(dist.max()), 3) if dist.size else None,
        'min_height_m': round(float(z.min()), 3) if z.size else None,
        'bad_messages': lost,
        'radio_bad_commands_note': 'the radio logs refused commands (no diagnostics): '
                                   'counted = None',
        'bad_parameters_sent': sent['parameter'], 'bad_parameters_accepted': params_accepted,
        'bad_parameters_unanswered': params_unanswered,
        'radio_dropouts': len(dropouts),
        # cycles past command_timeout: onboard = by the watchdog's own clock (the age of the
        # last command it had at the switch); end_to_end = from the stamp of the last command
        # the radio delivered, so it includes how far the loaded graph's clocks lag the physics
        'watchdog_switch_latency_cycles': {
            'onboard': onboard,
            'onboard_max': max(onboard) if onboard else None,
            'end_to_end': latencies,
            'end_to_end_median': float(np.median(latencies)) if latencies else None},
        'watchdog_switches': len(switches),
        'bag': str(output),
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--faults', type=int, default=240, help='number of faults (default 240)')
    p.add_argument('--spacing', type=float, default=0.15,
                   help='sim seconds between faults (default 0.15)')
    p.add_argument('--output', type=Path, default=None,
                   help='bag directory (default out/fault_campaign-<time>)')
    p.add_argument('--domain', type=int, default=None, help='ROS_DOMAIN_ID to use')
    args = p.parse_args()
    if args.faults < 1 or not (math.isfinite(args.spacing) and args.spacing > 0):
        p.error('--faults must be >= 1 and --spacing > 0')
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if args.domain is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain)
    output = args.output or ROOT / 'out' / f'fault_campaign-{time.strftime("%Y%m%d-%H%M%S")}'
    print(json.dumps(run(args.faults, args.spacing, output), indent=1))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
