"""The attitude reset of P5 (Problem 1, (5.24)-(5.27)) with three covariance treatments.

State layout everywhere in this package: ``x = (xi, delta)``, the attitude error
``delta`` (Rodrigues parameters, body frame, (5.21)) is the LAST three entries.

A reset moves the mean attitude error into the reference attitude so that the new error has
zero mean, without changing the attitude itself (5.26):

* ``none``: ``R_ref <- R_ref rot(mu)``, ``delta <- 0``, covariance unchanged (Markley 2003,
  P6 (6.13) as published; wrong even to first order, P5 §4).
* ``first_order``: Theorem 1 extended to the full state, (5.53)-(5.57):
  ``P <- T P T^T`` with ``T = diag(I, rot(-mu/2))``.
* ``unscented``: Procedure 1 / Procedure 2 (§5): sigma points of ``(x, P)`` are each mapped
  exactly through (5.76), the post reference is iterated until their mean error vanishes,
  and mean / covariance are the sigma-point statistics (5.74)-(5.78).
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .rotations import rot_floats, compose_rodrigues
from .sigma_points import SQUARE_ROOTS, generate_sigma_points, sigma_cov, sigma_mean

Array = NDArray[np.float64]


class ResetMode(str, enum.Enum):
    """Covariance treatment of the attitude reset."""

    NONE = 'none'
    FIRST_ORDER = 'first_order'
    UNSCENTED = 'unscented'

    @classmethod
    def parse(cls, value: 'ResetMode | str') -> 'ResetMode':
        """The mode named by ``value``; a clear error for anything else."""
        try:
            return cls(value)
        except ValueError:
            raise ValueError(f'unknown reset mode {value!r} (known: '
                             f'{", ".join(m.value for m in cls)})') from None


@dataclass(frozen=True)
class UnscentedResetSettings:
    """Parameters of Procedure 1; the paper uses ``e_min = 1e-9``, ``N_max = 10`` (Fig. 5.2).
    ``square_root``: the ``sqrt(n Sigma)`` of the reset's sigma points (5.58), see
    :mod:`.sigma_points`. The paper leaves it open; the default ``'principal'`` makes the reset
    independent of how the body axes are labelled (a Cholesky factor is not) and is the more
    accurate one on the Fig. 5.2 ensembles (p95 eps_Sigma 0.029 vs 0.045 at rho = 10)."""

    e_min: float = 1e-9
    n_max: int = 10
    square_root: str = 'principal'

    def __post_init__(self) -> None:
        if self.square_root not in SQUARE_ROOTS:
            raise ValueError(f'unknown square root {self.square_root!r} (known: {", ".join(SQUARE_ROOTS)})')
        if self.n_max < 1 or not self.e_min >= 0.0:
            raise ValueError(f'need n_max >= 1 and e_min >= 0 (got n_max={self.n_max}, e_min={self.e_min})')


def first_order_covariance_rotation(mu: ArrayLike) -> Array:
    """``rot(-mu/2)``, the rotation of the error covariance in Theorem 1 (5.29)."""
    x, y, z = (float(c) for c in np.asarray(mu, dtype=float).reshape(3))
    return rot_floats(-0.5 * x, -0.5 * y, -0.5 * z)


def reset_first_order(x: ArrayLike, P: ArrayLike, R_ref: ArrayLike,
                      rotate_covariance: bool = True) -> tuple[Array, Array, Array]:
    """Full-state first-order reset (5.54)-(5.57); with ``rotate_covariance=False`` the
    covariance is left unchanged (mode ``none``). Returns new ``(x, P, R_ref)``."""
    x = np.array(x, dtype=float)
    P = np.array(P, dtype=float)
    mu = x[-3:].copy()
    R_post = np.asarray(R_ref, dtype=float) @ rot_floats(*mu)          # (5.57)
    x[-3:] = 0.0                                                       # (5.55)
    if rotate_covariance:                                              # (5.56)
        T = first_order_covariance_rotation(mu)
        P[-3:, :] = T @ P[-3:, :]
        P[:, -3:] = P[:, -3:] @ T.T
    return x, P, R_post


def unscented_reset_points(delta_pre: ArrayLike, settings: UnscentedResetSettings = UnscentedResetSettings()
                           ) -> tuple[Array, Array, int]:
    """Procedure 1: post-reset attitude sigma points and the reference correction.

    ``delta_pre``: ``(2n, 3)`` pre-reset attitude points. Returns ``(delta_post, g, passes)``
    with ``R_ref,post = R_ref,pre rot(g)``; every candidate is mapped from the ORIGINAL points
    by (5.65), ``delta_post = rot^-1(rot(g)^T rot(delta_pre))``. The first pass is Theorem 1,
    so the mean error is never worse than the first-order reset."""
    pre = np.asarray(delta_pre, dtype=float)
    g = np.zeros(3)
    best = pre
    mean_best = best.mean(axis=0)
    err_best = float(np.linalg.norm(mean_best))
    kappa, i = 1.0, 1
    while True:
        i += 1
        g_try = compose_rodrigues(g, kappa * mean_best)      # R <- R_post rot(kappa E(best))
        cand = compose_rodrigues(-g_try, pre)                 # (5.65) from the original points
        mean_c = cand.mean(axis=0)
        err_c = float(np.linalg.norm(mean_c))
        if err_c < err_best:
            best, g, mean_best, err_best = cand, g_try, mean_c, err_c
        else:
            kappa *= 0.5
        if err_best <= settings.e_min or i >= settings.n_max:
            return best, g, i - 1


def unscented_reset_sigma_points(points: ArrayLike, settings: UnscentedResetSettings = UnscentedResetSettings()
                                 ) -> tuple[Array, Array]:
    """Procedure 2: full-state points ``(2n, n)`` -> post-reset points and ``g``
    (``R_ref,post = R_ref,pre rot(g)``); the ``xi`` part of each point is kept (5.77)."""
    pts = np.array(points, dtype=float)
    delta_post, g, _ = unscented_reset_points(pts[:, -3:], settings)
    pts[:, -3:] = delta_post
    return pts, g


def reset_unscented(x: ArrayLike, P: ArrayLike, R_ref: ArrayLike,
                    settings: UnscentedResetSettings = UnscentedResetSettings()) -> tuple[Array, Array, Array]:
    """Unscented full-state reset of a Gaussian ``(x, P)`` (§5.3): sigma points (5.58)-(5.59),
    Procedure 2, then ``E_sigma`` / ``Var_sigma`` (5.60)-(5.61). Returns ``(x, P, R_ref)``.

    The residual mean error Procedure 1 leaves (``<= e_min`` unless it ran out of passes) is
    then moved into ``R_ref`` by Theorem 1, so the returned ``delta`` is exactly zero, the
    invariant of EKF-A / UKF-A (§6.1), and models may linearise at ``delta = 0``."""
    pts, g = unscented_reset_sigma_points(generate_sigma_points(x, P, settings.square_root), settings)
    mean = sigma_mean(pts)
    return clear_residual(mean, sigma_cov(pts, mean), np.asarray(R_ref, dtype=float) @ rot_floats(*g))


def clear_residual(x: Array, P: Array, R_ref: Array) -> tuple[Array, Array, Array]:
    """First-order reset (5.54)-(5.57) of a small leftover attitude-error mean."""
    if np.any(x[-3:] != 0.0):
        return reset_first_order(x, P, R_ref)
    return x, P, R_ref


def reset(mode: ResetMode | str, x: ArrayLike, P: ArrayLike, R_ref: ArrayLike,
          settings: UnscentedResetSettings = UnscentedResetSettings()) -> tuple[Array, Array, Array]:
    """The reset of Problem 1 with the covariance treatment ``mode``; returns ``(x, P, R_ref)``."""
    mode = ResetMode.parse(mode)
    if mode is ResetMode.UNSCENTED:
        return reset_unscented(x, P, R_ref, settings)
    return reset_first_order(x, P, R_ref, rotate_covariance=mode is ResetMode.FIRST_ORDER)
