"""The sigma points of P5 (5.58)-(5.61): 2n points, no central point, equal weights.

Points are the rows of a ``(2n, n)`` array. (5.58) accepts any ``sqrt(n Sigma)`` with
``sqrt^T sqrt = n Sigma``; two are offered:

* ``'cholesky'`` (the default of the functions here, the usual choice of the paper's reference
  [5.1]): rows of the upper
  Cholesky factor ``U``; a positive semi-definite ``Sigma`` that Cholesky refuses
  (zero-variance directions, as in the example (5.44)) falls back to ``'principal'``.
* ``'principal'``: rows ``sqrt(n lambda_i) v_i^T`` of the eigen-decomposition, i.e. the points
  lie on the principal axes of ``Sigma``. Same mean and covariance, but the fourth moment along
  every principal axis is the Gaussian one, so for elongated covariances the unscented reset
  is more accurate (P5 Fig. 5.2 ensembles, 10^4 instances: p95 covariance error 0.029 instead
  of 0.045 at rho = 10, see ``reset_validation``); the reset's settings default to it.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


SQUARE_ROOTS = ('cholesky', 'principal')


def sqrt_rows(n_sigma: ArrayLike, square_root: str = 'cholesky') -> Array:
    """A matrix ``U`` with ``U^T U = n_sigma``; its rows are the offsets of (5.58)."""
    if square_root not in SQUARE_ROOTS:
        raise ValueError(f'unknown square root {square_root!r} (known: {", ".join(SQUARE_ROOTS)})')
    m = np.asarray(n_sigma, dtype=float)
    try:
        if square_root == 'cholesky':
            return np.linalg.cholesky(m).T
        raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:
        w, v = np.linalg.eigh(0.5 * (m + m.T))
        if w.min() < -1e-9 * max(1.0, float(np.abs(w).max())):
            raise ValueError(f'covariance is not positive semi-definite (eigenvalue {w.min():.3g})')
        return (v * np.sqrt(np.clip(w, 0.0, None))).T


def generate_sigma_points(mean: ArrayLike, cov: ArrayLike, square_root: str = 'cholesky') -> Array:
    """``GenerateSigmaPoints(mu, Sigma)`` (5.58)-(5.59), (5.109)-(5.110): ``(2n, n)``."""
    mu = np.asarray(mean, dtype=float)
    n = mu.shape[0]
    u = sqrt_rows(n * np.asarray(cov, dtype=float), square_root)
    return np.concatenate([mu + u, mu - u], axis=0)


def sigma_mean(points: ArrayLike) -> Array:
    """``E_sigma`` (5.60): the plain average of the points."""
    return np.mean(points, axis=0)


def sigma_cov(points: ArrayLike, mean: ArrayLike | None = None) -> Array:
    """``Var_sigma`` (5.61): average outer product about ``mean`` (default: ``E_sigma``)."""
    p = np.asarray(points, dtype=float)
    d = p - (sigma_mean(p) if mean is None else mean)
    return d.T @ d / p.shape[0]


def sigma_cross_cov(x_points: ArrayLike, z_points: ArrayLike) -> Array:
    """Cross covariance of two point sets (5.121)."""
    x = np.asarray(x_points, dtype=float)
    z = np.asarray(z_points, dtype=float).reshape(x.shape[0], -1)
    return (x - x.mean(axis=0)).T @ (z - z.mean(axis=0)) / x.shape[0]
