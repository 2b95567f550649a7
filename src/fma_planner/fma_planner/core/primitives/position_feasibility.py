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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_planner.core.primitives import kernels
from fma_planner.core.primitives.input_feasibility import _quadratic_roots
from fma_planner.core.primitives.primitive import Primitives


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
    if kernels.use_numba(backend):
        return kernels.plane(P, point, normal, w)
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
    if kernels.use_numba(backend):
        return kernels.box(P, lower, upper, w)
    out = np.zeros(len(P), dtype=bool)
    c = position_coefficients(P)[w]                             # (S, 3, 6)
    T = np.repeat(P.T[w], 3)
    S = c.shape[0]
    inside = _within(c.reshape(-1, 6), T, np.tile(lower, S), np.tile(upper, S))
    out[w] = np.all(inside.reshape(-1, 3), axis=1)              # one root set for both faces
    return out


def bernstein(c: NDArray, T: NDArray) -> NDArray:
    """Bernstein coefficients (S, 6) on [0, T] of the quintics c (S, 6); they bound the range
    (convex hull) and the first and last are the end values."""
    a = c * T[:, None] ** np.arange(6)
    b = np.empty_like(a)
    b[:, 0] = a[:, 0]
    b[:, 1] = a[:, 0] + a[:, 1] / 5.0
    b[:, 2] = a[:, 0] + 0.4 * a[:, 1] + a[:, 2] / 10.0
    b[:, 3] = a[:, 0] + 0.6 * a[:, 1] + 0.3 * a[:, 2] + a[:, 3] / 10.0
    b[:, 4] = a[:, 0] + 0.8 * a[:, 1] + 0.6 * a[:, 2] + 0.4 * a[:, 3] + a[:, 4] / 5.0
    b[:, 5] = a.sum(axis=1)
    return b


def _within(c: NDArray, T: NDArray, lo, hi) -> NDArray:
    """lo <= poly(t) <= hi on [0, T] for every row: ends and Bernstein hull first, the exact
    range only where those do not decide."""
    lo = np.broadcast_to(lo, T.shape)
    hi = np.broadcast_to(hi, T.shape)
    b = bernstein(c, T)
    end = _horner(c, T)
    ends_in = (c[:, 0] >= lo) & (c[:, 0] <= hi) & (end >= lo) & (end <= hi)
    hull_in = (b.min(axis=1) >= lo) & (b.max(axis=1) <= hi)
    result = ends_in & hull_in
    exact = ends_in & ~hull_in
    if exact.any():
        vmin, vmax = polynomial_range(c[exact], T[exact])
        result[exact] = (vmin >= lo[exact]) & (vmax <= hi[exact])
    return result


def _horner(c: NDArray, t: NDArray) -> NDArray:
    """sum_m c[..., m] t^m with c (S, d+1) and t (S,) or (S, K)."""
    if t.ndim == 2:
        c = c[:, None, :]
    v = c[..., -1]
    for m in range(c.shape[-1] - 2, -1, -1):
        v = v * t + c[..., m]
    return v


def _derivative(c: NDArray) -> NDArray:
    return c[:, 1:] * np.arange(1, c.shape[1])


def _bracketed_roots(c: NDArray, lo: NDArray, hi: NDArray, T: NDArray) -> NDArray:
    """Root of the polynomial c (S, d+1) in every interval [lo, hi] (S, K) where it is monotone
    and changes sign (safeguarded Newton); NaN elsewhere."""
    flo, fhi = _horner(c, lo), _horner(c, hi)
    roots = np.full(lo.shape, np.nan)
    rows, cols = np.nonzero(flo * fhi < 0.0)
    if rows.size == 0:
        return roots
    cc, dc = c[rows], _derivative(c)[rows]
    a, b, fa, fb = lo[rows, cols], hi[rows, cols], flo[rows, cols], fhi[rows, cols]
    tol = 1e-14 * T[rows]
    x = a - fa * (b - a) / (fb - fa)
    x = np.where((x > a) & (x < b), x, 0.5 * (a + b))
    result = x.copy()
    act = np.arange(rows.size)                # still iterating (indices into the roots)
    for _ in range(100):
        fx = _horner(cc, x)
        left = (fx < 0.0) == (fa < 0.0)
        a, fa = np.where(left, x, a), np.where(left, fx, fa)
        b = np.where(left, b, x)
        d = _horner(dc, x)
        with np.errstate(divide='ignore', invalid='ignore'):
            xn = np.where(d != 0.0, x - fx / d, 0.5 * (a + b))
        xn = np.where((xn > a) & (xn < b), xn, 0.5 * (a + b))
        xn = np.where(fx == 0.0, x, xn)
        done = (np.abs(xn - x) <= tol) | (b - a <= tol) | (fx == 0.0)
        result[act] = xn
        keep = ~done
        if not keep.any():
            break
        act, x, a, b, fa, tol = act[keep], xn[keep], a[keep], b[keep], fa[keep], tol[keep]
        cc, dc = cc[keep], dc[keep]
    roots[rows, cols] = result
    return roots


def polynomial_range(c: NDArray, T: NDArray) -> tuple[NDArray, NDArray]:
    """Exact min and max over [0, T] of polynomials of degree <= 5 (ascending coefficients
    (S, 6), any actual degree), by the derivative chain of the module docstring."""
    c = np.asarray(c, dtype=float)
    S = c.shape[0]
    q = _derivative(c)                       # quartic
    r = _derivative(q)                       # cubic
    s = _derivative(r)                       # quadratic
    zero, end = np.zeros((S, 1)), T[:, None]
    x1, x2 = _quadratic_roots(s[:, 2], s[:, 1], s[:, 0])
    inner = np.stack([x1, x2], axis=1)
    inner = np.where((inner > 0.0) & (inner < end), inner, end)
    brk = np.sort(np.concatenate([zero, inner, end], axis=1), axis=1)          # (S, 4)
    r_roots = _bracketed_roots(r, brk[:, :-1], brk[:, 1:], T)
    r_roots = np.where(np.isnan(r_roots), end, r_roots)
    pts = np.sort(np.concatenate([brk, r_roots], axis=1), axis=1)             # (S, 7)
    q_roots = _bracketed_roots(q, pts[:, :-1], pts[:, 1:], T)
    q_roots = np.where(np.isnan(q_roots), 0.0, q_roots)
    values = _horner(c, np.concatenate([pts, q_roots], axis=1))
    return values.min(axis=1), values.max(axis=1)
