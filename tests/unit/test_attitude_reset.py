"""The attitude reset (P5 §4, §5): the single example, the ensembles, the full-state reset."""
from __future__ import annotations

import numpy as np
import pytest

from fma_estimator.experiments import reset_validation as rv
from fma_estimator.core.attitude.reset import (ResetMode, reset, reset_first_order, unscented_reset_points)
from fma_estimator.core.attitude.rotations import compose_rodrigues, rot, rot_inv
from fma_estimator.core.attitude.sigma_points import generate_sigma_points, sigma_cov, sigma_mean


def within(value: float, target: float, rel: float = 0.10) -> bool:
    return abs(value - target) <= rel * abs(target)


@pytest.fixture(scope='module')
def example():
    mu, sig = rv.single_example()
    preds = {m.value: rv.predict_reset(m, mu, sig) for m in rv.ALL_MODES}
    truth = rv.exact_post_moments(mu, sig, mu)          # R_ref,post = rot(mu) for every mode here
    return mu, sig, preds, truth


def test_exact_truth_of_the_example_is_the_closed_form_and_agrees_with_monte_carlo(example):
    """For (5.43)-(5.44) the map (5.45) is linear in the one random coordinate y:
    delta_post = (0, y, -0.1 y) / 1.01, so the exact covariance is 0.1/1.01^2 [[1, -0.1], [-0.1, 0.01]]."""
    mu, sig, _, (t_mean, t_cov) = example
    closed = np.zeros((3, 3))
    closed[1:, 1:] = 0.1 / 1.01 ** 2 * np.array([[1.0, -0.1], [-0.1, 0.01]])
    assert np.allclose(t_mean, 0.0, atol=1e-15) and np.allclose(t_cov, closed, atol=1e-15)
    mc_mean, mc_cov = rv.monte_carlo_post_moments(mu, sig, mu, 2_000_000, np.random.default_rng(3))
    assert rv.covariance_error(mc_cov, t_cov, sig) < 4 * 0.098 * np.sqrt(2 / 2e6) / 0.1     # 4 sigma of MC noise
    assert np.linalg.norm(mc_mean) < 4 * np.sqrt(0.1 / 2e6)


def test_single_example_errors_reproduce_the_paper(example):
    mu, sig, preds, (t_mean, t_cov) = example
    assert np.allclose(preds['first_order'].cov * 100, [[0, 0, 0], [0, 9.901, -0.993], [0, -0.993, 0.100]],
                       atol=6e-4)                                                             # (5.49)
    assert np.allclose(preds['unscented'].cov * 100, [[0, 0, 0], [0, 9.8030, -0.9803], [0, -0.9803, 0.0980]],
                       atol=6e-5)                                                             # (5.73)
    eps = {m: rv.covariance_error(t_cov, p.cov, sig) for m, p in preds.items()}
    assert within(eps['first_order'], 9.9e-3)
    assert within(eps['none'], 104e-3)
    assert eps['unscented'] <= 3.6e-5 and eps['unscented'] < 1e-12          # exact: the map is linear here
    assert preds['unscented'].passes == 1                                   # Procedure 1 stops after one step
    assert np.allclose(preds['unscented'].g, mu)                            # same R_ref,post as Theorem 1
    for p in preds.values():
        assert rv.mean_error(t_mean, p.mean, mu) < 1e-12


def test_ensemble_rho_1_reproduces_figure_5_1():
    """Fig. 5.1 at rho = 1 (std 1 deg, notes' erratum), 1e6 particles per instance drawn in
    sampling-equivalent form (Wishart law of the sample covariance, see reset_validation)."""
    e = rv.ensemble_errors(1.0, 2500, np.random.default_rng(11), modes=('none', 'first_order'),
                           nodes_per_axis=5).summary()
    assert within(e['first_order']['eps_sigma_p95'], 0.0045) and e['first_order']['eps_sigma_p95'] < 0.005
    assert within(e['none']['eps_sigma_p95'], 0.039)
    assert within(e['ratio_none_to_first_order']['p_ge_5'], 0.86)
    assert within(e['ratio_none_to_first_order']['p_ge_20'], 0.20, rel=0.15)


def test_wishart_shortcut_matches_real_particles():
    """Same instances, 1e5 particles drawn for real vs the sampling-equivalent draw."""
    kw = dict(rho_deg=1.0, n_instances=30, n_particles=100_000, modes=('none', 'first_order'), nodes_per_axis=5)
    real = rv.ensemble_errors(rng=np.random.default_rng(5), method='particles', **kw)
    fast = rv.ensemble_errors(rng=np.random.default_rng(5), method='wishart', **kw)
    for m in ('none', 'first_order'):
        assert within(np.mean(fast.eps_sigma[m]), np.mean(real.eps_sigma[m]), rel=0.25)
        assert np.allclose(fast.eps_sigma_exact[m], real.eps_sigma_exact[m])


def test_unscented_beats_first_order_more_for_larger_rho():
    """Fig. 5.2: exact covariance errors (no sampling noise) of the two resets."""
    ratios = []
    for rho in (5.0, 10.0):
        e = rv.ensemble_errors(rho, 60, np.random.default_rng(2), modes=('first_order', 'unscented'),
                               nodes_per_axis=10)
        fo, ut = e.eps_sigma_exact['first_order'], e.eps_sigma_exact['unscented']
        assert np.median(ut) < 0.2 * np.median(fo)
        ratios.append(np.median(fo / ut))
    assert np.median(rv.ensemble_errors(10.0, 30, np.random.default_rng(4), modes=('first_order',),
                                        nodes_per_axis=10).eps_sigma_exact['first_order']) > \
        np.median(rv.ensemble_errors(1.0, 30, np.random.default_rng(4), modes=('first_order',),
                                     nodes_per_axis=10).eps_sigma_exact['first_order'])


def test_procedure_1_mean_is_never_worse_than_theorem_1():
    rng = np.random.default_rng(9)
    for _ in range(20):
        mu, sig = rv.sample_ensemble(20.0, 1, rng)
        pts = generate_sigma_points(mu[0], sig[0])
        theorem1 = np.linalg.norm(compose_rodrigues(-mu[0], pts).mean(axis=0))
        post, g, passes = unscented_reset_points(pts)
        assert np.linalg.norm(post.mean(axis=0)) <= theorem1 + 1e-15
        assert 1 <= passes <= 9
        assert np.allclose(rot(g) @ rot(post[0]), rot(pts[0]))             # (5.64): attitude unchanged


def test_full_state_reset_against_dense_sampling():
    """(5.53)-(5.57) and Procedure 2 on a correlated 6-state Gaussian vs 4e5 mapped particles."""
    rng = np.random.default_rng(1)
    A = 0.06 * rng.standard_normal((6, 6))
    P = A @ A.T
    x = np.r_[1.0, -2.0, 0.5, 0.2, -0.1, 0.15]
    R0 = rot([0.3, 0.2, -0.1])
    out = {m: reset(m, x, P, R0) for m in ('none', 'first_order', 'unscented')}
    xf, Pf, Rf = out['first_order']
    assert np.allclose(Pf[:3, :3], P[:3, :3]) and np.isclose(np.trace(Pf), np.trace(P))   # only delta rows/cols
    assert np.allclose(Rf, R0 @ rot(x[3:])) and np.allclose(xf, np.r_[x[:3], 0, 0, 0])
    particles = rng.multivariate_normal(x, P, size=400_000)
    errs = {}
    for m, (xm, Pm, Rm) in out.items():
        g = rot_inv(R0.T @ Rm)                                    # rot(g) = R_pre^T R_post
        post = particles.copy()
        post[:, 3:] = compose_rodrigues(-g, particles[:, 3:])
        errs[m] = np.abs(np.cov(post.T) - Pm).max() / np.abs(P).max()
        if m != 'none':                                           # (5.55): zero mean after the reset
            assert np.linalg.norm(post[:, 3:].mean(axis=0)) < 0.05 * np.linalg.norm(x[3:])
    assert errs['unscented'] < errs['first_order'] < errs['none']
    assert errs['unscented'] < 0.02


def test_sigma_points_reproduce_mean_and_covariance():
    rng = np.random.default_rng(0)
    A = rng.standard_normal((5, 5))
    P, x = A @ A.T, rng.standard_normal(5)
    pts = generate_sigma_points(x, P)
    assert pts.shape == (10, 5)
    assert np.allclose(sigma_mean(pts), x) and np.allclose(sigma_cov(pts), P)              # (5.60)-(5.61)
    singular = np.diag([0.0, 0.1, 0.0])
    assert np.allclose(sigma_cov(generate_sigma_points(np.zeros(3), singular)), singular)
    with pytest.raises(ValueError, match='positive semi-definite'):
        generate_sigma_points(np.zeros(2), np.diag([1.0, -1.0]))


def test_reset_mode_names():
    assert ResetMode.parse('first_order') is ResetMode.FIRST_ORDER
    with pytest.raises(ValueError, match="unknown reset mode 'second_order'"):
        ResetMode.parse('second_order')
    x, P, R = reset_first_order(np.r_[0.0, 0.1, 0, 0], np.eye(4), np.eye(3), rotate_covariance=False)
    assert np.allclose(P, np.eye(4)) and np.allclose(R, rot([0.1, 0, 0]))


def _conjugated_reset(mu, sig, C, square_root):
    """Unscented reset of (C mu, C Sigma C^T) mapped back by C^T: equals the reset of
    (mu, Sigma) iff the reset does not depend on the orientation of the error frame."""
    from fma_estimator.core.attitude.reset import UnscentedResetSettings
    p = rv.predict_reset('unscented', C @ mu, C @ sig @ C.T, UnscentedResetSettings(square_root=square_root))
    return C.T @ p.g, C.T @ p.cov @ C


def test_unscented_reset_does_not_depend_on_how_the_body_axes_are_labelled():
    """rot(C d) = C rot(d) C^T, so the exact reset commutes with a rotation C of the error frame.
    The principal-axis sigma points (default) keep that; a Cholesky factor does not."""
    rng = np.random.default_rng(21)
    mu, sig = (a[0] for a in rv.sample_ensemble(10.0, 1, rng))
    C = rot(rng.standard_normal(3))
    ref = rv.predict_reset('unscented', mu, sig)                                   # default settings
    g, cov = _conjugated_reset(mu, sig, C, 'principal')
    assert np.allclose(g, ref.g, atol=1e-12) and np.allclose(cov, ref.cov, atol=1e-12)
    g, cov = _conjugated_reset(mu, sig, C, 'cholesky')
    assert rv.covariance_error(cov, rv.predict_reset('unscented', mu, sig,
                               rv.UnscentedResetSettings(square_root='cholesky')).cov, sig) > 1e-4


def test_unscented_ensemble_p95_at_rho_5_and_10():
    """Fig. 5.2 ensembles, exact truth (no particle noise). 1e4-instance reference values
    (``python -m fma_estimator.experiments.consistency reset-ensemble --instances 10000``): p95 eps_Sigma
    0.0027 (rho 5) / 0.029 (rho 10) with principal-axis points, 0.0044 / 0.045 with Cholesky.
    400 instances here: the p95 scatters by ~±14 %, so ±25 % is ~3.5 of its standard deviations."""
    for rho, target in ((5.0, 0.0027), (10.0, 0.029)):
        kw = dict(rho_deg=rho, n_instances=400, modes=('unscented',), nodes_per_axis=8)
        principal = rv.ensemble_errors(rng=np.random.default_rng(31), **kw).eps_sigma_exact['unscented']
        chol = rv.ensemble_errors(rng=np.random.default_rng(31), settings=rv.UnscentedResetSettings(
            square_root='cholesky'), **kw).eps_sigma_exact['unscented']
        assert within(np.percentile(principal, 95), target, rel=0.25)
        assert np.percentile(principal, 95) < 0.8 * np.percentile(chol, 95)
