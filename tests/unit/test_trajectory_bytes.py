"""Trajectories read from their bytes (cdr_codec.read_trajectory, conversions.
trajectory_bytes_to_trajectory) give what the message decoder gives, and refuse what it refuses."""
from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import Twist
from rclpy.serialization import serialize_message

from fma_msgs_py import cdr_codec
from fma_msgs_py.conversions import (MessageError, msg_to_trajectory,
                                     trajectory_bytes_to_trajectory, trajectory_to_msg)
from fma_msgs_py.records import Trajectory, TrajectoryPoint

# joint names of every length modulo 8: the points start 8-aligned or 4 mod 8
VEHICLES = ['c', 'cf', 'cf1', 'cf12', 'cf123', 'vehicle', 'vehicle8', 'a_longer_name']


def _trajectory(rng: np.random.Generator, n: int = 60, start: float = 12.345) -> Trajectory:
    return Trajectory(start=start, points=tuple(
        TrajectoryPoint(time=0.01 * i + 0.003, position=tuple(rng.uniform(-1.5, 1.5, 3)),
                        velocity=tuple(rng.normal(size=3)), acceleration=tuple(rng.normal(size=3)),
                        yaw=float(rng.uniform(-3, 3))) for i in range(n)))


def _same(a: Trajectory, b: Trajectory) -> None:
    assert a.start == b.start and len(a.points) == len(b.points)
    for p, q in zip(a.points, b.points):
        assert p.time == q.time
        np.testing.assert_array_equal(p.position, q.position)
        np.testing.assert_array_equal(p.velocity, q.velocity)
        np.testing.assert_array_equal(p.acceleration, q.acceleration)
        assert p.yaw == pytest.approx(q.yaw, abs=1e-12)


@pytest.mark.parametrize('vehicle', VEHICLES)
def test_bytes_give_what_the_message_decoder_gives(vehicle):
    msg = trajectory_to_msg(_trajectory(np.random.default_rng(len(vehicle))), vehicle)
    data = serialize_message(msg)
    assert cdr_codec.read_trajectory(data) is not None          # the array path was taken
    _same(trajectory_bytes_to_trajectory(data), msg_to_trajectory(msg))


def test_angular_parts_are_read_but_not_used():
    msg = trajectory_to_msg(_trajectory(np.random.default_rng(1), n=3), 'cf1')
    msg.points[1].velocities[0].angular.x = 0.25
    msg.points[2].accelerations[0].angular.z = -4.0
    _, _, values = cdr_codec.read_trajectory(serialize_message(msg))
    assert values[1, 10] == 0.25 and values[2, 18] == -4.0


def test_another_layout_goes_through_the_message_decoder():
    msg = trajectory_to_msg(_trajectory(np.random.default_rng(2), n=5), 'cf1')
    msg.points[3].velocities = []                               # allowed: zero velocity
    msg.points[4].accelerations = [Twist(), Twist()]
    data = serialize_message(msg)
    assert cdr_codec.read_trajectory(data) is None
    _same(trajectory_bytes_to_trajectory(data), msg_to_trajectory(msg))


@pytest.mark.parametrize('change, problem', [
    (lambda m: setattr(m.points[2].transforms[0].translation, 'x', float('nan')), 'point 2'),
    (lambda m: setattr(m.points[4].transforms[0].translation, 'z', 99.0), 'outside the arena'),
    (lambda m: setattr(m.points[1].velocities[0].linear, 'y', 1e4), 'point 1 velocity'),
    (lambda m: setattr(m.points[0].accelerations[0].linear, 'x', -1e5), 'point 0 acceleration'),
    (lambda m: setattr(m.points[3], 'time_from_start', m.points[2].time_from_start),
     'increase strictly'),
    (lambda m: setattr(m.points[3].transforms[0].rotation, 'w', 5e3), 'rotation'),
    (lambda m: setattr(m.header.stamp, 'sec', -3), 'trajectory start'),
])
def test_what_the_message_decoder_refuses_is_refused_with_its_reason(change, problem):
    msg = trajectory_to_msg(_trajectory(np.random.default_rng(3), n=6), 'cf1')
    change(msg)
    with pytest.raises(MessageError, match=problem) as ours:
        trajectory_bytes_to_trajectory(serialize_message(msg))
    with pytest.raises(MessageError) as theirs:
        msg_to_trajectory(msg)
    assert str(ours.value) == str(theirs.value)


def test_truncated_and_garbage_bytes_are_refused():
    data = serialize_message(trajectory_to_msg(_trajectory(np.random.default_rng(4)), 'cf1'))
    for cut in (3, 10, 40, len(data) // 2, len(data) - 1):
        with pytest.raises(MessageError):
            trajectory_bytes_to_trajectory(data[:cut])
    huge = bytearray(data)
    huge[24:28] = (2**31).to_bytes(4, 'little')               # the points count of 'cf1'
    with pytest.raises(MessageError):
        trajectory_bytes_to_trajectory(bytes(huge))
