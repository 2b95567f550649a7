"""The P6 process model (6.14)-(6.17) for EKF-A: position, body velocity, attitude error.

State ``x = (p, rho, delta)``: world position ``p``, body-frame velocity ``rho = R^T p'``
and the Rodrigues attitude error ``delta`` (body frame, last; ``R = R_ref rot(delta)``
(5.21), i.e. half P6's small-angle error of (6.13)). Input ``u = (gyro, c, theta_sum, dt)``:
the gyro sample used as the angular velocity (6.11), the mass-normalised thrust
``c = kappa sum(theta_i^2) / m`` (6.4), the speed sum ``theta_sum = sum |theta_i|`` of the
drag model (6.5)-(6.7) and the step. Euler discretisation at the IMU rate::

    p+     = p + R rho dt                                                    (6.14)
    rho+   = rho + (c e3 + (C - S(omega)) rho - g R^T e3) dt,  C = K_aero theta_sum / m   (6.15)
    delta+ = rot^-1(rot(delta) rot(b)),  b = rot^-1(exp(omega dt))           (6.16), (5.16)

Jacobians at ``delta = 0`` (``rot(delta) ~ I + 2 S(delta)``, so every attitude column is
twice P6's): ``dp+/drho = R_ref dt``, ``dp+/ddelta = -2 R_ref S(rho) dt``,
``drho+/drho = I + (C - S(omega)) dt``, ``drho+/ddelta = -2 g S(R_ref^T e3) dt``,
``ddelta+/ddelta = I - S(b) + b b^T`` (~ ``I - S(omega) dt / 2``, (5.137); P6 prints ``I``).
Process noise: the gyro noise (through ``-S(omega) rho`` and ``delta``) and a white
acceleration on ``rho``, both per-sample variances scaled by ``dt^2`` (notes §3.5).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.dataclass_params import param
from fma_estimator.core.attitude.interfaces import ProcessModel
from fma_estimator.core.attitude.rotations import rot_floats, compose_rodrigues, rodrigues_from_rotvec

Array = NDArray[np.float64]


@dataclass(frozen=True)
class VehicleParams:
    """Vehicle constants of the estimator (P6 §6.1 values as defaults)."""

    mass: float = param(0.56, 'vehicle mass (kg; P6: 0.56)', minimum=1e-3)  # kg
    thrust_coefficient: float = param(  # kappa, N s^2 / rad^2 (6.4)
        6.41e-6, 'kappa of f = kappa theta^2 (N s^2/rad^2) (6.4)', minimum=1e-12)
    kappa_perp: float = param(  # drag in the rotor plane, N s^2 / (rad m) (6.22)
        -1.1e-4, 'drag coefficient in the rotor plane (6.22), <= 0', maximum=0.0)
    kappa_par: float = param(  # drag along the thrust axis (6.23)
        -2.3e-4, 'drag coefficient along the thrust axis (6.23), <= 0', maximum=0.0)
    gravity: float = param(9.81, 'gravity (m/s^2)', minimum=0.1)  # m/s^2

    def check(self) -> None:
        for name in ('mass', 'thrust_coefficient', 'gravity'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        for name in ('kappa_perp', 'kappa_par'):
            if not math.isfinite(getattr(self, name)) or getattr(self, name) > 0.0:
                raise ValueError(f'{name} must be <= 0 (drag opposes the airspeed), '
                                 f'got {getattr(self, name)}')


class UwbProcess(ProcessModel):
    """P6 dynamics as an EKF-A process model (module docstring)."""

    def __init__(self, vehicle: VehicleParams, gyro_var: tuple[float, float, float],
                 accel_var: float, exact_error_kinematics: bool = True) -> None:
        """``gyro_var``: per-sample gyro variances (rad^2/s^2, (6.24)); ``accel_var``: the
        acceleration process noise (m^2/s^4, 9 in P6); ``exact_error_kinematics=False`` uses
        P6's literal ``ddelta+/ddelta = I``."""
        vehicle.check()
        self.v = vehicle
        self.gyro_var = tuple(float(g) for g in gyro_var)
        self.accel_var = float(accel_var)
        self.exact = bool(exact_error_kinematics)
        self._F = np.eye(9)
        self._Q = np.zeros((9, 9))
        blocks = [(0, 3), (0, 6), (3, 3), (3, 6)] + ([(6, 6)] if self.exact else [])
        self._F_index = np.array([9 * (r + i) + c + j for r, c in blocks for i in range(3) for j in range(3)])
        q_blocks = [(3, 3), (3, 6), (6, 3)]
        self._Q_index = np.array([9 * (r + i) + c + j for r, c in q_blocks for i in range(3) for j in range(3)]
                                 + [60, 70, 80])
        self._kp = vehicle.kappa_perp / vehicle.mass
        self._kz = vehicle.kappa_par / vehicle.mass

    def step(self, x: Array, R_ref: Array, u) -> Array:
        """The Euler step of the module docstring at any ``delta``."""
        gyro, c, theta_sum, dt = u
        w = np.asarray(gyro, dtype=float)
        R = R_ref @ rot_floats(*x[6:9])
        rho = x[3:6]
        drag = np.array([self._kp, self._kp, self._kz]) * theta_sum * rho
        out = np.empty(9)
        out[:3] = x[:3] + R @ rho * dt
        out[3:6] = rho + (np.array([0.0, 0.0, c]) + drag - np.cross(w, rho)
                          - self.v.gravity * R[2, :]) * dt
        out[6:9] = compose_rodrigues(x[6:9], rodrigues_from_rotvec(w * dt))
        return out

    def noise(self, x: Array, R_ref: Array, u) -> Array:
        return self.linearize(x, R_ref, u)[2]

    def linearize(self, x: Array, R_ref: Array, u) -> tuple[Array, Array, Array]:
        """``(f, F, Q)`` at ``delta = 0`` in float arithmetic (numpy's per-call overhead
        dominates at 9 states); falls back to numerical Jacobians when ``delta != 0``."""
        gyro, c, theta_sum, dt = u
        px, py, pz, ux, uy, uz, d0, d1, d2 = x.tolist()
        if d0 != 0.0 or d1 != 0.0 or d2 != 0.0:
            return self.step(x, R_ref, u), self.jacobian(x, R_ref, u), self._noise(ux, uy, uz, dt)
        wx, wy, wz = float(gyro[0]), float(gyro[1]), float(gyro[2])
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_ref.tolist()
        g = self.v.gravity
        cp, cz = self._kp * theta_sum, self._kz * theta_sum
        # rho' = c e3 + C rho - w x rho - g R^T e3
        ax = cp * ux - (wy * uz - wz * uy) - g * r20
        ay = cp * uy - (wz * ux - wx * uz) - g * r21
        az = c + cz * uz - (wx * uy - wy * ux) - g * r22
        ex, ey, ez = wx * dt, wy * dt, wz * dt
        t2 = ex * ex + ey * ey + ez * ez
        k = 0.5 + t2 / 24.0 if t2 < 1e-8 else math.tan(0.5 * math.sqrt(t2)) / math.sqrt(t2)
        bx, by, bz = k * ex, k * ey, k * ez
        x_p = np.array([px + (r00 * ux + r01 * uy + r02 * uz) * dt,
                        py + (r10 * ux + r11 * uy + r12 * uz) * dt,
                        pz + (r20 * ux + r21 * uy + r22 * uz) * dt,
                        ux + ax * dt, uy + ay * dt, uz + az * dt, bx, by, bz])
        m = -2.0 * dt                                   # -2 R_ref S(rho) dt
        n = -2.0 * g * dt                               # -2 g S(v) dt, v = R_ref^T e3
        vals = [r00 * dt, r01 * dt, r02 * dt, r10 * dt, r11 * dt, r12 * dt, r20 * dt, r21 * dt, r22 * dt,
                m * (r01 * uz - r02 * uy), m * (r02 * ux - r00 * uz), m * (r00 * uy - r01 * ux),
                m * (r11 * uz - r12 * uy), m * (r12 * ux - r10 * uz), m * (r10 * uy - r11 * ux),
                m * (r21 * uz - r22 * uy), m * (r22 * ux - r20 * uz), m * (r20 * uy - r21 * ux),
                1.0 + cp * dt, wz * dt, -wy * dt,       # I + (C - S(w)) dt
                -wz * dt, 1.0 + cp * dt, wx * dt,
                wy * dt, -wx * dt, 1.0 + cz * dt,
                0.0, -n * r22, n * r21, n * r22, 0.0, -n * r20, -n * r21, n * r20, 0.0]
        if self.exact:                                  # I - S(b) + b b^T
            vals += [1.0 + bx * bx, bz + bx * by, -by + bx * bz,
                     -bz + by * bx, 1.0 + by * by, bx + by * bz,
                     by + bz * bx, -bx + bz * by, 1.0 + bz * bz]
        F = self._F
        F.flat[self._F_index] = vals
        return x_p, F, self._noise(ux, uy, uz, dt)

    def _noise(self, ux: float, uy: float, uz: float, dt: float) -> Array:
        """``G diag(gyro_var, accel_var) G^T`` with ``G_rho = [S(rho) dt, I dt]``,
        ``G_delta = [I dt / 2, 0]``, written out in floats (``S(rho) diag(g) S(rho)^T`` and
        ``S(rho) diag(g) / 2``)."""
        g0, g1, g2 = self.gyro_var
        d2 = dt * dt
        a = self.accel_var
        h = 0.5 * d2
        q = 0.25 * d2
        rd = (0.0, -uz * g1 * h, uy * g2 * h, uz * g0 * h, 0.0, -ux * g2 * h, -uy * g0 * h, ux * g1 * h, 0.0)
        Q = self._Q
        Q.flat[self._Q_index] = [
            (g1 * uz * uz + g2 * uy * uy + a) * d2, -g2 * ux * uy * d2, -g1 * ux * uz * d2,
            -g2 * ux * uy * d2, (g0 * uz * uz + g2 * ux * ux + a) * d2, -g0 * uy * uz * d2,
            -g1 * ux * uz * d2, -g0 * uy * uz * d2, (g0 * uy * uy + g1 * ux * ux + a) * d2,
            *rd, rd[0], rd[3], rd[6], rd[1], rd[4], rd[7], rd[2], rd[5], rd[8],
            g0 * q, g1 * q, g2 * q]
        return Q
