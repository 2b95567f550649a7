"""`fma summary` of a synthetic bag: metrics, real-time factor and the PNG."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from fma_sim.bag import BagWriter
from fma_sim.bag.types import typestore
from fma_sim.cli.summary import load_flight

T = typestore().types


def header(t: float):
    return T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](
        sec=int(t), nanosec=int(round(t % 1 * 1e9)) % 1_000_000_000), frame_id='map')


def pose(p):
    return T['geometry_msgs/msg/Pose'](position=T['geometry_msgs/msg/Point'](
        x=float(p[0]), y=float(p[1]), z=float(p[2])),
        orientation=T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0))


def odom(t, p):
    cov = np.zeros(36)
    return T['nav_msgs/msg/Odometry'](
        header=header(t), child_frame_id='cf1/base_link',
        pose=T['geometry_msgs/msg/PoseWithCovariance'](pose=pose(p), covariance=cov),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](
            twist=T['geometry_msgs/msg/Twist'](linear=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0),
                                               angular=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0)),
            covariance=cov))


def write_flight(path) -> None:
    store = typestore()
    bag = BagWriter(path)
    topics = {'/cf1/truth/odom': 'nav_msgs/msg/Odometry', '/ball1/truth/odom': 'nav_msgs/msg/Odometry',
              '/cf1/setpoint': 'geometry_msgs/msg/PoseStamped',
              '/cf1/controller/reference': 'nav_msgs/msg/Odometry',
              '/fma/events': 'diagnostic_msgs/msg/DiagnosticArray'}
    for topic, kind in topics.items():
        bag.add_topic(topic, kind)

    def put(topic, t, msg):
        bag.write(topic, int(t * 1e9), bytes(store.serialize_cdr(msg, topics[topic])))
        bag.span.add(int(t * 2e9), int(t * 1e9))              # real-time factor 0.5

    for t, kind in ((0.0, 'takeoff'), (1.0, 'hover'), (3.0, 'waypoint'), (5.0, 'land'),
                    (6.0, 'done')):
        status = T['diagnostic_msgs/msg/DiagnosticStatus'](level=0, name=f'mission/{kind}',
                                                          message='', hardware_id='cf1', values=[])
        put('/fma/events', t, T['diagnostic_msgs/msg/DiagnosticArray'](header=header(t),
                                                                      status=[status]))
    put('/cf1/setpoint', 0.5, T['geometry_msgs/msg/PoseStamped'](header=header(0.5),
                                                                pose=pose([0, 0, 1])))
    for i in range(0, 600):
        t = i * 0.01
        z = min(t, 1.0)
        truth = [0.003, -0.004, z] if 1.0 <= t < 3.0 else [0.0, 0.0, z]
        if 3.0 <= t < 5.0:
            truth = [t - 3.0, 0.01, 1.0]
            put('/cf1/controller/reference', t, odom(t, [t - 3.0, 0.0, 1.0]))
        put('/cf1/truth/odom', t, odom(t, truth))
        put('/ball1/truth/odom', t, odom(t, [5.0, 5.0, 0.0]))
    bag.close()


def test_load_flight_keeps_vehicles_and_skips_balls(tmp_path):
    write_flight(tmp_path / 'bag')
    info, series, phases = load_flight(tmp_path / 'bag')
    assert set(series) == {'cf1'}
    assert [p.kind for p in phases['cf1']] == ['takeoff', 'hover', 'waypoint', 'land', 'done']
    assert len(series['cf1'].truth_t) == 600 and series['cf1'].truth_t[100] == pytest.approx(1.0)


def test_summary_prints_metrics_and_writes_a_png(tmp_path):
    write_flight(tmp_path / 'bag')
    png = tmp_path / 'plot.png'
    out = subprocess.run([sys.executable, '-m', 'fma_sim.cli.main', 'summary',
                          str(tmp_path / 'bag'), '--png', str(png)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert 'real-time factor 0.500' in text
    assert 'vehicle cf1: flight time 6.0 s' in text
    assert 'hover     RMS     5.0 mm (x 3.0, y 4.0, z 0.0)' in text
    assert 'tracking  RMS    10.0 mm (x 0.0, y 10.0, z 0.0)' in text
    assert 'max error 10.0 mm' in text
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and png.stat().st_size > 20_000
