"""A 9-state IMU-driven rigid body for EKF-A: position, velocity, attitude error.

State ``x = (p, v, delta)``: world position ``p``, world velocity ``v``, Rodrigues attitude
error ``delta`` (body frame, last, ``R = R_ref rot(delta)`` (5.21)). Input
``u = (gyro, accel, dt)``: body rate (rad/s), specific force in the body frame (m/s^2), step.
Euler discretisation of ``p' = v``, ``v' = R a + g``, ``R' = R S(omega)`` (5.15)::

    p+ = p + v dt,   v+ = v + (R_ref rot(delta) a + g) dt,   delta+ = rot^-1(rot(delta) rot(b)),

``b = rot^-1(exp(omega dt))`` (5.12). Jacobians at ``delta = 0`` (every EKF-A prediction
starts from a reset state): ``dv+/ddelta = -2 R_ref S(a) dt`` (``rot(delta) ~ I + 2 S(delta)``),
``ddelta+/ddelta = I - S(b) + b b^T`` (~ ``I - S(omega dt)/2``, cf. (5.137)). Process
noise: white gyro and accelerometer noise with per-sample variances; the gyro noise enters
``delta`` as ``b ~ omega dt / 2``.

This is the kind of model the UWB estimator (P6) builds on, and the model of
``bench/attitude_kf.py``. :meth:`InertialProcess.linearize` is the fast path (preallocated
arrays, float arithmetic); with ``delta != 0`` it falls back to numerical Jacobians.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .interfaces import ProcessModel
from .rotations import rot_floats, compose_rodrigues, rodrigues_from_rotvec, rot_batch

Array = NDArray[np.float64]
GRAVITY = np.array([0.0, 0.0, -9.81])


class InertialProcess(ProcessModel):
    """IMU strapdown model of a 9-state EKF-A; ``u = (gyro, accel, dt)``."""

    def __init__(self, gyro_var: float, accel_var: float, dt: float) -> None:
        """Noise variances per sample (rad^2/s^2, m^2/s^4); ``dt`` sets the noise scale."""
        self.gyro_var, self.accel_var = float(gyro_var), float(accel_var)
        self._Q = np.diag([0.0] * 3 + [accel_var * dt * dt] * 3 + [0.25 * gyro_var * dt * dt] * 3)
        self._F = np.eye(9)
        self.g = float(GRAVITY[2])

    def step(self, x: Array, R_ref: Array, u) -> Array:
        """The Euler step of the module docstring at any ``delta`` (5.22)."""
        gyro, accel, dt = u
        out = np.empty(9)
        out[:3] = x[:3] + x[3:6] * dt
        out[3:6] = x[3:6] + (R_ref @ (rot_floats(*x[6:9]) @ np.asarray(accel, float)) + GRAVITY) * dt
        out[6:9] = compose_rodrigues(x[6:9], rodrigues_from_rotvec(np.asarray(gyro, float) * dt))
        return out

    def step_points(self, X: Array, R_ref: Array, u) -> Array:
        """:meth:`step` of every sigma point at once (UKF-A, (5.111))."""
        gyro, accel, dt = u
        out = np.array(X, dtype=float)
        out[:, :3] += X[:, 3:6] * dt
        specific = rot_batch(X[:, 6:9]) @ np.asarray(accel, dtype=float)       # rot(delta) a, (N, 3)
        out[:, 3:6] += (specific @ R_ref.T + GRAVITY) * dt
        out[:, 6:9] = compose_rodrigues(X[:, 6:9], rodrigues_from_rotvec(np.asarray(gyro, float) * dt))
        return out

    def noise(self, x: Array, R_ref: Array, u) -> Array:
        """``G Sigma_eta G^T`` (5.86) for per-sample gyro / accelerometer noise."""
        return self._Q

    def linearize(self, x: Array, R_ref: Array, u) -> tuple[Array, Array, Array]:
        """``(f, F, Q)`` at ``delta = 0``, all 3x3 blocks in float arithmetic (one numpy
        array per result): the per-call numpy overhead dominates at this size."""
        gyro, accel, dt = u
        px, py, pz, vx, vy, vz, d0, d1, d2 = x.tolist()
        if d0 != 0.0 or d1 != 0.0 or d2 != 0.0:
            return super().linearize(x, R_ref, u)
        wx, wy, wz = (float(gyro[0]) * dt, float(gyro[1]) * dt, float(gyro[2]) * dt)
        t2 = wx * wx + wy * wy + wz * wz
        if t2 < 1e-8:
            g = 0.5 + t2 / 24.0
        else:
            t = math.sqrt(t2)
            g = math.tan(0.5 * t) / t
        bx, by, bz = g * wx, g * wy, g * wz                      # b = rot^-1(exp(omega dt)), (5.12)
        ax, ay, az = float(accel[0]), float(accel[1]), float(accel[2])
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_ref.tolist()
        fx = (r00 * ax + r01 * ay + r02 * az) * dt                # R_ref a dt
        fy = (r10 * ax + r11 * ay + r12 * az) * dt
        fz = (r20 * ax + r21 * ay + r22 * az + self.g) * dt
        x_p = np.array([px + vx * dt, py + vy * dt, pz + vz * dt, vx + fx, vy + fy, vz + fz, bx, by, bz])
        F = self._F
        F[0, 3] = F[1, 4] = F[2, 5] = dt
        k = 2.0 * dt                                              # -2 R_ref S(a) dt, S(a) rows:
        F[3:9, 6:9] = (                                           # (0,-az,ay) (az,0,-ax) (-ay,ax,0)
            (k * (r02 * ay - r01 * az), k * (r00 * az - r02 * ax), k * (r01 * ax - r00 * ay)),
            (k * (r12 * ay - r11 * az), k * (r10 * az - r12 * ax), k * (r11 * ax - r10 * ay)),
            (k * (r22 * ay - r21 * az), k * (r20 * az - r22 * ax), k * (r21 * ax - r20 * ay)),
            (1.0 + bx * bx, bz + bx * by, -by + bx * bz),         # I - S(b) + b b^T
            (-bz + by * bx, 1.0 + by * by, bx + by * bz),
            (by + bz * bx, -bx + bz * by, 1.0 + bz * bz))
        return x_p, F, self._Q
