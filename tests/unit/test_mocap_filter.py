"""Unit tests of the mocap estimator core (fma_estimator.core.mocap_filter)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.stats import chi2

from fma_estimator.core.mocap_filter import MocapFilter, MocapFilterParams, PoseVerdict

DT = 0.005
POS_STD = 1.0e-4
ATT_STD = math.radians(0.1)


def _circle(t: float) -> tuple[np.ndarray, np.ndarray]:
    p = np.array([np.cos(t), np.sin(t), 1.0 + 0.2 * np.sin(2 * t)])
    v = np.array([-np.sin(t), np.cos(t), 0.4 * np.cos(2 * t)])
    return p, v


def _run_circle(seed: int = 1, duration: float = 10.0):
    rng = np.random.default_rng(seed)
    filt = MocapFilter()
    rates = np.array([0.3, -0.2, 1.0])
    attitude = Rotation.from_euler('z', 0.4)
    v_err, w_err, q_err = [], [], []
    for k in range(int(duration / DT)):
        t = k * DT
        p, v = _circle(t)
        if k:
            attitude = attitude * Rotation.from_rotvec(rates * DT)
        noisy = attitude * Rotation.from_rotvec(rng.normal(0.0, ATT_STD, 3))
        verdict, est = filt.update(t, p + rng.normal(0.0, POS_STD, 3), noisy.as_quat())
        assert verdict in (PoseVerdict.INITIALISED, PoseVerdict.UPDATED)
        assert abs(np.linalg.norm(est.quaternion) - 1.0) < 1e-12
        if t > 1.0:
            v_err.append(est.velocity - v)
            w_err.append(est.angular_velocity - rates)
            q_err.append((attitude.inv() * Rotation.from_quat(est.quaternion)).magnitude())
    return filt, np.array(v_err), np.array(w_err), np.array(q_err)


def test_converges_on_noisy_circle():
    filt, v_err, w_err, q_err = _run_circle()
    v_rms = np.sqrt(np.mean(v_err ** 2, axis=0))
    w_rms = np.sqrt(np.mean(w_err ** 2, axis=0))
    # velocity from 0.1 mm position noise at 200 Hz: a few cm/s, no bias
    assert np.all(v_rms < 0.05), v_rms
    assert np.all(np.abs(v_err.mean(axis=0)) < 0.01)
    # body rates from 0.1 deg attitude noise; raw differencing would give ~0.49 rad/s
    assert np.all(w_rms < 0.40), w_rms
    assert np.all(np.abs(w_err.mean(axis=0)) < 0.05)
    # attitude smoothed below the raw measurement error (rms magnitude sqrt(3) * 0.1 deg)
    assert np.sqrt(np.mean(q_err ** 2)) < 0.9 * math.sqrt(3) * ATT_STD
    assert filt.accepted == 2000 and filt.rejected == 0


def test_quaternion_sign_is_continuous():
    filt = MocapFilter()
    last = None
    for k in range(400):
        # measurement sign flips every sample: the output must not
        q = Rotation.from_euler('z', 0.01 * k).as_quat() * (-1) ** k
        _, est = filt.update(k * DT, [0, 0, 1], q)
        if last is not None:
            assert np.dot(est.quaternion, last) > 0.99
        last = est.quaternion
    assert abs(est.angular_velocity[2] - 2.0) < 0.05      # 0.01 rad per 5 ms


def _simulate_axis_truth(rng, steps, dts, psd):
    """Exact samples of the white-acceleration model (position, velocity) for 3 axes."""
    x = np.zeros((3, 2))
    x[:, 1] = rng.normal(0.0, 1.0, 3)
    out = []
    for dt in dts[:steps]:
        q = psd * np.array([[dt ** 3 / 3, dt ** 2 / 2], [dt ** 2 / 2, dt]])
        w = rng.standard_normal((3, 2)) @ np.linalg.cholesky(q).T
        x = x @ np.array([[1.0, 0.0], [dt, 1.0]]) + w
        out.append(x.copy())
    return out


def test_position_velocity_nees_within_chi_square_bounds():
    """Truth drawn from the filter's own model (irregular dt): NEES over 100 runs is
    consistent with a chi-square with 6 dof per run (95 % two-sided bound of the mean)."""
    psd, runs, steps = 10.0, 100, 200
    params = MocapFilterParams(accel_psd=psd, initial_velocity_std=1.0)
    rng = np.random.default_rng(7)
    nees_final = []
    for _ in range(runs):
        dts = rng.uniform(0.004, 0.006, steps)
        dts[100] = 0.05                                   # a dropped stretch of ~9 poses
        truth = _simulate_axis_truth(rng, steps, dts, psd)
        filt = MocapFilter(params)
        t = 0.0
        for x, dt in zip(truth, dts):
            t += dt
            _, est = filt.update(t, x[:, 0] + rng.normal(0.0, POS_STD, 3), [0, 0, 0, 1])
        cov = filt.position_velocity_covariance()
        err = np.stack([est.position - truth[-1][:, 0], est.velocity - truth[-1][:, 1]], axis=1)
        inv = np.linalg.inv(cov)
        nees_final.append(sum(e @ inv @ e for e in err))
    mean = float(np.mean(nees_final))
    lo, hi = chi2.ppf([0.025, 0.975], runs * 6) / runs
    assert lo < mean < hi, (lo, mean, hi)


def test_attitude_rate_nees_roughly_consistent():
    """Attitude error / body rate NEES (3 axes x 2) stays near 6 for a random-walk body rate."""
    psd, runs, steps = 50.0, 60, 200
    rng = np.random.default_rng(11)
    nees = []
    for _ in range(runs):
        filt = MocapFilter(MocapFilterParams(angular_accel_psd=psd, initial_rate_std=1.0))
        attitude = Rotation.random(random_state=rng.integers(1 << 30))
        rate = rng.normal(0.0, 1.0, 3)
        for k in range(steps):
            if k:
                q = psd * np.array([[DT ** 3 / 3, DT ** 2 / 2], [DT ** 2 / 2, DT]])
                w = rng.standard_normal((3, 2)) @ np.linalg.cholesky(q).T
                attitude = attitude * Rotation.from_rotvec(rate * DT + w[:, 0])
                rate = rate + w[:, 1]
            noisy = attitude * Rotation.from_rotvec(rng.normal(0.0, ATT_STD, 3))
            _, est = filt.update(k * DT, [0, 0, 0], noisy.as_quat())
        cov = filt.attitude_rate_covariance()
        att_err = (attitude.inv() * Rotation.from_quat(est.quaternion)).as_rotvec()
        err = np.stack([att_err, est.angular_velocity - rate], axis=1)
        inv = np.linalg.inv(cov)
        nees.append(sum(e @ inv @ e for e in err))
    mean = float(np.mean(nees))
    lo, hi = chi2.ppf([0.005, 0.995], runs * 6) / runs
    assert lo < mean < hi, (lo, mean, hi)


def test_published_covariances_match_filter():
    filt, *_ = _run_circle(duration=1.0)
    est = filt.estimate()
    pv = filt.position_velocity_covariance()
    ar = filt.attitude_rate_covariance()
    np.testing.assert_allclose(np.diag(est.pose_covariance), [pv[0, 0]] * 3 + [ar[0, 0]] * 3)
    np.testing.assert_allclose(np.diag(est.twist_covariance), [pv[1, 1]] * 3 + [ar[1, 1]] * 3)
    assert np.allclose(est.pose_covariance, est.pose_covariance.T)
    assert np.all(np.linalg.eigvalsh(est.twist_covariance) > 0)
    # steady state: position is known to well below the measurement noise std
    assert math.sqrt(pv[0, 0]) < POS_STD


def test_gap_is_bridged_by_prediction_and_covariance_grows():
    filt = MocapFilter()
    for k in range(200):
        t = k * DT
        filt.update(t, [0.5 * t, 0, 1], [0, 0, 0, 1])     # 0.5 m/s along x
    var_before = filt.position_velocity_covariance()[0, 0]
    t_gap = 199 * DT + 0.2                                 # 40 poses lost, below reset_after
    verdict, est = filt.update(t_gap, [0.5 * t_gap, 0, 1], [0, 0, 0, 1])
    assert verdict is PoseVerdict.UPDATED
    assert abs(est.velocity[0] - 0.5) < 0.01             # prediction across the gap was right
    assert abs(est.position[0] - 0.5 * t_gap) < 1e-3
    assert filt.position_velocity_covariance()[1, 1] > 0    # still a valid covariance
    # the prediction alone must have grown the variance (check through a fresh predict)
    probe = MocapFilter()
    for k in range(200):
        probe.update(k * DT, [0.5 * k * DT, 0, 1], [0, 0, 0, 1])
    probe._translation.predict(0.2)
    assert probe.position_velocity_covariance()[0, 0] > 100 * var_before


def test_long_outage_resets_filter():
    filt = MocapFilter(MocapFilterParams(reset_after=0.5))
    for k in range(100):
        filt.update(k * DT, [k * DT, 0, 1], [0, 0, 0, 1])
    verdict, est = filt.update(5.0, [3.0, 2.0, 1.0], Rotation.from_euler('z', 1.0).as_quat())
    assert verdict is PoseVerdict.RESET
    np.testing.assert_allclose(est.position, [3.0, 2.0, 1.0])
    np.testing.assert_allclose(est.velocity, 0.0)
    assert est.twist_covariance[0, 0] == pytest.approx(1.0)   # initial_velocity_std ** 2


def test_duplicate_and_out_of_order_stamps_are_ignored():
    filt = MocapFilter()
    filt.update(1.0, [0, 0, 1], [0, 0, 0, 1])
    filt.update(1.005, [0.001, 0, 1], [0, 0, 0, 1])
    before = filt.estimate()
    assert filt.update(1.005, [5, 5, 5], [0, 0, 0, 1]) == (PoseVerdict.REJECTED_STALE, None)
    assert filt.update(1.0, [5, 5, 5], [0, 0, 0, 1]) == (PoseVerdict.REJECTED_STALE, None)
    after = filt.estimate()
    np.testing.assert_array_equal(before.position, after.position)
    assert filt.rejected == 2 and filt.accepted == 2


@pytest.mark.parametrize('position, quaternion', [
    ([float('nan'), 0, 1], [0, 0, 0, 1]),
    ([0, 0, float('inf')], [0, 0, 0, 1]),
    ([0, 0, 1], [float('nan'), 0, 0, 1]),
    ([0, 0, 1], [0, 0, 0, 0]),
    ([0, 0], [0, 0, 0, 1]),
])
def test_non_finite_poses_are_rejected(position, quaternion):
    filt = MocapFilter()
    filt.update(0.0, [0, 0, 1], [0, 0, 0, 1])
    assert filt.update(0.005, position, quaternion) == (PoseVerdict.REJECTED_INVALID, None)
    est = filt.estimate()
    assert np.all(np.isfinite(est.position)) and est.stamp == 0.0
    # the next good pose is used normally
    assert filt.update(0.010, [0, 0, 1], [0, 0, 0, 1])[0] is PoseVerdict.UPDATED


def test_invalid_params_rejected():
    with pytest.raises(ValueError, match='position_noise'):
        MocapFilterParams(position_noise=0.0)


def test_float_quaternion_helpers_match_scipy():
    """The filter's hand-written quaternion algebra (hot path) against scipy's Rotation."""
    from scipy.spatial.transform import Rotation

    from fma_estimator.core.mocap_filter import (_conjugate, _quat_from_rotvec, _quat_mul,
                                                 _quat_to_rotvec)
    rng = np.random.default_rng(5)
    axes = rng.normal(size=(7, 3))
    vectors = [a / np.linalg.norm(a) * angle
               for a, angle in zip(axes, (1e-9, 1e-5, 1e-3, 0.01, 0.5, 2.0, 3.1))]
    for v in vectors:
        np.testing.assert_allclose(_quat_from_rotvec(*v), Rotation.from_rotvec(v).as_quat(),
                                   atol=1e-15, rtol=1e-12)
        q = Rotation.from_rotvec(v).as_quat()
        np.testing.assert_allclose(_quat_to_rotvec(tuple(q)), v, atol=1e-13, rtol=1e-11)
        np.testing.assert_allclose(_quat_to_rotvec(tuple(-q)), v, atol=1e-13, rtol=1e-11)
    for _ in range(20):
        a, b = Rotation.random(random_state=rng), Rotation.random(random_state=rng)
        np.testing.assert_allclose(_quat_mul(tuple(a.as_quat()), tuple(b.as_quat())),
                                   (a * b).as_quat(), atol=1e-15)
        np.testing.assert_allclose(_quat_mul(_conjugate(tuple(a.as_quat())), tuple(b.as_quat())),
                                   (a.inv() * b).as_quat(), atol=1e-15)
