"""Static calibration of P4 §5.2: gyro bias, frame misalignment, per-propeller thrust factors.

* Gyro bias: the mean gyro output over the first ``initial_window`` seconds after power-on
  (vehicle at rest), refined whenever the offboard estimate shows a stationary hover for
  ``hover_window`` seconds (the true rates are then zero).
* Frame misalignment: in that hover the thrust points straight up, so the mean roll and pitch
  the offboard side measures are the misalignment of the measurement frame.
* Thrust factors gamma_i (f_i = gamma_i f_i^c), eq. (4.31): zero moments and collective g
  from the hover thrust commands f_i^c, solved with :func:`numpy.linalg.lstsq` (exact when the
  4x4 system is regular).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_failsafe.core.blind_hover.params import GRAVITY, CalibrationParams


def thrust_factor_matrix(commanded: ArrayLike, arm_length: float, torque_to_thrust: float,
                         mass: float) -> NDArray[np.float64]:
    """The matrix of eq. (4.31) for hover thrust commands f^c (N, propellers 1..4)."""
    f = np.asarray(commanded, dtype=float).reshape(4)
    l, k = arm_length, torque_to_thrust
    return np.array([[0.0, l * f[1], 0.0, -l * f[3]],
                     [-l * f[0], 0.0, l * f[2], 0.0],
                     [k * f[0], -k * f[1], k * f[2], -k * f[3]],
                     f / mass])


def thrust_factors(commanded: ArrayLike, arm_length: float, torque_to_thrust: float,
                   mass: float, gravity: float = GRAVITY) -> NDArray[np.float64]:
    """gamma_1..4 of eq. (4.31): the factors that make the hover commands f^c balance."""
    f = np.asarray(commanded, dtype=float).reshape(-1)
    if f.shape != (4,) or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError(f'thrust calibration needs 4 positive hover thrusts, got {f.tolist()}')
    a = thrust_factor_matrix(f, arm_length, torque_to_thrust, mass)
    gamma, *_ = np.linalg.lstsq(a, np.array([0.0, 0.0, 0.0, gravity]), rcond=None)
    return gamma


@dataclass
class _Mean:
    total: NDArray[np.float64]
    count: int = 0
    start: float = math.nan

    def add(self, t: float, value: ArrayLike) -> None:
        if self.count == 0:
            self.start = t
        self.total = self.total + np.asarray(value, dtype=float)
        self.count += 1

    def mean(self) -> NDArray[np.float64]:
        return self.total / max(self.count, 1)

    def clear(self, size: int) -> None:
        self.total, self.count, self.start = np.zeros(size), 0, math.nan


class Calibrator:
    """Collects the averages of P4 §5.2 while the vehicle rests or hovers.

    :meth:`on_gyro` every cycle; :meth:`on_hover_sample` with each offboard update (roll,
    pitch, speed, rate norm) together with the mean collective command and the hover
    thrust commands f^c since the previous update."""

    def __init__(self, vehicle, params: CalibrationParams | None = None,
                 gravity: float = GRAVITY) -> None:
        self.vehicle = vehicle
        self.params = params or CalibrationParams()
        self.gravity = gravity
        self.gyro_bias = np.zeros(3)
        self.misalignment = np.zeros(2)          # roll, pitch (rad)
        self.gamma = np.ones(4)
        self.initial_done = False
        self.hover_calibrations = 0
        self._boot = _Mean(np.zeros(3))
        self._hover_gyro = _Mean(np.zeros(3))
        self._hover_angles = _Mean(np.zeros(2))
        self._hover_thrust = _Mean(np.zeros(4))
        self._first_time: float | None = None
        self.events: list[str] = []              # drained by the node

    @property
    def thrust_scale(self) -> float:
        """Mean thrust factor: the collective the motors give per commanded collective."""
        return float(np.mean(self.gamma))

    def on_gyro(self, t: float, gyro: ArrayLike, motors_on: bool, hovering: bool) -> None:
        if not self.params.enabled:
            return
        if self._first_time is None:
            self._first_time = t
        if not self.initial_done:
            if motors_on:                       # took off before the window closed
                self._finish_boot()
            elif t - self._first_time < self.params.initial_window:
                self._boot.add(t, gyro)
            else:
                self._finish_boot()
        if hovering:
            self._hover_gyro.add(t, gyro)

    def _finish_boot(self) -> None:
        self.initial_done = True
        if self._boot.count:
            self.gyro_bias = self._boot.mean()
            self.events.append(f'gyro bias at power-on: {np.round(self.gyro_bias, 5).tolist()} '
                               f'rad/s ({self._boot.count} samples)')

    def is_stationary(self, speed: float, rate: float) -> bool:
        p = self.params
        return speed < p.hover_max_speed and rate < p.hover_max_rate

    def on_hover_sample(self, t: float, stationary: bool, roll: float, pitch: float,
                        thrust_commands: ArrayLike | None) -> None:
        """An offboard update; ``stationary`` from :meth:`is_stationary` while flying."""
        if not self.params.enabled:
            return
        if not stationary:
            self._hover_gyro.clear(3)
            self._hover_angles.clear(2)
            self._hover_thrust.clear(4)
            return
        self._hover_angles.add(t, (roll, pitch))
        if thrust_commands is not None:
            self._hover_thrust.add(t, thrust_commands)
        if t - self._hover_angles.start >= self.params.hover_window and \
                self._hover_gyro.count > 0:
            self.gyro_bias = self._hover_gyro.mean()
            self.misalignment = self._hover_angles.mean()
            msg = (f'hover calibration: gyro bias {np.round(self.gyro_bias, 5).tolist()} rad/s, '
                   f'misalignment {np.round(np.degrees(self.misalignment), 3).tolist()} deg')
            if self._hover_thrust.count:
                v = self.vehicle
                try:
                    self.gamma = thrust_factors(self._hover_thrust.mean(), v.arm_length,
                                                v.torque_to_thrust, v.mass, self.gravity)
                    msg += f', gamma {np.round(self.gamma, 4).tolist()}'
                except ValueError:
                    pass
            self.hover_calibrations += 1
            self.events.append(msg)
            self._hover_gyro.clear(3)
            self._hover_angles.clear(2)
            self._hover_thrust.clear(4)
