"""IMU error model: white noise (given as densities) and constant biases.

MuJoCo's gyro/accelerometer sensors give the true body rate and specific force;
MuJoCo no longer applies sensor noise itself, so it is added here.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.config import ImuConfig


class ImuModel:
    """Adds the configured noise and bias to true gyro and accelerometer readings."""

    def __init__(self, config: ImuConfig, rng: np.random.Generator) -> None:
        self.config = config
        self.rng = rng
        self.gyro_bias = np.asarray(config.gyro_bias, dtype=float)
        self.accel_bias = np.asarray(config.accel_bias, dtype=float)
        self.gyro_std = config.gyro_std
        self.accel_std = config.accel_std
        self._noise = np.empty((0, 6))
        self._next = 0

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
        gyro = gyro_true + self.gyro_bias + self.gyro_std * noise[:3]
        accel = accel_true + self.accel_bias + self.accel_std * noise[3:]
        return gyro, accel
