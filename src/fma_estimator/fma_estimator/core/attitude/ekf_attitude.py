"""EKF-A: the extended Kalman filter with an attitude, P5 §6.2 (with the notes' errata).

State ``x = (xi, delta)`` (``delta``, Rodrigues parameters in the body frame, last), its
covariance ``P`` and the reference attitude ``R_ref`` (a rotation matrix, no covariance);
the attitude estimate is ``R_ref rot(delta)`` (5.79). One filter cycle::

    ekf.predict(process_model, u)       # Step 1 (5.85)-(5.90) + Step 2 prediction reset (5.91)-(5.94)
    ekf.update(measurement_model, z)    # Step 3 (5.95)-(5.101) + Step 4 measurement reset (5.102)-(5.104)

``reset_mode`` picks the covariance treatment of both resets: ``'first_order'`` (Theorem 1,
the paper's EKF-A), ``'unscented'`` (Procedure 2 inside the EKF, §6.4) or ``'none'``
(covariance left unchanged, the MEKF / P6 convention, kept for comparison). The Jacobians
are taken at the prior (``delta = 0``), see the notes' errata for (5.99)-(5.100).

Several independent measurements may be fused with ``update(..., reset=False)`` followed by
one :meth:`reset`. Scalar measurements (a :class:`~.interfaces.ScalarMeasurementModel`)
take :meth:`EKFA.scalar_update`, without matrix inverse.
Written for numpy's per-call overhead on 9-state problems: in-place slices, no scipy
``Rotation`` objects, the 3x3 rotations built from Python floats.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .interfaces import MeasurementModel, ProcessModel, ScalarMeasurementModel
from .reset import ResetMode, UnscentedResetSettings, reset_unscented
from .rotations import rot_floats, orthonormalize, rot

Array = NDArray[np.float64]


def validated_state(x0: ArrayLike, P0: ArrayLike, R_ref0: ArrayLike) -> tuple[Array, Array, Array]:
    """Checked copies of an initial state, covariance and reference attitude."""
    x = np.array(x0, dtype=float).reshape(-1)
    n = x.size
    if n < 3:
        raise ValueError(f'state must hold at least the 3 attitude-error entries, got {n}')
    P = np.array(P0, dtype=float)
    if P.shape != (n, n):
        raise ValueError(f'covariance must be {n}x{n} for a {n}-state filter, got shape {P.shape}')
    R = np.array(R_ref0, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f'reference attitude must be a 3x3 rotation matrix, got shape {R.shape}')
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(P)) and np.all(np.isfinite(R))):
        raise ValueError('initial state, covariance and reference attitude must be finite')
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
        raise ValueError('reference attitude is not a rotation matrix (R^T R != I or det < 0)')
    if np.abs(P - P.T).max() > 1e-9 * max(1.0, np.abs(P).max()) or np.linalg.eigvalsh(P).min() < -1e-12:
        raise ValueError('covariance must be symmetric positive semi-definite')
    return x, 0.5 * (P + P.T), orthonormalize(R)


class EKFA:
    """Extended Kalman filter with an attitude (P5 §6.2)."""

    REORTHONORMALIZE_EVERY = 1000

    def __init__(self, x0: ArrayLike, P0: ArrayLike, R_ref0: ArrayLike = np.eye(3),
                 reset_mode: ResetMode | str = ResetMode.FIRST_ORDER,
                 unscented: UnscentedResetSettings = UnscentedResetSettings()) -> None:
        """Step 0 (5.82)-(5.84). ``x0`` should carry ``delta = 0``; a nonzero error is reset
        into ``R_ref0`` at once."""
        self.x, self.P, self.R_ref = validated_state(x0, P0, R_ref0)
        self.n = self.x.size
        self.reset_mode = ResetMode.parse(reset_mode)
        self.unscented = unscented
        self._resets = 0
        self._reset_pending = False
        self.last_innovation: Array | float | None = None
        self.last_innovation_cov: Array | float | None = None
        self.last_nis = float('nan')
        self.reset()

    # ---------------------------------------------------------------- estimate
    @property
    def attitude(self) -> Array:
        """Attitude estimate ``R_ref rot(delta)`` (5.79) (equals ``R_ref`` after a reset)."""
        return self.R_ref @ rot(self.x[-3:])

    @property
    def xi(self) -> Array:
        """The non-attitude part of the state (a view)."""
        return self.x[:-3]

    # ---------------------------------------------------------------- steps
    def predict(self, model: ProcessModel, u: Any = None, reset: bool = True) -> None:
        """Step 1 (5.85)-(5.90), then (unless ``reset=False``) the prediction reset, Step 2.

        ``model.linearize`` must return a state array the filter may keep (not a buffer the
        model reuses); ``F`` and ``Q`` may be reused buffers. A measurement reset still
        pending from ``update(..., reset=False)`` is done first (§6.1: ``delta_m = 0``)."""
        if self._reset_pending:
            self.reset()
        x_p, F, Q = model.linearize(self.x, self.R_ref, u)
        P = F @ self.P @ F.T
        P += Q
        P += P.T
        P *= 0.5
        self.x = x_p if type(x_p) is np.ndarray and x_p.dtype == np.float64 else np.array(x_p, dtype=float)
        self.P = P
        if reset:
            self.reset()

    def update(self, model: MeasurementModel, z: ArrayLike, reset: bool = True,
               max_nis: float | None = None) -> bool:
        """Step 3 (5.95)-(5.101), then the measurement reset, Step 4 (5.102)-(5.104).

        ``max_nis``: reject the measurement (return False, state untouched) when the
        normalised innovation squared ``y^T S^-1 y`` exceeds it (outlier gate). The innovation,
        its covariance and the NIS are kept in ``last_innovation`` / ``last_innovation_cov``
        / ``last_nis`` for consistency checks (floats for a :class:`ScalarMeasurementModel`,
        which goes through :meth:`scalar_update`)."""
        if isinstance(model, ScalarMeasurementModel):
            value, row, variance = model.linearize_scalar(self.x, self.R_ref)
            zs = z if isinstance(z, float) else float(np.asarray(z, dtype=float).reshape(-1)[0])
            return self.scalar_update(row, float(model.innovation(zs, float(value))),
                                      float(variance), reset, max_nis)
        z_hat, H, Rz = model.linearize(self.x, self.R_ref)
        H = np.asarray(H, dtype=float)
        y = model.innovation(np.asarray(z, dtype=float).reshape(-1),
                             np.asarray(z_hat, dtype=float).reshape(-1))
        PHt = self.P @ H.T
        S = H @ PHt + Rz
        S = 0.5 * (S + S.T)
        K = np.linalg.solve(S, PHt.T).T                    # (5.95)
        nis = float(y @ np.linalg.solve(S, y))
        self.last_innovation, self.last_innovation_cov, self.last_nis = y, S, nis
        if max_nis is not None and nis > max_nis:
            return False
        self.x += K @ y                                    # (5.96)
        IKH = np.eye(self.n) - K @ H                       # (5.97) in Joseph form
        P = IKH @ self.P @ IKH.T + K @ Rz @ K.T
        self.P = 0.5 * (P + P.T)
        self._after_update(reset)
        return True

    def scalar_update(self, h: Array, innovation: float, variance: float, reset: bool = True,
                      max_nis: float | None = None) -> bool:
        """Step 3 for one scalar measurement (Crazyflie's ``kalmanCoreScalarUpdate``): the row
        ``h`` (n,) of ``H``, the innovation ``y = z - h(x)`` and its noise variance; gain
        ``L = P h / s`` with ``s = h P h^T + variance`` and the symmetric rank-1 downdate of
        ``P`` (5.95)-(5.97). Then Step 4 as :meth:`update`."""
        h = h.reshape(-1)
        ph = self.P @ h
        s = float(h @ ph) + variance
        nis = innovation * innovation / s
        self.last_innovation, self.last_innovation_cov, self.last_nis = innovation, s, nis
        if max_nis is not None and nis > max_nis:
            return False
        self.x += ph * (innovation / s)                   # (5.95)-(5.96), L = P h / s
        self.P -= np.outer(ph, ph) * (1.0 / s)            # (5.97), symmetric rank-1 downdate
        self._after_update(reset)
        return True

    def _after_update(self, reset: bool) -> None:
        if reset:
            self.reset()
        else:
            self._reset_pending = True

    def reset(self) -> None:
        """Move the attitude-error mean into ``R_ref`` (Steps 2 and 4) with ``reset_mode``."""
        self._reset_pending = False
        if self.reset_mode is ResetMode.UNSCENTED:
            if np.any(self.x[-3:] != 0.0):
                self.x, self.P, self.R_ref = reset_unscented(self.x, self.P, self.R_ref, self.unscented)
        else:
            dx, dy, dz = self.x[-3:].tolist()
            if dx == 0.0 and dy == 0.0 and dz == 0.0:
                return
            self.R_ref = self.R_ref @ rot_floats(dx, dy, dz)          # (5.93) / (5.104)
            self.x[-3:] = 0.0                                           # (5.91) / (5.102)
            if self.reset_mode is ResetMode.FIRST_ORDER:                # (5.92) / (5.103)
                T = rot_floats(-0.5 * dx, -0.5 * dy, -0.5 * dz)
                P = self.P
                P[-3:, :] = T @ P[-3:, :]
                P[:, -3:] = P[:, -3:] @ T.T
        self._resets += 1
        if self._resets % self.REORTHONORMALIZE_EVERY == 0:
            self.R_ref = orthonormalize(self.R_ref)
