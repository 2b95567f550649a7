"""Acceptance (issue 6): the vehicle hovers on the UWB + IMU estimate alone, every node a
process (arena, radio, uwb, uwb_ekf, controller; no mocap), a UWB outage set while flying
makes the estimate's covariance grow, and the estimator survives bad
input (NaN / negative range, unknown anchor, malformed frame, NaN IMU, IMU gap) with a log
line and a diagnostic."""
from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import Imu, Range

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, odometry_to_state, setpoint_msg, time_msg
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = pytest.mark.integration
NODES = ['arena', 'radio', 'uwb', 'uwb_ekf', 'controller']
TARGET = np.array([0.0, 0.0, 1.0])


def _states(probe: Probe, topic: str) -> list:
    return [odometry_to_state(m) for m in probe.messages(topic)]


def test_closed_loop_hover_on_uwb_estimate(repo_root):
    with NodeGraph.from_launch_file('config/launch/uwb_hover.yaml', NODES, workdir=repo_root) as graph:
        probe = Probe('uwb_hover_probe')
        try:
            truth = probe.record(topics.TRUTH_ODOM, body='cf1')
            est = probe.record(topics.UWB_ESTIMATE, vehicle='cf1')
            mocap = probe.record(topics.MOCAP_POSE, vehicle='cf1')
            setpoint = probe.publisher(topics.SETPOINT, vehicle='cf1')
            probe.wait_for(lambda: len(probe.messages(est)) > 20, 30, 'UWB estimates')

            def airborne() -> bool:
                setpoint.publish(setpoint_msg(0.0, TARGET))
                s = _states(probe, truth)
                return bool(s) and s[-1].position[2] > 0.5
            probe.wait_for(airborne, 30, 'take-off on the UWB estimate', poll=0.5)
            t0 = _states(probe, truth)[-1].stamp + 4.0              # settle
            probe.wait_for(lambda: _states(probe, truth)[-1].stamp > t0 + 10.0, 90, '10 s of hover')
            T = [s for s in _states(probe, truth) if t0 <= s.stamp <= t0 + 10.0]
            E = [s for s in _states(probe, est) if t0 <= s.stamp <= t0 + 10.0]
            t_truth = np.array([s.stamp for s in T])
            p_truth = np.array([s.position for s in T])
            t_est = np.array([s.stamp for s in E])
            p_est = np.array([s.position for s in E])
            err = p_est - np.column_stack([np.interp(t_est, t_truth, p_truth[:, i]) for i in range(3)])
            track = p_truth - TARGET
            print(f'UWB hover: {len(E)} estimates, {len(T)} truth; estimate error mean '
                  f'{np.round(err.mean(axis=0) * 1e3, 1)} mm, std {np.round(err.std(axis=0) * 1e3, 1)} mm; '
                  f'tracking RMS {np.sqrt((track ** 2).sum(axis=1).mean()) * 1e3:.1f} mm')
            assert len(E) > 600 and len(T) > 600          # 200 Hz best effort: a busy probe drops some
            assert (err.std(axis=0)[:2] <= 0.036).all()                   # P6 hover: 36 mm
            assert (np.abs(err.mean(axis=0)) <= 0.05).all()
            assert np.sqrt((track ** 2).sum(axis=1).mean()) <= 0.10
            assert not probe.messages(mocap)                               # no mocap at all

            # a UWB outage set while flying: announced, the estimate goes on with growing sigma
            events = probe.record(topics.EVENTS)
            reply = probe.call(SetParameters, '/uwb/set_parameters', SetParameters.Request(parameters=[
                Parameter(name='outage', value=ParameterValue(type=ParameterType.PARAMETER_BOOL,
                                                              bool_value=True))]))
            assert reply.results[0].successful
            t_cut = _states(probe, est)[-1].stamp
            probe.wait_for(lambda: _states(probe, est)[-1].stamp > t_cut + 1.0, 30, '1 s of outage')
            probe.wait_for(lambda: any(e.kind == 'outage' for m in probe.messages(events)
                                       for e in msg_to_events(m)), 10, 'the outage event')
            sigma = [s.pose_covariance[0, 0] ** 0.5 for s in _states(probe, est) if s.stamp > t_cut]
            assert sigma[-1] > 3.0 * sigma[0], (sigma[0], sigma[-1])
        finally:
            probe.close()
        assert 'Traceback' not in graph.output()


def _imu(t: float, gyro=(0.0, 0.0, 0.0), accel=(0.0, 0.0, 9.81)) -> Imu:
    m = Imu()
    m.header.stamp = time_msg(t)
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = gyro
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = accel
    return m


def _range(t: float, frame: str, value: float) -> Range:
    m = Range()
    m.header.stamp = time_msg(t)
    m.header.frame_id = frame
    m.range = value
    m.variance = 0.025 ** 2
    return m


def test_bad_input_is_rejected_and_the_filter_keeps_running(repo_root, tmp_path):
    launch = tmp_path / 'uwb_ekf_only.yaml'
    launch.write_text(yaml.safe_dump({
        'params': [str(repo_root / 'config/params/uwb.yaml')],
        'nodes': [{'package': 'fma_estimator', 'executable': 'uwb_ekf',
                   'args': ['-p', 'uwb_ekf:anchors_file:=config/uwb/p6_default.yaml',
                            '-p', 'uwb_ekf:use_sim_time:=false',
                            '-p', 'uwb_ekf:initial_position:=[0.0, 0.0, 1.0]']}]}))
    with NodeGraph.from_launch_file(launch, ['uwb_ekf'], workdir=repo_root) as graph:
        probe = Probe('uwb_bad_input_probe')
        try:
            est = probe.record(topics.UWB_ESTIMATE, vehicle='cf1')
            diag = probe.record(topics.DIAGNOSTICS)
            imu = probe.publisher(topics.IMU, vehicle='cf1')
            ranges = probe.publisher(topics.UWB_RANGE, vehicle='cf1')
            time.sleep(2.0)                                           # discovery
            t = 0.0
            true_range = math.dist((0.0, 0.0, 1.0), (-4.0, -3.0, 0.0))

            def feed(n: int, bad=None) -> None:
                nonlocal t
                for k in range(n):
                    t += 1.0 / 800.0
                    imu.publish(_imu(t))
                    if k % 4 == 0:
                        ranges.publish(_range(t, 'uwb/anchor0', true_range))
                    if bad is not None and k == n // 2:
                        bad(t)
                    time.sleep(0.0005)
            feed(400)
            bad_msgs = [lambda s: ranges.publish(_range(s, 'uwb/anchor0', float('nan'))),
                        lambda s: ranges.publish(_range(s, 'uwb/anchor0', -1.0)),
                        lambda s: ranges.publish(_range(s, 'uwb/anchor42', 3.0)),
                        lambda s: ranges.publish(_range(s, 'sonar', 3.0)),
                        lambda s: imu.publish(_imu(s + 0.0001, gyro=(float('nan'), 0.0, 0.0)))]
            for bad in bad_msgs:
                feed(200, bad)
            t += 0.3                                                  # IMU gap of 300 ms
            feed(400)

            def last_diag() -> dict:
                for m in reversed(probe.messages(diag)):
                    for s in m.status:
                        if s.name.startswith('uwb_ekf'):
                            return {kv.key: kv.value for kv in s.values} | {'_level': s.level[0]}
                return {}
            probe.wait_for(lambda: int(last_diag().get('imu_gaps', 0)) >= 1, 10, 'the IMU-gap diagnostic')
            d = last_diag()
            print('diagnostic:', d)
            assert d['range_nan'] == '1' and d['range_negative'] == '1'
            assert d['range_unknown_anchor'] == '2' and d['imu_rejected'] == '1'
            assert d['_level'] == 1
            out = graph.output()
            for text in ('not finite', 'outside', 'unknown anchor id 42', "'sonar'", 'IMU gap'):
                assert text in out, text
            last = odometry_to_state(probe.messages(est)[-1])
            assert last.stamp == pytest.approx(t, abs=0.01)              # still publishing after all of it
            assert np.linalg.norm(last.position - np.array([0.0, 0.0, 1.0])) < 0.5
        finally:
            probe.close()
        assert 'Traceback' not in graph.output()


def _run_to_exit(exe: str, *args: str, cwd) -> subprocess.CompletedProcess:
    lib = Path(sys.executable).parent.parent / 'lib'
    return subprocess.run([str(lib / exe), '--ros-args', *args], cwd=cwd, capture_output=True,
                          text=True, timeout=30)


def test_bad_uwb_configuration_is_refused_with_the_reason(repo_root, tmp_path):
    layout = tmp_path / 'anchors.yaml'
    layout.write_text('anchors:\n  - {id: 0, position: [0, 0, 0]}\n  - {id: 0, position: [1, 0, 0]}\n')
    cases = [
        ('fma_sim/uwb', ['-p', f'anchors_file:={layout}'], 'duplicate id 0'),
        ('fma_sim/uwb', ['-p', "anchor_dropout:=['9:0.5']"], 'unknown anchor id 9'),
        ('fma_estimator/uwb_ekf', ['-p', 'reset_mode:=sometimes'], 'unknown reset_mode'),
        ('fma_estimator/uwb_ekf', ['-p', 'gyro_var:=[0.01, 0.01]'], 'gyro_var'),
        ('fma_planner/controller', ['-p', 'estimate_source:=gps'], "'gps' is not 'mocap' or 'uwb'"),
    ]
    for exe, args, text in cases:
        out = _run_to_exit(exe, *args, cwd=repo_root)
        assert out.returncode == 2, (exe, args, out.stderr[-500:])
        assert text in out.stderr and 'Traceback' not in out.stderr, (exe, out.stderr[-500:])
