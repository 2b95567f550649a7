"""Polynomial helpers of the primitive tests (a leaf): real quadratic roots, Horner evaluation,
bracketed roots of monotone pieces, the exact range of a quintic over [0, T] by its derivative
chain, and Bernstein coefficients (a bound on the range, P1 §4.2). Each as a numpy batch
function beside its scalar numba kernel (``*_scalar`` and the kernels' own helpers).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fma_planner.core.primitives.jit import jit


# ------------------------------------------------------------------ numba kernels (scalar)
@jit
def quadratic_roots_scalar(a, b, c):
    """Real roots of a t^2 + b t + c (NaN where missing); stable for tiny a."""
    if a == 0.0:
        if b == 0.0:
            return math.nan, math.nan
        return -c / b, math.nan
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return math.nan, math.nan
    q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    if q == 0.0:
        return 0.0, 0.0
    return q / a, c / q


@jit
def horner_scalar(c, deg, t):
    v = c[deg]
    for m in range(deg - 1, -1, -1):
        v = v * t + c[m]
    return v


@jit
def monotone_root(c, deg, dc, lo, hi, flo, fhi, tol):
    """The root of the polynomial c (degree deg, derivative dc) on [lo, hi], where it is
    monotone and changes sign: Newton steps kept inside the shrinking bracket."""
    x = lo - flo * (hi - lo) / (fhi - flo)
    if not (x > lo and x < hi):
        x = 0.5 * (lo + hi)
    for _ in range(100):
        fx = horner_scalar(c, deg, x)
        if fx == 0.0:
            return x
        if (fx < 0.0) == (flo < 0.0):
            lo, flo = x, fx
        else:
            hi = x
        d = horner_scalar(dc, deg - 1, x)
        xn = x - fx / d if d != 0.0 else 0.5 * (lo + hi)
        if not (xn > lo and xn < hi):
            xn = 0.5 * (lo + hi)
        if abs(xn - x) <= tol or hi - lo <= tol:
            return xn
        x = xn
    return x


@jit
def quintic_range(c, T, work):
    """Exact (to root precision) min and max over [0, T] of sum_m c[m] t^m, m <= 5, for any
    actual degree: the derivative chain quadratic -> cubic -> quartic splits [0, T] into
    intervals where each derivative is monotone, so every root is bracketed.
    ``work``: scratch (5, 16)."""
    q, r, s, brk, pts = work[0], work[1], work[2], work[3], work[4]
    for m in range(5):
        q[m] = (m + 1) * c[m + 1]          # d'  (quartic)
    for m in range(4):
        r[m] = (m + 1) * q[m + 1]          # d'' (cubic)
    for m in range(3):
        s[m] = (m + 1) * r[m + 1]          # d''' (quadratic)
    tol = 1e-14 * T
    # breakpoints of the cubic: 0, roots of the quadratic in (0, T), T
    x1, x2 = quadratic_roots_scalar(s[2], s[1], s[0])
    if x2 < x1:
        x1, x2 = x2, x1
    nb = 0
    brk[nb] = 0.0
    nb += 1
    for x in (x1, x2):
        if x > 0.0 and x < T:
            brk[nb] = x
            nb += 1
    brk[nb] = T
    nb += 1
    # roots of the cubic on each interval -> breakpoints of the quartic (kept sorted)
    npt = 0
    fa = horner_scalar(r, 3, brk[0])
    for m in range(nb - 1):
        pts[npt] = brk[m]
        npt += 1
        fb = horner_scalar(r, 3, brk[m + 1])
        if fa * fb < 0.0:
            pts[npt] = monotone_root(r, 3, s, brk[m], brk[m + 1], fa, fb, tol)
            npt += 1
        fa = fb
    pts[npt] = T
    npt += 1
    # roots of the quartic (stationary points of d) on each interval
    lo_v = horner_scalar(c, 5, 0.0)
    hi_v = lo_v
    fa = horner_scalar(q, 4, pts[0])
    for m in range(npt):
        v = horner_scalar(c, 5, pts[m])
        lo_v = min(lo_v, v)
        hi_v = max(hi_v, v)
        if m + 1 < npt:
            fb = horner_scalar(q, 4, pts[m + 1])
            if fa * fb < 0.0:
                x = monotone_root(q, 4, r, pts[m], pts[m + 1], fa, fb, tol)
                v = horner_scalar(c, 5, x)
                lo_v = min(lo_v, v)
                hi_v = max(hi_v, v)
            fa = fb
    return lo_v, hi_v


@jit
def bernstein_scalar(c, T, b):
    """Bernstein coefficients b (6,) on [0, T] of the quintic sum_m c[m] t^m."""
    a1 = c[1] * T
    a2 = c[2] * T * T
    a3 = c[3] * T * T * T
    a4 = c[4] * T * T * T * T
    a5 = c[5] * T * T * T * T * T
    b[0] = c[0]
    b[1] = c[0] + a1 / 5.0
    b[2] = c[0] + 0.4 * a1 + a2 / 10.0
    b[3] = c[0] + 0.6 * a1 + 0.3 * a2 + a3 / 10.0
    b[4] = c[0] + 0.8 * a1 + 0.6 * a2 + 0.4 * a3 + a4 / 5.0
    b[5] = c[0] + a1 + a2 + a3 + a4 + a5


@jit
def bernstein_within(b, lo, hi, stack, max_depth):
    """Is the polynomial with Bernstein coefficients b (6,) within [lo, hi] on its interval?
    1 yes, 0 no, -1 undecided. Halves the interval (de Casteljau) up to ``max_depth`` times:
    the coefficients bound the range of each piece (convex hull) and the end coefficients are
    true values. ``stack``: scratch (max_depth + 2, 7), column 6 = depth."""
    if b[0] < lo or b[0] > hi or b[5] < lo or b[5] > hi:           # fast exits: the ends,
        return 0
    if (min(b[1], b[2], b[3], b[4]) >= lo and max(b[1], b[2], b[3], b[4]) <= hi):
        return 1                                                    # and the whole hull
    top = 1
    for m in range(6):
        stack[0, m] = b[m]
    stack[0, 6] = 0.0
    undecided = False
    while top > 0:
        top -= 1
        c0, c1, c2, c3, c4, c5 = (stack[top, 0], stack[top, 1], stack[top, 2],
                                  stack[top, 3], stack[top, 4], stack[top, 5])
        depth = stack[top, 6]
        if c0 < lo or c0 > hi or c5 < lo or c5 > hi:
            return 0
        if (min(c1, c2, c3, c4) >= lo and max(c1, c2, c3, c4) <= hi):
            continue
        if depth >= max_depth:
            undecided = True
            continue
        # de Casteljau at 1/2: left piece l0..l5, right piece r0..r5
        d01, d12, d23, d34, d45 = (0.5 * (c0 + c1), 0.5 * (c1 + c2), 0.5 * (c2 + c3),
                                   0.5 * (c3 + c4), 0.5 * (c4 + c5))
        e0, e1, e2, e3 = (0.5 * (d01 + d12), 0.5 * (d12 + d23), 0.5 * (d23 + d34),
                          0.5 * (d34 + d45))
        f0, f1, f2 = 0.5 * (e0 + e1), 0.5 * (e1 + e2), 0.5 * (e2 + e3)
        g0, g1 = 0.5 * (f0 + f1), 0.5 * (f1 + f2)
        h0 = 0.5 * (g0 + g1)
        stack[top, 0] = h0                       # right piece, examined later
        stack[top, 1] = g1
        stack[top, 2] = f2
        stack[top, 3] = e3
        stack[top, 4] = d45
        stack[top, 5] = c5
        stack[top, 6] = depth + 1.0
        top += 1
        stack[top, 0] = c0                       # left piece first
        stack[top, 1] = d01
        stack[top, 2] = e0
        stack[top, 3] = f0
        stack[top, 4] = g0
        stack[top, 5] = h0
        stack[top, 6] = depth + 1.0
        top += 1
    return -1 if undecided else 1


# ------------------------------------------------------------------ numpy (batches)
def quadratic_roots(a: NDArray, b: NDArray, c: NDArray) -> tuple[NDArray, NDArray]:
    """Vectorised :func:`quadratic_roots_scalar` (same arithmetic, NaN where missing)."""
    with np.errstate(divide='ignore', invalid='ignore'):
        disc = b * b - 4.0 * a * c
        q = -0.5 * (b + np.copysign(np.sqrt(np.maximum(disc, 0.0)), b))
        r1 = np.where(q == 0.0, 0.0, q / a)
        r2 = np.where(q == 0.0, 0.0, c / q)
        quad = a != 0.0
        r1 = np.where(quad, np.where(disc < 0.0, np.nan, r1), np.where(b != 0.0, -c / b, np.nan))
        r2 = np.where(quad & (disc >= 0.0), r2, np.nan)
    return r1, r2


def horner(c: NDArray, t: NDArray) -> NDArray:
    """sum_m c[..., m] t^m with c (S, d+1) and t (S,) or (S, K)."""
    if t.ndim == 2:
        c = c[:, None, :]
    v = c[..., -1]
    for m in range(c.shape[-1] - 2, -1, -1):
        v = v * t + c[..., m]
    return v


def derivative(c: NDArray) -> NDArray:
    return c[:, 1:] * np.arange(1, c.shape[1])


def bracketed_roots(c: NDArray, lo: NDArray, hi: NDArray, T: NDArray) -> NDArray:
    """Root of the polynomial c (S, d+1) in every interval [lo, hi] (S, K) where it is monotone
    and changes sign (safeguarded Newton); NaN elsewhere."""
    flo, fhi = horner(c, lo), horner(c, hi)
    roots = np.full(lo.shape, np.nan)
    rows, cols = np.nonzero(flo * fhi < 0.0)
    if rows.size == 0:
        return roots
    cc, dc = c[rows], derivative(c)[rows]
    a, b, fa, fb = lo[rows, cols], hi[rows, cols], flo[rows, cols], fhi[rows, cols]
    tol = 1e-14 * T[rows]
    x = a - fa * (b - a) / (fb - fa)
    x = np.where((x > a) & (x < b), x, 0.5 * (a + b))
    result = x.copy()
    act = np.arange(rows.size)                # still iterating (indices into the roots)
    for _ in range(100):
        fx = horner(cc, x)
        left = (fx < 0.0) == (fa < 0.0)
        a, fa = np.where(left, x, a), np.where(left, fx, fa)
        b = np.where(left, b, x)
        d = horner(dc, x)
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
    q = derivative(c)                       # quartic
    r = derivative(q)                       # cubic
    s = derivative(r)                       # quadratic
    zero, end = np.zeros((S, 1)), T[:, None]
    x1, x2 = quadratic_roots(s[:, 2], s[:, 1], s[:, 0])
    inner = np.stack([x1, x2], axis=1)
    inner = np.where((inner > 0.0) & (inner < end), inner, end)
    brk = np.sort(np.concatenate([zero, inner, end], axis=1), axis=1)          # (S, 4)
    r_roots = bracketed_roots(r, brk[:, :-1], brk[:, 1:], T)
    r_roots = np.where(np.isnan(r_roots), end, r_roots)
    pts = np.sort(np.concatenate([brk, r_roots], axis=1), axis=1)             # (S, 7)
    q_roots = bracketed_roots(q, pts[:, :-1], pts[:, 1:], T)
    q_roots = np.where(np.isnan(q_roots), 0.0, q_roots)
    values = horner(c, np.concatenate([pts, q_roots], axis=1))
    return values.min(axis=1), values.max(axis=1)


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
