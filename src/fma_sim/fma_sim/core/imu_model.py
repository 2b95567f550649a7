"""IMU error model: white noise (given as densities) and constant biases.

MuJoCo's gyro/accelerometer sensors give the true body rate and specific force;
MuJoCo no longer applies sensor noise itself, so it is added here. A real IMU also has
scale-factor errors, misaligned axes and biases that wander (a random walk); those come from
the vehicle's :class:`~fma_sim.core.vehicle_imperfections.VehicleImperfections` when given:
``measured = M true + bias(t) + noise``. Their vibration noise comes from the propellers: it
scales with :attr:`ImuModel.vibration_scale` (the simulation sets it to the mean rotor speed over
the hover speed; zero with the motors off, so a vehicle on the floor is still).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.config import ImuConfig
from fma_sim.core.vehicle_imperfections import VehicleImperfections


class ImuModel:
    """Adds the configured noise and bias to true gyro and accelerometer readings."""

    def __init__(self, config: ImuConfig, rng: np.random.Generator,
                 imperfections: VehicleImperfections | None = None,
                 walk_rng: np.random.Generator | None = None) -> None:
        self.config = config
        self.rng = rng
        self.gyro_bias = np.asarray(config.gyro_bias, dtype=float)
        self.accel_bias = np.asarray(config.accel_bias, dtype=float)
        self.gyro_std = config.gyro_std
        self.accel_std = config.accel_std
        self._noise = np.empty((0, 6))
        self._next = 0
        self.exact = imperfections is None or imperfections.imu_neutral
        if not self.exact:
            self.gyro_matrix, self.accel_matrix = imperfections.sensor_matrices()
            dt = 1.0 / config.rate_hz
            self.gyro_walk = imperfections.gyro_bias_walk * np.sqrt(dt)
            self.accel_walk = imperfections.accel_bias_walk * np.sqrt(dt)
            self.walk_rng = walk_rng or np.random.default_rng(0)
            self.vibration = np.concatenate([imperfections.gyro_vibration_std,
                                             imperfections.accel_vibration_std])
            self.vibration_scale = 0.0

    def _draw(self) -> np.ndarray:
        """Standard normal 6-vectors, drawn in blocks (one RNG call per 4096 samples)."""
        if self._next >= len(self._noise):
            self._noise = self.rng.standard_normal((4096, 6))
            self._next = 0
        row = self._noise[self._next]
        self._next += 1
        return row

    def measure(self, gyro_true: NDArray[np.float64],
                accel_true: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        noise = self._draw()
        if not self.exact:
            return self._measure_imperfect(gyro_true, accel_true, noise)
        gyro = gyro_true + self.gyro_bias + self.gyro_std * noise[:3]
        accel = accel_true + self.accel_bias + self.accel_std * noise[3:]
        return gyro, accel

    def _measure_imperfect(self, gyro_true, accel_true, noise):
        if self.gyro_walk or self.accel_walk:
            step = self.walk_rng.standard_normal(6)
            self.gyro_bias = self.gyro_bias + self.gyro_walk * step[:3]
            self.accel_bias = self.accel_bias + self.accel_walk * step[3:]
        gyro = self.gyro_matrix @ gyro_true + self.gyro_bias + self.gyro_std * noise[:3]
        accel = self.accel_matrix @ accel_true + self.accel_bias + self.accel_std * noise[3:]
        if self.vibration_scale > 0.0 and self.vibration.any():
            shake = self.vibration_scale * self.vibration * self.walk_rng.standard_normal(6)
            gyro, accel = gyro + shake[:3], accel + shake[3:]
        return gyro, accel
