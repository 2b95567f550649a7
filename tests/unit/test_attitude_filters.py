"""EKF-A, UKF-A and the MEKF against brute force: numerical Jacobians, dense sampling."""
from __future__ import annotations

import numpy as np
import pytest

from fma_estimator.core.attitude import EKFA, MEKF, UKFA, MeasurementModel, ProcessModel, numerical_jacobian
from fma_estimator.core.attitude.inertial_model import InertialProcess
from fma_estimator.core.attitude.mekf import GyroBiasProcess, mekf_transition
from fma_estimator.core.attitude.reset import reset_unscented
from fma_estimator.core.attitude.rotations import attitude_error, compose_rodrigues, exp_rotvec, rot
from fma_estimator.experiments.spinning_body import DirectionMeasurement, SpinningBodyProcess
from fma_estimator.core.uwb.mm_range import RangeModel

R0 = exp_rotvec([0.4, -0.3, 1.2])


class NumericProcess(ProcessModel):
    """The spinning-body dynamics with the base class's finite-difference Jacobian."""

    def __init__(self, inner):
        self.inner = inner

    def step(self, x, R_ref, u):
        return self.inner.step(x, R_ref, u)

    def noise(self, x, R_ref, u):
        return self.inner.noise(x, R_ref, u)


class NumericDirection(MeasurementModel):
    def __init__(self, inner):
        self.inner = inner

    def predict(self, x, R_ref):
        return self.inner.predict(x, R_ref)

    def noise(self, x, R_ref):
        return self.inner.noise(x, R_ref)


def test_model_jacobians_against_finite_differences():
    x6 = np.r_[1.0, -2.0, 4.0, 0.1, -0.05, 0.2]
    sp = SpinningBodyProcess(1e-4)
    assert np.allclose(sp.jacobian(x6, R0, 0.02), numerical_jacobian(lambda x: sp.step(x, R0, 0.02), x6), atol=1e-8)
    assert np.allclose(sp.step_points(np.array([x6, 2 * x6]), R0, 0.02)[1], sp.step(2 * x6, R0, 0.02))
    dm = DirectionMeasurement([1.0, 0.0, 0.0], 0.1)
    assert np.allclose(dm.jacobian(x6, R0), numerical_jacobian(lambda x: dm.predict(x, R0), x6), atol=1e-8)
    assert np.allclose(dm.predict_points(np.array([x6]), R0)[0], dm.predict(x6, R0))
    assert np.allclose(dm.jacobian(np.r_[x6[:3], 0, 0, 0], R0)[:, 3:], 2 * np.cross(np.eye(3), R0.T[:, 0]).T * -1)
    x9 = np.r_[0.5, 1.0, 2.0, 0.3, -0.1, 0.2, 0.0, 0.0, 0.0]
    ip = InertialProcess(0.01, 9.0, 0.01)
    u = (np.array([0.5, -1.0, 2.0]), np.array([0.3, 0.2, 9.6]), 0.01)
    xp, F, Q = ip.linearize(x9, R0, u)
    assert np.allclose(xp, ip.step(x9, R0, u))
    assert np.allclose(F, numerical_jacobian(lambda x: ip.step(x, R0, u), x9), atol=1e-7)
    X = x9 + 0.1 * np.random.default_rng(0).standard_normal((4, 9))
    assert np.allclose(ip.step_points(X, R0, u), [ip.step(xx, R0, u) for xx in X])
    assert np.allclose(ip.linearize(X[0], R0, u)[1], numerical_jacobian(lambda x: ip.step(x, R0, u), X[0]),
                       atol=1e-6)                                              # delta != 0: numerical fallback
    rm = RangeModel(9, (1.0, -1.0, 0.5), 0.1 ** 2)
    r, H, var = rm.linearize_scalar(x9, R0)
    assert np.isclose(r, rm.predict(x9, R0)[0]) and var == pytest.approx(0.01)
    assert np.allclose(H, numerical_jacobian(lambda x: rm.predict(x, R0), x9), atol=1e-8)
    assert np.allclose(rm.predict_points(np.array([x9]), R0), r)


def test_ekf_with_analytic_models_equals_ekf_with_numerical_jacobians():
    sp, dm = SpinningBodyProcess(1e-4), DirectionMeasurement([0.0, 0.6, 0.8], 0.05)
    P0 = np.diag([0.01] * 3 + [0.003] * 3)
    a = EKFA(np.r_[1.0, -2.0, 4.0, 0, 0, 0], P0, R0)
    b = EKFA(np.r_[1.0, -2.0, 4.0, 0, 0, 0], P0, R0)
    z = np.array([0.1, 0.5, 0.85])
    for _ in range(5):
        a.predict(sp, 0.02)
        b.predict(NumericProcess(sp), 0.02)
        a.update(dm, z)
        b.update(NumericDirection(dm), z)
    assert np.allclose(a.x, b.x, atol=1e-7) and np.allclose(a.P, b.P, atol=1e-9)
    assert np.allclose(a.R_ref, b.R_ref, atol=1e-8)


def test_ekf_prediction_reset_matches_dense_sampling_to_first_order():
    """Predict + first-order reset vs 2e5 particles pushed through the exact step and the
    same reference change: the covariance agrees to a few per cent for a small prior."""
    sp = SpinningBodyProcess(0.0)
    P0 = np.diag([0.02] * 3 + [0.01] * 3)
    x0 = np.r_[2.0, -1.0, 3.0, 0, 0, 0]
    ekf = EKFA(x0, P0, R0)
    ukf = UKFA(x0, P0, R0)
    ekf.predict(sp, 0.05)
    ukf.predict(sp, 0.05)
    particles = np.random.default_rng(0).multivariate_normal(x0, P0, size=200_000)
    moved = sp.step_points(particles, R0, 0.05)
    for filt, tol in ((ekf, 0.05), (ukf, 0.02)):
        g = attitude_error(filt.R_ref, R0)                    # rot(g) = R_pre^T R_post
        post = moved.copy()
        post[:, 3:] = compose_rodrigues(-g, moved[:, 3:])
        cov = np.cov(post.T)
        assert np.abs(cov - filt.P).max() < tol * np.abs(cov).max()
        assert np.abs(post[:, 3:].mean(axis=0) - filt.x[3:]).max() < 2e-3


def test_ukf_update_matches_a_linear_kalman_filter_on_a_linear_problem():
    """A measurement linear in the state: the UKF-A update equals the Kalman update (before
    the reset, i.e. checked through the attitude estimate, which the reset leaves unchanged)."""
    class Linear(MeasurementModel):
        H = np.array([[1.0, 0, 0, 0, 0, 0.5], [0, 0, 1.0, 0.3, 0, 0]])

        def predict(self, x, R_ref):
            return self.H @ x

        def noise(self, x, R_ref):
            return np.diag([0.01, 0.02])

        def predict_points(self, X, R_ref):
            return X @ self.H.T

    rng = np.random.default_rng(3)
    A = 0.1 * rng.standard_normal((6, 6))
    P0 = A @ A.T + 1e-3 * np.eye(6)
    x0 = np.r_[0.5, 0.1, -0.2, 0, 0, 0]
    z = np.array([0.6, -0.1])
    ukf = UKFA(x0, P0, R0, reset_mode='none')
    ukf.update(Linear(), z)
    H, Rz = Linear.H, Linear().noise(None, None)
    K = P0 @ H.T @ np.linalg.inv(H @ P0 @ H.T + Rz)
    x_kf = x0 + K @ (z - H @ x0)
    assert np.allclose(ukf.x[:3], x_kf[:3])
    assert np.allclose(ukf.attitude, R0 @ rot(x_kf[3:]))
    ekf = EKFA(x0, P0, R0, reset_mode='none')
    ekf.update(Linear(), z)
    assert np.allclose(ekf.x[:3], x_kf[:3]) and np.allclose(ekf.attitude, R0 @ rot(x_kf[3:]))
    assert np.isclose(ekf.last_nis, ukf.last_nis)


def test_reset_leaves_the_attitude_unchanged_and_unscented_reset_matches_first_order_for_small_errors():
    rng = np.random.default_rng(4)
    A = 0.02 * rng.standard_normal((6, 6))
    P = A @ A.T
    x = np.r_[0.3, 0.2, 0.1, 0.01, -0.02, 0.005]
    for mode in ('none', 'first_order', 'unscented'):
        f = EKFA(np.r_[x[:3], 0, 0, 0], P, R0, reset_mode=mode)
        f.x = x.copy()
        before = f.attitude
        f.reset()
        # Theorem 1 keeps the mean attitude exactly; Procedure 1 keeps every sigma point's
        # attitude (5.64), so the mean attitude moves only at second order
        assert np.allclose(f.attitude, before, atol=1e-8 if mode != 'unscented' else 1e-3)
        assert np.linalg.norm(f.x[3:]) < 1e-9
    a = EKFA(np.zeros(6), P, R0, reset_mode='first_order')
    a.x = x.copy()
    a.reset()
    xu, Pu, _ = reset_unscented(x, P, R0)
    assert np.abs(Pu - a.P).max() < 1e-3 * np.abs(P).max()


def test_scalar_update_equals_the_matrix_update_and_gate_rejects_outliers():
    ip = InertialProcess(0.01, 9.0, 0.01)
    rm = RangeModel(9, (1.0, -1.0, 0.5), 0.1 ** 2)
    P0 = np.diag([0.1] * 3 + [0.2] * 3 + [0.01] * 3)
    x0 = np.r_[0.5, 1.0, 2.0, 0.3, -0.1, 0.2, 0, 0, 0]
    a, b = EKFA(x0, P0, R0), EKFA(x0, P0, R0)
    u = (np.array([0.5, -1.0, 2.0]), np.array([0.3, 0.2, 9.6]), 0.01)
    for f in (a, b):
        f.predict(ip, u)

    class AsVector(MeasurementModel):
        def linearize(self, x, R_ref):
            r, H, var = rm.linearize_scalar(x, R_ref)
            return np.array([r, 0.0]), np.vstack([H, np.eye(9)[0]]), np.diag([var, 1e12])

    assert a.update(rm, 2.5)
    assert b.update(AsVector(), np.array([2.5, b.x[0]]))
    assert np.allclose(a.x, b.x, atol=1e-9) and np.allclose(a.P, b.P, atol=1e-9)
    b.predict(ip, u)
    b.predict(ip, u)                                                       # position-attitude correlation
    assert b.update(rm, 2.4, reset=False) and np.any(b.x[-3:] != 0.0)       # fuse, reset later
    att = b.attitude
    b.predict(ip, (u[0], u[1], 0.0))                                       # dt = 0: only the pending reset
    assert np.all(b.x[-3:] == 0.0) and np.allclose(b.attitude, att)
    x_before = a.x.copy()
    assert not a.update(rm, 50.0, max_nis=9.0)
    assert np.array_equal(a.x, x_before) and a.last_nis > 9.0


def test_mekf_prediction_equals_ekf_a_prediction_to_first_order_in_dt():
    """Appendix A: T_reset F of EKF-A (5.142) equals F_M of the MEKF (5.133) up to o(dt)."""
    gyro = np.array([0.8, -1.5, 2.5])
    x0 = np.r_[0.05, -0.02, 0.1, 0, 0, 0]
    rng = np.random.default_rng(6)
    A = 0.1 * rng.standard_normal((6, 6))
    P0 = A @ A.T
    diffs = []
    for dt in (1e-2, 1e-3):
        ekf, mekf = EKFA(x0, P0, R0), MEKF(x0, P0, R0, rate_states='bias')
        ekf.predict(GyroBiasProcess(), (gyro, dt))
        mekf.predict(dt, gyro=gyro)
        assert np.allclose(ekf.R_ref, mekf.R_ref, atol=1e-12)         # (5.140) vs (5.131)
        diffs.append(np.abs(ekf.P - mekf.P).max())
    assert diffs[1] < diffs[0] / 50                                   # o(dt): shrinks like dt^2
    assert np.allclose(mekf_transition(gyro, 0.1, -1.0)[3:, :3], -0.05 * np.eye(3))


def test_bad_input_is_refused_with_a_reason():
    with pytest.raises(ValueError, match='covariance must be 6x6'):
        EKFA(np.zeros(6), np.eye(5))
    with pytest.raises(ValueError, match='not a rotation matrix'):
        EKFA(np.zeros(6), np.eye(6), 2 * np.eye(3))
    with pytest.raises(ValueError, match='finite'):
        UKFA(np.r_[np.nan, 0, 0, 0, 0, 0], np.eye(6))
    with pytest.raises(ValueError, match='unknown reset mode'):
        EKFA(np.zeros(6), np.eye(6), reset_mode='exact')
    with pytest.raises(ValueError, match='position_index'):
        RangeModel(6, (0, 0, 0), 0.01, position_index=2)
