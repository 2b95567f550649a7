"""A spinning rigid body with direction measurements: the consistency test system.

Truth (discrete, exactly the filter's model): body rate ``omega`` as a random walk,
``omega[k] = omega[k-1] + eta``, ``eta ~ N(0, q I)``, and the attitude (body -> world)
``R[k] = R[k-1] exp(omega[k-1] dt)`` (5.16). Measurements: known world directions ``u_j``
seen in the body frame, ``z_j = R^T u_j + zeta_j`` (``zeta_j ~ N(0, sigma_j^2 I)``), with
very different noise levels per direction, so the attitude covariance is strongly
anisotropic in the body frame and spins with the body: a reset that does not rotate the
covariance (mode ``none``) then misstates it.

Filter state ``x = (omega, delta)``; with ``b = rot^-1(exp(omega dt))`` (5.12) the
prediction is ``delta' = rot^-1(rot(delta) rot(b))`` (the body turns by ``omega dt`` during
the step), whose Jacobian at ``delta = 0`` is ``I - S(b) + b b^T ~ I - S(omega dt)/2``,
cf. (5.137).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_estimator.core.attitude.interfaces import MeasurementModel, ProcessModel
from fma_estimator.core.attitude.rotations import (attitude_error, compose_rodrigues, exp_rotvec,
                                                  rodrigues_from_rotvec, rot_floats, skew)

Array = NDArray[np.float64]


def _rodrigues_step_jacobian(v: Array) -> Array:
    """``d rodrigues_from_rotvec(v) / dv`` (derivative of (5.12))."""
    t = float(np.linalg.norm(v))
    if t < 1e-4:
        return (0.5 + t * t / 24.0) * np.eye(3) + np.outer(v, v) / 12.0
    g = np.tan(t / 2.0) / t
    dg = (0.5 / np.cos(t / 2.0) ** 2 * t - np.tan(t / 2.0)) / (t * t)
    return g * np.eye(3) + dg * np.outer(v, v) / t


def _compose_jacobians(a: Array, b: Array) -> tuple[Array, Array]:
    """Jacobians of ``compose_rodrigues(a, b)`` with respect to ``a`` and ``b``."""
    num = a + b + np.cross(a, b)
    den = 1.0 - float(a @ b)
    da = (np.eye(3) - skew(b)) / den + np.outer(num, b) / den ** 2
    db = (np.eye(3) + skew(a)) / den + np.outer(num, a) / den ** 2
    return da, db


class SpinningBodyProcess(ProcessModel):
    """Constant body rate with random-walk noise; input ``u`` = time step ``dt`` (s)."""

    def __init__(self, rate_noise_var: float) -> None:
        self.q = float(rate_noise_var)

    def step(self, x: Array, R_ref: Array, u: float) -> Array:
        """(5.22): ``omega`` kept, ``delta' = rot^-1(rot(delta) exp(omega dt))`` ((5.16), (5.12))."""
        b = rodrigues_from_rotvec(x[:3] * u)
        return np.concatenate([x[:3], compose_rodrigues(x[3:], b)])

    def step_points(self, X: Array, R_ref: Array, u: float) -> Array:
        """:meth:`step` of every sigma point (5.111)."""
        b = rodrigues_from_rotvec(X[:, :3] * u)
        return np.concatenate([X[:, :3], compose_rodrigues(X[:, 3:], b)], axis=1)

    def jacobian(self, x: Array, R_ref: Array, u: float) -> Array:
        """Exact ``F = df/dx`` (5.88) at any ``delta`` (chain rule through the composition)."""
        b = rodrigues_from_rotvec(x[:3] * u)
        da, db = _compose_jacobians(x[3:], b)
        F = np.eye(6)
        F[3:, 3:] = da
        F[3:, :3] = db @ _rodrigues_step_jacobian(x[:3] * u) * u
        return F

    def noise(self, x: Array, R_ref: Array, u: float) -> Array:
        """``G Sigma_eta G^T`` (5.86): the rate random walk only."""
        return np.diag([self.q] * 3 + [0.0] * 3)

    def linearize(self, x: Array, R_ref: Array, u: float) -> tuple[Array, Array, Array]:
        """Fast path at ``delta = 0``: ``F_dd = I - S(b) + b b^T``, ``F_dw = J(omega dt) dt``."""
        if x[3] != 0.0 or x[4] != 0.0 or x[5] != 0.0:
            return super().linearize(x, R_ref, u)
        v = x[:3] * u
        b = rodrigues_from_rotvec(v)
        F = np.eye(6)
        F[3:, 3:] += np.outer(b, b) - skew(b)
        F[3:, :3] = _rodrigues_step_jacobian(v) * u
        return np.concatenate([x[:3], b]), F, self.noise(x, R_ref, u)


class DirectionMeasurement(MeasurementModel):
    """A known world direction seen in the body frame: ``h = rot(delta)^T R_ref^T u``."""

    def __init__(self, direction_world: ArrayLike, sigma: float) -> None:
        u = np.asarray(direction_world, dtype=float)
        self.u = u / np.linalg.norm(u)
        self.var = float(sigma) ** 2

    def predict(self, x: Array, R_ref: Array) -> Array:
        """``h = R^T u`` with ``R = R_ref rot(delta)`` (5.21), (5.23)."""
        return rot_floats(*x[-3:]).T @ (R_ref.T @ self.u)

    def predict_points(self, X: Array, R_ref: Array) -> Array:
        """:meth:`predict` of every sigma point (5.117)."""
        w = R_ref.T @ self.u
        d = X[:, -3:]
        c = 2.0 / (1.0 + np.einsum('ij,ij->i', d, d))
        dxw = np.cross(d, w)
        return w + c[:, None] * (-dxw + np.cross(d, dxw))          # rot(d)^T = I + c(-S + S^2)

    def jacobian(self, x: Array, R_ref: Array) -> Array:
        """Analytic ``dh/dx``; at ``delta = 0`` it is ``[0, 2 S(w)]``."""
        w = R_ref.T @ self.u
        d = x[-3:]
        c = 2.0 / (1.0 + float(d @ d))
        dxw = np.cross(d, w)
        q = -dxw + np.cross(d, dxw)
        dq = skew(w) + float(d @ w) * np.eye(3) + np.outer(d, w) - 2.0 * np.outer(w, d)
        H = np.zeros((3, x.size))
        H[:, -3:] = c * dq - c * c * np.outer(q, d)
        return H

    def noise(self, x: Array, R_ref: Array) -> Array:
        """``Sigma_zeta`` (5.101): isotropic."""
        return self.var * np.eye(3)

    def linearize(self, x: Array, R_ref: Array) -> tuple[Array, Array, Array]:
        """Fast path at ``delta = 0``: ``h = w``, ``H = [0, 2 S(w)]`` with ``w = R_ref^T u``."""
        if x[-3] != 0.0 or x[-2] != 0.0 or x[-1] != 0.0:
            return super().linearize(x, R_ref)
        w = R_ref.T @ self.u
        H = np.zeros((3, x.size))
        H[:, -3:] = 2.0 * skew(w)
        return w, H, self.noise(x, R_ref)


@dataclass(frozen=True)
class SpinningScenario:
    """Parameters of the Monte Carlo consistency experiment."""

    dt: float = 0.02
    steps: int = 150
    rate_mean: tuple[float, float, float] = (2.0, -4.0, 8.0)     # rad/s (9.2 rad/s, ~1.5 rev/s)
    rate_sd0: float = 0.1                                        # rad/s, initial rate uncertainty
    attitude_sd0: float = 0.05                                   # rad, initial attitude uncertainty
    rate_noise_sd: float = 0.02                                  # rad/s per step (random walk)
    directions: Sequence[tuple[float, float, float]] = ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    sigmas: Sequence[float] = (0.02, 0.3)                        # per direction
    measure_every: int = 1


@dataclass
class TruthRun:
    """One simulated truth trajectory with its measurements."""

    omega: Array                  # (K+1, 3)
    R: Array                      # (K+1, 3, 3)
    z: list[list[Array]] = field(default_factory=list)   # z[k][j], k = 1..K (index k-1)


def simulate_truth(sc: SpinningScenario, rng: np.random.Generator) -> tuple[TruthRun, Array, Array]:
    """A truth run plus the filter's initial rate mean and initial attitude guess.

    The initial rate and attitude errors are drawn from the filter's prior, so the prior is
    exactly consistent: ``omega_true = omega_hat0 + N(0, rate_sd0^2)``,
    ``R_true = R_hat0 rot(N(0, attitude_sd0^2 I))``."""
    omega_hat0 = np.asarray(sc.rate_mean, dtype=float)
    R_hat0 = exp_rotvec(rng.standard_normal(3))
    omega = np.empty((sc.steps + 1, 3))
    R = np.empty((sc.steps + 1, 3, 3))
    omega[0] = omega_hat0 + sc.rate_sd0 * rng.standard_normal(3)
    R[0] = R_hat0 @ rot_floats(*(sc.attitude_sd0 * rng.standard_normal(3)))
    run = TruthRun(omega, R)
    for k in range(1, sc.steps + 1):
        R[k] = R[k - 1] @ exp_rotvec(omega[k - 1] * sc.dt)
        omega[k] = omega[k - 1] + sc.rate_noise_sd * rng.standard_normal(3)
        run.z.append([R[k].T @ np.asarray(u, float) / np.linalg.norm(u) + s * rng.standard_normal(3)
                      for u, s in zip(sc.directions, sc.sigmas)])
    return run, omega_hat0, R_hat0


def initial_covariance(sc: SpinningScenario) -> Array:
    """Prior covariance of ``(omega, delta)``; the prior attitude error is drawn directly in
    Rodrigues parameters with this covariance by :func:`simulate_truth`."""
    return np.diag([sc.rate_sd0 ** 2] * 3 + [sc.attitude_sd0 ** 2] * 3)


def estimation_error(filt, omega_true: Array, R_true: Array) -> Array:
    """Error ``(omega - omega_hat, delta_true)`` with ``R_true = R_ref rot(delta_true)``,
    relative to the estimate's own mean (``delta_hat`` is ~0 after a reset)."""
    return np.concatenate([omega_true - filt.x[:3], attitude_error(R_true, filt.R_ref) - filt.x[3:]])
