"""Conversions between fma records / numpy arrays and standard ROS messages."""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import (Point, PointStamped, PoseStamped, Quaternion, Transform, Twist,
                               Vector3)
from nav_msgs.msg import Odometry
from numpy.typing import ArrayLike, NDArray
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu, JointState, Joy
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from fma_msgs_py import cdr_codec, frames
from fma_msgs_py import validation as va
from fma_msgs_py.quaternion import (rotate_xyzw, yaw_from_quaternion_xyzw, yaw_quaternion_xyzw,
                                    yaws_from_quaternions_xyzw)
from fma_msgs_py.records import (ArenaEvent, BodyState, ImuSample, InterceptionTarget,
                                 RadioCommand, RelaxedHoverCommand, RotorState, Trajectory,
                                 TrajectoryPoint)


class MessageError(ValueError):
    """A message that cannot be used (NaN, out of its physical range, wrong size, ...); the
    text says why. Every decoder below checks finiteness and the ranges of
    :mod:`fma_msgs_py.validation` (``limits`` argument, default :data:`validation.LIMITS`)."""


def _checked(check, *args) -> None:
    try:
        check(*args)
    except ValueError as exc:
        raise MessageError(str(exc)) from None


# --- time ---------------------------------------------------------------------------------
_sec_nsec = cdr_codec.sec_nsec


def time_msg(t: float) -> Time:
    sec, nsec = _sec_nsec(t)
    return Time(sec=sec, nanosec=nsec)


def seconds(stamp: Time | Duration) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def duration_msg(t: float) -> Duration:
    m = time_msg(t)
    return Duration(sec=m.sec, nanosec=m.nanosec)


# --- small vectors ------------------------------------------------------------------------
def vector3(v: ArrayLike) -> Vector3:
    x, y, z = (float(a) for a in np.asarray(v, dtype=float))
    return Vector3(x=x, y=y, z=z)


def point(v: ArrayLike) -> Point:
    x, y, z = (float(a) for a in np.asarray(v, dtype=float))
    return Point(x=x, y=y, z=z)


def quaternion_msg(q_xyzw: ArrayLike) -> Quaternion:
    x, y, z, w = (float(a) for a in np.asarray(q_xyzw, dtype=float))
    return Quaternion(x=x, y=y, z=z, w=w)


def xyz(msg: Vector3 | Point) -> NDArray[np.float64]:
    return np.array([msg.x, msg.y, msg.z])


def xyzw(msg: Quaternion) -> NDArray[np.float64]:
    return np.array([msg.x, msg.y, msg.z, msg.w])


# --- commands -----------------------------------------------------------------------------
RELAXED_HOVER_MODE = 1     # buttons[2] of a command: onboard relaxed-hover mode (P3)


def command_to_joy(cmd: RadioCommand) -> Joy:
    """Rate mode: axes [c, p, q, r], buttons [armed, mocap_lost].

    Relaxed-hover mode (``cmd.relaxed_hover`` set): axes [f_Sigma/m, n_des x, y, z (world),
    attitude x, y, z, w], buttons [armed, mocap_lost, 1, bitmask of the lost propellers
    (bit i-1 = propeller i)].
    """
    msg = Joy()
    msg.header.stamp = time_msg(cmd.stamp)
    rh = cmd.relaxed_hover
    if rh is None:
        msg.axes = [float(cmd.thrust), *(float(r) for r in cmd.rates)]
        msg.buttons = [int(cmd.armed), int(cmd.mocap_lost)]
        return msg
    msg.axes = [float(cmd.thrust), *(float(v) for v in rh.direction),
                *(float(v) for v in rh.attitude)]
    msg.buttons = [int(cmd.armed), int(cmd.mocap_lost), RELAXED_HOVER_MODE,
                   sum(1 << (i - 1) for i in rh.failed)]
    return msg


def _joy_to_relaxed_hover(msg: Joy, buttons: list[int]) -> RadioCommand:
    if len(msg.axes) != 8:
        raise MessageError(f'relaxed-hover command needs axes [f/m, n_des x, y, z, qx, qy, qz, '
                           f'qw], got {len(msg.axes)} axes')
    mask = int(buttons[3])
    if not 0 < mask < 256:
        raise MessageError(f'relaxed-hover command: failed propellers bitmask buttons[3] = {mask} '
                           f'must be in 1..255')
    failed = tuple(i + 1 for i in range(8) if mask >> i & 1)
    axes = [float(a) for a in msg.axes]
    _checked(va.check_bound, 'relaxed-hover direction', axes[1:4], 1e3, '')
    try:
        return RadioCommand(stamp=seconds(msg.header.stamp), thrust=axes[0], rates=(0.0, 0.0, 0.0),
                            armed=bool(buttons[0]), mocap_lost=bool(buttons[1]),
                            relaxed_hover=RelaxedHoverCommand(
                                failed=failed, direction=tuple(axes[1:4]),
                                attitude=tuple(axes[4:8])))
    except ValueError as exc:
        raise MessageError(str(exc)) from None


def joy_to_command(msg: Joy, limits: va.Limits = va.LIMITS) -> RadioCommand:
    """Decode a command; raises :class:`MessageError` on a malformed, non-finite or
    out-of-range one. A command without the [armed, mocap_lost] buttons is malformed (not
    a disarm): only an explicit ``buttons[0] = 0`` turns the motors off."""
    if len(msg.buttons) < 2:
        raise MessageError(f'command needs buttons [armed, mocap_lost, ...], got '
                           f'{len(msg.buttons)} buttons')
    if any(b not in (0, 1) for b in msg.buttons[:2]):
        raise MessageError(f'command buttons armed/mocap_lost must be 0 or 1, got '
                           f'{list(msg.buttons[:2])}')
    buttons = list(msg.buttons) + [0, 0, 0, 0]
    _checked(va.check_stamp_value, 'command stamp', seconds(msg.header.stamp), limits)
    if len(msg.axes) >= 1:
        _checked(va.check_thrust, 'command thrust', float(msg.axes[0]), limits)
    if buttons[2] == RELAXED_HOVER_MODE:
        return _joy_to_relaxed_hover(msg, buttons)
    if buttons[2] != 0:
        raise MessageError(f'unknown command mode buttons[2] = {buttons[2]} (0 rates, '
                           f'{RELAXED_HOVER_MODE} relaxed hover)')
    if len(msg.axes) != 4:
        raise MessageError(f'command needs axes [thrust, p, q, r], got {len(msg.axes)} axes')
    _checked(va.check_rates, 'command rates', [float(a) for a in msg.axes[1:4]], limits)
    try:
        return RadioCommand(stamp=seconds(msg.header.stamp), thrust=float(msg.axes[0]),
                            rates=(float(msg.axes[1]), float(msg.axes[2]), float(msg.axes[3])),
                            armed=bool(buttons[0]), mocap_lost=bool(buttons[1]))
    except ValueError as exc:
        raise MessageError(str(exc)) from None


# --- states -------------------------------------------------------------------------------
def _cov36(c: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.ascontiguousarray(c, dtype=np.float64).reshape(36)


def state_to_odometry(state: BodyState, body: str, msg: Odometry | None = None) -> Odometry:
    """World-frame velocity is rotated into the body frame (twist is in child_frame_id).

    Pass ``msg`` (one built by this function for the same body) to refill it in place: the
    arena and the estimator publish one per vehicle at 200 Hz, where building the nested
    message objects anew was most of the cost (publishing serialises at once, so reuse is safe).
    """
    if msg is None:
        msg = Odometry()
        msg.header.frame_id = frames.WORLD
        msg.child_frame_id = frames.base_link(body)
    stamp = msg.header.stamp
    stamp.sec, stamp.nanosec = _sec_nsec(state.stamp)
    pose, twist = msg.pose.pose, msg.twist.twist
    p, q = pose.position, pose.orientation
    p.x, p.y, p.z = (float(c) for c in state.position)
    q.x, q.y, q.z, q.w = (float(c) for c in state.quaternion)
    v, w = twist.linear, twist.angular
    v.x, v.y, v.z = (float(c) for c in rotate_xyzw(state.quaternion, state.velocity, inverse=True))
    w.x, w.y, w.z = (float(c) for c in state.angular_velocity)
    msg.pose.covariance = _cov36(state.pose_covariance)
    msg.twist.covariance = _cov36(state.twist_covariance)
    return msg


def odometry_writer(body: str) -> cdr_codec.OdometryWriter:
    """The serialised Odometry of ``body`` that :func:`state_to_odometry_bytes` refills."""
    return cdr_codec.OdometryWriter(frames.WORLD, frames.base_link(body))


def state_to_odometry_bytes(state: BodyState, writer: cdr_codec.OdometryWriter) -> bytes:
    """:func:`state_to_odometry` as the bytes a publisher sends (``writer``: the body's
    :func:`odometry_writer`): the same message, without building it in Python."""
    return writer.encode(state.stamp, state.position, state.quaternion,
                         rotate_xyzw(state.quaternion, state.velocity, inverse=True),
                         state.angular_velocity, state.pose_covariance, state.twist_covariance)


def odometry_to_state(msg: Odometry, limits: va.Limits = va.LIMITS) -> BodyState:
    """Decode an Odometry; raises :class:`MessageError` on NaN, a zero quaternion or a value
    out of its range (position outside the arena + margin, speed, rates, stamp)."""
    return _odometry_state(seconds(msg.header.stamp), xyz(msg.pose.pose.position),
                           xyzw(msg.pose.pose.orientation), xyz(msg.twist.twist.linear),
                           xyz(msg.twist.twist.angular), np.array(msg.pose.covariance),
                           np.array(msg.twist.covariance), limits)


def odometry_bytes_to_state(data: bytes, limits: va.Limits = va.LIMITS) -> BodyState:
    """:func:`odometry_to_state` of a serialised Odometry (a raw subscription's bytes), read
    without building the message (:mod:`fma_msgs_py.cdr_codec`)."""
    if not cdr_codec.little_endian(data):
        return odometry_to_state(_deserialize(data, Odometry), limits)
    stamp, v = _numbers(cdr_codec.read_odometry, data)
    return _odometry_state(stamp, v[0:3], v[3:7], v[43:46], v[46:49], v[7:43], v[49:85], limits)


def _numbers(read: Callable[[bytes], tuple[float, NDArray[np.float64]]], data: bytes
             ) -> tuple[float, NDArray[np.float64]]:
    """(stamp, a copy of the doubles) by a :mod:`cdr_codec` reader; MessageError for bytes
    that are not the message."""
    try:
        stamp, values = read(data)
    except cdr_codec.CdrError as exc:
        raise MessageError(str(exc)) from None
    return stamp, values.copy()


def _deserialize(data: bytes, msg_type: type) -> Any:
    try:
        return deserialize_message(data, msg_type)
    except Exception as exc:            # rclpy raises several kinds for bytes it cannot read
        raise MessageError(f'not a {msg_type.__name__}: {exc}') from None


def _odometry_state(stamp: float, position: NDArray[np.float64], q: NDArray[np.float64],
                    v_body: NDArray[np.float64], w: NDArray[np.float64],
                    pose_cov: NDArray[np.float64], twist_cov: NDArray[np.float64],
                    limits: va.Limits) -> BodyState:
    # the checks run on Python floats: per element, numpy scalars cost ~10x more (200 Hz)
    qx, qy, qz, qw = q.tolist()
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not math.isfinite(norm) or norm < 1e-6:
        raise MessageError(f'odometry has an invalid orientation {q.tolist()}')
    q = q / norm
    _checked(va.check_bound, 'odometry body velocity', v_body.tolist(), 2 * limits.max_speed,
             'm/s')
    velocity = rotate_xyzw(q, v_body)
    p, v, rates = position.tolist(), velocity.tolist(), w.tolist()
    if not all(math.isfinite(x) for x in (*p, *v, *rates)):
        raise MessageError('odometry has non-finite values')
    _checked(va.check_stamp_value, 'odometry stamp', stamp, limits)
    _checked(va.check_position, 'odometry position', p, limits)
    _checked(va.check_velocity, 'odometry velocity', v, limits)
    _checked(va.check_rates, 'odometry angular velocity', rates, limits)
    return BodyState(stamp=stamp, position=position, quaternion=q, velocity=velocity,
                     angular_velocity=w, pose_covariance=pose_cov.reshape(6, 6),
                     twist_covariance=twist_cov.reshape(6, 6))


def pose_stamped(stamp: float, position: ArrayLike, q_xyzw: ArrayLike,
                 frame_id: str = frames.WORLD) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = time_msg(stamp)
    msg.header.frame_id = frame_id
    msg.pose.position = point(position)
    msg.pose.orientation = quaternion_msg(q_xyzw)
    return msg


def pose_to_arrays(msg: PoseStamped, limits: va.Limits = va.LIMITS
                   ) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """(stamp, position, unit quaternion xyzw); raises :class:`MessageError` if unusable
    (non-finite, zero quaternion, position outside the arena + margin, absurd stamp)."""
    return _pose_arrays(seconds(msg.header.stamp), xyz(msg.pose.position),
                        xyzw(msg.pose.orientation), limits)


def pose_bytes_to_arrays(data: bytes, limits: va.Limits = va.LIMITS
                         ) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """:func:`pose_to_arrays` of a serialised PoseStamped (read by :mod:`cdr_codec`)."""
    if not cdr_codec.little_endian(data):
        return pose_to_arrays(_deserialize(data, PoseStamped), limits)
    stamp, v = _numbers(cdr_codec.read_pose_stamped, data)
    return _pose_arrays(stamp, v[0:3], v[3:7], limits)


def _pose_arrays(stamp: float, p: NDArray[np.float64], q: NDArray[np.float64],
                 limits: va.Limits) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    pl, (qx, qy, qz, qw) = p.tolist(), q.tolist()          # Python floats: see above
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not (all(math.isfinite(x) for x in pl) and math.isfinite(n) and n > 1e-6):
        raise MessageError(f'pose is not finite or has a zero quaternion: p={pl} '
                           f'q={q.tolist()}')
    _checked(va.check_stamp_value, 'pose stamp', stamp, limits)
    _checked(va.check_position, 'pose position', pl, limits)
    return stamp, p, q / n


def point_stamped(stamp: float, position: ArrayLike) -> PointStamped:
    msg = PointStamped()
    msg.header.stamp = time_msg(stamp)
    msg.header.frame_id = frames.WORLD
    msg.point = point(position)
    return msg


def setpoint_to_arrays(msg: PoseStamped, limits: va.Limits = va.LIMITS
                       ) -> tuple[NDArray[np.float64], float]:
    """(position, yaw) of a setpoint; raises :class:`MessageError` on NaN or a position
    outside the arena + margin (the controller's envelope is tighter)."""
    p = xyz(msg.pose.position)
    q = xyzw(msg.pose.orientation)
    if not np.all(np.isfinite(p)) or not np.all(np.isfinite(q)):
        raise MessageError(f'setpoint has non-finite values: p={p.tolist()} q={q.tolist()}')
    _checked(va.check_position, 'setpoint position', p, limits)
    if float(np.max(np.abs(q))) > 1e3:
        raise MessageError(f'setpoint orientation {q.tolist()} is not a quaternion')
    yaw = yaw_from_quaternion_xyzw(q) if np.linalg.norm(q) > 1e-6 else 0.0
    return p, yaw


def setpoint_msg(stamp: float, position: ArrayLike, yaw: float = 0.0) -> PoseStamped:
    return pose_stamped(stamp, position, yaw_quaternion_xyzw(yaw))


# --- sensors ------------------------------------------------------------------------------
def imu_to_msg(sample: ImuSample, vehicle: str, msg: Imu | None = None) -> Imu:
    """The Imu message of a sample; pass ``msg`` to refill a message in place (the arena does,
    at 800 Hz per vehicle, where building a new message dominated the cost of publishing)."""
    if msg is None:
        msg = Imu()
        msg.header.frame_id = frames.imu_link(vehicle)
        msg.orientation_covariance[0] = -1.0          # no orientation estimate (REP 145)
    stamp = msg.header.stamp
    stamp.sec, stamp.nanosec = _sec_nsec(sample.stamp)
    w, a = msg.angular_velocity, msg.linear_acceleration
    w.x, w.y, w.z = (float(c) for c in sample.gyro)
    a.x, a.y, a.z = (float(c) for c in sample.accel)
    msg.angular_velocity_covariance[[0, 4, 8]] = float(sample.gyro_variance)
    msg.linear_acceleration_covariance[[0, 4, 8]] = float(sample.accel_variance)
    return msg


def imu_writer(vehicle: str) -> cdr_codec.ImuWriter:
    return cdr_codec.ImuWriter(frames.imu_link(vehicle))


def imu_to_bytes(sample: ImuSample, writer: cdr_codec.ImuWriter) -> bytes:
    """:func:`imu_to_msg` as the bytes a publisher sends (``writer``: :func:`imu_writer`)."""
    return writer.encode(sample.stamp, sample.gyro, sample.accel, sample.gyro_variance,
                         sample.accel_variance)


def msg_to_imu(msg: Imu, limits: va.Limits = va.LIMITS) -> ImuSample:
    """Decode an IMU sample; raises :class:`MessageError` on NaN or out-of-range values."""
    return _imu_sample(seconds(msg.header.stamp), xyz(msg.linear_acceleration),
                       xyz(msg.angular_velocity), float(msg.linear_acceleration_covariance[0]),
                       float(msg.angular_velocity_covariance[0]), limits)


def imu_bytes_to_sample(data: bytes, limits: va.Limits = va.LIMITS) -> ImuSample:
    """:func:`msg_to_imu` of a serialised Imu (read by :mod:`cdr_codec`)."""
    if not cdr_codec.little_endian(data):
        return msg_to_imu(_deserialize(data, Imu), limits)
    stamp, v = _numbers(cdr_codec.read_imu, data)
    return _imu_sample(stamp, v[25:28], v[13:16], float(v[28]), float(v[16]), limits)


def _imu_sample(stamp: float, accel: NDArray[np.float64], gyro: NDArray[np.float64],
                accel_variance: float, gyro_variance: float, limits: va.Limits) -> ImuSample:
    accel, gyro = accel.tolist(), gyro.tolist()       # Python floats: see _odometry_state
    if not all(math.isfinite(x) for x in (*accel, *gyro)):
        raise MessageError('IMU sample has non-finite values')
    _checked(va.check_stamp_value, 'IMU stamp', stamp, limits)
    _checked(va.check_acceleration, 'IMU acceleration', accel, limits)
    _checked(va.check_rates, 'IMU angular velocity', gyro, limits)
    if not all(math.isfinite(v) and 0.0 <= v <= 1e6 for v in (accel_variance, gyro_variance)):
        raise MessageError(f'IMU variances {[accel_variance, gyro_variance]} must be finite '
                           f'and >= 0')
    return ImuSample(stamp=stamp, accel=tuple(accel), gyro=tuple(gyro),
                     accel_variance=accel_variance, gyro_variance=gyro_variance)


def rotors_writer(vehicle: str, count: int) -> cdr_codec.JointStateWriter:
    return cdr_codec.JointStateWriter('', tuple(frames.rotor_joint(vehicle, i + 1)
                                                for i in range(count)))


def rotors_to_bytes(state: RotorState, writer: cdr_codec.JointStateWriter) -> bytes:
    """:func:`rotors_to_msg` as the bytes a publisher sends (``writer``: :func:`rotors_writer`)."""
    return writer.encode(state.stamp, state.speeds, state.thrusts)


def rotors_to_msg(state: RotorState, vehicle: str) -> JointState:
    msg = JointState()
    msg.header.stamp = time_msg(state.stamp)
    msg.name = [frames.rotor_joint(vehicle, i + 1) for i in range(len(state.speeds))]
    msg.velocity = [float(s) for s in state.speeds]
    msg.effort = [float(f) for f in state.thrusts]
    return msg


# --- trajectories -------------------------------------------------------------------------
def trajectory_to_msg(traj: Trajectory, vehicle: str) -> MultiDOFJointTrajectory:
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = time_msg(traj.start)
    msg.header.frame_id = frames.WORLD
    msg.joint_names = [vehicle]
    for p in traj.points:
        pt = MultiDOFJointTrajectoryPoint()
        pt.transforms = [Transform(translation=vector3(p.position),
                                   rotation=quaternion_msg(yaw_quaternion_xyzw(p.yaw)))]
        pt.velocities = [Twist(linear=vector3(p.velocity))]
        pt.accelerations = [Twist(linear=vector3(p.acceleration))]
        pt.time_from_start = duration_msg(p.time)
        msg.points.append(pt)
    return msg


def msg_to_trajectory(msg: MultiDOFJointTrajectory, limits: va.Limits = va.LIMITS
                      ) -> Trajectory:
    """Decode a trajectory; raises :class:`MessageError` on empty, NaN, out-of-range
    (position outside the arena + margin, speed, acceleration, time) or unordered points."""
    points = []
    _checked(va.check_stamp_value, 'trajectory start', seconds(msg.header.stamp), limits)
    for i, pt in enumerate(msg.points):
        if not pt.transforms:
            raise MessageError(f'trajectory point {i} has no transform')
        vel = xyz(pt.velocities[0].linear) if pt.velocities else np.zeros(3)
        acc = xyz(pt.accelerations[0].linear) if pt.accelerations else np.zeros(3)
        pos = xyz(pt.transforms[0].translation)
        q = xyzw(pt.transforms[0].rotation)
        t = seconds(pt.time_from_start)
        _checked(va.check_position, f'trajectory point {i} position', pos, limits)
        _checked(va.check_velocity, f'trajectory point {i} velocity', vel, limits)
        _checked(va.check_acceleration, f'trajectory point {i} acceleration', acc, limits)
        _checked(va.check_range, f'trajectory point {i} time', t, 0.0,
                 limits.max_time_from_start, 's')
        _checked(va.check_bound, f'trajectory point {i} rotation', q, 1e3, '')
        yaw = yaw_from_quaternion_xyzw(q) if np.linalg.norm(q) > 1e-6 else 0.0
        points.append(TrajectoryPoint(time=t, position=tuple(pos),
                                      velocity=tuple(vel), acceleration=tuple(acc), yaw=yaw))
    try:
        return Trajectory(start=seconds(msg.header.stamp), points=tuple(points))
    except ValueError as exc:
        raise MessageError(str(exc)) from None


def trajectory_bytes_to_trajectory(data: bytes, limits: va.Limits = va.LIMITS) -> Trajectory:
    """:func:`msg_to_trajectory` of a serialised MultiDOFJointTrajectory (a raw subscription's
    bytes). A trajectory in fma's layout whose points are all within the limits is read and
    checked as arrays (:func:`fma_msgs_py.cdr_codec.read_trajectory`: ~0.7 ms for 100 points
    instead of ~7 ms); any other layout, and any point out of range, goes through the message
    decoder, which names the point and the problem."""
    if cdr_codec.little_endian(data):
        try:
            got = cdr_codec.read_trajectory(data)
        except cdr_codec.CdrError as exc:
            raise MessageError(str(exc)) from None
        if got is not None and _within_limits(*got, limits):
            start, times, v = got
            q = v[:, 3:7]
            yaw = np.where(np.linalg.norm(q, axis=1) > 1e-6, yaws_from_quaternions_xyzw(q), 0.0)
            try:
                return Trajectory(start=start, points=tuple(
                    TrajectoryPoint(time=float(t), position=tuple(p[0:3]), velocity=tuple(p[7:10]),
                                    acceleration=tuple(p[13:16]), yaw=float(a))
                    for t, p, a in zip(times, v, yaw)))
            except ValueError as exc:
                raise MessageError(str(exc)) from None
    return msg_to_trajectory(_deserialize(data, MultiDOFJointTrajectory), limits)


def _within_limits(start: float, times: NDArray[np.float64], v: NDArray[np.float64],
                   limits: va.Limits) -> bool:
    """Every check of :func:`msg_to_trajectory` passes (position, rotation, linear velocity and
    acceleration, time from start, start stamp): the array form of its per-point checks."""
    checked = np.concatenate([v[:, 0:10], v[:, 13:16]], axis=1)
    if not (math.isfinite(start) and 0.0 <= start <= limits.max_stamp
            and np.all(np.isfinite(checked)) and np.all(np.isfinite(times))):
        return False
    p = v[:, 0:3]
    return bool(np.all(p >= np.asarray(limits.position_low))
                and np.all(p <= np.asarray(limits.position_high))
                and np.all(np.abs(v[:, 3:7]) <= 1e3)
                and np.all(np.abs(v[:, 7:10]) <= limits.max_speed)
                and np.all(np.abs(v[:, 13:16]) <= limits.max_acceleration)
                and np.all(times >= 0.0) and np.all(times <= limits.max_time_from_start))


def target_to_msg(target: InterceptionTarget, vehicle: str) -> MultiDOFJointTrajectory:
    """One-point trajectory: ``header.stamp`` = target stamp, ``time_from_start`` = time - stamp.

    Free components travel as NaN (the one place fma puts NaN into a message on purpose).
    """
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = time_msg(target.stamp)
    msg.header.frame_id = frames.WORLD
    msg.joint_names = [vehicle]
    pt = MultiDOFJointTrajectoryPoint()
    pt.transforms = [Transform(translation=vector3(target.position),
                               rotation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))]
    pt.velocities = [Twist(linear=vector3(target.velocity))]
    pt.accelerations = [Twist(linear=vector3(target.acceleration))]
    pt.time_from_start = duration_msg(target.time - target.stamp)
    msg.points = [pt]
    return msg


def msg_to_target(msg: MultiDOFJointTrajectory, limits: va.Limits = va.LIMITS
                  ) -> InterceptionTarget:
    """Decode an interception target; raises :class:`MessageError` when malformed or out of
    range (free components are NaN on purpose and not range-checked)."""
    if len(msg.points) != 1 or not msg.points[0].transforms:
        raise MessageError(f'interception target needs exactly one point with a transform, got '
                           f'{len(msg.points)} points')
    pt = msg.points[0]
    vel = xyz(pt.velocities[0].linear) if pt.velocities else np.full(3, np.nan)
    acc = xyz(pt.accelerations[0].linear) if pt.accelerations else np.full(3, np.nan)
    stamp = seconds(msg.header.stamp)
    _checked(va.check_stamp_value, 'target stamp', stamp, limits)
    _checked(va.check_range, 'target time from stamp', seconds(pt.time_from_start), 0.0,
             limits.max_time_from_start, 's')
    pos = xyz(pt.transforms[0].translation)
    lo, hi = limits.position_low, limits.position_high
    for name, v, bound in (('position', pos, None), ('velocity', vel, limits.max_speed),
                           ('acceleration', acc, limits.max_acceleration)):
        for k, c in enumerate(v):
            if math.isnan(c):
                continue                        # free component
            if math.isinf(c) or (abs(c) > bound if bound is not None
                                 else not lo[k] <= c <= hi[k]):
                raise MessageError(f'target {name} {v.tolist()} is out of range')
    try:
        return InterceptionTarget(stamp=stamp, time=stamp + seconds(pt.time_from_start),
                                  position=tuple(map(float, xyz(pt.transforms[0].translation))),
                                  velocity=tuple(map(float, vel)),
                                  acceleration=tuple(map(float, acc)))
    except ValueError as exc:
        raise MessageError(str(exc)) from None


# --- events and diagnostics ---------------------------------------------------------------
def diagnostic_array(stamp: float, name: str, message: str, hardware_id: str = '', level: int = 0,
                     values: Mapping[str, object] | Iterable[KeyValue] = ()) -> DiagnosticArray:
    """One-status ``DiagnosticArray`` (level 0 OK, 1 WARN, 2 ERROR); ``values`` as a mapping
    (stringified) or ready ``KeyValue`` pairs."""
    if isinstance(values, Mapping):
        pairs = [KeyValue(key=str(k), value=str(v)) for k, v in values.items()]
    else:
        pairs = list(values)
    msg = DiagnosticArray()
    msg.header.stamp = time_msg(stamp)
    msg.status = [DiagnosticStatus(level=bytes([level]), name=name, message=message,
                                   hardware_id=hardware_id, values=pairs)]
    return msg


def event_to_msg(event: ArenaEvent) -> DiagnosticArray:
    msg = DiagnosticArray()
    msg.header.stamp = time_msg(event.stamp)
    status = DiagnosticStatus(level=bytes([event.level]), name=f'{event.source}/{event.kind}',
                              message=event.message, hardware_id=event.body)
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in event.values.items()]
    msg.status = [status]
    return msg


def msg_to_events(msg: DiagnosticArray) -> list[ArenaEvent]:
    out = []
    for s in msg.status:
        source, _, kind = s.name.partition('/')
        level = s.level[0] if isinstance(s.level, (bytes, bytearray)) else int(s.level)
        out.append(ArenaEvent(stamp=seconds(msg.header.stamp), source=source, kind=kind,
                              body=s.hardware_id, level=level, message=s.message,
                              values={kv.key: kv.value for kv in s.values}))
    return out
