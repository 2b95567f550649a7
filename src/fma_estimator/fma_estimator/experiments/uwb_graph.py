"""The UWB hover on the real node graph (``config/launch/uwb_hover.yaml``: arena, radio, uwb,
uwb_ekf, controller as processes, no mocap): take off to 1 m, hover ``duration`` s of sim
time, estimate error against the arena's truth (matched by stamp). Every wait is on sim time,
so a slow machine only makes the run longer."""
from __future__ import annotations

import os
import threading
import time

import numpy as np

NODES = ['arena', 'radio', 'uwb', 'uwb_ekf', 'controller']
LAUNCH = 'config/launch/uwb_hover.yaml'


def graph_hover(duration: float = 60.0, settle: float = 5.0, height: float = 1.0, timeout: float = 900.0,
                progress=print) -> tuple[dict, dict]:
    from fma_msgs_py import topics
    from fma_msgs_py.conversions import odometry_to_state, setpoint_msg
    from fma_sim.graph import NodeGraph, spinning_node

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    truth, est = [], []
    lock = threading.Lock()
    target = np.array([0.0, 0.0, height])
    with (NodeGraph.from_launch_file(LAUNCH, NODES) as graph,
          spinning_node('uwb_experiment_probe') as node):
        def keep(store):
            def cb(msg):
                s = odometry_to_state(msg)
                with lock:
                    store.append((s.stamp, *s.position, *s.velocity, *s.quaternion))
            return cb
        topics.create_subscription(node, topics.TRUTH_ODOM, keep(truth), body='cf1')
        topics.create_subscription(node, topics.UWB_ESTIMATE, keep(est), vehicle='cf1')
        sp = topics.create_publisher(node, topics.SETPOINT, vehicle='cf1')
        deadline = time.monotonic() + timeout

        def last_t() -> float:
            with lock:
                return truth[-1][0] if truth else -1.0
        while time.monotonic() < deadline:
            with lock:
                up = bool(truth) and truth[-1][3] > 0.5 * height
            if up:
                break
            sp.publish(setpoint_msg(0.0, target))
            time.sleep(0.5)
        t0 = last_t() + settle
        next_report = t0
        while time.monotonic() < deadline and last_t() < t0 + duration:
            if last_t() >= next_report:
                progress(f'  graph hover: sim {max(last_t() - t0, 0.0):.0f} / {duration:g} s')
                next_report += 10.0
            time.sleep(0.5)
        log = graph.output()
    T, E = np.array(truth), np.array(est)
    mt = (T[:, 0] >= t0) & (T[:, 0] <= t0 + duration)
    me = (E[:, 0] >= t0) & (E[:, 0] <= t0 + duration)
    T, E = T[mt], E[me]
    err = E[:, 1:4] - np.column_stack([np.interp(E[:, 0], T[:, 0], T[:, i]) for i in (1, 2, 3)])
    track = T[:, 1:4] - target
    out = {'duration_s': round(float(T[-1, 0] - T[0, 0]), 2) if len(T) else 0.0,
           'truth_samples': int(len(T)), 'estimate_samples': int(len(E)),
           'mean_mm': np.round(err.mean(axis=0) * 1e3, 1).tolist(),
           'std_mm': np.round(err.std(axis=0) * 1e3, 1).tolist(),
           'tracking_rms_mm': round(float(np.sqrt((track ** 2).sum(axis=1).mean())) * 1e3, 1),
           'complete': bool(len(T) and T[-1, 0] >= t0 + duration - 0.1),
           'node_warnings': sum(1 for line in log.splitlines() if '[WARN]' in line)}
    out['meets_goal'] = bool(out['complete'] and max(out['std_mm'][:2]) <= 36.0)
    trace = {'t': E[:, 0], 'x': np.interp(E[:, 0], T[:, 0], T[:, 1]), 'y': np.interp(E[:, 0], T[:, 0], T[:, 2]),
             'z': np.interp(E[:, 0], T[:, 0], T[:, 3]), 'ex': E[:, 1], 'ey': E[:, 2], 'ez': E[:, 3]}
    return out, trace
