"""Attitude operators of P5 §2 against scipy and their defining formulas."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from fma_estimator.core.attitude import rotations as ro


@pytest.fixture
def rng():
    return np.random.default_rng(7)


def test_skew_is_the_cross_product_and_conjugates(rng):
    v, w = rng.standard_normal(3), rng.standard_normal(3)
    assert np.allclose(ro.skew(v) @ w, np.cross(v, w))
    R = Rotation.random(random_state=1).as_matrix()
    assert np.allclose(ro.skew(R @ v), R @ ro.skew(v) @ R.T)              # (5.3)
    assert np.allclose(ro.skew_batch(np.array([v, w]))[1], ro.skew(w))


def test_exp_matches_matrix_exponential_and_scipy(rng):
    for v in [rng.standard_normal(3), 1e-9 * rng.standard_normal(3), np.array([0.0, 0.0, 3.0])]:
        assert np.allclose(ro.exp_rotvec(v), expm(ro.skew(v)), atol=1e-12)                  # (5.4)
        assert np.allclose(ro.exp_rotvec(v), Rotation.from_rotvec(v).as_matrix(), atol=1e-12)
        assert np.allclose(ro.exp_rotvec(v).T, ro.exp_rotvec(-v))                           # (5.10)
        assert np.allclose(ro.exp_rotvec(v) @ v, v)                                         # (5.11)


def test_cayley_closed_form_equals_definition_and_series(rng):
    d = 0.4 * rng.standard_normal(3)
    S = ro.skew(d)
    assert np.allclose(ro.rot(d), (np.eye(3) + S) @ np.linalg.inv(np.eye(3) - S))          # (5.5)
    small = d / (2 * np.linalg.norm(d))
    series = np.eye(3) + 2 * sum(np.linalg.matrix_power(ro.skew(small), k) for k in range(1, 80))
    assert np.allclose(ro.rot(small), series)                                              # (5.7)
    assert np.allclose(ro.rot_batch(np.array([d, small]))[0], ro.rot(d))


def test_rodrigues_parameters_quaternion_and_inverse(rng):
    v = rng.standard_normal(3)
    d = ro.rodrigues_from_rotvec(v)                                                        # (5.12)
    R = Rotation.from_rotvec(v)
    assert np.allclose(ro.rot(d), R.as_matrix())                                          # Fact 3
    assert np.allclose(ro.rot_inv(R.as_matrix()), d)                                      # (5.9)
    q = R.as_quat()
    assert np.allclose(ro.rodrigues_from_quat(q), d)
    assert np.allclose(ro.quat_from_rodrigues(d), q * np.sign(q[3]))
    assert np.allclose(ro.rotvec_from_rodrigues(d), v)
    assert np.allclose(ro.rodrigues_from_rotvec(np.zeros(3)), 0.0)
    assert np.allclose(ro.to_scipy(ro.rot(d)).as_rotvec(), v)


def test_first_order_relation_of_rotation_vector_and_rodrigues():
    v = np.array([0.3, -0.2, 0.1])
    errs = [np.abs(ro.exp_rotvec(s * v) - ro.rot(0.5 * s * v)).max() / s for s in (1e-1, 1e-2, 1e-3)]
    assert errs[2] < errs[1] < errs[0] and errs[2] < 1e-5                                  # (5.13): o(|v|)


def test_composition_is_the_matrix_product(rng):
    a, b = 0.5 * rng.standard_normal((2, 4, 3))
    c = ro.compose_rodrigues(a, b)
    assert np.allclose(ro.rot_batch(c), ro.rot_batch(a) @ ro.rot_batch(b))
    assert np.allclose(ro.attitude_error(ro.rot(a[0]) @ ro.rot(b[0]), ro.rot(a[0])), b[0])


def test_rodrigues_kinematics_by_finite_differences(rng):
    """(5.17) against the derivative of rot^-1(R0 exp(omega t)) with R0 = rot(delta0)."""
    d0, w = 0.3 * rng.standard_normal(3), rng.standard_normal(3)
    h = 1e-6
    fd = (ro.rot_inv(ro.rot(d0) @ ro.exp_rotvec(w * h)) - ro.rot_inv(ro.rot(d0) @ ro.exp_rotvec(-w * h))) / (2 * h)
    assert np.allclose(fd, 0.5 * (w + np.cross(d0, w) + (w @ d0) * d0), atol=1e-7)


def test_orthonormalize_removes_drift():
    R = Rotation.from_rotvec([0.2, 0.1, -0.4]).as_matrix() + 1e-6
    Q = ro.orthonormalize(R)
    assert np.allclose(Q.T @ Q, np.eye(3), atol=1e-14) and np.isclose(np.linalg.det(Q), 1.0)
