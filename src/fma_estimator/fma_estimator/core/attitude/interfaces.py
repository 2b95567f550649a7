"""User models for the attitude filters: the rewritten dynamics (5.22) and measurements (5.23).

State layout: ``x = (xi, delta)``, ``n = n_xi + 3``, the Rodrigues attitude error ``delta``
last; the attitude is ``R = R_ref rot(delta)`` (5.21) with ``R_ref`` frozen during a
prediction and an update. A model sees the state ``x``, the reference ``R_ref`` and the
step's input ``u`` (anything: gyro sample, dt, ...).

Subclass :class:`ProcessModel` / :class:`MeasurementModel` and implement at least ``step``
/ ``predict``; everything else has a working default:

=====================  ======================================================  ===========
method                 meaning                                                 used by
=====================  ======================================================  ===========
``step``               ``f(x, R_ref, u, eta=0)``                               all
``jacobian``           ``F = df/dx`` (5.88); default: central differences      EKF-A
``noise``              ``G Sigma_eta G^T`` (5.86) / additive ``Sigma_eta``     EKF-A/UKF-A
``linearize``          ``(step, jacobian, noise)`` in one call: override for   EKF-A
                       speed (shared sub-expressions)
``step_points``        ``f`` of every row of ``(2n, n)`` sigma points          UKF-A
=====================  ======================================================  ===========

Measurement models mirror this with ``predict`` (``h(x, R_ref, zeta=0)``), ``jacobian``
(``H = dh/dx`` (5.99)), ``noise`` (``M Sigma_zeta M^T`` (5.95)), ``linearize`` and
``predict_points``. ``innovation(z, z_hat)`` defaults to ``z - z_hat`` (override for angles).
``linearize`` returns arrays: ``h`` (m,), ``H`` (m, n), the noise (m, m).

A scalar measurement (m = 1, the common case: a range, one accelerometer axis) subclasses
:class:`ScalarMeasurementModel` instead and implements one method, ``linearize_scalar`` ->
:class:`ScalarLinearization` (value, row of H, variance; floats and a 1-D row): EKF-A then takes
the scalar update (:meth:`~.ekf_attitude.EKFA.scalar_update`, no matrix inverse) and the array
methods above follow from it. ``mm_template.py`` is the skeleton to copy, ``uwb/mm_range.py`` a
complete one; ``tests/unit/test_measurement_models.py`` finds every model and checks it.
"""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def numerical_jacobian(fun, x: Array, eps: float = 1e-6) -> Array:
    """Central-difference Jacobian of ``fun`` at ``x`` (brute-force reference for tests)."""
    x = np.asarray(x, dtype=float)
    f0 = np.atleast_1d(fun(x))
    J = np.empty((f0.size, x.size))
    for i in range(x.size):
        dx = np.zeros_like(x)
        dx[i] = eps
        J[:, i] = (np.atleast_1d(fun(x + dx)) - np.atleast_1d(fun(x - dx))) / (2.0 * eps)
    return J


class ProcessModel:
    """``x[k] = f(k-1, x[k-1], R_ref, eta)`` (5.22) with its linearisation."""

    def step(self, x: Array, R_ref: Array, u: Any) -> Array:
        """``f`` with zero noise (5.85)."""
        raise NotImplementedError

    def jacobian(self, x: Array, R_ref: Array, u: Any) -> Array:
        """``F = df/dx`` (5.88); default: central differences of :meth:`step`."""
        return numerical_jacobian(lambda xx: self.step(xx, R_ref, u), x)

    def noise(self, x: Array, R_ref: Array, u: Any) -> Array:
        """``G Sigma_eta G^T`` of the step (5.86), ``n x n``."""
        raise NotImplementedError

    def linearize(self, x: Array, R_ref: Array, u: Any) -> tuple[Array, Array, Array]:
        """``(f(x), F, G Sigma_eta G^T)`` at ``(x, R_ref, eta=0)``, (5.85)-(5.89)."""
        return self.step(x, R_ref, u), self.jacobian(x, R_ref, u), self.noise(x, R_ref, u)

    def step_points(self, X: Array, R_ref: Array, u: Any) -> Array:
        """:meth:`step` of every row of ``X`` (5.111); override with a vectorised version."""
        return np.array([self.step(xi, R_ref, u) for xi in X])


class MeasurementModel:
    """``z[k] = h(k, x[k], R_ref, zeta)`` (5.23) with its linearisation."""

    def predict(self, x: Array, R_ref: Array) -> Array:
        """``h`` with zero noise (5.96)."""
        raise NotImplementedError

    def jacobian(self, x: Array, R_ref: Array) -> Array:
        """``H = dh/dx`` (5.99); default: central differences of :meth:`predict`."""
        return numerical_jacobian(lambda xx: self.predict(xx, R_ref), x)

    def noise(self, x: Array, R_ref: Array) -> Array:
        """``M Sigma_zeta M^T`` (5.95), ``m x m``."""
        raise NotImplementedError

    def linearize(self, x: Array, R_ref: Array) -> tuple[Array, Array, Array]:
        """``(h(x), H, M Sigma_zeta M^T)`` at ``(x, R_ref, zeta=0)``, (5.99)-(5.101)."""
        return np.atleast_1d(self.predict(x, R_ref)), np.atleast_2d(self.jacobian(x, R_ref)), \
            np.atleast_2d(self.noise(x, R_ref))

    def predict_points(self, X: Array, R_ref: Array) -> Array:
        """:meth:`predict` of every row of ``X`` (5.117): ``(2n, m)``."""
        return np.array([np.atleast_1d(self.predict(xi, R_ref)) for xi in X])

    def innovation(self, z: Array, z_hat: Array) -> Array:
        """``z - z_hat`` (5.96); override for wrapped quantities."""
        return z - z_hat


class ScalarLinearization(NamedTuple):
    """A scalar measurement linearised at the prior: ``h(x)``, the row ``H`` (n,) and the noise
    variance ``M Sigma_zeta M^T`` (5.99)-(5.101). ``row`` may be the model's own buffer: use
    it before the model's next call."""

    value: float
    row: Array
    variance: float


class ScalarMeasurementModel(MeasurementModel):
    """A measurement with m = 1: implement :meth:`linearize_scalar`; the array interface of
    :class:`MeasurementModel` (and so the UKF-A) follows from it."""

    def linearize_scalar(self, x: Array, R_ref: Array) -> ScalarLinearization:
        """``(h, H row, variance)`` at ``(x, R_ref, zeta=0)``."""
        raise NotImplementedError

    def predict(self, x: Array, R_ref: Array) -> Array:
        return np.array([self.linearize_scalar(x, R_ref).value])

    def jacobian(self, x: Array, R_ref: Array) -> Array:
        return self.linearize_scalar(x, R_ref).row.reshape(1, -1).copy()

    def noise(self, x: Array, R_ref: Array) -> Array:
        return np.array([[self.linearize_scalar(x, R_ref).variance]])

    def linearize(self, x: Array, R_ref: Array) -> tuple[Array, Array, Array]:
        value, row, variance = self.linearize_scalar(x, R_ref)
        return np.array([value]), row.reshape(1, -1).copy(), np.array([[variance]])
