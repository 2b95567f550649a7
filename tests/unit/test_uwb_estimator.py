"""P6 estimator core: Jacobians, a synthetic flight, gating and bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fma_estimator.core.attitude.interfaces import numerical_jacobian
from fma_estimator.core.uwb import EstimatorSettings, UwbEstimator, UwbProcess, VehicleParams
from fma_estimator.core.uwb.mm_accelerometer import AccelerometerAxis
from fma_estimator.core.uwb.mm_range import RangeModel

ANCHORS = {0: (-4.0, -3.0, 0.0), 1: (4.0, -3.0, 0.0), 2: (0.0, 4.0, 0.0), 3: (-4.0, 3.0, 1.7),
           4: (4.0, 3.0, 1.7)}
VEHICLE = VehicleParams(mass=0.5)
DT = 1.0 / 800.0


@pytest.mark.parametrize('exact', [True, False])
def test_process_jacobian_matches_central_differences(exact: bool) -> None:
    model = UwbProcess(VEHICLE, (0.01, 0.01, 0.25), 9.0, exact_error_kinematics=exact)
    R_ref = Rotation.from_rotvec([0.2, -0.3, 1.1]).as_matrix()
    x = np.r_[0.3, -0.2, 1.0, 1.5, -0.7, 0.4, 0.0, 0.0, 0.0]
    u = (np.array([0.4, -0.6, 1.2]), 9.9, 1850.0, 0.01)
    f, F, Q = model.linearize(x, R_ref, u)
    assert np.allclose(f, model.step(x, R_ref, u), atol=1e-12)
    F_num = numerical_jacobian(lambda xx: model.step(xx, R_ref, u), x)
    if not exact:
        F_num[6:9, 6:9] = np.eye(3)                       # P6's literal d delta+/d delta = I
    assert np.allclose(F, F_num, atol=1e-6)
    assert np.allclose(Q, Q.T) and np.linalg.eigvalsh(Q).min() > -1e-15
    S = np.array([[0, -0.4, -0.7], [0.4, 0, -1.5], [0.7, 1.5, 0]])
    G = np.zeros((9, 6))
    G[3:6, :3], G[3:6, 3:], G[6:9, :3] = S * 0.01, np.eye(3) * 0.01, 0.5 * 0.01 * np.eye(3)
    assert np.allclose(Q, G @ np.diag([0.01, 0.01, 0.25, 9, 9, 9]) @ G.T)


def test_measurement_jacobians() -> None:
    x = np.r_[0.3, -0.2, 1.0, 1.5, -0.7, 0.4, 0.0, 0.0, 0.0]
    R = np.eye(3)
    m = RangeModel().set(ANCHORS[3], 0.01)
    assert np.allclose(m.jacobian(x, R), numerical_jacobian(lambda xx: m.predict(xx, R), x), atol=1e-8)
    a = AccelerometerAxis(1).set(-0.4, 9.0)
    assert np.allclose(a.jacobian(x, R), numerical_jacobian(lambda xx: a.predict(xx, R), x), atol=1e-8)


def _circle(t: float):
    """A level vehicle on a 1 m circle at 1.2 m height, 0.5 rad/s, constant yaw rate 0.3."""
    w = 0.5
    p = np.array([math.cos(w * t), math.sin(w * t), 1.2])
    v = np.array([-w * math.sin(w * t), w * math.cos(w * t), 0.0])
    acc = np.array([-w * w * math.cos(w * t), -w * w * math.sin(w * t), 0.0])
    yaw = 0.3 * t
    return p, v, acc, yaw


def _fly(settings: EstimatorSettings, seconds: float = 20.0, seed: int = 0, outliers: float = 0.0,
         drag: bool = False):
    """Exact inputs of a level flight (the thrust tilt is ignored: a small-tilt test flight,
    the horizontal acceleration is fed through a tilt that the estimator must find)."""
    rng = np.random.default_rng(seed)
    settings.initial_position = (1.0, 0.0, 1.2)
    est = UwbEstimator(settings, ANCHORS)
    kp = VEHICLE.kappa_perp if drag else 0.0
    errs = []
    for k in range(int(seconds / DT)):
        t = k * DT
        p, v, acc, yaw = _circle(t)
        f_world = acc + np.array([0.0, 0.0, 9.81])
        z_b = f_world / np.linalg.norm(f_world)
        x_c = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        y_b = np.cross(z_b, x_c)
        y_b /= np.linalg.norm(y_b)
        R = np.column_stack([np.cross(y_b, z_b), y_b, z_b])
        thrust = float(np.linalg.norm(f_world))
        w_body = np.array([0.0, 0.0, 0.3])                 # the small tilt rate is neglected
        speeds = [math.sqrt(thrust * VEHICLE.mass / (4 * VEHICLE.thrust_coefficient))] * 4
        theta_sum = sum(speeds)
        drag_acc = np.array([kp, kp, 0.0]) * theta_sum / VEHICLE.mass * (R.T @ v)
        accel = np.array([0.0, 0.0, thrust]) + drag_acc + 0.05 * rng.standard_normal(3)
        if k % 4 == 0:
            est.rotors(t, speeds)
        est.imu(t, w_body + 0.003 * rng.standard_normal(3), accel)
        if k % 4 == 0:
            i = (k // 4) % 5
            r = float(np.linalg.norm(p - np.array(ANCHORS[i]))) + 0.025 * rng.standard_normal()
            if rng.random() < outliers:
                r += 2.0 + rng.exponential(1.0)
            est.range(t, i, r, 0.025 ** 2)
        if t > seconds / 2:
            e = est.estimate()
            errs.append(np.r_[e.position - p, e.velocity - v])
    return est, np.array(errs)


@pytest.mark.parametrize('reset_mode', ['first_order', 'none'])
def test_synthetic_flight_tracks_position_and_velocity(reset_mode: str) -> None:
    est, errs = _fly(EstimatorSettings(vehicle=VehicleParams(mass=0.5, kappa_perp=0.0, kappa_par=0.0),
                                       reset_mode=reset_mode))
    rms = np.sqrt((errs ** 2).mean(axis=0))
    assert (rms[:3] < 0.05).all(), rms
    assert (rms[3:] < 0.15).all(), rms
    assert est.counters['range_accepted'] > 0.9 * est.counters['ranges']


def test_drag_accelerometer_is_fused() -> None:
    est, errs = _fly(EstimatorSettings(vehicle=VEHICLE), seconds=12.0, drag=True)
    assert est.counters['accel_updates'] > 0
    assert np.sqrt((errs[:, :3] ** 2).mean()) < 0.05


def test_gate_rejects_outliers() -> None:
    est, errs = _fly(EstimatorSettings(vehicle=VehicleParams(mass=0.5, kappa_perp=0.0, kappa_par=0.0),
                                       range_variance=0.025 ** 2, gate_squared=False), outliers=0.1)
    c = est.counters
    assert c['range_gated'] > 0.08 * c['ranges']
    assert np.sqrt((errs[:, :3] ** 2).mean()) < 0.05


def _started() -> UwbEstimator:
    est = UwbEstimator(EstimatorSettings(vehicle=VEHICLE), ANCHORS)
    est.imu(0.0, (0, 0, 0), (0, 0, 9.81))
    return est


@pytest.mark.parametrize('args, counter, kind, text', [
    ((0.0, 1, float('nan')), 'range_nan', 'range_not_finite', 'not finite'),
    ((0.0, 1, -0.5), 'range_negative', 'range_out_of_range', 'outside'),
    ((0.0, 42, 3.0), 'range_unknown_anchor', 'range_unknown_anchor', 'unknown anchor id 42'),
    ((-1.0, 1, 3.0), 'range_stale', 'range_stale', 'old'),
])
def test_bad_ranges_are_rejected_with_a_reason(args, counter, kind, text) -> None:
    est = _started()
    x = est.ekf.x.copy()
    problem = est.range(*args)
    assert text in problem and est.counters[counter] == 1
    assert problem.kind == kind                             # a node throttles by it
    assert np.array_equal(est.ekf.x, x)
    assert est.range(0.0, 1, float(np.linalg.norm(np.array(ANCHORS[1])))) is None


def test_bad_imu_and_gaps() -> None:
    est = _started()
    assert 'not finite' in est.imu(DT, (float('nan'), 0, 0), (0, 0, 9.81))
    assert 'not after' in est.imu(0.0, (0, 0, 0), (0, 0, 9.81))
    assert 'need 3' in est.imu(DT, (0, 0), (0, 0, 9.81))
    assert est.imu(DT, (0, 0, 0), (0, 0, 9.81)) is None
    P_before = np.trace(est.ekf.P[:6, :6])
    assert 'IMU gap' in est.imu(DT + 0.5, (0, 0, 0), (0, 0, 9.81))
    assert est.counters['imu_gaps'] == 1 and est.time == pytest.approx(DT + 0.5)
    assert np.trace(est.ekf.P[:6, :6]) > P_before
    assert 'not finite' in est.rotors(0.1, [float('inf')] * 4)
    assert np.all(np.isfinite(est.ekf.P))


def test_settings_are_checked() -> None:
    with pytest.raises(ValueError, match='reset_mode'):
        UwbEstimator(EstimatorSettings(reset_mode='sometimes'))
    with pytest.raises(ValueError, match='kappa_perp'):
        UwbEstimator(EstimatorSettings(vehicle=VehicleParams(kappa_perp=1.0)))


def test_estimate_covariance_conventions() -> None:
    est = _started()
    e = est.estimate()
    assert e.pose_covariance.shape == (6, 6) and np.allclose(e.pose_covariance, e.pose_covariance.T)
    assert e.yaw_std == pytest.approx(math.radians(10.0), rel=1e-6)   # the initial yaw std
    assert not est.yaw_weakly_observable()                             # 10 deg is not above 10 deg
    est.settings.yaw_warn_std = math.radians(5.0)
    assert est.yaw_weakly_observable()
