"""Unit tests of fma_msgs_py: config validation, quaternion order, message conversions."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Joy

from fma_msgs_py import conversions as cv
from fma_msgs_py import topics
from fma_msgs_py.config import ConfigError, load_vehicle_model, load_world
from fma_msgs_py.quaternion import mujoco_from_ros, ros_from_mujoco
from fma_msgs_py.records import BodyState, RadioCommand, Trajectory, TrajectoryPoint

ROOT = Path(__file__).resolve().parents[2]


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_shipped_configs_load():
    model = load_vehicle_model(ROOT / 'config/vehicles/hummingbird.yaml')
    assert model.mass == 0.5 and model.arm_length == 0.17
    assert load_world(ROOT / 'config/worlds/pair.yaml').vehicle_names == ['cf1', 'cf2']


def test_malformed_yaml_names_file_and_line(tmp_path):
    path = _write(tmp_path, 'w.yaml', 'arena:\n  size: [10, 10\nvehicles: []\n')
    with pytest.raises(ConfigError, match=r'w\.yaml:\d+:\d+: YAML syntax error'):
        load_world(path)


def test_unknown_key_suggests_the_right_one(tmp_path):
    text = (ROOT / 'config/vehicles/hummingbird.yaml').read_text().replace('mass:', 'mas:')
    path = _write(tmp_path, 'vehicles/bad.yaml', text)
    with pytest.raises(ConfigError, match=r"mas: unknown key \(did you mean 'mass'\?\)|mass: "
                                          r"missing"):
        load_vehicle_model(path)


def test_bad_values_are_named(tmp_path):
    base = (ROOT / 'config/vehicles/hummingbird.yaml').read_text()
    path = _write(tmp_path, 'vehicles/neg.yaml', base.replace('mass: 0.50', 'mass: -0.5'))
    with pytest.raises(ConfigError, match=r'neg\.yaml: mass: must be > 0, got -0.5'):
        load_vehicle_model(path)
    path = _write(tmp_path, 'vehicles/weak.yaml', base.replace('thrust_max: 3.8', 'thrust_max: 1.0'))
    with pytest.raises(ConfigError, match='cannot lift'):
        load_vehicle_model(path)


def test_unknown_vehicle_model_and_name(tmp_path):
    _write(tmp_path, 'vehicles/hummingbird.yaml',
           (ROOT / 'config/vehicles/hummingbird.yaml').read_text())
    path = _write(tmp_path, 'w.yaml', 'vehicles:\n  - {name: cf1, model: nosuch}\n')
    with pytest.raises(ConfigError, match=r"vehicles\[0\]\.model: unknown vehicle model "
                                          r"'nosuch' \(known: hummingbird"):
        load_world(path)
    world = load_world(ROOT / 'config/worlds/single.yaml')
    with pytest.raises(ConfigError, match=r"unknown vehicle 'cf9' \(this world has: cf1\)"):
        world.vehicle('cf9')
    path = _write(tmp_path, 'd.yaml', 'vehicles:\n  - {name: cf1, model: hummingbird}\n'
                                      '  - {name: cf1, model: hummingbird}\n')
    with pytest.raises(ConfigError, match='duplicate vehicle names: cf1'):
        load_world(path)


def test_quaternion_orders_round_trip():
    q_ros = Rotation.from_euler('xyz', [0.1, -0.2, 0.3]).as_quat()
    q_mj = mujoco_from_ros(q_ros)
    assert q_mj[0] == pytest.approx(q_ros[3])
    assert ros_from_mujoco(q_mj) == pytest.approx(q_ros)


def test_odometry_twist_is_in_body_frame():
    q = Rotation.from_euler('z', 90, degrees=True).as_quat()
    state = BodyState(stamp=12.25, position=np.array([1.0, 2, 3]), quaternion=q,
                      velocity=np.array([1.0, 0, 0]), angular_velocity=np.array([0, 0, 0.5]))
    msg = cv.state_to_odometry(state, 'cf1')
    assert msg.child_frame_id == 'cf1/base_link' and msg.header.frame_id == 'map'
    assert msg.twist.twist.linear.y == pytest.approx(-1.0)      # world +x is body -y
    back = cv.odometry_to_state(msg)
    assert back.velocity == pytest.approx([1.0, 0, 0]) and back.stamp == pytest.approx(12.25)


def test_command_round_trip_and_nan_rejected():
    cmd = RadioCommand(stamp=1.5, thrust=9.81, rates=(0.1, -0.2, 0.3), mocap_lost=True)
    back = cv.joy_to_command(cv.command_to_joy(cmd))
    assert (back.stamp, back.armed, back.mocap_lost) == (1.5, True, True)
    assert back.thrust == pytest.approx(9.81)
    assert back.rates == pytest.approx((0.1, -0.2, 0.3))
    bad = Joy(axes=[9.81, float('nan'), 0.0, 0.0], buttons=[1, 0])
    with pytest.raises(cv.MessageError, match='non-finite'):
        cv.joy_to_command(bad)
    with pytest.raises(cv.MessageError, match='axes'):
        cv.joy_to_command(Joy(axes=[1.0], buttons=[1, 0]))
    with pytest.raises(cv.MessageError, match='buttons'):       # malformed, not a disarm
        cv.joy_to_command(Joy(axes=[9.81, 0.0, 0.0, 0.0]))


def test_trajectory_round_trip():
    traj = Trajectory(start=3.0, points=(TrajectoryPoint(0.0, (0, 0, 1), yaw=0.5),
                                         TrajectoryPoint(0.5, (1, 0, 1), (2, 0, 0), (0, 0, 1))))
    back = cv.msg_to_trajectory(cv.trajectory_to_msg(traj, 'cf1'))
    assert back.start == pytest.approx(3.0)
    assert back.points[1].velocity == pytest.approx((2, 0, 0))
    assert back.points[0].yaw == pytest.approx(0.5)


def test_time_conversion_and_topic_names():
    assert cv.seconds(cv.time_msg(1.9999999999)) == pytest.approx(2.0)
    assert topics.MOCAP_POSE.name(vehicle='cf1') == '/mocap/cf1/pose'
    with pytest.raises(ValueError, match='invalid vehicle name'):
        topics.IMU.name(vehicle='cf 1')
    assert all(t.msg_type.count('/') == 2 for t in topics.ALL_TOPICS)
    assert math.isfinite(topics.IMU.rate_hz)


def test_fast_quaternion_paths_match_scipy():
    from fma_msgs_py.quaternion import from_rotvec_xyzw, multiply_xyzw, rotate_xyzw
    rng = np.random.default_rng(5)
    for _ in range(20):
        a, b = Rotation.random(2, random_state=rng)
        v = rng.standard_normal(3)
        assert multiply_xyzw(a.as_quat(), b.as_quat()) == pytest.approx((a * b).as_quat(), abs=1e-12) \
            or multiply_xyzw(a.as_quat(), b.as_quat()) == pytest.approx(-(a * b).as_quat(), abs=1e-12)
        assert rotate_xyzw(a.as_quat(), v) == pytest.approx(a.apply(v))
        assert rotate_xyzw(a.as_quat(), v, inverse=True) == pytest.approx(a.inv().apply(v))
        r = rng.standard_normal(3)
        assert Rotation.from_quat(from_rotvec_xyzw(r)).as_rotvec() == pytest.approx(r)


def test_imu_message_refilled_in_place_matches_a_new_one():
    from fma_msgs_py.records import ImuSample
    a = ImuSample(stamp=1.25, accel=(0.1, 0.2, 9.8), gyro=(0.01, -0.02, 0.03), accel_variance=0.1,
                  gyro_variance=0.2)
    b = ImuSample(stamp=2.5, accel=(1.0, 2.0, 3.0), gyro=(4.0, 5.0, 6.0), accel_variance=0.3,
                  gyro_variance=0.4)
    reused = cv.imu_to_msg(b, 'cf1', cv.imu_to_msg(a, 'cf1'))
    assert reused == cv.imu_to_msg(b, 'cf1')
    assert reused.header.frame_id == 'cf1/imu_link' and cv.seconds(reused.header.stamp) == 2.5


def test_interception_target_round_trip_keeps_free_components() -> None:
    import math

    from fma_msgs_py.conversions import MessageError, msg_to_target, target_to_msg
    from fma_msgs_py.records import InterceptionTarget

    target = InterceptionTarget(stamp=1.0, time=2.5, position=(1.0, 2.0, 3.0),
                                velocity=(0.0, math.nan, 1.0))
    back = msg_to_target(target_to_msg(target, 'cf1'))
    assert back.time == pytest.approx(2.5) and back.position == (1.0, 2.0, 3.0)
    assert back.free_mask().tolist() == [[False] * 3, [False, True, False], [True] * 3]
    with pytest.raises(ValueError, match='infinite'):
        InterceptionTarget(stamp=0.0, time=1.0, position=(math.inf, 0.0, 0.0))
    with pytest.raises(ValueError, match='before'):
        InterceptionTarget(stamp=2.0, time=1.0, position=(0.0, 0.0, 0.0))
    msg = target_to_msg(target, 'cf1')
    msg.points = []
    with pytest.raises(MessageError, match='exactly one point'):
        msg_to_target(msg)


def test_warning_throttle_logs_once_per_period_and_rearms_on_clock_jump_back() -> None:
    from fma_msgs_py.node_process import WarningThrottle

    class Clock:                      # a node's clock and logger, just enough for the throttle
        t = 0.0

        def now(self):
            return type('T', (), {'nanoseconds': int(self.t * 1e9)})()

    class Node:
        def __init__(self) -> None:
            self.clock, self.lines = Clock(), []

        def get_clock(self):
            return self.clock

        def get_logger(self):
            return type('L', (), {'warning': lambda _, text: self.lines.append(text)})()

    node = Node()
    throttle = WarningThrottle(node, period=2.0)
    assert throttle.warn('nan', 'a') and not throttle.warn('nan', 'b')
    assert throttle.warn('stale', 'c')            # keys are independent
    node.clock.t = 1.9
    assert not throttle.warn('nan', 'd')
    node.clock.t = 2.0
    assert throttle.warn('nan', 'e')
    node.clock.t = 0.5                            # sim restarted: the clock went back
    assert throttle.warn('nan', 'f')
    assert not throttle.warn('nan', 'g', period=10.0)
    assert node.lines == ['a', 'c', 'e', 'f']
