"""One blind-hover run on the real node graph (arena with ``command_input: onboard``, mocap,
radio, estimator, controller, watchdog as processes): hover (v0 = 0) or fly along +x at v0,
cut mocap at x = 0 with the mocap node's ``outage`` parameter, measure the ground-truth speed
2 s after the watchdog's emergency-hover event."""
from __future__ import annotations

import math
import os
import threading
import time

import numpy as np

NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'blind_hover_watchdog']
OVERRIDES = {'arena': {'command_input': 'onboard', 'world_file': 'config/worlds/single_p4.yaml'},
             'blind_hover_watchdog': {'world_file': 'config/worlds/single_p4.yaml'}}


def graph_trial(v0: float, height: float = 2.0, timeout: float = 120.0) -> dict:
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from fma_failsafe.experiments.blind_hover_scenarios import run_up, run_up_distance
    from fma_msgs_py import topics
    from fma_msgs_py.quaternion import rotate_xyzw
    from fma_msgs_py.conversions import (msg_to_events, seconds, setpoint_msg,
                                         trajectory_to_msg)
    from fma_sim.graph import NodeGraph

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    overrides = dict(OVERRIDES)
    if v0 > 3.0:
        overrides['controller'] = {'max_tilt_deg': 60.0}
    truth: list[tuple[float, float, float, float, float, float]] = []
    events: list = []
    status: dict[str, str] = {}
    with NodeGraph(NODES, overrides=overrides) as graph:
        ctx = rclpy.Context()
        rclpy.init(context=ctx)
        node = Node('blind_hover_experiment', context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        stop = threading.Event()
        spin = threading.Thread(target=lambda: [ex.spin_once(timeout_sec=0.05)
                                                for _ in iter(stop.is_set, True)], daemon=True)

        def on_truth(m) -> None:
            q = m.pose.pose.orientation
            v = rotate_xyzw(np.array([q.x, q.y, q.z, q.w]), np.array(
                [m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z]))
            p = m.pose.pose.position
            truth.append((seconds(m.header.stamp), p.x, p.z, *v))
        node.create_subscription(topics.message_class(topics.TRUTH_ODOM.msg_type),
                                 '/cf1/truth/odom', on_truth,
                                 topics.qos_profile(topics.TRUTH_ODOM.qos))
        node.create_subscription(topics.message_class(topics.EVENTS.msg_type), '/fma/events',
                                 lambda m: events.extend(msg_to_events(m)),
                                 topics.qos_profile(topics.EVENTS.qos))
        node.create_subscription(
            topics.message_class(topics.FAILSAFE_STATE.msg_type), '/cf1/failsafe/state',
            lambda m: status.update({v.key: v.value for v in m.status[0].values}),
            topics.qos_profile(topics.FAILSAFE_STATE.qos))
        sp = node.create_publisher(topics.message_class(topics.SETPOINT.msg_type),
                                   '/cf1/setpoint', topics.qos_profile(topics.SETPOINT.qos))
        tp = node.create_publisher(topics.message_class(topics.TRAJECTORY.msg_type),
                                   '/cf1/trajectory', topics.qos_profile(topics.TRAJECTORY.qos))
        client = node.create_client(SetParameters, '/mocap/set_parameters')
        spin.start()
        deadline = time.monotonic() + timeout
        accel = 12.0 if v0 > 5.0 else 5.0
        x_start = 0.0 if v0 <= 0 else max(-(run_up_distance(v0, accel) + 0.6 + 0.15 * v0), -4.6)
        try:
            while time.monotonic() < deadline:
                sp.publish(setpoint_msg(0.0, [x_start, 0.0, height]))
                time.sleep(0.5)
                if truth and abs(truth[-1][2] - height) < 0.05 and truth[-1][0] > 6.0:
                    break
            if v0 > 0:
                tp.publish(trajectory_to_msg(run_up(x_start, height, v0, accel, truth[-1][0] + 0.2),
                                             'cf1'))
                while time.monotonic() < deadline and truth[-1][1] < 0.0:
                    time.sleep(0.001)
            cut = truth[-1][0]
            client.wait_for_service(timeout_sec=10.0)
            client.call_async(SetParameters.Request(parameters=[Parameter(
                name='outage', value=ParameterValue(type=ParameterType.PARAMETER_BOOL,
                                                    bool_value=True))]))
            while time.monotonic() < deadline and not any(
                    e.source == 'blind_hover' and e.kind in ('idle', 'motors_off') for e in events):
                time.sleep(0.1)
            time.sleep(0.5)
        finally:
            stop.set()
            spin.join(timeout=2.0)
            ex.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=ctx)
        died = 'died' in graph.output()
    arr = np.array(truth)
    modes = [(round(e.stamp, 4), e.kind) for e in events if e.source == 'blind_hover']
    start = next((t for t, k in modes if k == 'emergency_hover'), None)
    out = {'v0': v0, 'cut_time': cut, 'modes': modes, 'node_died': died,
           'watchdog_status': status}
    i_cut = int(np.searchsorted(arr[:, 0], cut))
    out['speed_at_cut'] = round(float(np.linalg.norm(arr[min(i_cut, len(arr) - 1), 3:])), 3)
    if start is not None:
        i = min(int(np.searchsorted(arr[:, 0], start + 2.0)), len(arr) - 1)
        out['end_speed'] = round(float(np.linalg.norm(arr[i, 3:])), 3)
        out['end_time'] = float(arr[i, 0])
    out['min_height_after_cut'] = round(float(arr[i_cut:, 2].min()), 3) if len(arr) else math.nan
    return out
