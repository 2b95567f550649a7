"""Property-based tests of the message validation: every decoding conversion either returns
values that are finite and inside the documented ranges, or raises MessageError; never any
other exception (so a node's `except MessageError` is enough to survive any message)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped, Transform, Twist
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, Joy
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from fma_msgs_py import conversions as cv
from fma_msgs_py import validation as va

SETTINGS = settings(max_examples=100, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])
L = va.LIMITS

# any double, with the interesting ones often: NaN, +-Inf, huge, in range
any_float = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                      st.sampled_from([0.0, 1.0, -1.0, 1e308, -1e308, 5.9, 12.5, 1e-300]),
                      st.floats(-20, 20))
any_float32 = st.one_of(st.floats(width=32, allow_nan=True, allow_infinity=True),
                        st.sampled_from([3.4e38, -3.4e38, 9.81, 0.0, 150.0]),
                        st.floats(-50, 50, width=32))
stamp_parts = st.tuples(st.integers(0, 2**31 - 1), st.integers(0, 999_999_999))


def _inside(p) -> bool:
    lo, hi = L.position_low, L.position_high
    return all(lo[i] <= p[i] <= hi[i] for i in range(3))


def _stamp(msg, parts) -> None:
    msg.header.stamp.sec, msg.header.stamp.nanosec = parts


@SETTINGS
@given(st.lists(any_float32, max_size=9), st.lists(st.integers(-3, 300), max_size=5), stamp_parts)
def test_joy_to_command_refuses_or_returns_a_command_in_range(axes, buttons, parts):
    msg = Joy(axes=axes, buttons=buttons)
    _stamp(msg, parts)
    try:
        cmd = cv.joy_to_command(msg)
    except cv.MessageError:
        return
    assert len(buttons) >= 2                          # no buttons: malformed, never a disarm
    assert 0.0 <= cmd.thrust <= L.max_thrust
    assert all(abs(r) <= L.max_angular_rate for r in cmd.rates)
    assert 0.0 <= cmd.stamp <= L.max_stamp


@SETTINGS
@given(st.lists(any_float, min_size=13, max_size=13), stamp_parts)
def test_odometry_to_state_refuses_or_returns_a_plausible_state(v, parts):
    msg = Odometry()
    _stamp(msg, parts)
    p, q, t = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    p.x, p.y, p.z, q.x, q.y, q.z, q.w = v[:7]
    t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = v[7:]
    try:
        s = cv.odometry_to_state(msg)
    except cv.MessageError:
        return
    assert s.is_finite() and _inside(s.position)
    assert np.all(np.abs(s.velocity) <= L.max_speed)
    assert np.all(np.abs(s.angular_velocity) <= L.max_angular_rate)
    assert np.linalg.norm(s.quaternion) == pytest.approx(1.0)


@SETTINGS
@given(st.lists(any_float, min_size=7, max_size=7), stamp_parts)
def test_pose_and_setpoint_refuse_or_return_positions_inside_the_arena(v, parts):
    msg = PoseStamped()
    _stamp(msg, parts)
    p, q = msg.pose.position, msg.pose.orientation
    p.x, p.y, p.z, q.x, q.y, q.z, q.w = v
    try:
        stamp, pos, quat = cv.pose_to_arrays(msg)
        assert _inside(pos) and np.all(np.isfinite(quat)) and 0 <= stamp <= L.max_stamp
    except cv.MessageError:
        pass
    try:
        pos, yaw = cv.setpoint_to_arrays(msg)
        assert _inside(pos) and math.isfinite(yaw)
    except cv.MessageError:
        pass


@SETTINGS
@given(st.lists(any_float, min_size=6, max_size=6), st.lists(any_float, min_size=2, max_size=2),
       stamp_parts)
def test_imu_refuses_or_returns_a_sample_in_range(v, var, parts):
    msg = Imu()
    _stamp(msg, parts)
    a, w = msg.linear_acceleration, msg.angular_velocity
    a.x, a.y, a.z, w.x, w.y, w.z = v
    msg.linear_acceleration_covariance[0], msg.angular_velocity_covariance[0] = var
    try:
        s = cv.msg_to_imu(msg)
    except cv.MessageError:
        return
    assert all(abs(x) <= L.max_acceleration for x in s.accel)
    assert all(abs(x) <= L.max_angular_rate for x in s.gyro)
    assert math.isfinite(s.accel_variance) and s.accel_variance >= 0


def _trajectory_msg(rows, parts) -> MultiDOFJointTrajectory:
    msg = MultiDOFJointTrajectory()
    _stamp(msg, parts)
    for t, x, y, z, vx, ax in rows:
        pt = MultiDOFJointTrajectoryPoint()
        tr = Transform()
        tr.translation.x, tr.translation.y, tr.translation.z = x, y, z
        tr.rotation.w = 1.0
        pt.transforms = [tr]
        vel, acc = Twist(), Twist()
        vel.linear.x, acc.linear.x = vx, ax
        pt.velocities, pt.accelerations = [vel], [acc]
        if math.isfinite(t) and 0 <= t < 2**31:
            pt.time_from_start = cv.duration_msg(t)
        msg.points.append(pt)
    return msg


@SETTINGS
@given(st.lists(st.tuples(st.floats(0, 100), any_float, any_float, any_float, any_float,
                          any_float), max_size=6), stamp_parts)
def test_trajectory_and_target_refuse_or_return_points_in_range(rows, parts):
    msg = _trajectory_msg(rows, parts)
    try:
        traj = cv.msg_to_trajectory(msg)
        for p in traj.points:
            assert _inside(p.position)
            assert all(abs(c) <= L.max_speed for c in p.velocity)
            assert all(abs(c) <= L.max_acceleration for c in p.acceleration)
    except cv.MessageError:
        pass
    try:
        target = cv.msg_to_target(msg)
        assert _inside(target.position) and math.isfinite(target.time)
    except cv.MessageError:
        pass


def test_finite_but_absurd_values_are_refused_with_their_range():
    msg = Odometry()
    msg.pose.pose.orientation.w = 1.0
    msg.pose.pose.position.x = 1e308
    with pytest.raises(cv.MessageError, match='outside the arena'):
        cv.odometry_to_state(msg)
    with pytest.raises(cv.MessageError, match='command thrust'):
        cv.joy_to_command(Joy(axes=[3.4e38, 0.0, 0.0, 0.0], buttons=[1, 0]))
    with pytest.raises(cv.MessageError, match='buttons'):
        cv.joy_to_command(Joy(axes=[9.81, 0.0, 0.0, 0.0]))


# --- stamps ---------------------------------------------------------------------------------
def test_check_stamp_window():
    assert va.check_stamp(10.0, 10.0, 0.5, 1.0) == ''
    assert 'future' in va.check_stamp(1e6, 10.0, 0.5, 1.0)
    assert 'old' in va.check_stamp(5.0, 10.0, 0.5, 1.0)
    assert 'not finite' in va.check_stamp(math.nan, 10.0, 0.5, 1.0)


@SETTINGS
@given(st.integers(0, 199), st.one_of(st.floats(-1e7, 1e7), st.sampled_from([1e6, -1.0, 0.0])),
       st.booleans())
def test_a_single_bad_stamp_costs_at_most_heal_after(index, bad, first):
    """200 Hz genuine stamps with one bad stamp anywhere (or first of all): the genuine
    stamps are accepted again at most heal_after (+ one period) after the bad one."""
    period, heal = 0.005, 0.05
    seq = va.StampSequence(max_jump=1.0, heal_after=heal)
    genuine = [1.0 + k * period for k in range(400)]
    where = 0 if first else index
    stamps = genuine[:where] + [bad] + genuine[where:]
    accepted = [t for t in stamps if seq.check(t) == '']
    assert genuine[-1] in accepted
    refused_genuine = [t for t in genuine if t not in accepted]
    assert len(refused_genuine) <= heal / period + 2


def test_stamp_sequence_refuses_a_jump_and_keeps_the_old_time_base():
    seq = va.StampSequence(max_jump=0.5, heal_after=0.1)
    assert seq.check(1.0) == '' and seq.check(1.01) == ''
    assert 'jumps' in seq.check(1e6)
    assert seq.check(1.02) == '' and not seq.restarted
    assert 'not after' in seq.check(1.0)


def test_refusal_counter_values():
    c = va.RefusalCounter()
    c.refuse('setpoint')
    c.refuse('setpoint')
    assert c.values() == {'refused_setpoint': 2} and c.total == 2
