"""Offboard position loop of the relaxed hover (P3 §4.1, §5.3) with rotation averaging.

Desired average acceleration of a damped second-order system (omega_n 1.5 rad/s, zeta 0.7):
a_des = a_ref - 2 zeta omega_n (v - v_ref) - omega_n^2 (d - d_ref), limited in norm; then
(3.20): n_des = (a_des - g) / ||a_des - g||, f_Sigma / m = ||a_des - g|| / (z_B . n).

Averaging (notes §3.6): at a relaxed hover the vehicle runs on a small circle (3.19) at the
spin rate; fed back raw, that circle becomes a constant tilt in the rotating frame and a
steady offset. With ``averaging`` the position and velocity fed back are their means over
the last hover period T_hvr (a moving window of the estimates).

Integral action (P3 §5.4 suggests it for the steady vertical offsets it observed): the
position error (after averaging) is integrated, each component clipped to
``integral_band`` first, and ``-integral_gain x integral`` (limited to
``max_integral_accel`` per axis) is added to a_des. ``integral_gain`` 0 gives P3's plain loop.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.dataclass_params import param


@dataclass(frozen=True)
class PositionLoopParams:
    natural_frequency: float = param(  # rad/s (P3 §5.3)
        1.5, 'position loop omega_n (rad/s, P3: 1.5)', minimum=0.05)
    damping_ratio: float = param(0.7, 'position loop zeta (P3: 0.7)', minimum=0.05)
    averaging: bool = param(  # mean of d, v over one hover period (notes §3.6)
        True, 'feed back position/velocity averaged over one rotation')
    max_accel: float = param(  # m/s^2, norm limit of a_des (horizontal + vertical)
        4.0, 'norm limit of the desired acceleration (m/s^2)', minimum=0.1)
    integral_gain: float = param(  # 1/s^3 on every axis, 0 = off
        1.0, 'integral gain on the position error (1/s^3), 0 = off', minimum=0.0)
    integral_band: float = param(  # m, error clipped to this before integrating
        0.3, 'error clip before integrating (m)', minimum=0.0)
    max_integral_accel: float = param(  # m/s^2 per axis
        2.0, 'clamp of the integral acceleration (m/s^2)', minimum=0.0)
    gravity: float = 9.81


class RelaxedHoverPositionLoop:
    """Position -> (f_Sigma / m, n_des^E) for one hover solution."""

    def __init__(self, params: PositionLoopParams, period: float, thrust_axis_cosine: float
                 ) -> None:
        if not 0.0 < thrust_axis_cosine <= 1.0:
            raise ValueError(f'z_B . n must be in (0, 1], got {thrust_axis_cosine}')
        self.params = params
        self.period = period
        self.cos_n = thrust_axis_cosine
        self._window: deque[tuple[float, NDArray[np.float64], NDArray[np.float64]]] = deque()
        self._integral = np.zeros(3)
        self._last_command: float | None = None

    def add_estimate(self, t: float, position: ArrayLike, velocity: ArrayLike) -> None:
        self._window.append((t, np.asarray(position, dtype=float).copy(),
                             np.asarray(velocity, dtype=float).copy()))
        span = self.period if (self.params.averaging and math.isfinite(self.period)) else 0.0
        while len(self._window) > 1 and self._window[0][0] < t - span:
            self._window.popleft()

    def feedback_state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(position, velocity) fed back: window means (averaging) or the newest estimate."""
        if not self._window:
            raise ValueError('no estimate yet')
        if not self.params.averaging or len(self._window) == 1:
            return self._window[-1][1], self._window[-1][2]
        pos = np.mean([w[1] for w in self._window], axis=0)
        vel = np.mean([w[2] for w in self._window], axis=0)
        return pos, vel

    def command(self, now: float, target: ArrayLike, target_velocity: ArrayLike = (0, 0, 0),
                target_accel: ArrayLike = (0, 0, 0)) -> tuple[float, NDArray[np.float64]]:
        """(f_Sigma / m in m/s^2, unit n_des^E) at time ``now`` (s, for the integral)."""
        p = self.params
        pos, vel = self.feedback_state()
        error = pos - np.asarray(target, dtype=float)
        if self._last_command is not None and p.integral_gain > 0:
            dt = min(max(now - self._last_command, 0.0), 0.1)
            self._integral += np.clip(error, -p.integral_band, p.integral_band) * dt
            limit = p.max_integral_accel / p.integral_gain
            self._integral = np.clip(self._integral, -limit, limit)
        self._last_command = now
        a_des = (np.asarray(target_accel, dtype=float) - p.integral_gain * self._integral
                 - 2 * p.damping_ratio * p.natural_frequency * (vel - np.asarray(target_velocity))
                 - p.natural_frequency ** 2 * (pos - np.asarray(target, dtype=float)))
        norm = float(np.linalg.norm(a_des))
        if norm > p.max_accel:
            a_des *= p.max_accel / norm
        thrust = a_des + np.array([0.0, 0.0, p.gravity])          # a_des - g
        length = float(np.linalg.norm(thrust))
        return length / self.cos_n, thrust / length
