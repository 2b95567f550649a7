"""Accelerometer measurement model of P6 (6.9), (6.18): the drag force seen in the body frame.

With the thrust ``c = kappa sum(theta_i^2) / m`` known from the motor speeds, the specific
force minus the thrust is the aerodynamic force (6.5)-(6.7) over the mass, linear in the body
velocity ``rho = x[3:6]``::

    z_tilde = z_acc - c e3 = (K_aero theta_sum / m) rho + eta_acc      (6.18), notes' erratum

so each axis ``i`` is the scalar ``h_i = C_i rho_i`` with ``C = (kappa_perp, kappa_perp,
kappa_par) theta_sum / m`` and ``H_i = C_i`` on entry ``3 + i``. It observes the airspeed
(no wind: the velocity), which is what makes yaw observable in P6 (body velocity from the
accelerometer, world velocity from the ranges).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fma_estimator.core.attitude.interfaces import ScalarLinearization, ScalarMeasurementModel

Array = NDArray[np.float64]


class AccelerometerAxis(ScalarMeasurementModel):
    """One body axis of (6.18); :meth:`set` loads the drag gain ``C_i`` and the variance."""

    def __init__(self, axis: int, n_states: int = 9) -> None:
        if axis not in (0, 1, 2):
            raise ValueError(f'axis must be 0, 1 or 2, got {axis}')
        self.i = 3 + axis
        self._H = np.zeros(n_states)
        self.gain = 0.0
        self.var = 1.0

    def set(self, gain: float, variance: float) -> 'AccelerometerAxis':
        self.gain, self.var = float(gain), float(variance)
        self._H[self.i] = self.gain
        return self

    def linearize_scalar(self, x: Array, R_ref: Array) -> ScalarLinearization:
        """``(C_i rho_i, H row, variance)`` (6.18)."""
        return ScalarLinearization(self.gain * float(x[self.i]), self._H, self.var)
