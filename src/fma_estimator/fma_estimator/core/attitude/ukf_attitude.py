"""UKF-A: the unscented Kalman filter with an attitude, P5 §6.3 (with the notes' errata).

Same state layout and models as :mod:`.ekf_attitude` (``x = (xi, delta)``, ``delta``
last, ``R = R_ref rot(delta)``), but the models are only evaluated, never differentiated:
``ProcessModel.step_points`` / ``MeasurementModel.predict_points`` on the ``2n`` sigma
points of (5.108)-(5.110). Process and measurement noise are additive, as in the paper:
``ProcessModel.noise`` is added after the prediction reset (5.114), ``MeasurementModel.noise``
to the predicted measurement covariance (5.119).

``reset_mode='unscented'`` (default) is the paper's UKF-A (Procedure 2 in both resets);
``'first_order'`` / ``'none'`` use Theorem 1 on the sigma-point mean and covariance instead
(the mixed structures of §6.4). The tiny mean error Procedure 1 leaves is cleared by
Theorem 1 (``reset.clear_residual``), so ``delta_hat`` is exactly 0 between steps.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .ekf_attitude import validated_state
from .interfaces import MeasurementModel, ProcessModel
from .reset import ResetMode, UnscentedResetSettings, clear_residual, reset_first_order, unscented_reset_sigma_points
from .rotations import rot_floats, orthonormalize, rot
from .sigma_points import generate_sigma_points, sigma_cov, sigma_cross_cov, sigma_mean

Array = NDArray[np.float64]


class UKFA:
    """Unscented Kalman filter with an attitude (P5 §6.3)."""

    def __init__(self, x0: ArrayLike, P0: ArrayLike, R_ref0: ArrayLike = np.eye(3),
                 reset_mode: ResetMode | str = ResetMode.UNSCENTED,
                 unscented: UnscentedResetSettings = UnscentedResetSettings(),
                 redraw_for_update: bool = True) -> None:
        """Step 0 (5.105)-(5.107). ``redraw_for_update=False`` reuses the predicted points in
        the update instead of drawing new ones (5.116) (allowed, but worse, says the paper)."""
        self.x, self.P, self.R_ref = validated_state(x0, P0, R_ref0)
        self.n = self.x.size
        self.reset_mode = ResetMode.parse(reset_mode)
        self.unscented = unscented
        self.redraw_for_update = redraw_for_update
        self._points: Array | None = None
        self._resets = 0
        self.last_innovation: Array | None = None
        self.last_innovation_cov: Array | None = None
        self.last_nis = float('nan')
        self._reset_gaussian()

    @property
    def attitude(self) -> Array:
        """Attitude estimate ``R_ref rot(delta)`` (5.79)."""
        return self.R_ref @ rot(self.x[-3:])

    def _reset_points(self, points: Array) -> Array:
        """Reset of a point set by ``reset_mode``; updates ``R_ref``, returns the new points."""
        if self.reset_mode is ResetMode.UNSCENTED:
            post, g = unscented_reset_sigma_points(points, self.unscented)      # Procedure 2
            self.R_ref = self.R_ref @ rot_floats(*g)
            self._count_reset()
            return post
        x, P, self.R_ref = reset_first_order(sigma_mean(points), sigma_cov(points), self.R_ref,
                                             rotate_covariance=self.reset_mode is ResetMode.FIRST_ORDER)
        self._count_reset()
        return generate_sigma_points(x, P)

    def _reset_gaussian(self) -> None:
        """Measurement reset (Step 4): fresh points of ``(x, P)``, reset, statistics."""
        pts = self._reset_points(generate_sigma_points(self.x, self.P, self._reset_square_root))
        x = sigma_mean(pts)
        self.x, self.P, self.R_ref = clear_residual(x, sigma_cov(pts, x), self.R_ref)
        self._points = pts

    @property
    def _reset_square_root(self) -> str:
        """Square root of the measurement reset's fresh points: the unscented reset's own."""
        return self.unscented.square_root if self.reset_mode is ResetMode.UNSCENTED else 'cholesky'

    def _count_reset(self) -> None:
        """Re-orthonormalise ``R_ref`` every 1000 resets (round-off hygiene)."""
        self._resets += 1
        if self._resets % 1000 == 0:
            self.R_ref = orthonormalize(self.R_ref)

    def predict(self, model: ProcessModel, u: Any = None) -> None:
        """Step 1 (5.108)-(5.111) and the prediction reset, Step 2 (5.112)-(5.115)."""
        Q = model.noise(self.x, self.R_ref, u)
        X_p = np.asarray(model.step_points(generate_sigma_points(self.x, self.P), self.R_ref, u), dtype=float)
        X_q = self._reset_points(X_p)
        x = sigma_mean(X_q)                                        # (5.113)
        P = sigma_cov(X_q, x) + Q                                  # (5.114)
        self.x, self.P, self.R_ref = clear_residual(x, 0.5 * (P + P.T), self.R_ref)
        self._points = X_q

    def update(self, model: MeasurementModel, z: ArrayLike, max_nis: float | None = None) -> bool:
        """Step 3 (5.116)-(5.125) and the measurement reset, Step 4. ``max_nis`` gates
        outliers as in :meth:`EKFA.update`."""
        X_r = generate_sigma_points(self.x, self.P) if self.redraw_for_update or self._points is None \
            else self._points                                      # (5.116)
        Z = np.asarray(model.predict_points(X_r, self.R_ref), dtype=float).reshape(X_r.shape[0], -1)  # (5.117)
        z_hat = sigma_mean(Z)                                      # (5.118)
        Pz = sigma_cov(Z, z_hat) + np.atleast_2d(model.noise(self.x, self.R_ref))   # (5.119)
        Pxz = sigma_cross_cov(X_r, Z)                              # (5.121)
        y = model.innovation(np.asarray(z, dtype=float).reshape(-1), z_hat)
        nis = float(y @ np.linalg.solve(Pz, y))
        self.last_innovation, self.last_innovation_cov, self.last_nis = y, Pz, nis
        if max_nis is not None and nis > max_nis:
            return False
        L = np.linalg.solve(Pz, Pxz.T).T                           # (5.122)
        self.x = self.x + L @ y                                    # (5.123)
        P = self.P - L @ Pz @ L.T                                  # (5.124)
        self.P = 0.5 * (P + P.T)
        self._reset_gaussian()
        return True
