"""UWB range measurement model (6.10), after the template ``attitude/mm_template.py``.

``h = |p - p_anchor|`` with the world position ``p = x[0:3]``;
``H = [(p - p_anchor)^T / |p - p_anchor|, 0, 0]`` (notes §3.6). The attitude does not enter.
One instance serves every anchor: :meth:`RangeModel.set` loads the anchor and the noise of
the measurement at hand (the range message carries its own variance).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fma_estimator.core.attitude.models import MeasurementModel

Array = NDArray[np.float64]


class RangeModel(MeasurementModel):
    """Scalar range from the tag (at the vehicle's centre) to one anchor."""

    def __init__(self, n_states: int = 9) -> None:
        self._H = np.zeros(n_states)
        self.anchor = (0.0, 0.0, 0.0)
        self.var = 1.0

    def set(self, anchor: tuple[float, float, float], variance: float) -> 'RangeModel':
        """Use anchor position ``anchor`` (m) and measurement variance ``variance`` (m^2)."""
        self.anchor = anchor
        self.var = float(variance)
        return self

    def predict(self, x: Array, R_ref: Array) -> Array:
        return np.array([self.linearize(x, R_ref)[0]])

    def jacobian(self, x: Array, R_ref: Array) -> Array:
        return self.linearize(x, R_ref)[1].reshape(1, -1).copy()

    def noise(self, x: Array, R_ref: Array) -> Array:
        return np.array([[self.var]])

    def predict_points(self, X: Array, R_ref: Array) -> Array:
        return np.linalg.norm(X[:, 0:3] - np.asarray(self.anchor), axis=1)[:, None]

    def linearize(self, x: Array, R_ref: Array) -> tuple[float, Array, float]:
        """``(h, H, variance)``: floats and a 1-D row, the EKF-A scalar fast path."""
        ax, ay, az = self.anchor
        dx, dy, dz = x[0] - ax, x[1] - ay, x[2] - az
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        H = self._H
        if r < 1e-9:
            H[0], H[1], H[2] = 1.0, 0.0, 0.0          # direction undefined on the anchor
        else:
            H[0], H[1], H[2] = dx / r, dy / r, dz / r
        return r, H, self.var
