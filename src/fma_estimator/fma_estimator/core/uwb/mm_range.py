"""The range measurement model (P6 (6.10)), the one of fma (the EKF-A bench and tests use it too).

``h = |p - p_anchor|`` with the world position ``p = x[i:i+3]`` (``i = position_index``, 0 in
P6's 9-state filter); ``H = [(p - p_anchor)^T / |p - p_anchor|, 0, ...]`` (notes §3.6). The
attitude does not enter; at ``p = p_anchor`` the direction is undefined and ``(1, 0, 0)`` is
used, like the Crazyflie. One instance serves every anchor: :meth:`RangeModel.set` loads the
anchor and the noise of the measurement at hand (the range message carries its own variance).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fma_estimator.core.attitude.interfaces import ScalarLinearization, ScalarMeasurementModel

Array = NDArray[np.float64]


class RangeModel(ScalarMeasurementModel):
    """Scalar range from the tag (at the vehicle's centre) to one anchor."""

    def __init__(self, n_states: int = 9, anchor: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 variance: float = 1.0, position_index: int = 0) -> None:
        self.i = int(position_index)
        if not 0 <= self.i <= n_states - 6:
            raise ValueError(f'position_index {position_index} does not fit a {n_states}-state '
                             'filter (the last 3 entries are the attitude error)')
        if not variance > 0.0:
            raise ValueError(f'range variance must be > 0, got {variance}')
        self._H = np.zeros(n_states)
        self.set(tuple(float(a) for a in anchor), variance)

    def set(self, anchor: tuple[float, float, float], variance: float) -> 'RangeModel':
        """Use anchor position ``anchor`` (m, floats) and measurement variance ``variance``
        (m^2, > 0: the caller checks, this is the filter's inner loop)."""
        self.anchor = anchor
        self.var = float(variance)
        return self

    def predict_points(self, X: Array, R_ref: Array) -> Array:
        return np.linalg.norm(X[:, self.i:self.i + 3] - np.asarray(self.anchor), axis=1)[:, None]

    def linearize_scalar(self, x: Array, R_ref: Array) -> ScalarLinearization:
        """``(h, H row, variance)`` (6.10), the row in this model's buffer."""
        ax, ay, az = self.anchor
        i = self.i
        dx, dy, dz = x[i] - ax, x[i + 1] - ay, x[i + 2] - az
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        H = self._H
        if r < 1e-9:
            H[i], H[i + 1], H[i + 2] = 1.0, 0.0, 0.0          # direction undefined on the anchor
        else:
            H[i], H[i + 1], H[i + 2] = dx / r, dy / r, dz / r
        return ScalarLinearization(r, H, self.var)
