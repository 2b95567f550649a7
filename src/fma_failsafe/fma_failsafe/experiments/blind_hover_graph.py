"""One blind-hover run on the real node graph (arena with ``command_input: onboard``, mocap,
radio, estimator, controller, watchdog as processes): hover (v0 = 0) or fly the run-up of
:class:`~.blind_hover_scenarios.RunUp` (as in process: +x, the diagonal above 5 m/s), cut
mocap at the cut point with the mocap node's ``outage`` parameter, measure the ground-truth
speed ``hover_duration`` after the watchdog's emergency-hover entry (or at floor/net contact).

Every wait is on sim-time conditions (truth stamps, events), so a slow machine only makes the
run longer; the emergency entry measured from is the one after the cut that was followed by
the crash landing, and a run whose truth does not reach the end time says so
(``end_speed`` None, ``incomplete``) instead of reading the last sample."""
from __future__ import annotations

import math
import os
import time

import numpy as np

NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'blind_hover_watchdog']
OVERRIDES = {'arena': {'command_input': 'onboard', 'world_file': 'config/worlds/single_p4.yaml'},
             'blind_hover_watchdog': {'world_file': 'config/worlds/single_p4.yaml'}}


def graph_trial(v0: float, height: float = 2.0, timeout: float = 300.0,
                hover_duration: float = 2.0, watchdog_params: dict | None = None) -> dict:
    """``watchdog_params``: flat watchdog parameters (``group.name``) for the node, e.g. the
    experiment's ``--set`` overrides, so that both paths fly the same parameters."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    from fma_failsafe.experiments.blind_hover_scenarios import (ARENA_HALF, FLOOR_CONTACT,
                                                                RunUp, run_up)
    from fma_msgs_py import topics
    from fma_msgs_py.quaternion import rotate_xyzw
    from fma_msgs_py.conversions import (msg_to_events, seconds, setpoint_msg,
                                         trajectory_to_msg)
    from fma_sim.graph import NodeGraph, spinning_node

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    overrides = {k: dict(v) for k, v in OVERRIDES.items()}
    overrides['blind_hover_watchdog'].update(watchdog_params or {})
    if watchdog_params and 'switching.hover_duration' in watchdog_params:
        hover_duration = float(watchdog_params['switching.hover_duration'])
    if v0 > 3.0:
        overrides['controller'] = {'max_tilt_deg': 60.0}
    truth: list[tuple[float, ...]] = []        # t, x, y, z, vx, vy, vz (world)
    events: list = []
    status: dict[str, str] = {}
    delays: dict[str, float] = {}             # update count -> its delay on arrival (s)

    def on_status(values: dict[str, str]) -> None:
        status.update(values)
        if values.get('updates', '0') != '0':
            delays[values['updates']] = float(values.get('last_update_delay', 'nan'))
    with (NodeGraph(NODES, overrides=overrides) as graph,
          spinning_node('blind_hover_experiment') as node):
        def on_truth(m) -> None:
            q = m.pose.pose.orientation
            v = rotate_xyzw(np.array([q.x, q.y, q.z, q.w]), np.array(
                [m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z]))
            p = m.pose.pose.position
            truth.append((seconds(m.header.stamp), p.x, p.y, p.z, *v))
        node.create_subscription(topics.message_class(topics.TRUTH_ODOM.msg_type),
                                 '/cf1/truth/odom', on_truth,
                                 topics.qos_profile(topics.TRUTH_ODOM.qos))
        node.create_subscription(topics.message_class(topics.EVENTS.msg_type), '/fma/events',
                                 lambda m: events.extend(msg_to_events(m)),
                                 topics.qos_profile(topics.EVENTS.qos))
        node.create_subscription(
            topics.message_class(topics.FAILSAFE_STATE.msg_type), '/cf1/failsafe/state',
            lambda m: on_status({v.key: v.value for v in m.status[0].values}),
            topics.qos_profile(topics.FAILSAFE_STATE.qos))
        sp = node.create_publisher(topics.message_class(topics.SETPOINT.msg_type),
                                   '/cf1/setpoint', topics.qos_profile(topics.SETPOINT.qos))
        tp = node.create_publisher(topics.message_class(topics.TRAJECTORY.msg_type),
                                   '/cf1/trajectory', topics.qos_profile(topics.TRAJECTORY.qos))
        client = node.create_client(SetParameters, '/mocap/set_parameters')
        deadline = time.monotonic() + timeout
        geo = RunUp.for_speed(v0)
        cut = math.nan

        def blind_events(*kinds: str) -> list:
            return [e for e in list(events) if e.source == 'blind_hover' and e.kind in kinds
                    and e.stamp >= cut]
        settled_at = None
        while time.monotonic() < deadline:
            sp.publish(setpoint_msg(0.0, [*geo.start, height]))
            time.sleep(0.2)
            if not truth:
                continue
            t, x, y, z = truth[-1][:4]
            near = abs(z - height) < 0.05 and math.hypot(x - geo.start[0],
                                                         y - geo.start[1]) < 0.05
            settled_at = (settled_at or t) if near else None
            if settled_at is not None and t - settled_at > 1.0 and t > 6.0:
                break
        if v0 > 0:
            tp.publish(trajectory_to_msg(run_up(geo.start, height, v0, geo.accel,
                                                truth[-1][0] + 0.2,
                                                heading_deg=geo.heading_deg), 'cf1'))
            while time.monotonic() < deadline and geo.along(truth[-1][1:3]) < \
                    geo.cut_distance:
                time.sleep(0.001)
        cut = truth[-1][0]
        client.wait_for_service(timeout_sec=10.0)
        client.call_async(SetParameters.Request(parameters=[Parameter(
            name='outage', value=ParameterValue(type=ParameterType.PARAMETER_BOOL,
                                                bool_value=True))]))
        # until the landing is over (or the vehicle is down) and the truth covers the
        # emergency hover plus a margin, in sim time
        while time.monotonic() < deadline:
            landed = blind_events('idle', 'motors_off')
            hover = blind_events('emergency_hover')
            if landed and hover and truth[-1][0] > hover[-1].stamp + hover_duration + 0.5:
                break
            time.sleep(0.1)
        died = 'died' in graph.output()
    arr = np.array(truth)
    modes = [(round(e.stamp, 4), e.kind, e.values.get('reason', '')) for e in events
             if e.source == 'blind_hover']
    out = {'v0': v0, 'cut_time': cut, 'run_up': geo.describe(), 'modes': modes,
           'node_died': died, 'watchdog_status': status,
           'timed_out': time.monotonic() >= deadline}
    d = np.array([v for v in delays.values() if math.isfinite(v)])
    if d.size:
        out['update_delay_s'] = {'min': round(float(d.min()), 4), 'mean': round(float(d.mean()), 4),
                                 'max': round(float(d.max()), 4), 'n': int(d.size)}
    return out | measure(arr, cut, modes, hover_duration, FLOOR_CONTACT, ARENA_HALF)


def measure(arr: np.ndarray, cut: float, modes: list[tuple], hover_duration: float,
            floor_contact: float, arena_half: float) -> dict:
    """Speed at the cut and ``hover_duration`` after the emergency entry (rows t, x, y, z, vx,
    vy, vz), or just before floor/net contact, as in :func:`.speed_trial`."""
    out: dict = {}
    if len(arr) == 0 or not math.isfinite(cut):
        return out | {'end_speed': None, 'incomplete': 'no truth or no cut'}
    i_cut = min(int(np.searchsorted(arr[:, 0], cut)), len(arr) - 1)
    at_cut = float(np.linalg.norm(arr[i_cut, 4:]))
    out['speed_at_cut'] = round(at_cut, 3)
    # the entry that lasted: the last emergency_hover after the cut before the crash landing
    landing = next((t for t, k, *_ in modes if k == 'crash_landing' and t >= cut), math.inf)
    entries = [t for t, k, *_ in modes if k == 'emergency_hover' and cut <= t <= landing]
    after = arr[:, 0] > cut
    out['min_height_after_cut'] = round(float(arr[after, 3].min()), 3) if after.any() else None
    if not entries:
        return out | {'end_speed': None, 'incomplete': 'no emergency hover after the cut'}
    start = entries[-1]
    end_t, ended_by = start + hover_duration, 'hover_duration'
    floor = np.nonzero(after & (arr[:, 3] < floor_contact))[0]
    net = np.nonzero(after & (np.maximum(np.abs(arr[:, 1]), np.abs(arr[:, 2]))
                              > arena_half - 0.25))[0]
    if floor.size and arr[floor[0], 0] < end_t:
        end_t, ended_by = arr[floor[0], 0] - 0.01, 'floor_contact'
    if net.size and arr[net[0], 0] < end_t:
        end_t, ended_by = arr[net[0], 0] - 0.01, 'net_contact'
    if arr[-1, 0] < end_t:
        return out | {'end_speed': None, 'emergency_start': start,
                      'incomplete': f'truth ends at {arr[-1, 0]:.3f} s, before {end_t:.3f} s'}
    i = int(np.searchsorted(arr[:, 0], end_t))
    end = float(np.linalg.norm(arr[i, 4:]))
    return out | {'emergency_start': start, 'end_time': float(arr[i, 0]),
                  'end_speed': round(end, 3), 'ended_by': ended_by,
                  'end_position': [round(float(c), 3) for c in arr[i, 1:4]],
                  'kinetic_energy_reduction':
                      round(1.0 - (end / at_cut) ** 2, 3) if at_cut > 0.5 else None}
