"""Conservative convex input limits of the interception MPC (P2 §2.2, (2.11)-(2.17)).

The true thrust limit (2.11) is a spherical shell around gravity, which is not convex.
P2 replaces it by a gravity-aligned box on the per-axis accelerations whose corners lie
inside the f_max sphere (2.12)-(2.15), and the body-rate limit by a per-axis jerk box
|j_k| <= f_min * omega_max / sqrt(3) (2.16)-(2.17).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.dataclass_params import param

GRAVITY = 9.81


@dataclass(frozen=True)
class AxisLimits:
    """Acceleration box [acc_min, acc_max] (m/s^2) and jerk bound |j| <= jerk_max (m/s^3)."""

    acc_min: float
    acc_max: float
    jerk_max: float

    def __post_init__(self) -> None:
        values = (self.acc_min, self.acc_max, self.jerk_max)
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f'axis limits must be finite, got {values}')
        if not self.acc_min < self.acc_max:
            raise ValueError(f'acc_min {self.acc_min} must be below acc_max {self.acc_max}')
        if self.jerk_max <= 0.0:
            raise ValueError(f'jerk_max must be > 0, got {self.jerk_max}')


@dataclass(frozen=True)
class InterceptionLimits:
    """The three per-axis boxes (x, y, z) of the decoupled problem."""

    axes: tuple[AxisLimits, AxisLimits, AxisLimits]

    @classmethod
    def symmetric(cls, acc_max: float, jerk_max: float) -> InterceptionLimits:
        """Every axis |a| <= acc_max and |j| <= jerk_max (the P2 §3 test problems: 7, 70)."""
        axis = AxisLimits(-acc_max, acc_max, jerk_max)
        return cls((axis, axis, axis))

    @classmethod
    def from_vehicle(cls, f_min: float, f_max: float, omega_max: float,
                     horizontal_acc: float | None = None, gravity: float = GRAVITY
                     ) -> InterceptionLimits:
        """Boxes inside the thrust shell (2.12)-(2.15) and the jerk bound (2.17).

        ``horizontal_acc`` = None splits f_max equally (2.33): a with 2a^2 + (a+g)^2 = f_max^2
        (7.31 m/s^2 for f_max = 20). Otherwise the x/y boxes are +-horizontal_acc and the z
        box gets what is left of f_max (P2 §4.3 box selection).
        """
        if not 0.0 < f_min < gravity < f_max:
            raise ValueError(f'need 0 < f_min < g < f_max, got f_min={f_min}, f_max={f_max}')
        if omega_max <= 0.0:
            raise ValueError(f'omega_max must be > 0, got {omega_max}')
        if horizontal_acc is None:
            # 3 a^2 + 2 g a + g^2 - f_max^2 = 0, positive root
            a = (-2.0 * gravity + math.sqrt(4.0 * gravity**2 - 12.0 * (gravity**2 - f_max**2))) / 6.0
            ax, az = a, a
        else:
            ax = float(horizontal_acc)
            rest = f_max**2 - 2.0 * ax**2
            if ax <= 0.0 or rest <= gravity**2:
                raise ValueError(f'horizontal_acc {ax} leaves no vertical acceleration inside '
                                 f'f_max={f_max}')
            az = math.sqrt(rest) - gravity
        jerk = f_min * omega_max / math.sqrt(3.0)
        horizontal = AxisLimits(-ax, ax, jerk)
        return cls((horizontal, horizontal, AxisLimits(f_min - gravity, az, jerk)))

    def acc_bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(3,) lower and upper acceleration bounds."""
        return (np.array([a.acc_min for a in self.axes]), np.array([a.acc_max for a in self.axes]))


@dataclass(frozen=True)
class VehicleInputLimits:
    """The vehicle's input limits of P2 §4 as the ``mpc`` node declares them; :meth:`boxes`
    turns them into the per-axis boxes (:meth:`InterceptionLimits.from_vehicle`)."""

    f_min: float = param(5.0, 'min mass-normalised thrust (m/s^2), P2 §4', minimum=0.01)
    f_max: float = param(20.0, 'max mass-normalised thrust (m/s^2), P2 §4', minimum=0.01)
    omega_max: float = param(25.0, 'body-rate limit (rad/s), P2 §4', minimum=0.01)
    horizontal_acc: float = param(
        0.0, 'x/y acceleration box (m/s^2); 0 = split f_max equally (2.33)', minimum=0.0)

    def boxes(self) -> InterceptionLimits:
        return InterceptionLimits.from_vehicle(self.f_min, self.f_max, self.omega_max,
                                               self.horizontal_acc or None)
