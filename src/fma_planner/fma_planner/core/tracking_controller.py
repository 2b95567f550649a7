"""Cascaded offboard tracking controller: position -> thrust direction -> body-rate command.

The structure of P4 §2.3/§4.2 and P3 §4 (pure numpy, SI units, world ENU, body FLU):

1. **Position loop.** Every axis is made a damped second-order system (P3 §4; P4 (4.24)-(4.25)
   use the same form on velocity)::

       a_des = a_ref + 2 zeta omega_n (v_ref - v) + omega_n^2 (p_ref - p) + e_z k_i integral(p_ref,z - p_z)

   with the FMA values omega_n = 2.0 rad/s, zeta = 0.7 (P4 §4.2; P3 uses 1.5 / 0.7). The optional
   integral acts on z only, integrates the z error clipped to +-``integral_band`` (so a step
   does not wind it up), is clamped (``max_integral_accel``) and frozen while the thrust
   saturates (anti-windup).
2. **Thrust.** From (4.1)/(4.16), ``x'' = R c^B + g``: the specific force needed is
   ``f = a_des - g``; the desired thrust direction is ``z_des = f / |f|`` (P3 (3.20):
   n_des = (a_des - g)/|a_des - g|). Before that, ``f`` is limited: vertical part in
   [c_min, c_max], horizontal part to ``f_z tan(max_tilt)``, and the norm to c_max (the
   horizontal part gives way first). The collective is ``c = f . z_B`` — the part of ``f`` the
   current thrust axis can produce, so a tilt error does not turn into unwanted acceleration
   (at hover ``c = g / (cos theta cos phi)``, cf. P4 (4.30)) — clipped to [c_min, c_max].
3. **Attitude loop (reduced attitude first, then yaw).** The desired attitude ``R_des`` has
   body z = z_des and heading yaw_ref. The body-frame error quaternion ``q_e = q^-1 q_des`` is
   split as ``q_e = q_tilt q_yaw`` with ``q_yaw`` a rotation about body z and ``q_tilt`` a
   rotation about an axis in the body x-y plane (the tilt that aligns z_B with z_des). With
   ``q_e = (w, x, y, z)``::

       q_yaw  = (w, 0, 0, z) / sqrt(w^2 + z^2)
       q_tilt = (sqrt(w^2 + z^2), (w x - y z), (w y + x z), 0) / sqrt(w^2 + z^2)

   The body-rate command drives each part to zero as a first-order system,
   ``(p, q) = rotvec(q_tilt)_xy / tau_tilt`` and ``r = angle(q_yaw) / tau_yaw``: the linear
   law of P4 (4.24) (rate = -angle / tau) generalised to large angles, with the tilt
   corrected faster than the heading because only the tilt moves the vehicle.
4. **Feed-forward rates (optional).** For a reference jerk ``j``, the desired thrust axis
   turns at ``z_des' = (j - (z_des . j) z_des) / |f|``; the body rates
   ``R^T (z_des x z_des')`` are added to (p, q).

The onboard firmware tracks (p, q, r) with its own rate loop (P4 (4.26)); the command rates are
clipped to +-max_rate.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.dataclass_params import param
from fma_msgs_py.quaternion import matrix_from_xyzw, multiply_xyzw, xyzw_from_matrix

GRAVITY = 9.81
_E3 = np.array([0.0, 0.0, 1.0])
_CONJUGATE = np.array([-1.0, -1.0, -1.0, 1.0])   # q * _CONJUGATE = q^-1 for a unit q


@dataclass(frozen=True)
class ControllerGains:
    """Gains and limits of :class:`TrackingController` (SI units)."""

    natural_frequency: float = param(
        2.0, 'position loop natural frequency omega_n (rad/s)', minimum=0.01)
    damping_ratio: float = param(0.7, 'position loop damping ratio zeta', minimum=0.01)
    integral_gain: float = param(1.0, 'integral gain on the z error (1/s^3), 0 = off', minimum=0.0)
    max_integral_accel: float = param(
        1.0, 'clamp of the integral acceleration (m/s^2)', minimum=0.0)
    integral_band: float = param(
        0.1, 'z error clipped to this before integrating (m)', minimum=1e-3)
    max_tilt: float = param(
        math.radians(35.0), 'max tilt of the desired thrust axis (deg)',
        minimum=1.0, maximum=85.0, degrees=True)
    min_thrust: float = param(2.0, 'c_min, mass-normalised collective (m/s^2)', minimum=0.0)
    max_thrust: float = param(25.0, 'c_max, mass-normalised collective (m/s^2)', minimum=1.0)
    tilt_time_constant: float = param(
        0.12, 'reduced-attitude (tilt) time constant (s)', minimum=0.005)
    yaw_time_constant: float = param(0.4, 'yaw time constant (s)', minimum=0.005)
    max_rate: float = param(10.0, 'clip of every commanded body rate (rad/s)', minimum=0.1)
    feedforward_rates: bool = param(True, 'add body rates from the reference jerk')
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        positive = ('natural_frequency', 'damping_ratio', 'min_thrust', 'max_thrust',
                    'tilt_time_constant', 'yaw_time_constant', 'max_rate', 'gravity')
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'controller parameter {name} must be > 0, got {value}')
        if not (0.0 <= self.integral_gain < 1e3 and 0.0 <= self.max_integral_accel < 1e3
                and self.integral_band > 0):
            raise ValueError('controller integral_gain / max_integral_accel must be >= 0, '
                             'integral_band > 0')
        if not 0.0 < self.max_tilt < math.radians(89.0):
            raise ValueError(f'controller max_tilt must be in (0, 89 deg), got {self.max_tilt}')
        if self.min_thrust >= self.max_thrust:
            raise ValueError(f'controller min_thrust {self.min_thrust} must be < max_thrust '
                             f'{self.max_thrust}')
        if self.max_thrust < self.gravity:
            raise ValueError(f'controller max_thrust {self.max_thrust} cannot hold gravity')


@dataclass(frozen=True)
class Reference:
    """What the vehicle should do now (world frame)."""

    position: NDArray[np.float64]
    velocity: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    acceleration: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    yaw: float = 0.0
    jerk: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    yaw_rate: float = 0.0

    def is_finite(self) -> bool:
        return bool(all(np.all(np.isfinite(v)) for v in
                        (self.position, self.velocity, self.acceleration, self.jerk))
                    and math.isfinite(self.yaw) and math.isfinite(self.yaw_rate))


@dataclass(frozen=True)
class ControlOutput:
    """The command (the fields of :class:`fma_msgs_py.records.RadioCommand`) plus diagnostics."""

    thrust: float                              # c, m/s^2
    rates: tuple[float, float, float]          # p, q, r, rad/s (body)
    desired_acceleration: NDArray[np.float64]  # a_des after limits, world
    desired_thrust_axis: NDArray[np.float64]   # z_des, world
    tilt_error: float                          # rad, angle between z_B and z_des
    yaw_error: float                           # rad
    position_error: NDArray[np.float64]        # p_ref - p
    saturated: bool                            # thrust or tilt limit active


def desired_attitude(thrust_axis: NDArray[np.float64], yaw: float) -> NDArray[np.float64]:
    """Rotation matrix with body z = ``thrust_axis`` and heading ``yaw`` (body x in the
    vertical plane of (cos yaw, sin yaw, 0))."""
    heading = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    y_axis = np.cross(thrust_axis, heading)
    y_axis /= np.linalg.norm(y_axis)        # |tilt| < 89 deg: never parallel
    x_axis = np.cross(y_axis, thrust_axis)
    return np.column_stack([x_axis, y_axis, thrust_axis])


def split_tilt_yaw(q_error: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """Split a body-frame error quaternion into (tilt rotation vector, yaw angle), see step 3."""
    x, y, z, w = np.asarray(q_error, dtype=float)
    if w < 0:                               # shortest rotation
        x, y, z, w = -x, -y, -z, -w
    n = math.hypot(w, z)
    if n < 1e-9:                            # pure 180 deg tilt: yaw undefined, take none
        return math.pi * np.array([x, y, 0.0]) / max(math.hypot(x, y), 1e-12), 0.0
    tilt = np.array([(w * x - y * z) / n, (w * y + x * z) / n, 0.0])
    sin_half = float(np.linalg.norm(tilt))
    angle = 2.0 * math.atan2(sin_half, n)
    tilt_vector = tilt * (angle / sin_half) if sin_half > 1e-12 else 2.0 * tilt
    yaw = 2.0 * math.atan2(z, w)
    return tilt_vector, yaw


class TrackingController:
    """Position -> attitude -> body-rate cascade; call :meth:`update` once per command."""

    def __init__(self, gains: ControllerGains | None = None) -> None:
        self.gains = gains or ControllerGains()
        self.integral = 0.0            # integral of the z position error, m s
        self._last_saturated = False

    def reset(self) -> None:
        """Forget the integral (call when arming)."""
        self.integral = 0.0
        self._last_saturated = False

    def limit_specific_force(self, force: NDArray[np.float64]) -> tuple[NDArray[np.float64], bool]:
        """Apply the thrust and tilt limits to ``f = a_des - g`` (step 2)."""
        g = self.gains
        fz = float(np.clip(force[2], g.min_thrust, g.max_thrust))
        horizontal = force[:2].copy()
        h_max = fz * math.tan(g.max_tilt)
        h_max = min(h_max, math.sqrt(max(g.max_thrust ** 2 - fz ** 2, 0.0)))
        h = float(np.linalg.norm(horizontal))
        if h > h_max:
            horizontal *= h_max / h
        limited = np.array([horizontal[0], horizontal[1], fz])
        saturated = bool(abs(fz - force[2]) > 1e-9 or h > h_max)
        return limited, saturated

    def update(self, position: ArrayLike, velocity: ArrayLike, quaternion: ArrayLike,
               reference: Reference, dt: float) -> ControlOutput:
        """One command from the estimated state (world position/velocity, attitude x,y,z,w)."""
        g = self.gains
        p = np.asarray(position, dtype=float)
        v = np.asarray(velocity, dtype=float)
        rot = matrix_from_xyzw(quaternion)
        wn, zeta = g.natural_frequency, g.damping_ratio
        pos_err = reference.position - p
        vel_err = reference.velocity - v
        if g.integral_gain > 0 and not self._last_saturated and dt > 0:
            limit = g.max_integral_accel / g.integral_gain
            error = float(np.clip(pos_err[2], -g.integral_band, g.integral_band))
            self.integral = float(np.clip(self.integral + error * dt, -limit, limit))
        a_des = reference.acceleration + 2 * zeta * wn * vel_err + wn ** 2 * pos_err
        a_des[2] += g.integral_gain * self.integral
        force, saturated = self.limit_specific_force(a_des + np.array([0.0, 0.0, g.gravity]))
        f_norm = float(np.linalg.norm(force))
        z_des = force / f_norm
        body_z = rot[:, 2]
        thrust = float(np.clip(force @ body_z, g.min_thrust, g.max_thrust))
        saturated = saturated or thrust != force @ body_z
        self._last_saturated = saturated

        q_now = xyzw_from_matrix(rot)
        q_des = xyzw_from_matrix(desired_attitude(z_des, reference.yaw))
        tilt_vec, yaw_err = split_tilt_yaw(multiply_xyzw(q_now * _CONJUGATE, q_des))
        rates = np.array([tilt_vec[0] / g.tilt_time_constant, tilt_vec[1] / g.tilt_time_constant,
                          yaw_err / g.yaw_time_constant])
        if g.feedforward_rates:
            jerk = reference.jerk
            z_dot = (jerk - (z_des @ jerk) * z_des) / f_norm
            rates[:2] += (rot.T @ np.cross(z_des, z_dot))[:2]
            rates[2] += reference.yaw_rate * body_z[2]
        rates = np.clip(rates, -g.max_rate, g.max_rate)
        tilt_err = math.acos(float(np.clip(body_z @ z_des, -1.0, 1.0)))
        return ControlOutput(thrust=thrust, rates=(float(rates[0]), float(rates[1]),
                                                   float(rates[2])),
                             desired_acceleration=force - np.array([0.0, 0.0, g.gravity]),
                             desired_thrust_axis=z_des, tilt_error=tilt_err, yaw_error=yaw_err,
                             position_error=pos_err, saturated=saturated)


def blind_hover_thrust(quaternion: ArrayLike | None, gravity: float = GRAVITY,
                       max_tilt: float = math.radians(60.0)) -> float:
    """Collective to hold height at the last known attitude, c = g / (cos theta cos phi)
    (P4 (4.30)); plain g without an attitude. Used while mocap is lost."""
    if quaternion is None:
        return gravity
    cos_tilt = float(matrix_from_xyzw(quaternion)[2, 2])
    return gravity / max(cos_tilt, math.cos(max_tilt))
