"""The MEKF baseline of P5 Appendix A (Markley 2003, zero-order-hold discretisation).

State ``(r, delta)``: three rate-related states ``r`` and the attitude error ``delta``
(here in Rodrigues scale, as the thesis writes (5.133); Markley's own error is ``2 delta``).
Two uses of ``r``:

* ``rate_states='bias'`` (the appendix system (5.126)-(5.129)): ``r = b`` is a gyro bias,
  the body rate is ``omega = g - b`` with the gyro sample ``g`` as input;
* ``rate_states='rate'``: ``r = omega`` is the body rate itself (the spinning body).

Prediction (5.130)-(5.133): ``r`` and ``delta = 0`` are kept, the rate is pushed straight
into the reference ``R_ref <- R_ref exp(omega dt)``, the covariance is propagated with
``F_M = [[I, 0], [c I dt / 2, I - S(omega dt)]]`` (``c = -1`` for a bias, ``+1`` for a rate).
The update is the usual EKF update followed by Markley's reset, which moves ``delta`` into
``R_ref`` and leaves the covariance UNCHANGED (the step P5 shows to be wrong).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .ekf_attitude import EKFA
from .interfaces import ProcessModel
from .reset import ResetMode
from .rotations import compose_rodrigues, exp_rotvec, rodrigues_from_rotvec, skew

Array = NDArray[np.float64]


def mekf_transition(omega: ArrayLike, dt: float, rate_sign: float = -1.0) -> Array:
    """``F_M(omega)`` of (5.133) (``rate_sign = -1``: bias states; ``+1``: rate states)."""
    F = np.eye(6)
    F[3:, :3] = 0.5 * rate_sign * dt * np.eye(3)
    F[3:, 3:] -= skew(np.asarray(omega, dtype=float) * dt)
    return F


class MEKF(EKFA):
    """Multiplicative EKF (Appendix A), sharing the update of :class:`EKFA` with reset ``none``."""

    def __init__(self, x0: ArrayLike, P0: ArrayLike, R_ref0: ArrayLike = np.eye(3),
                 rate_states: str = 'rate') -> None:
        if rate_states not in ('rate', 'bias'):
            raise ValueError(f"rate_states must be 'rate' or 'bias', got {rate_states!r}")
        if np.asarray(x0).size != 6:
            raise ValueError('the MEKF state is (r, delta): 6 entries')
        super().__init__(x0, P0, R_ref0, reset_mode=ResetMode.NONE)
        self.rate_sign = 1.0 if rate_states == 'rate' else -1.0

    def predict(self, dt: float, rate_noise_var: float = 0.0,  # type: ignore[override]
                gyro: ArrayLike | None = None) -> None:
        """(5.130)-(5.133); ``gyro`` is required for bias states; ``rate_noise_var`` is a
        per-step variance added to the ``r`` block."""
        r = self.x[:3]
        if self.rate_sign < 0:
            if gyro is None:
                raise ValueError('a bias-state MEKF needs the gyro sample')
            omega = np.asarray(gyro, dtype=float) - r
        else:
            omega = r.copy()
        F = mekf_transition(omega, dt, self.rate_sign)
        self.R_ref = self.R_ref @ exp_rotvec(omega * dt)                 # (5.131)
        P = F @ self.P @ F.T                                             # (5.132)
        P[:3, :3] += rate_noise_var * np.eye(3)
        self.P = 0.5 * (P + P.T)


class GyroBiasProcess(ProcessModel):
    """EKF-A model of the appendix system (5.128)-(5.129), (5.134)-(5.137): state
    ``(b, delta)``, input ``u = (gyro, dt)``; ``delta' = rot^-1(rot(delta) exp((g - b) dt))``."""

    def __init__(self, bias_noise_var: float = 0.0) -> None:
        self.q = float(bias_noise_var)

    def step(self, x, R_ref, u):
        """(5.134): ``b`` kept, ``delta' = rot^-1(rot(delta) exp((g - b) dt))``."""
        g, dt = u
        b = rodrigues_from_rotvec((np.asarray(g, dtype=float) - x[:3]) * dt)
        return np.concatenate([x[:3], compose_rodrigues(x[3:], b)])

    def jacobian(self, x, R_ref, u):
        """(5.137): ``[[I, 0], [-I dt / 2, I - S((g - b) dt) / 2]]`` (first order in dt)."""
        g, dt = u
        F = np.eye(6)
        F[3:, :3] = -0.5 * dt * np.eye(3)
        F[3:, 3:] -= 0.5 * skew((np.asarray(g, dtype=float) - x[:3]) * dt)
        return F

    def noise(self, x, R_ref, u):
        """Bias random walk (the appendix sets it to zero)."""
        return np.diag([self.q] * 3 + [0.0] * 3)
