"""The one place where quaternion component orders meet.

ROS messages and scipy use (x, y, z, w); MuJoCo uses (w, x, y, z). Every
conversion between the two goes through these functions.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray


def ros_from_mujoco(q_wxyz: ArrayLike) -> NDArray[np.float64]:
    """MuJoCo (w, x, y, z) -> ROS/scipy (x, y, z, w)."""
    q = np.asarray(q_wxyz, dtype=float)
    return np.concatenate([q[..., 1:4], q[..., :1]], axis=-1)


def mujoco_from_ros(q_xyzw: ArrayLike) -> NDArray[np.float64]:
    """ROS/scipy (x, y, z, w) -> MuJoCo (w, x, y, z)."""
    q = np.asarray(q_xyzw, dtype=float)
    return np.concatenate([q[..., 3:4], q[..., :3]], axis=-1)


def normalized(q: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternion (any order); raises on a zero or non-finite quaternion."""
    q = np.asarray(q, dtype=float)
    n = float(np.linalg.norm(q))
    if not np.isfinite(n) or n < 1e-9:
        raise ValueError(f'not a valid quaternion: {q.tolist()}')
    return q / n


def yaw_quaternion_xyzw(yaw: float) -> NDArray[np.float64]:
    """Rotation about world z by ``yaw`` (rad), ROS order."""
    return np.array([0.0, 0.0, np.sin(yaw / 2.0), np.cos(yaw / 2.0)])


def yaw_from_quaternion_xyzw(q: ArrayLike) -> float:
    """Yaw (ZYX Euler, rad) of a ROS-order quaternion."""
    return float(yaws_from_quaternions_xyzw(q))


def yaws_from_quaternions_xyzw(q: ArrayLike) -> NDArray[np.float64]:
    """Yaw (ZYX Euler, rad) of a ROS-order quaternion (4,) or of each of ``q`` (n, 4)."""
    x, y, z, w = np.asarray(q, dtype=float).T
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


# --- fast paths for per-sample work ------------------------------------------------------------
# scipy.spatial.transform.Rotation is the reference implementation used everywhere else; these
# few numpy one-liners replace it only where it runs hundreds of times per second per body
# (message conversion, sensor noise), where Rotation's ~20 us of validation per call dominated.

def multiply_xyzw(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product a * b of ROS-order quaternions (same as Rotation(a) * Rotation(b))."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def from_rotvec_xyzw(rotvec: ArrayLike) -> NDArray[np.float64]:
    """Quaternion (x, y, z, w) of a rotation vector (axis * angle, rad)."""
    v = np.asarray(rotvec, dtype=float)
    angle = float(np.sqrt(v @ v))
    if angle < 1e-12:
        return np.array([0.5 * v[0], 0.5 * v[1], 0.5 * v[2], 1.0])
    s = np.sin(angle / 2.0) / angle
    return np.array([v[0] * s, v[1] * s, v[2] * s, np.cos(angle / 2.0)])


def rotate_xyzw(q: ArrayLike, v: ArrayLike, inverse: bool = False) -> NDArray[np.float64]:
    """R(q) v (or R(q)^T v): rotate a 3-vector by a unit ROS-order quaternion."""
    x, y, z, w = q
    if inverse:
        x, y, z = -x, -y, -z
    vx, vy, vz = v
    # v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    return np.array([vx + 2.0 * (w * cx + y * cz - z * cy),
                     vy + 2.0 * (w * cy + z * cx - x * cz),
                     vz + 2.0 * (w * cz + x * cy - y * cx)])


def matrix_from_xyzw(q: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix (body -> world) of a quaternion (x, y, z, w), normalised first."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def xyzw_from_matrix(m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    tr = np.trace(m)
    if tr > 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s]
    q = np.array(q)
    return q / np.linalg.norm(q)
