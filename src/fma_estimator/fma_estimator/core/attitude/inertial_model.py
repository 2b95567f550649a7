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

from .models import ProcessModel
from .rotations import _rot_floats, compose_rodrigues, rodrigues_from_rotvec

Array = NDArray[np.float64]
GRAVITY = np.array([0.0, 0.0, -9.81])


class InertialProcess(ProcessModel):
    """IMU strapdown model of a 9-state EKF-A; ``u = (gyro, accel, dt)``."""

    def __init__(self, gyro_var: float, accel_var: float, dt: float) -> None:
        """Noise variances per sample (rad^2/s^2, m^2/s^4); ``dt`` sets the noise scale."""
        self.gyro_var, self.accel_var = float(gyro_var), float(accel_var)
        self._Q = np.diag([0.0] * 3 + [accel_var * dt * dt] * 3 + [0.25 * gyro_var * dt * dt] * 3)
        self._F = np.eye(9)
        self._x = np.empty(9)

    def step(self, x: Array, R_ref: Array, u) -> Array:
        gyro, accel, dt = u
        out = np.empty(9)
        out[:3] = x[:3] + x[3:6] * dt
        out[3:6] = x[3:6] + (R_ref @ (_rot_floats(*x[6:9]) @ np.asarray(accel, float)) + GRAVITY) * dt
        out[6:9] = compose_rodrigues(x[6:9], rodrigues_from_rotvec(np.asarray(gyro, float) * dt))
        return out

    def noise(self, x: Array, R_ref: Array, u) -> Array:
        return self._Q

    def linearize(self, x: Array, R_ref: Array, u) -> tuple[Array, Array, Array]:
        """``(f, F, Q)`` at ``delta = 0`` with float arithmetic for the 3x3 blocks."""
        gyro, accel, dt = u
        if x[6] != 0.0 or x[7] != 0.0 or x[8] != 0.0:
            return super().linearize(x, R_ref, u)
        wx, wy, wz = gyro[0] * dt, gyro[1] * dt, gyro[2] * dt
        t2 = wx * wx + wy * wy + wz * wz
        if t2 < 1e-8:
            g = 0.5 + t2 / 24.0
        else:
            t = math.sqrt(t2)
            g = math.tan(0.5 * t) / t
        bx, by, bz = g * wx, g * wy, g * wz                      # b = rot^-1(exp(omega dt)), (5.12)
        ax, ay, az = accel[0], accel[1], accel[2]
        xp = self._x
        xp[:3] = x[:3] + x[3:6] * dt
        xp[3:6] = x[3:6] + (R_ref @ accel + GRAVITY) * dt
        xp[6], xp[7], xp[8] = bx, by, bz
        F = self._F
        F[0, 3] = F[1, 4] = F[2, 5] = dt
        F[3:6, 6:9] = R_ref @ np.array([[0.0, 2.0 * az, -2.0 * ay], [-2.0 * az, 0.0, 2.0 * ax],
                                        [2.0 * ay, -2.0 * ax, 0.0]]) * dt       # -2 R_ref S(a) dt
        F[6:9, 6:9] = np.array([[1.0 + bx * bx, bz + bx * by, -by + bx * bz],
                                [-bz + by * bx, 1.0 + by * by, bx + by * bz],
                                [by + bz * bx, -bx + bz * by, 1.0 + bz * bz]])   # I - S(b) + b b^T
        return xp.copy(), F, self._Q
