"""Attitude operators of P5 §2: one convention for the whole attitude package.

Convention
----------
* A rotation matrix ``R`` maps coordinates of the body (or "error") frame into the frame it
  is expressed in: ``u_world = R u_body`` (P5's passive rotations, (5.1)). This is the matrix
  that ``scipy.spatial.transform.Rotation.as_matrix()`` returns for the body orientation, i.e.
  the ROS convention for a pose orientation.
* Composition is the matrix product (5.1c); the attitude of the filter is
  ``R = R_ref rot(delta)`` (5.21): the error ``delta`` lives in the body frame.
* Rotation vector ``v`` (axis * angle): ``exp(v) = expm(S(v))`` (5.4), same as
  ``Rotation.from_rotvec(v).as_matrix()``.
* Rodrigues (Gibbs) parameters ``delta = tan(|v|/2) v/|v|`` (5.12), with ``rot(delta)`` the
  Cayley transform (5.5). With a scipy/ROS quaternion ``(x, y, z, w)`` of the same rotation,
  ``delta = (x, y, z) / w``.

Everything here is plain numpy (or Python floats on the per-step paths): scipy's
``Rotation`` objects cost ~10 us to build, too slow for a 30 us filter step; use
:func:`to_scipy` / :func:`from_scipy` at the boundaries.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

Array = NDArray[np.float64]


def skew(v: ArrayLike) -> Array:
    """Cross-product matrix ``S(v)`` with ``S(v) w = v x w`` (5.2)."""
    x, y, z = (float(c) for c in np.asarray(v, dtype=float).reshape(3))
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def skew_batch(v: ArrayLike) -> Array:
    """``S(v)`` for every row of an ``(N, 3)`` array: ``(N, 3, 3)`` (5.2)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def exp_rotvec(v: ArrayLike) -> Array:
    """``exp(v) = expm(S(v))`` for a rotation vector (5.4), Euler-Rodrigues closed form."""
    x, y, z = (float(c) for c in np.asarray(v, dtype=float).reshape(3))
    t2 = x * x + y * y + z * z
    if t2 < 1e-12:                       # series: sin t / t ~ 1 - t^2/6, (1-cos t)/t^2 ~ 1/2 - t^2/24
        a, b = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        t = math.sqrt(t2)
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    return np.array([
        [1.0 - b * (y * y + z * z), b * x * y - a * z, b * x * z + a * y],
        [b * x * y + a * z, 1.0 - b * (x * x + z * z), b * y * z - a * x],
        [b * x * z - a * y, b * y * z + a * x, 1.0 - b * (x * x + y * y)],
    ])


def rot(delta: ArrayLike) -> Array:
    """Cayley transform ``rot(delta) = (I + S)(I - S)^-1`` (5.5), in the closed form
    ``I + 2/(1 + |delta|^2) (S + S^2)`` (the sum (5.7) summed up)."""
    x, y, z = (float(c) for c in np.asarray(delta, dtype=float).reshape(3))
    return rot_floats(x, y, z)


def rot_floats(x: float, y: float, z: float) -> Array:
    """:func:`rot` from three floats (the per-step fast path)."""
    c = 2.0 / (1.0 + x * x + y * y + z * z)
    return np.array([
        [1.0 - c * (y * y + z * z), c * (x * y - z), c * (x * z + y)],
        [c * (x * y + z), 1.0 - c * (x * x + z * z), c * (y * z - x)],
        [c * (x * z - y), c * (y * z + x), 1.0 - c * (x * x + y * y)],
    ])


def rot_batch(delta: ArrayLike) -> Array:
    """:func:`rot` (5.5) of every row of an ``(N, 3)`` array: ``(N, 3, 3)``."""
    d = np.asarray(delta, dtype=float)
    s = skew_batch(d)
    c = 2.0 / (1.0 + np.einsum('...i,...i->...', d, d))
    return np.eye(3) + c[..., None, None] * (s + s @ s)


def rot_inv(R: ArrayLike) -> Array:
    """Rodrigues parameters of a rotation matrix, ``rot^-1(R)`` (5.9). Singular at 180 deg."""
    R = np.asarray(R, dtype=float)
    den = 1.0 + R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    v = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                  R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    return v / den[..., None]


def rodrigues_from_rotvec(v: ArrayLike) -> Array:
    """``delta = tan(|v|/2) v/|v|`` (5.12), any leading shape ``(..., 3)``."""
    v = np.asarray(v, dtype=float)
    t = np.linalg.norm(v, axis=-1, keepdims=True)
    small = t < 1e-6
    safe = np.where(small, 1.0, t)
    g = np.where(small, 0.5 + t * t / 24.0, np.tan(safe / 2.0) / safe)
    return g * v


def rotvec_from_rodrigues(delta: ArrayLike) -> Array:
    """Inverse of (5.12): ``v = 2 atan(|delta|) delta/|delta|``, any leading shape."""
    d = np.asarray(delta, dtype=float)
    n = np.linalg.norm(d, axis=-1, keepdims=True)
    small = n < 1e-6
    safe = np.where(small, 1.0, n)
    g = np.where(small, 2.0 - 2.0 * n * n / 3.0, 2.0 * np.arctan(safe) / safe)
    return g * d


def rodrigues_from_quat(q_xyzw: ArrayLike) -> Array:
    """Rodrigues parameters of a scipy/ROS quaternion ``(x, y, z, w)``: ``(x, y, z)/w``."""
    q = np.asarray(q_xyzw, dtype=float)
    return q[..., :3] / q[..., 3:4]


def quat_from_rodrigues(delta: ArrayLike) -> Array:
    """Unit scipy/ROS quaternion ``(x, y, z, w)`` with ``w >= 0`` of ``rot(delta)``."""
    d = np.asarray(delta, dtype=float)
    q = np.concatenate([d, np.ones(d.shape[:-1] + (1,))], axis=-1)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def compose_rodrigues(a: ArrayLike, b: ArrayLike) -> Array:
    """Rodrigues parameters of ``rot(a) rot(b)``: ``(a + b + a x b) / (1 - a.b)``.

    The quaternion product written in Gibbs vectors; broadcasts over leading axes, so it
    maps a whole particle or sigma-point set at once (used for (5.45), (5.65), (5.76))."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim == 1 and b.ndim == 1:                      # single vectors: float fast path
        ax, ay, az = a.tolist()
        bx, by, bz = b.tolist()
        k = 1.0 / (1.0 - ax * bx - ay * by - az * bz)
        return np.array([(ax + bx + ay * bz - az * by) * k, (ay + by + az * bx - ax * bz) * k,
                         (az + bz + ax * by - ay * bx) * k])
    num = a + b + np.cross(a, b)
    den = 1.0 - np.einsum('...i,...i->...', a, b)
    return num / den[..., None]


def orthonormalize(R: ArrayLike) -> Array:
    """Nearest rotation matrix (polar decomposition via SVD); removes round-off drift."""
    u, _, vt = np.linalg.svd(np.asarray(R, dtype=float))
    out = u @ vt
    if np.linalg.det(out) < 0.0:
        u[:, -1] *= -1.0
        out = u @ vt
    return out


def to_scipy(R: ArrayLike) -> Rotation:
    """scipy ``Rotation`` of a matrix in this package's convention (no conversion needed)."""
    return Rotation.from_matrix(np.asarray(R, dtype=float))


def from_scipy(rotation: Rotation) -> Array:
    """Matrix in this package's convention from a scipy ``Rotation``."""
    return rotation.as_matrix()


def attitude_error(R_true: ArrayLike, R_ref: ArrayLike) -> Array:
    """Rodrigues error ``delta`` with ``R_true = R_ref rot(delta)`` (5.21), i.e.
    ``rot^-1(R_ref^T R_true)``; any leading shape ``(..., 3, 3)``."""
    R_true = np.asarray(R_true, dtype=float)
    R_ref = np.asarray(R_ref, dtype=float)
    return rot_inv(np.swapaxes(R_ref, -1, -2) @ R_true)
