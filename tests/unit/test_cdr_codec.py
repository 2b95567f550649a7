"""fma_msgs_py.cdr_codec: the hand-written wire forms are the messages rclpy writes and reads."""
from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu, JointState

from fma_msgs_py import cdr_codec
from fma_msgs_py.conversions import (MessageError, imu_bytes_to_sample, imu_to_bytes, imu_to_msg,
                                     imu_writer, msg_to_imu, odometry_bytes_to_state,
                                     odometry_to_state, odometry_writer, pose_bytes_to_arrays,
                                     pose_stamped, pose_to_arrays, rotors_to_bytes, rotors_to_msg,
                                     rotors_writer, state_to_odometry, state_to_odometry_bytes)
from fma_msgs_py.records import BodyState, ImuSample, RotorState

# names of every length modulo 8: the padding before the doubles changes with them
BODIES = ['c', 'cf', 'cf1', 'cf12', 'ball1', 'ball12', 'vehicle', 'vehicle8', 'a_longer_name']


def _state(rng: np.random.Generator, stamp: float = 12.3456789) -> BodyState:
    q = rng.normal(size=4)
    return BodyState(stamp=stamp, position=rng.uniform(-2, 2, 3), quaternion=q / np.linalg.norm(q),
                     velocity=rng.normal(size=3), angular_velocity=rng.normal(size=3),
                     pose_covariance=rng.normal(size=(6, 6)),
                     twist_covariance=rng.normal(size=(6, 6)))


def _same_state(a: BodyState, b: BodyState) -> None:
    assert a.stamp == b.stamp
    for field in ('position', 'quaternion', 'velocity', 'angular_velocity', 'pose_covariance',
                  'twist_covariance'):
        np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=1e-12)


@pytest.mark.parametrize('body', BODIES)
def test_odometry_writer_is_what_rclpy_writes(body):
    state = _state(np.random.default_rng(len(body)))
    reference = serialize_message(state_to_odometry(state, body))
    ours = state_to_odometry_bytes(state, odometry_writer(body))
    assert len(ours) == len(reference)
    assert deserialize_message(ours, Odometry) == state_to_odometry(state, body)


@pytest.mark.parametrize('body', BODIES)
def test_odometry_reader_gives_what_the_message_decoder_gives(body):
    state = _state(np.random.default_rng(7 + len(body)))
    msg = state_to_odometry(state, body)
    _same_state(odometry_bytes_to_state(serialize_message(msg)), odometry_to_state(msg))


def test_a_writer_refills_the_same_buffer_for_each_sample():
    rng = np.random.default_rng(3)
    writer = odometry_writer('cf1')
    first, second = _state(rng, 1.0), _state(rng, 2.005)
    a = state_to_odometry_bytes(first, writer)
    b = state_to_odometry_bytes(second, writer)
    _same_state(odometry_bytes_to_state(a), odometry_to_state(state_to_odometry(first, 'cf1')))
    _same_state(odometry_bytes_to_state(b), odometry_to_state(state_to_odometry(second, 'cf1')))


@pytest.mark.parametrize('vehicle', BODIES)
@pytest.mark.parametrize('rotors', [1, 3, 4, 6])
def test_rotors_writer_is_what_rclpy_writes(vehicle, rotors):
    rng = np.random.default_rng(rotors + len(vehicle))
    writer = rotors_writer(vehicle, rotors)
    for stamp in (0.005, 123.456789):
        state = RotorState(stamp, tuple(rng.normal(0, 600, rotors)),
                           tuple(rng.uniform(0, 4, rotors)))
        ours = rotors_to_bytes(state, writer)
        reference = serialize_message(rotors_to_msg(state, vehicle))
        # for some name lengths rclpy's buffer runs 8 unset bytes past the last field
        assert len(reference) - len(ours) in (0, 8)
        assert deserialize_message(ours, JointState) == rotors_to_msg(state, vehicle)


def test_a_joint_state_writer_needs_joints():
    with pytest.raises(ValueError, match='at least one joint'):
        cdr_codec.JointStateWriter('', ())


@pytest.mark.parametrize('frame', ['map', 'mapx', 'world_frame', 'm'])
def test_pose_writer_and_reader(frame):
    rng = np.random.default_rng(len(frame))
    p, q = rng.uniform(-2, 2, 3), rng.normal(size=4)
    msg = pose_stamped(3.25, p, q, frame_id=frame)
    ours = cdr_codec.PoseStampedWriter(frame).encode(3.25, p, q)
    assert deserialize_message(ours, PoseStamped) == msg
    got, expected = pose_bytes_to_arrays(serialize_message(msg)), pose_to_arrays(msg)
    assert got[0] == expected[0]
    np.testing.assert_allclose(got[1], expected[1], atol=1e-12)
    np.testing.assert_allclose(got[2], expected[2], atol=1e-12)


@pytest.mark.parametrize('vehicle', BODIES[:4])
def test_imu_writer_and_reader(vehicle):
    sample = ImuSample(stamp=1.25, accel=(0.1, -0.2, 9.81), gyro=(0.01, 0.02, -0.3),
                       accel_variance=0.004, gyro_variance=2e-5)
    msg = imu_to_msg(sample, vehicle)
    ours = imu_to_bytes(sample, imu_writer(vehicle))
    assert deserialize_message(ours, Imu) == msg
    assert imu_bytes_to_sample(serialize_message(msg)) == msg_to_imu(msg)


def test_bad_bytes_are_refused_with_the_reason():
    data = serialize_message(state_to_odometry(_state(np.random.default_rng(1)), 'cf1'))
    with pytest.raises(MessageError, match=r'Odometry: 700 bytes, 724 expected'):
        odometry_bytes_to_state(data[:700])
    with pytest.raises(MessageError, match='too short for its header'):
        odometry_bytes_to_state(data[:14])
    with pytest.raises(MessageError, match='not a PoseStamped'):
        pose_bytes_to_arrays(b'\x00\x00\x00\x00garbage')      # not little endian: via rclpy
    nan = state_to_odometry(_state(np.random.default_rng(1)), 'cf1')
    nan.pose.pose.position.x = float('nan')
    with pytest.raises(MessageError, match='non-finite'):
        odometry_bytes_to_state(serialize_message(nan))
    zero = state_to_odometry(_state(np.random.default_rng(1)), 'cf1')
    zero.pose.pose.orientation.w = zero.pose.pose.orientation.x = 0.0
    zero.pose.pose.orientation.y = zero.pose.pose.orientation.z = 0.0
    with pytest.raises(MessageError, match='invalid orientation'):
        odometry_bytes_to_state(serialize_message(zero))


@pytest.mark.parametrize('t', [0.0, 0.005, 12.345678901, 1999.9999999996])
def test_clock_bytes_are_what_rclpy_writes(t):
    from rosgraph_msgs.msg import Clock

    from fma_msgs_py.conversions import time_msg
    from fma_msgs_py.sim_clock import clock_from_cdr
    data = cdr_codec.clock_bytes(t)
    assert data == serialize_message(Clock(clock=time_msg(t)))
    assert clock_from_cdr(data) == cdr_codec.sec_nsec(t)
