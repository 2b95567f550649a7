"""Recorder node in its own process: QoS matched to publishers, sim-time stamps, clean close."""
from __future__ import annotations

import os
import signal
import subprocess
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from fma_msgs_py.topics import CLOCK, EVENTS
from fma_msgs_py.topics import QosKind, qos_profile
from fma_sim.bag import bag_info, read_messages
from fma_sim.cli.ament import find_executable

pytestmark = pytest.mark.timeout(90)


@pytest.fixture
def ros_node():
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('recorder_test_source', context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def start_recorder(tmp_path, *params: str) -> subprocess.Popen:
    exe = find_executable('fma_sim', 'recorder').path
    args = [str(exe), '--ros-args', '-p', f'output:={tmp_path / "bag"}',
            '-p', 'discovery_period:=0.1']
    for p in params:
        args += ['-p', p]
    proc = subprocess.Popen(args, env=os.environ, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 30
    for line in proc.stdout:
        if line.strip() == 'recorder ready':
            return proc
        if time.monotonic() > deadline:
            break
    proc.kill()
    raise AssertionError('recorder did not get ready')


def stop(proc: subprocess.Popen) -> str:
    proc.send_signal(signal.SIGINT)
    try:
        out, _ = proc.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    assert proc.returncode == 0, out
    return out


def spin_until(executor, condition, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, 'condition not met'
        executor.spin_once(timeout_sec=0.02)


def test_recorder_matches_qos_and_stamps_with_sim_time(tmp_path, ros_node):
    node, executor = ros_node
    clock = node.create_publisher(Clock, CLOCK.name(), qos_profile(QosKind.CLOCK))
    pose = node.create_publisher(PoseStamped, '/mocap/cf1/pose', qos_profile(QosKind.SENSOR))
    events = node.create_publisher(DiagnosticArray, EVENTS.name(), qos_profile(QosKind.EVENTS))
    ignored = node.create_publisher(String, '/chatter_ignored', 10)
    events.publish(DiagnosticArray(status=[DiagnosticStatus(name='mission/takeoff',
                                                            hardware_id='cf1')]))
    proc = start_recorder(tmp_path, 'use_sim_time:=true', 'exclude:=ignored|rosout')
    try:
        spin_until(executor, lambda: pose.get_subscription_count() > 0
                   and clock.get_subscription_count() > 1)   # recorder's TimeSource + raw sub
        for i in range(1, 201):
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = 10 + i // 200, (i % 200) * 5_000_000
            clock.publish(msg)
            p = PoseStamped()
            p.pose.position.x = float(i)
            pose.publish(p)
            ignored.publish(String(data='x'))
            executor.spin_once(timeout_sec=0.005)
    finally:
        out = stop(proc)
    assert 'bag ' in out and '/mocap/cf1/pose' in out
    info = bag_info(tmp_path / 'bag')
    assert '/chatter_ignored' not in info.topics and '/rosout' not in info.topics
    assert info.topics['/mocap/cf1/pose'].offered_qos[0]['reliability'] == 'best_effort'
    assert info.topics['/fma/events'].offered_qos[0]['durability'] == 'transient_local'
    assert info.custom_data['fma.time_base'] == 'sim'
    data = read_messages(tmp_path / 'bag')
    # the transient-local event published before the recorder started is in the bag
    assert [m.status[0].name for _, m in data['/fma/events']] == ['mission/takeoff']
    poses = data['/mocap/cf1/pose']
    assert len(poses) >= 150                                      # best effort, local: ~all
    stamps = [t for t, _ in poses]
    assert all(10e9 <= t <= 11.1e9 for t in stamps)               # sim time, not wall time
    assert info.sim_duration_s is not None and 0.5 < info.sim_duration_s < 1.1
    assert info.real_time_factor is not None and info.real_time_factor > 0


def test_recorder_without_clock_uses_wall_time_and_topic_list(tmp_path, ros_node):
    node, executor = ros_node
    a = node.create_publisher(String, '/a', 10)
    b = node.create_publisher(String, '/b', 10)
    proc = start_recorder(tmp_path, 'topics:=[/a]', 'use_sim_time:=false')
    try:
        spin_until(executor, lambda: a.get_subscription_count() > 0)
        t0 = time.time_ns()
        for i in range(20):
            a.publish(String(data=str(i)))
            b.publish(String(data=str(i)))
            executor.spin_once(timeout_sec=0.01)
        time.sleep(0.3)
    finally:
        stop(proc)
    data = read_messages(tmp_path / 'bag')
    assert set(data) == {'/a'}
    assert [m.data for _, m in data['/a']] == [str(i) for i in range(20)]
    assert all(t >= t0 - 1e9 for t, _ in data['/a'])
    assert bag_info(tmp_path / 'bag').custom_data['fma.time_base'] == 'wall'


def test_existing_output_is_a_clear_parameter_error(tmp_path):
    (tmp_path / 'bag').mkdir()
    exe = find_executable('fma_sim', 'recorder').path
    out = subprocess.run([str(exe), '--ros-args', '-p', f'output:={tmp_path / "bag"}'],
                         env=os.environ, capture_output=True, text=True, timeout=30)
    assert out.returncode == 2
    assert 'recorder.output' in out.stderr and 'exists already' in out.stderr
    assert 'Traceback' not in out.stderr
