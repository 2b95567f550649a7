"""Simulation speed and live-graph latency. Prints one JSON object.

* ``core``: the arena in one process with full sensors, headless and as fast as possible:
  MuJoCo physics + firmware + IMU model (800 Hz), ground truth, rotor state and the mocap
  model (200 Hz); the tracking controller (50 Hz) hovers the vehicle on the truth.
  ``core_with_messages``: the same plus building every ROS message the arena node publishes
  (Imu at 800 Hz, Odometry and JointState at 200 Hz). ``core_closed_loop_with_filter``: the
  same, but the controller flies on the offboard mocap filter fed by the mocap model.
* ``arena_node``: the arena node over DDS with ``rate <= 0`` (as fast as it can) and the
  mocap node consuming its ground truth; sim-time advance per wall second seen on /clock.
* ``live_graph``: arena (real time), mocap, radio, estimator, controller as separate
  processes; from the wall-clock arrival of each mocap pose to the estimate with the same
  stamp, and to the next command leaving the controller (age of the newest mocap data in a
  command; the controller runs on its own 50 Hz timer).

Usage: python bench/sim_speed.py [--seconds 20] [--graph-seconds 15] [--skip-graph]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from fma_sim.campaign.worker_domains import own_domain

ROOT = Path(__file__).resolve().parent.parent


def bench_core(sim_seconds: float, messages: bool, offboard_filter: bool) -> dict:
    """Run the arena in one process; ``messages``: also build every message the arena node
    publishes; ``offboard_filter``: the controller flies on the mocap filter, not the truth."""
    from fma_estimator.core.mocap_filter import MocapFilter
    from fma_msgs_py.config import load_world
    from fma_msgs_py.conversions import imu_to_msg, rotors_to_msg, state_to_odometry
    from fma_msgs_py.records import RadioCommand
    from fma_planner.core.flight_manager import FlightManager
    from fma_sim.core.mocap_model import MocapModel, MocapSettings
    from fma_sim.core.simulation import ArenaSimulation

    sim = ArenaSimulation(load_world(ROOT / 'config/worlds/single.yaml'), seed=0)
    mocap = MocapModel(MocapSettings(), np.random.default_rng(1))
    filt = MocapFilter()
    flight = FlightManager()
    target = np.array([0.0, 0.0, 1.0])
    steps = int(round(sim_seconds / sim.dt))
    errors = []
    start = time.perf_counter()
    for k in range(1, steps + 1):
        sim.step(1)
        t = sim.time
        imu = sim.imu('cf1')
        if messages:
            imu_to_msg(imu, 'cf1')
        if k % 4 == 0:                                  # 200 Hz truth + mocap
            truth = sim.truth('cf1')
            rotors = sim.rotors('cf1')
            if messages:
                state_to_odometry(truth, 'cf1')
                rotors_to_msg(rotors, 'cf1')
            mocap.capture('cf1', t, truth.position, truth.quaternion)
            if not offboard_filter:
                flight.set_estimate(t, truth.position, truth.velocity, truth.quaternion)
            if t > 3.0:
                errors.append(truth.position - target)
        for sample in mocap.due(t):
            if not offboard_filter:
                continue
            _, est = filt.update(sample.stamp, sample.position, sample.quaternion)
            if est is not None:
                flight.set_estimate(t, est.position, est.velocity, est.quaternion)
        if k % 16 == 0:                                 # 50 Hz controller
            if k == 16:
                flight.set_setpoint(t, target, 0.0)
            cmd = flight.step(t)
            sim.send_command('cf1', RadioCommand(stamp=t, thrust=cmd.thrust, rates=cmd.rates,
                                                 armed=cmd.armed))
    wall = time.perf_counter() - start
    err = np.array(errors)
    return {'sim_seconds': round(sim.time, 3), 'wall_seconds': round(wall, 3),
            'real_time_factor': round(sim.time / wall, 2),
            'steps_per_second': round(steps / wall),
            'hover_position_rms_m': round(float(np.sqrt((err ** 2).sum(axis=1).mean())), 5)}


def _probe(name: str):
    import rclpy
    from rclpy.node import Node
    rclpy.init()
    return rclpy, Node(name)


def bench_arena_node(wall_seconds: float) -> dict:
    from fma_sim.graph import NodeGraph
    from rosgraph_msgs.msg import Clock

    from fma_msgs_py import topics
    from fma_msgs_py.conversions import seconds
    with NodeGraph(['arena', 'mocap'], overrides={'arena': {'rate': 0.0}}, workdir=ROOT):
        rclpy, node = _probe('bench_clock_probe')
        samples = []
        node.create_subscription(Clock, '/clock',
                                 lambda m: samples.append((time.monotonic(), seconds(m.clock))),
                                 topics.qos_profile(topics.CLOCK.qos))
        end = time.monotonic() + wall_seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        node.destroy_node()
        rclpy.try_shutdown()
    samples = [s for s in samples if s[1] > 0.5]      # once the physics runs (start_delay)
    if len(samples) < 2:
        return {'error': 'no /clock received'}
    (w0, s0), (w1, s1) = samples[0], samples[-1]
    return {'wall_seconds': round(w1 - w0, 2), 'sim_seconds': round(s1 - s0, 2),
            'real_time_factor': round((s1 - s0) / (w1 - w0), 2)}


def bench_live_graph(wall_seconds: float) -> dict:
    from geometry_msgs.msg import PoseStamped
    from fma_sim.graph import NodeGraph
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Joy

    from fma_msgs_py import topics
    from fma_msgs_py.conversions import seconds, setpoint_msg
    nodes = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller']
    with NodeGraph(nodes, workdir=ROOT):
        rclpy, node = _probe('bench_latency_probe')
        pose_arrival: dict[float, float] = {}
        est_delay, cmd_age = [], []
        last_pose = [None]

        def on_pose(m: PoseStamped) -> None:
            now = time.monotonic()
            pose_arrival[seconds(m.header.stamp)] = now
            last_pose[0] = now

        def on_estimate(m: Odometry) -> None:
            t = pose_arrival.get(seconds(m.header.stamp))
            if t is not None:
                est_delay.append(time.monotonic() - t)

        def on_command(m: Joy) -> None:
            if last_pose[0] is not None and m.buttons and m.buttons[0]:
                cmd_age.append(time.monotonic() - last_pose[0])

        sensor = topics.qos_profile(topics.QosKind.SENSOR)
        node.create_subscription(PoseStamped, '/mocap/cf1/pose', on_pose, sensor)
        node.create_subscription(Odometry, '/cf1/estimate/odom', on_estimate, sensor)
        node.create_subscription(Joy, '/cf1/cmd', on_command,
                                 topics.qos_profile(topics.COMMAND.qos))
        setpoints = node.create_publisher(PoseStamped, '/cf1/setpoint',
                                          topics.qos_profile(topics.SETPOINT.qos))
        end = time.monotonic() + wall_seconds
        next_sp = 0.0
        while time.monotonic() < end:
            if time.monotonic() > next_sp:               # the vehicle flies: commands flow
                setpoints.publish(setpoint_msg(0.0, [0.0, 0.0, 1.0]))
                next_sp = time.monotonic() + 1.0
            rclpy.spin_once(node, timeout_sec=0.01)
        node.destroy_node()
        rclpy.try_shutdown()

    def stats(values: list[float]) -> dict:
        if not values:
            return {'samples': 0}
        ms = np.array(values) * 1e3
        return {'samples': len(ms), 'median_ms': round(float(np.median(ms)), 3),
                'p99_ms': round(float(np.percentile(ms, 99)), 3)}
    return {'mocap_to_estimate': stats(est_delay), 'mocap_to_command': stats(cmd_age)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=20.0, help='sim seconds for the core')
    parser.add_argument('--graph-seconds', type=float, default=15.0,
                        help='wall seconds for each node-graph measurement')
    parser.add_argument('--skip-graph', action='store_true', help='core only (no DDS)')
    args = parser.parse_args()
    own_domain()
    os.environ['PATH'] = f'{Path(sys.executable).parent}{os.pathsep}{os.environ["PATH"]}'
    os.environ.setdefault('AMENT_PREFIX_PATH', str(Path(sys.executable).parent.parent))
    result = {'benchmark': 'sim_speed', 'vehicles': 1, 'physics_rate_hz': 800}
    print('core ...', file=sys.stderr, flush=True)
    result['core'] = bench_core(args.seconds, messages=False, offboard_filter=False)
    print('core + message encoding ...', file=sys.stderr, flush=True)
    result['core_with_messages'] = bench_core(args.seconds, messages=True, offboard_filter=False)
    print('core + messages + offboard mocap filter ...', file=sys.stderr, flush=True)
    result['core_closed_loop_with_filter'] = bench_core(args.seconds, messages=True,
                                                        offboard_filter=True)
    if not args.skip_graph:
        print('arena node over DDS ...', file=sys.stderr, flush=True)
        result['arena_node'] = bench_arena_node(args.graph_seconds)
        print('live graph latency ...', file=sys.stderr, flush=True)
        result['live_graph'] = bench_live_graph(args.graph_seconds)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
