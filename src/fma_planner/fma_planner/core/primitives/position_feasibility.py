"""Affine position constraints along primitives (P1 §4.2): planes and axis-aligned boxes.

The signed distance to a plane, ``d(t) = n . (x(t) - P)``, is a polynomial of degree <= 5
whose actual degree drops when leading coefficients vanish (a primitive with free position
has alpha = 0, a hover has no jerk at all, a normal can be orthogonal to an axis ...). Its
range over [0, T] is found exactly, for every degree, by the derivative chain: the roots of
the quadratic d''' split [0, T] into pieces where the cubic d'' is monotone, its roots (one
per piece at most, bracketed) split it where the quartic d' is monotone, and the roots of d'
(again bracketed) are the interior extrema of d. No closed-form quartic (whose degenerate
cases are easy to get wrong) is needed. Cheap exits come first: an end point outside, or the
Bernstein coefficients of d on [0, T] (a bound on its range) inside.

A primitive is feasible for a plane when d(t) >= 0 on [0, T] (touching is allowed); the
normal points into the allowed half-space. The box test treats each axis once for both
faces (one root set per axis).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_planner.core.primitives.jit import compact, jit, row, use_numba
from fma_planner.core.primitives.polynomials import (bernstein, bernstein_scalar, bernstein_within,
                                                     horner, polynomial_range, quintic_range)

if TYPE_CHECKING:
    from fma_planner.core.primitives.primitive import Primitives

_SUBDIVISIONS = 4          # Bernstein halvings before the exact root chain of a position test


def _where(P: Primitives, where: ArrayLike | None) -> NDArray:
    if where is None:
        return np.ones(len(P), dtype=bool)
    w = np.asarray(where)
    if w.dtype != bool or w.shape != (len(P),):
        raise ValueError(f'where: expected a bool array of shape ({len(P)},), '
                         f'got {w.dtype} {w.shape}')
    return np.ascontiguousarray(w)


def _vector(name: str, v: ArrayLike) -> NDArray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f'{name}: expected 3 finite values, got {v!r}')
    return a


def position_coefficients(P: Primitives) -> NDArray:
    """Ascending coefficients of x(t) per axis, shape (N, 3, 6), from (1.22)."""
    return np.stack([P.p0, P.v0, P.a0 / 2.0, P.gamma / 6.0, P.beta / 24.0, P.alpha / 120.0],
                    axis=-1)


def plane_feasible(P: Primitives, point: ArrayLike, normal: ArrayLike,
                   where: ArrayLike | None = None, backend: str | None = None) -> NDArray:
    """(N,) bool: n . (x(t) - point) >= 0 for all t in [0, T]."""
    point, normal = _vector('point', point), _vector('normal', normal)
    if not np.any(normal):
        raise ValueError('normal: must not be the zero vector')
    w = _where(P, where)
    if use_numba(backend):
        return plane_numba(P, point, normal, w)
    out = np.zeros(len(P), dtype=bool)
    c = np.einsum('k,nkm->nm', normal, position_coefficients(P)[w])
    c[:, 0] -= normal @ point
    out[w] = _within(c, P.T[w], 0.0, np.inf)
    return out


def box_feasible(P: Primitives, lower: ArrayLike, upper: ArrayLike,
                 where: ArrayLike | None = None, backend: str | None = None) -> NDArray:
    """(N,) bool: lower <= x(t) <= upper (per axis) for all t in [0, T]."""
    lower, upper = _vector('lower', lower), _vector('upper', upper)
    if np.any(lower > upper):
        raise ValueError(f'box: lower {lower.tolist()} must be <= upper {upper.tolist()}')
    w = _where(P, where)
    if use_numba(backend):
        return box_numba(P, lower, upper, w)
    out = np.zeros(len(P), dtype=bool)
    c = position_coefficients(P)[w]                             # (S, 3, 6)
    T = np.repeat(P.T[w], 3)
    S = c.shape[0]
    inside = _within(c.reshape(-1, 6), T, np.tile(lower, S), np.tile(upper, S))
    out[w] = np.all(inside.reshape(-1, 3), axis=1)              # one root set for both faces
    return out


def _within(c: NDArray, T: NDArray, lo, hi) -> NDArray:
    """lo <= poly(t) <= hi on [0, T] for every row: ends and Bernstein hull first, the exact
    range only where those do not decide."""
    lo = np.broadcast_to(lo, T.shape)
    hi = np.broadcast_to(hi, T.shape)
    b = bernstein(c, T)
    end = horner(c, T)
    ends_in = (c[:, 0] >= lo) & (c[:, 0] <= hi) & (end >= lo) & (end <= hi)
    hull_in = (b.min(axis=1) >= lo) & (b.max(axis=1) <= hi)
    result = ends_in & hull_in
    exact = ends_in & ~hull_in
    if exact.any():
        vmin, vmax = polynomial_range(c[exact], T[exact])
        result[exact] = (vmin >= lo[exact]) & (vmax <= hi[exact])
    return result


# ------------------------------------------------------------------ numba kernels
@jit
def _axis_position_coeffs(c, p0, v0, a0, al, be, ga):
    c[0] = p0
    c[1] = v0
    c[2] = a0 / 2.0
    c[3] = ga / 6.0
    c[4] = be / 24.0
    c[5] = al / 120.0


@jit
def _plane_kernel(p0, v0, a0, alpha, beta, gamma, T, point, normal, where, out):
    c = np.empty(6)
    b = np.empty(6)
    stack = np.empty((_SUBDIVISIONS + 2, 7))
    work = np.empty((5, 16))
    offset = normal[0] * point[0] + normal[1] * point[1] + normal[2] * point[2]
    for i in range(T.shape[0]):
        if not where[i]:
            out[i] = False
            continue
        ip, iv, ia = row(p0, i), row(v0, i), row(a0, i)
        n0, n1, n2 = normal[0], normal[1], normal[2]
        c[0] = n0 * p0[ip, 0] + n1 * p0[ip, 1] + n2 * p0[ip, 2] - offset
        c[1] = n0 * v0[iv, 0] + n1 * v0[iv, 1] + n2 * v0[iv, 2]
        c[2] = (n0 * a0[ia, 0] + n1 * a0[ia, 1] + n2 * a0[ia, 2]) / 2.0
        c[3] = (n0 * gamma[i, 0] + n1 * gamma[i, 1] + n2 * gamma[i, 2]) / 6.0
        c[4] = (n0 * beta[i, 0] + n1 * beta[i, 1] + n2 * beta[i, 2]) / 24.0
        c[5] = (n0 * alpha[i, 0] + n1 * alpha[i, 1] + n2 * alpha[i, 2]) / 120.0
        t = T[i]
        bernstein_scalar(c, t, b)
        verdict = bernstein_within(b, 0.0, math.inf, stack, _SUBDIVISIONS)
        if verdict < 0:
            dmin, _ = quintic_range(c, t, work)
            out[i] = dmin >= 0.0
        else:
            out[i] = verdict == 1


@jit
def _box_kernel(p0, v0, a0, alpha, beta, gamma, T, lower, upper, where, out):
    c = np.empty(6)
    b = np.empty(6)
    stack = np.empty((_SUBDIVISIONS + 2, 7))
    work = np.empty((5, 16))
    for i in range(T.shape[0]):
        if not where[i]:
            out[i] = False
            continue
        ok = True
        t = T[i]
        ip, iv, ia = row(p0, i), row(v0, i), row(a0, i)
        for k in range(3):
            lo, hi = lower[k], upper[k]
            _axis_position_coeffs(c, p0[ip, k], v0[iv, k], a0[ia, k],
                                  alpha[i, k], beta[i, k], gamma[i, k])
            bernstein_scalar(c, t, b)
            verdict = bernstein_within(b, lo, hi, stack, _SUBDIVISIONS)
            if verdict < 0:
                pmin, pmax = quintic_range(c, t, work)      # one root set for both faces
                verdict = 1 if (pmin >= lo and pmax <= hi) else 0
            if verdict == 0:
                ok = False
                break
        out[i] = ok


def plane_numba(P, point, normal, where):
    out = np.empty(len(P), dtype=np.bool_)
    _plane_kernel(compact(P.p0), compact(P.v0), compact(P.a0), P.alpha, P.beta, P.gamma, P.T,
                  compact(point), compact(normal), compact(where), out)
    return out


def box_numba(P, lower, upper, where):
    out = np.empty(len(P), dtype=np.bool_)
    _box_kernel(compact(P.p0), compact(P.v0), compact(P.a0), P.alpha, P.beta, P.gamma, P.T,
                compact(lower), compact(upper), compact(where), out)
    return out
