"""The sigma points of P5 (5.58)-(5.61): 2n points, no central point, equal weights.

Points are the rows of a ``(2n, n)`` array. ``sqrt(n Sigma)`` is the upper Cholesky factor
(rows of ``U`` with ``U^T U = n Sigma``); a positive semi-definite ``Sigma`` that Cholesky
refuses (zero-variance directions, as in the example (5.44)) falls back to the symmetric
eigen-decomposition, which is an equally valid square root for (5.58).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def sqrt_rows(n_sigma: ArrayLike) -> Array:
    """A matrix ``U`` with ``U^T U = n_sigma``; its rows are the offsets of (5.58)."""
    m = np.asarray(n_sigma, dtype=float)
    try:
        return np.linalg.cholesky(m).T
    except np.linalg.LinAlgError:
        w, v = np.linalg.eigh(0.5 * (m + m.T))
        if w.min() < -1e-9 * max(1.0, float(np.abs(w).max())):
            raise ValueError(f'covariance is not positive semi-definite (eigenvalue {w.min():.3g})')
        return (v * np.sqrt(np.clip(w, 0.0, None))).T


def generate_sigma_points(mean: ArrayLike, cov: ArrayLike) -> Array:
    """``GenerateSigmaPoints(mu, Sigma)`` (5.58)-(5.59), (5.109)-(5.110): ``(2n, n)``."""
    mu = np.asarray(mean, dtype=float)
    n = mu.shape[0]
    u = sqrt_rows(n * np.asarray(cov, dtype=float))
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
