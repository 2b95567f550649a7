"""Template for a new measurement model (Crazyflie ``mm_*.c`` style): a range to an anchor.

Copy this file to add a sensor. A measurement model answers, for the filter's state
``x = (xi, delta)`` (attitude error last, ``R = R_ref rot(delta)`` (5.21)) and the frozen
reference ``R_ref``:

1. ``predict(x, R_ref)``: the noise-free measurement ``h(x, R_ref, 0)`` (5.23);
2. ``jacobian(x, R_ref)``: ``H = dh/dx`` (5.99), evaluated by EKF-A at the prior, where
   ``delta = 0``; an attitude-dependent measurement differentiates through
   ``rot(delta) ~ I + 2 S(delta)`` (Rodrigues scale: twice the rotation-vector Jacobian);
3. ``noise(x, R_ref)``: ``M Sigma_zeta M^T`` (5.95);
4. optionally ``linearize`` (all three in one call: the fast path for EKF-A),
   ``predict_points`` (vectorised ``h`` over ``(2n, n)`` sigma points for UKF-A) and
   ``innovation`` (``z - z_hat``; wrap angles there).

Then ``ekf.update(model, z)`` (Steps 3 and 4 of EKF-A) or ``ukf.update(model, z)``; pass
``max_nis=...`` for an outlier gate on ``y^2 / S``. The unit tests check every model's
Jacobian against :func:`.models.numerical_jacobian`: add yours there.

The example: UWB-style range ``h = |p - p_anchor|`` with the world position ``p`` at
``x[position_index : position_index + 3]``; ``H = [(p - p_anchor)^T / |p - p_anchor|, 0]``
(the attitude does not enter; at ``p = p_anchor`` the direction is undefined and
``(1, 0, 0)`` is used, like the Crazyflie).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .models import MeasurementModel

Array = NDArray[np.float64]


class RangeMeasurement(MeasurementModel):
    """Scalar range to a fixed anchor (the template)."""

    def __init__(self, anchor: ArrayLike, sigma: float, n_states: int, position_index: int = 0) -> None:
        self.anchor = np.asarray(anchor, dtype=float).reshape(3)
        if not sigma > 0.0:
            raise ValueError(f'range noise sigma must be > 0, got {sigma}')
        self.var = float(sigma) ** 2
        self.i = int(position_index)
        if not 0 <= self.i <= n_states - 6:
            raise ValueError(f'position_index {position_index} does not fit a {n_states}-state filter '
                             '(the last 3 entries are the attitude error)')
        self._H = np.zeros((1, n_states))

    def predict(self, x: Array, R_ref: Array) -> Array:
        """``h = |p - p_anchor|`` (5.23)."""
        return np.array([np.linalg.norm(x[self.i:self.i + 3] - self.anchor)])

    def predict_points(self, X: Array, R_ref: Array) -> Array:
        """:meth:`predict` of every sigma point (5.117), ``(2n, 1)``."""
        return np.linalg.norm(X[:, self.i:self.i + 3] - self.anchor, axis=1)[:, None]

    def jacobian(self, x: Array, R_ref: Array) -> Array:
        """``H = dh/dx`` (5.99)."""
        return self.linearize(x, R_ref)[1].copy()

    def noise(self, x: Array, R_ref: Array) -> Array:
        """``Sigma_zeta`` (5.101)."""
        return np.array([[self.var]])

    def linearize(self, x: Array, R_ref: Array):
        """``(h, H, variance)`` with ``h`` and the variance as floats (EKF-A scalar path)."""
        d = x[self.i:self.i + 3] - self.anchor
        dx, dy, dz = d.tolist()
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        H = self._H
        if r < 1e-9:
            H[0, self.i:self.i + 3] = (1.0, 0.0, 0.0)
        else:
            H[0, self.i], H[0, self.i + 1], H[0, self.i + 2] = dx / r, dy / r, dz / r
        return r, H, self.var
