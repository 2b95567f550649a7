"""The one place where quaternion component orders meet.

ROS messages and scipy use (x, y, z, w); MuJoCo uses (w, x, y, z). Every
conversion between the two goes through these functions.
"""
from __future__ import annotations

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
    x, y, z, w = np.asarray(q, dtype=float)
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
