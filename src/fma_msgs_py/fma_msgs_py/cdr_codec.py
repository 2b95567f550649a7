"""Serialised (CDR) forms of the messages the graph sends at 200-800 Hz, written and read here.

rclpy turns a message into its wire form in C, but it still reads every field off a Python
message object, and on the way in it builds one Python object per nested field (an Odometry
is twelve of them) before fma's own decoder reads them out again. For the streams every
vehicle sends at 200 Hz (truth, mocap poses, estimates) and its 800 Hz IMU, that is most of
what publishing and receiving costs in Python. These writers keep one buffer per stream in
the exact bytes rmw_fastrtps writes (plain CDR, little endian, doubles 8-byte aligned from the
end of the 4-byte encapsulation header) and refill only the stamp and the numbers; the readers
take the numbers straight out of the received bytes. ``Publisher.publish`` sends ``bytes`` as
they are and a ``raw=True`` subscription hands them over, so the topics, types and bytes on the
wire are the standard ones (``tests/unit/test_cdr_codec.py`` checks every writer against
``rclpy.serialization``: the same bytes but for the padding, which rclpy leaves unset). A
payload in another encoding (big endian) is decoded through rclpy instead.

Hand-written rather than a library: rosbags' CDR codec and rclpy's are general and build
objects field by field, which is the cost this module exists to avoid.
"""
from __future__ import annotations

import math
import struct
from typing import Any

import numpy as np
from numpy.typing import NDArray

_CDR_LE = b'\x00\x01\x00\x00'      # encapsulation: plain CDR, little endian
_STAMP = struct.Struct('<iI')      # builtin_interfaces/Time: int32 sec, uint32 nanosec
_U32 = struct.Struct('<I')
ODOMETRY_DOUBLES = 85              # pose 3+4, covariance 36, twist 3+3, covariance 36
POSE_DOUBLES = 7                   # position 3, orientation 4
IMU_DOUBLES = 37                   # orientation 4 + 9, angular velocity 3 + 9, accel 3 + 9


class CdrError(ValueError):
    """Bytes that are not the message they should be (truncated, a bad string length)."""


def sec_nsec(t: float) -> tuple[int, int]:
    """Seconds -> (sec, nanosec) of a builtin_interfaces/Time, nanoseconds rounded."""
    sec = math.floor(t)
    nsec = int(round((t - sec) * 1e9))
    if nsec >= 1_000_000_000:
        sec, nsec = sec + 1, nsec - 1_000_000_000
    return int(sec), nsec


def clock_bytes(t: float) -> bytes:
    """The CDR bytes of a ``rosgraph_msgs/Clock`` at ``t`` seconds (12 bytes: header, sec,
    nanosec), what rmw_fastrtps would serialise from the message."""
    return _CDR_LE + _STAMP.pack(*sec_nsec(t))


def _pad(offset: int, align: int) -> int:
    """Padding before a field of ``align`` bytes at ``offset`` (alignment counts from the end of
    the encapsulation header)."""
    return -(offset - 4) % align


def _append_u32(out: bytearray, value: int) -> None:
    out += bytes(_pad(len(out), 4)) + _U32.pack(value)


def _append_string(out: bytearray, text: str) -> None:
    data = text.encode() + b'\0'
    _append_u32(out, len(data))
    out += data


def _header(strings: tuple[str, ...]) -> bytearray:
    """Encapsulation, a zero stamp and the strings (header.frame_id, ...)."""
    out = bytearray(_CDR_LE + _STAMP.pack(0, 0))
    for s in strings:
        _append_string(out, s)
    return out


def _head(strings: tuple[str, ...]) -> bytearray:
    """:func:`_header`, padded to 8 for the doubles that follow."""
    out = _header(strings)
    out += bytes(_pad(len(out), 8))
    return out


def _stamped(buf: bytearray, stamp: float) -> bytes:
    """The bytes of ``buf`` with its header stamp set to ``stamp``."""
    _STAMP.pack_into(buf, 4, *sec_nsec(stamp))
    return bytes(buf)


class _Writer:
    """One stream's serialised message: a fixed head (stamp slot, strings) and ``n`` doubles."""

    def __init__(self, strings: tuple[str, ...], n: int) -> None:
        head = _head(strings)
        self._offset = len(head)
        self._buf = head + bytes(8 * n)
        self.values: NDArray[np.float64] = np.frombuffer(self._buf, dtype='<f8', count=n,
                                                         offset=self._offset)

    def _bytes(self, stamp: float) -> bytes:
        return _stamped(self._buf, stamp)


class OdometryWriter(_Writer):
    """nav_msgs/Odometry of one body (``frame_id`` / ``child_frame_id`` fixed)."""

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        super().__init__((frame_id, child_frame_id), ODOMETRY_DOUBLES)

    def encode(self, stamp: float, position: Any, quaternion: Any, velocity_body: Any,
               angular_velocity: Any, pose_covariance: Any, twist_covariance: Any) -> bytes:
        """The message's bytes; velocities in the child (body) frame, covariances 6x6."""
        v = self.values
        v[0:3] = position
        v[3:7] = quaternion
        v[7:43] = np.ravel(pose_covariance)
        v[43:46] = velocity_body
        v[46:49] = angular_velocity
        v[49:85] = np.ravel(twist_covariance)
        return self._bytes(stamp)


class PoseStampedWriter(_Writer):
    """geometry_msgs/PoseStamped in ``frame_id``."""

    def __init__(self, frame_id: str) -> None:
        super().__init__((frame_id,), POSE_DOUBLES)

    def encode(self, stamp: float, position: Any, quaternion: Any) -> bytes:
        v = self.values
        v[0:3] = position
        v[3:7] = quaternion
        return self._bytes(stamp)


class ImuWriter(_Writer):
    """sensor_msgs/Imu without an orientation estimate (orientation_covariance[0] = -1, REP
    145), diagonal gyro and accelerometer covariances."""

    def __init__(self, frame_id: str) -> None:
        super().__init__((frame_id,), IMU_DOUBLES)
        self.values[3] = 1.0         # the identity orientation, as rclpy's default message
        self.values[4] = -1.0

    def encode(self, stamp: float, gyro: Any, accel: Any, gyro_variance: float,
               accel_variance: float) -> bytes:
        v = self.values
        v[13:16] = gyro
        v[16:25:4] = gyro_variance
        v[25:28] = accel
        v[28:37:4] = accel_variance
        return self._bytes(stamp)


class JointStateWriter:
    """sensor_msgs/JointState of fixed joints: names, no positions, velocity and effort (the
    arena's rotor speeds and thrusts)."""

    def __init__(self, frame_id: str, names: tuple[str, ...]) -> None:
        n = len(names)
        if n == 0:
            raise ValueError('a JointStateWriter needs at least one joint')
        out = _header((frame_id,))
        _append_u32(out, n)                                          # name[]
        for text in names:
            _append_string(out, text)
        _append_u32(out, 0)                                          # position[]: empty
        offsets = []
        for _ in ('velocity', 'effort'):
            _append_u32(out, n)
            out += bytes(_pad(len(out), 8))
            offsets.append(len(out))
            out += bytes(8 * n)
        self._buf = out
        self.velocity, self.effort = (np.frombuffer(out, dtype='<f8', count=n, offset=o)
                                      for o in offsets)

    def encode(self, stamp: float, velocity: Any, effort: Any) -> bytes:
        self.velocity[:] = velocity
        self.effort[:] = effort
        return _stamped(self._buf, stamp)


def _skip_string(data: bytes, offset: int) -> int:
    """The offset after the CDR string (uint32 length, bytes) at ``offset``."""
    offset += _pad(offset, 4)
    (length,) = _U32.unpack_from(data, offset)
    return offset + 4 + length


def _read(data: bytes, strings: int, n: int, what: str) -> tuple[float, NDArray[np.float64]]:
    """(stamp, the ``n`` doubles) of a little-endian message whose head holds ``strings``
    strings; :class:`CdrError` when the bytes are too short for it."""
    try:
        sec, nsec = _STAMP.unpack_from(data, 4)
        offset = 12
        for _ in range(strings):
            offset = _skip_string(data, offset)
        offset += _pad(offset, 8)
    except struct.error:
        raise CdrError(f'{what}: {len(data)} bytes, too short for its header') from None
    if len(data) < offset + 8 * n:
        raise CdrError(f'{what}: {len(data)} bytes, {offset + 8 * n} expected')
    return sec + nsec * 1e-9, np.frombuffer(data, dtype='<f8', count=n, offset=offset)


def little_endian(data: bytes) -> bool:
    """True for the encoding the readers below take (what rmw_fastrtps writes on x86/ARM)."""
    return len(data) >= 4 and data[:2] == _CDR_LE[:2]


def read_odometry(data: bytes) -> tuple[float, NDArray[np.float64]]:
    """(stamp, the 85 doubles: position, quaternion, pose covariance, body velocity, angular
    velocity, twist covariance) of an Odometry's bytes (little endian, see
    :func:`little_endian`)."""
    return _read(data, 2, ODOMETRY_DOUBLES, 'Odometry')


def read_pose_stamped(data: bytes) -> tuple[float, NDArray[np.float64]]:
    """(stamp, position + quaternion xyzw) of a PoseStamped's bytes."""
    return _read(data, 1, POSE_DOUBLES, 'PoseStamped')


def read_imu(data: bytes) -> tuple[float, NDArray[np.float64]]:
    """(stamp, the 37 doubles: orientation + covariance, angular velocity + covariance, linear
    acceleration + covariance) of an Imu's bytes."""
    return _read(data, 1, IMU_DOUBLES, 'Imu')


# trajectory_msgs/MultiDOFJointTrajectory as fma's planners send it: one transform, one velocity
# and one acceleration per point. A point that starts 8-aligned takes 184 bytes and the next one
# starts 8-aligned again; one that starts 4 mod 8 (after some joint names) takes 180.
_POINT = np.dtype({'names': ['n_transforms', 'transform', 'n_velocities', 'velocity',
                             'n_accelerations', 'acceleration', 'sec', 'nanosec'],
                   'formats': ['<u4', ('<f8', 7), '<u4', ('<f8', 6), '<u4', ('<f8', 6), '<i4',
                               '<u4'],
                   'offsets': [0, 8, 64, 72, 120, 128, 176, 180], 'itemsize': 184})
_POINT_AT_4 = struct.Struct('<I7dI4x6dI4x6diI')
TRAJECTORY_POINT_DOUBLES = 19      # translation 3, rotation 4, velocity 3+3, acceleration 3+3


def read_trajectory(data: bytes) -> tuple[float, NDArray[np.float64], NDArray[np.float64]] | None:
    """(start stamp, every point's time from start, every point's 19 doubles: translation,
    rotation xyzw, linear + angular velocity, linear + angular acceleration) of a
    MultiDOFJointTrajectory's bytes (little endian), or None when they do not hold exactly one
    transform, velocity and acceleration per point (another layout, or too few bytes for the
    points announced: rclpy's decoder then reads them or says what is wrong); :class:`CdrError`
    when the bytes are too short for the header."""
    try:
        sec, nsec = _STAMP.unpack_from(data, 4)
        offset = _skip_string(data, 12)                       # header.frame_id
        offset += _pad(offset, 4)
        (names,) = _U32.unpack_from(data, offset)
        offset += 4
        for _ in range(names):
            offset = _skip_string(data, offset)
        offset += _pad(offset, 4)
        (n,) = _U32.unpack_from(data, offset)
        offset += 4
    except struct.error:
        raise CdrError(f'MultiDOFJointTrajectory: {len(data)} bytes, too short for its header'
                       ) from None
    if n > len(data) // _POINT_AT_4.size:
        return None
    values = np.empty((n, TRAJECTORY_POINT_DOUBLES))
    times = np.empty(n)
    first = 0
    if n and _pad(offset, 8):
        if len(data) < offset + _POINT_AT_4.size:
            return None
        f = _POINT_AT_4.unpack_from(data, offset)
        if (f[0], f[8], f[15]) != (1, 1, 1):
            return None
        values[0] = f[1:8] + f[9:15] + f[16:22]
        times[0] = f[22] + f[23] * 1e-9
        offset += _POINT_AT_4.size
        first = 1
    if len(data) < offset + _POINT.itemsize * (n - first):
        return None
    points = np.frombuffer(data, dtype=_POINT, count=n - first, offset=offset)
    if not (np.all(points['n_transforms'] == 1) and np.all(points['n_velocities'] == 1)
            and np.all(points['n_accelerations'] == 1)):
        return None
    values[first:, 0:7] = points['transform']
    values[first:, 7:13] = points['velocity']
    values[first:, 13:19] = points['acceleration']
    times[first:] = points['sec'] + points['nanosec'] * 1e-9
    return sec + nsec * 1e-9, times, values
