"""Monte Carlo validation of the attitude reset, P5 §4.2 and §5.2.

The pre-reset error ``delta ~ N(mu_pre, Sigma_pre)`` (with ``R_ref,pre = I``) is mapped
exactly by (5.45): ``delta_post = rot^-1(rot(g)^T rot(delta))`` where
``R_ref,post = rot(g)`` is what a reset method chose. The method's predicted post
statistics are compared with those of the mapped distribution by the error measures
(5.50) and (5.51).

Three ways to get the statistics of the mapped distribution:

* :func:`exact_post_moments`: deterministic dense sampling, a tensor Gauss-Hermite rule
  along the eigen-directions of ``Sigma_pre`` (zero-variance directions dropped). The map is
  smooth and, for the paper's magnitudes, far from its pole, so a handful of nodes per axis
  already gives the moments to round-off. This is the "truth".
* :func:`monte_carlo_post_moments`: plain Monte Carlo in chunks (what the paper did with
  1e9 samples): sampling noise ~ ``sigma^2 sqrt(2/N)`` in the covariance.
* :func:`ensemble_errors` ``method='wishart'``: the paper's ensemble (1e6 particles per
  instance) without drawing the particles: the sample covariance of N particles of the mapped
  (Gaussian to first order) distribution is drawn from its Wishart law around the exact
  covariance, the sample mean from its normal law, with ONE standardised draw per instance
  shared by all reset methods (the paper compared the methods on the same particles). The
  ``'particles'`` method draws the particles themselves.
"""
from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_estimator.core.attitude.reset import (ResetMode, UnscentedResetSettings,
                                              first_order_covariance_rotation, unscented_reset_points)
from fma_estimator.core.attitude.rotations import compose_rodrigues
from fma_estimator.core.attitude.sigma_points import generate_sigma_points, sigma_cov

Array = NDArray[np.float64]
ALL_MODES = (ResetMode.NONE, ResetMode.FIRST_ORDER, ResetMode.UNSCENTED)


def mean_error(sample_mean: ArrayLike, predicted_mean: ArrayLike, mu_pre: ArrayLike) -> float:
    """``eps_mu = |E(delta_post) - mu_bar| / |mu_pre|`` (5.50)."""
    return float(np.linalg.norm(np.subtract(sample_mean, predicted_mean)) / np.linalg.norm(mu_pre))


def covariance_error(sample_cov: ArrayLike, predicted_cov: ArrayLike, sigma_pre: ArrayLike) -> float:
    """``eps_Sigma = sigma_max(Var(delta_post) - Sigma_bar) / sigma_max(Sigma_pre)`` (5.51)."""
    d = np.subtract(sample_cov, predicted_cov)
    return float(np.linalg.norm(d, 2) / np.linalg.norm(np.asarray(sigma_pre, dtype=float), 2))


@dataclass(frozen=True)
class ResetPrediction:
    """What a reset method predicts: ``R_ref,post = rot(g)`` and the post mean / covariance."""

    g: Array
    mean: Array
    cov: Array
    passes: int = 1


def predict_reset(mode: ResetMode | str, mu_pre: ArrayLike, sigma_pre: ArrayLike,
                  settings: UnscentedResetSettings = UnscentedResetSettings()) -> ResetPrediction:
    """Post-reset statistics by ``mode``: (5.28)-(5.29) for ``first_order``, the same
    reference with ``Sigma`` kept for ``none``, Procedure 1 + (5.67) for ``unscented``."""
    mode = ResetMode.parse(mode)
    mu = np.asarray(mu_pre, dtype=float)
    sig = np.asarray(sigma_pre, dtype=float)
    if mode is ResetMode.UNSCENTED:
        post, g, passes = unscented_reset_points(generate_sigma_points(mu, sig, settings.square_root), settings)
        return ResetPrediction(g, np.zeros(3), sigma_cov(post, np.zeros(3)), passes)
    if mode is ResetMode.FIRST_ORDER:
        T = first_order_covariance_rotation(mu)
        return ResetPrediction(mu.copy(), np.zeros(3), T @ sig @ T.T)
    return ResetPrediction(mu.copy(), np.zeros(3), sig.copy())


def map_particles(delta_pre: ArrayLike, g: ArrayLike) -> Array:
    """(5.45) with ``R_ref,pre = I``, ``R_ref,post = rot(g)``."""
    return compose_rodrigues(-np.asarray(g, dtype=float), delta_pre)


def _quadrature(sigma_pre: Array, nodes_per_axis: int) -> tuple[Array, Array]:
    """Offsets ``(K, 3)`` and weights ``(K,)`` of a Gauss-Hermite rule for N(0, Sigma)."""
    w, v = np.linalg.eigh(0.5 * (sigma_pre + sigma_pre.T))
    keep = w > 1e-14 * max(float(w.max()), 1e-300)
    axes = v[:, keep] * np.sqrt(w[keep])
    x1, w1 = np.polynomial.hermite_e.hermegauss(nodes_per_axis)
    w1 = w1 / w1.sum()
    r = int(keep.sum())
    if r == 0:
        return np.zeros((1, 3)), np.ones(1)
    grid = np.array(list(itertools.product(x1, repeat=r)))
    weights = np.prod(np.array(list(itertools.product(w1, repeat=r))), axis=1)
    return grid @ axes.T, weights


def exact_post_moments(mu_pre: ArrayLike, sigma_pre: ArrayLike, g: ArrayLike,
                       nodes_per_axis: int = 16) -> tuple[Array, Array]:
    """Mean and covariance of the mapped error (5.45) by Gauss-Hermite dense sampling."""
    offsets, weights = _quadrature(np.asarray(sigma_pre, dtype=float), nodes_per_axis)
    post = map_particles(np.asarray(mu_pre, dtype=float) + offsets, g)
    mean = weights @ post
    d = post - mean
    return mean, (d * weights[:, None]).T @ d


def monte_carlo_post_moments(mu_pre: ArrayLike, sigma_pre: ArrayLike, g: ArrayLike, n_samples: int,
                             rng: np.random.Generator, chunk: int = 1 << 22,
                             progress: Callable[[int, int], None] | None = None) -> tuple[Array, Array]:
    """Sample mean and covariance of ``n_samples`` mapped particles, drawn in chunks so
    1e9 samples fit in memory; sums are accumulated about the exact mean for accuracy."""
    mu = np.asarray(mu_pre, dtype=float)
    sig = np.asarray(sigma_pre, dtype=float)
    root = np.linalg.cholesky(sig + 1e-300 * np.eye(3)) if np.all(np.linalg.eigvalsh(sig) > 0) else None
    if root is None:
        w, v = np.linalg.eigh(sig)
        root = v * np.sqrt(np.clip(w, 0.0, None))
    centre, _ = exact_post_moments(mu, sig, g, nodes_per_axis=6)
    s1, s2, done = np.zeros(3), np.zeros((3, 3)), 0
    while done < n_samples:
        m = min(chunk, n_samples - done)
        d = map_particles(mu + rng.standard_normal((m, 3)) @ root.T, g) - centre
        s1 += d.sum(axis=0)
        s2 += d.T @ d
        done += m
        if progress is not None:
            progress(done, n_samples)
    m1 = s1 / n_samples
    return centre + m1, (s2 - n_samples * np.outer(m1, m1)) / (n_samples - 1)


def single_example() -> tuple[Array, Array]:
    """The example (5.43)-(5.44): ``mu_pre = (0.1, 0, 0)``, ``Sigma_pre = diag(0, 0.1, 0)``."""
    return np.array([0.1, 0.0, 0.0]), np.diag([0.0, 0.1, 0.0])


def sample_ensemble(rho_deg: float, n_instances: int, rng: np.random.Generator) -> tuple[Array, Array]:
    """Instances of §4.2(2): ``mu_pre`` and ``s_k`` with standard deviation ``rho`` DEGREES
    per axis (the notes' erratum), ``Sigma_pre = sum_k s_k s_k^T`` (5.52)."""
    sd = rho_deg * np.pi / 180.0
    mu = rng.standard_normal((n_instances, 3)) * sd
    s = rng.standard_normal((n_instances, 3, 3)) * sd          # [j, k, :] = s_k[j]
    return mu, np.einsum('jki,jkl->jil', s, s)


def percentile_band(values: ArrayLike, q: float = 95.0, subset: int = 100, draws: int = 2000,
                    seed: int = 0) -> list[float]:
    """5 % and 95 % quantiles of the ``q``-th percentile of ``subset`` instances drawn (without
    replacement) from ``values``: how far a small ensemble (the notes used 100) may scatter."""
    v = np.asarray(values, dtype=float)
    if v.size <= subset:
        return [float('nan'), float('nan')]
    rng = np.random.default_rng(seed)
    p = np.array([np.percentile(rng.choice(v, subset, replace=False), q) for _ in range(draws)])
    return [float(np.percentile(p, 5)), float(np.percentile(p, 95))]


@dataclass
class EnsembleErrors:
    """Errors per instance and mode: ``eps_mu[mode]``, ``eps_sigma[mode]`` (sample
    statistics, as in the paper) and ``eps_sigma_exact[mode]`` (against the exact moments)."""

    rho_deg: float
    eps_mu: dict[str, Array]
    eps_sigma: dict[str, Array]
    eps_sigma_exact: dict[str, Array]

    def summary(self) -> dict:
        """Percentiles and ratio fractions of Fig. 5.1 / 5.2."""
        out: dict = {'rho_deg': self.rho_deg, 'instances': int(len(next(iter(self.eps_sigma.values()))))}
        for mode, e in self.eps_sigma.items():
            out[mode] = {'eps_sigma_p50': float(np.percentile(e, 50)), 'eps_sigma_p95': float(np.percentile(e, 95)),
                         'eps_sigma_p95_of_100_band': percentile_band(e),
                         'eps_mu_p95': float(np.percentile(self.eps_mu[mode], 95)),
                         'exact_eps_sigma_p95': float(np.percentile(self.eps_sigma_exact[mode], 95))}
        if 'none' in self.eps_sigma and 'first_order' in self.eps_sigma:
            ratio = self.eps_sigma['none'] / self.eps_sigma['first_order']
            out['ratio_none_to_first_order'] = {'p_ge_5': float(np.mean(ratio >= 5.0)),
                                                'p_ge_20': float(np.mean(ratio >= 20.0)),
                                                'median': float(np.median(ratio))}
        return out


def ensemble_errors(rho_deg: float, n_instances: int, rng: np.random.Generator, n_particles: int = 1_000_000,
                    method: str = 'wishart', modes: Iterable[ResetMode | str] = ALL_MODES,
                    settings: UnscentedResetSettings = UnscentedResetSettings(), nodes_per_axis: int = 8,
                    progress: Callable[[int, int], None] | None = None) -> EnsembleErrors:
    """The ensemble validation of §4.2(2) and §5.2(2) for each reset mode."""
    from scipy import stats              # here: importing scipy.stats costs 0.4 s
    if method not in ('wishart', 'particles'):
        raise ValueError(f"unknown ensemble method {method!r} (known: wishart, particles)")
    modes = [ResetMode.parse(m).value for m in modes]
    mus, sigmas = sample_ensemble(rho_deg, n_instances, rng)
    e_mu = {m: np.empty(n_instances) for m in modes}
    e_s = {m: np.empty(n_instances) for m in modes}
    e_x = {m: np.empty(n_instances) for m in modes}
    if method == 'wishart':
        std_cov = stats.wishart.rvs(df=n_particles - 1, scale=np.eye(3), size=n_instances,
                                    random_state=rng) / (n_particles - 1)
        std_mean = rng.standard_normal((n_instances, 3)) / np.sqrt(n_particles)
    for j in range(n_instances):
        mu, sig = mus[j], sigmas[j]
        preds = {m: predict_reset(m, mu, sig, settings) for m in modes}
        if method == 'particles':
            pre = mu + rng.standard_normal((n_particles, 3)) @ np.linalg.cholesky(sig).T
        for m, p in preds.items():
            t_mean, t_cov = exact_post_moments(mu, sig, p.g, nodes_per_axis)
            if method == 'particles':
                post = map_particles(pre, p.g)
                s_mean, s_cov = post.mean(axis=0), np.cov(post.T)
            else:
                c = np.linalg.cholesky(t_cov)
                s_mean, s_cov = t_mean + c @ std_mean[j], c @ std_cov[j] @ c.T
            e_mu[m][j] = mean_error(s_mean, p.mean, mu)
            e_s[m][j] = covariance_error(s_cov, p.cov, sig)
            e_x[m][j] = covariance_error(t_cov, p.cov, sig)
        if progress is not None:
            progress(j + 1, n_instances)
    return EnsembleErrors(rho_deg, e_mu, e_s, e_x)
