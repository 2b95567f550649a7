"""Small geometry for drawing: pose composition and covariance ellipsoids (numpy, scipy).

Per-frame work uses the numpy fast paths of :mod:`fma_msgs_py.quaternion` (tested
against scipy's Rotation): Rotation validates ~20 us per call,
which dominated a frame.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from fma_msgs_py.quaternion import multiply_xyzw, rotate_xyzw, xyzw_from_matrix


def compose(position: ArrayLike, q_xyzw: ArrayLike, offset: ArrayLike,
            local_q_xyzw: ArrayLike | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """World pose of a part at ``offset`` (body frame) of a body at (position, q)."""
    q = np.asarray(q_xyzw, dtype=float)
    p = np.asarray(position, dtype=float) + rotate_xyzw(q, np.asarray(offset, dtype=float))
    return p, (q if local_q_xyzw is None else multiply_xyzw(q, local_q_xyzw))


def ellipsoid(covariance: ArrayLike, sigma: float = 3.0
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Axes lengths (full diameters, m) and orientation (x, y, z, w) of a sigma ellipsoid.

    The position block of an Odometry pose covariance (metres squared) is
    eigen-decomposed; the ellipsoid's principal axes are the eigenvectors, its
    semi-axes ``sigma * sqrt(eigenvalue)``. Negative eigenvalues (numerical noise)
    count as zero.
    """
    c = np.asarray(covariance, dtype=float)
    if c.shape != (3, 3) or not np.all(np.isfinite(c)):
        raise ValueError(f'covariance must be a finite 3x3 matrix, got shape {c.shape}')
    values, vectors = np.linalg.eigh(0.5 * (c + c.T))
    if np.linalg.det(vectors) < 0:            # a proper rotation for the orientation
        vectors[:, 0] = -vectors[:, 0]
    diameters = 2.0 * sigma * np.sqrt(np.clip(values, 0.0, None))
    return diameters, xyzw_from_matrix(vectors)


def toward(origin: ArrayLike, target: ArrayLike, length: float) -> NDArray[np.float64]:
    """The point ``length`` from ``origin`` in the direction of ``target``."""
    o, t = np.asarray(origin, dtype=float), np.asarray(target, dtype=float)
    d = t - o
    n = float(np.linalg.norm(d))
    if n < 1e-9:
        return o.copy()
    return o + d * (length / n)


def thin(count: int, keep: int) -> list[int]:
    """Indices of at most ``keep`` of ``count`` items, evenly spread, first and last kept."""
    if keep <= 0 or count <= 0:
        return []
    if count <= keep:
        return list(range(count))
    return sorted({int(round(i)) for i in np.linspace(0, count - 1, keep)})
