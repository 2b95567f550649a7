"""Skeleton of a new measurement model (Crazyflie ``mm_*.c`` style): copy this file, rename the
class, fill in the marked lines. It does not run as it is (``NotImplementedError``).

A measurement model answers, for the filter's state ``x = (xi, delta)`` (attitude error last,
``R = R_ref rot(delta)`` (5.21)) and the frozen reference ``R_ref``:

* a scalar sensor (m = 1): subclass :class:`~.interfaces.ScalarMeasurementModel` and return
  :class:`~.interfaces.ScalarLinearization` ``(h, H row, variance)`` from ``linearize_scalar``:
  ``h(x, R_ref, 0)`` (5.23), ``H = dh/dx`` (5.99) as a 1-D row evaluated at the prior
  (``delta = 0``; an attitude-dependent measurement differentiates through ``rot(delta) ~ I +
  2 S(delta)``, twice the rotation-vector Jacobian) and ``M Sigma_zeta M^T`` (5.95); EKF-A then
  runs :meth:`~.ekf_attitude.EKFA.scalar_update`;
* a vector sensor: subclass :class:`~.interfaces.MeasurementModel` with ``predict``,
  ``jacobian`` (or the central-difference default) and ``noise``, arrays of m values.

Optionally ``predict_points`` (vectorised ``h`` over ``(2n, n)`` sigma points for UKF-A) and
``innovation`` (``z - z_hat``; wrap angles there). Then ``ekf.update(model, z)`` or
``ukf.update(model, z)``; ``max_nis=...`` gates outliers on ``y^2 / s``. A complete example is
:class:`fma_estimator.core.uwb.mm_range.RangeModel`. ``tests/unit/test_measurement_models.py``
finds every model subclass and checks ``H`` against :func:`.interfaces.numerical_jacobian`: give
yours an example state there (the test fails until you do).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .interfaces import ScalarLinearization, ScalarMeasurementModel

Array = NDArray[np.float64]


class MeasurementTemplate(ScalarMeasurementModel):
    """Rename me: one scalar measurement of <sensor> (cite the paper's equation)."""

    def __init__(self, n_states: int, variance: float) -> None:
        self._H = np.zeros(n_states)            # the row of H, reused every call
        self.var = float(variance)

    def linearize_scalar(self, x: Array, R_ref: Array) -> ScalarLinearization:
        raise NotImplementedError('mm_template.MeasurementTemplate is a skeleton: copy the file '
                                  'and write h, H and the variance of your sensor here')
