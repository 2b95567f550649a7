"""Compiled (numba) kernels of the primitive library: generation, the recursive input test and
the exact position tests, one primitive per loop iteration.

Why numba: the batch numpy code is bound by array temporaries and by the level-wise
book-keeping of the recursive test (about 0.4 M primitives/s for generate + input); a scalar
loop compiled by LLVM does the same arithmetic without temporaries, visits the sections of
each primitive depth-first on a small stack, and stops on the first decisive section, as the
paper's C++ does. It is a PyPI wheel (no compiler needed) and the numpy code stays the
reference: both give the same verdicts (tests/unit/test_primitives_backends.py).

The kernels are compiled on first use; with ``cache=True`` (only when the cache directory is
writable: ``NUMBA_CACHE_DIR`` or ``__pycache__`` beside this file) later processes load them
from disk. ``FMA_PRIMITIVES_BACKEND=numpy`` forces the numpy code.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

try:
    import numba
    HAVE_NUMBA = True
except ImportError:   # pragma: no cover - numba is pinned in requirements.txt
    numba = None
    HAVE_NUMBA = False

FEASIBLE, INDETERMINABLE, INFEASIBLE = 0, 1, 2          # InputFeasibility values
_UNDECIDED = 3                                          # a section that needs splitting
_SUBDIVISIONS = 4          # Bernstein halvings before the exact root chain of a position test
THRUST_HIGH, THRUST_LOW, BODY_RATE = 1, 2, 4            # InfeasibilityReason flags


def _cache_writable() -> bool:
    """numba's cache goes to NUMBA_CACHE_DIR or to __pycache__ next to this file."""
    target = os.environ.get('NUMBA_CACHE_DIR')
    path = Path(target) if target else Path(__file__).resolve().parent / '__pycache__'
    probe = path if path.exists() else path.parent
    return os.access(probe, os.W_OK)


CACHE = HAVE_NUMBA and _cache_writable()


def use_numba(backend: str | None) -> bool:
    """Resolve a backend name: 'numba', 'numpy', or None/'auto' (env FMA_PRIMITIVES_BACKEND,
    else numba when installed)."""
    name = backend or os.environ.get('FMA_PRIMITIVES_BACKEND') or 'auto'
    if name == 'numpy':
        return False
    if name == 'numba':
        if not HAVE_NUMBA:
            raise ValueError("backend 'numba' requested but numba is not installed")
        return True
    if name == 'auto':
        return HAVE_NUMBA
    raise ValueError(f"backend: expected 'numba', 'numpy' or None, got {backend!r}")


def _jit(fn):
    if not HAVE_NUMBA:   # pragma: no cover
        return fn
    return numba.njit(cache=CACHE, error_model='numpy', nogil=True)(fn)


@_jit
def _row(a, i):
    """Row of ``a`` for primitive i: arrays with one row are shared by the whole batch."""
    return i if a.shape[0] > 1 else 0


def compact(a: np.ndarray, readonly: bool = True) -> np.ndarray:
    """A C-contiguous array for the kernels (read-only unless ``readonly`` is False, so that
    each kernel sees one array type); a batch-wide broadcast (stride 0) becomes its single
    row."""
    if a.ndim == 2 and a.shape[0] > 1 and a.strides[0] == 0:
        a = a[:1]
    if not a.flags.c_contiguous or (readonly and a.flags.writeable) or (
            not readonly and not a.flags.writeable):
        a = np.array(a, order='C')
        a.flags.writeable = not readonly
    return a


# ------------------------------------------------------------------ generation (Appendix A)
@_jit
def _generate_kernel(p0, v0, a0, T, pf, vf, af, alpha, beta, gamma, cost):
    for i in range(T.shape[0]):
        ip, iv, ia = _row(p0, i), _row(v0, i), _row(a0, i)
        jp, jv, ja = _row(pf, i), _row(vf, i), _row(af, i)
        t = T[i]
        T2 = t * t
        T3 = T2 * t
        T5 = T3 * T2
        total = 0.0
        for k in range(3):
            P, V, A = pf[jp, k], vf[jv, k], af[ja, k]
            fp, fv, fa = P == P, V == V, A == A
            dp = (P if fp else 0.0) - p0[ip, k] - v0[iv, k] * t - 0.5 * a0[ia, k] * t * t
            dv = (V if fv else 0.0) - v0[iv, k] - a0[ia, k] * t
            da = (A if fa else 0.0) - a0[ia, k]
            if fp and fv and fa:
                al = (720.0 * dp - 360.0 * t * dv + 60.0 * T2 * da) / T5
                be = (-360.0 * t * dp + 168.0 * T2 * dv - 24.0 * T3 * da) / T5
                ga = (60.0 * T2 * dp - 24.0 * T3 * dv + 3.0 * T2 * T2 * da) / T5
            elif fp and fv:
                al = (320.0 * dp - 120.0 * t * dv) / T5
                be = (-200.0 * t * dp + 72.0 * T2 * dv) / T5
                ga = (40.0 * T2 * dp - 12.0 * T3 * dv) / T5
            elif fp and fa:
                al = (90.0 * dp - 15.0 * T2 * da) / (2.0 * T5)
                be = (-90.0 * t * dp + 15.0 * T3 * da) / (2.0 * T5)
                ga = (30.0 * T2 * dp - 3.0 * T2 * T2 * da) / (2.0 * T5)
            elif fv and fa:
                al = 0.0
                be = (-12.0 * dv + 6.0 * t * da) / T3
                ga = (6.0 * t * dv - 2.0 * T2 * da) / T3
            elif fp:
                al = 20.0 * dp / T5
                be = -20.0 * dp / (T2 * T2)
                ga = 10.0 * dp / T3
            elif fv:
                al = 0.0
                be = -3.0 * dv / T3
                ga = 3.0 * dv / T2
            elif fa:
                al = 0.0
                be = 0.0
                ga = da / t
            else:
                al = 0.0
                be = 0.0
                ga = 0.0
            alpha[i, k] = al
            beta[i, k] = be
            gamma[i, k] = ga
            total += (ga * ga + be * ga * t + be * be * t * t / 3.0
                      + al * ga * t * t / 3.0 + al * be * t * t * t / 4.0
                      + al * al * t * t * t * t / 20.0)                       # (1.26)
        cost[i] = total


def generate(p0, v0, a0, T, pf, vf, af):
    n = T.shape[0]
    alpha, beta, gamma = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    cost = np.empty(n)
    _generate_kernel(p0, v0, a0, T, pf, vf, af, alpha, beta, gamma, cost)
    return alpha, beta, gamma, cost


# ------------------------------------------------------------------ polynomial helpers
@_jit
def quadratic_roots(a, b, c):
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


@_jit
def _horner(c, deg, t):
    v = c[deg]
    for m in range(deg - 1, -1, -1):
        v = v * t + c[m]
    return v


@_jit
def _monotone_root(c, deg, dc, lo, hi, flo, fhi, tol):
    """The root of the polynomial c (degree deg, derivative dc) on [lo, hi], where it is
    monotone and changes sign: Newton steps kept inside the shrinking bracket."""
    x = lo - flo * (hi - lo) / (fhi - flo)
    if not (x > lo and x < hi):
        x = 0.5 * (lo + hi)
    for _ in range(100):
        fx = _horner(c, deg, x)
        if fx == 0.0:
            return x
        if (fx < 0.0) == (flo < 0.0):
            lo, flo = x, fx
        else:
            hi = x
        d = _horner(dc, deg - 1, x)
        xn = x - fx / d if d != 0.0 else 0.5 * (lo + hi)
        if not (xn > lo and xn < hi):
            xn = 0.5 * (lo + hi)
        if abs(xn - x) <= tol or hi - lo <= tol:
            return xn
        x = xn
    return x


@_jit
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
    x1, x2 = quadratic_roots(s[2], s[1], s[0])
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
    fa = _horner(r, 3, brk[0])
    for m in range(nb - 1):
        pts[npt] = brk[m]
        npt += 1
        fb = _horner(r, 3, brk[m + 1])
        if fa * fb < 0.0:
            pts[npt] = _monotone_root(r, 3, s, brk[m], brk[m + 1], fa, fb, tol)
            npt += 1
        fa = fb
    pts[npt] = T
    npt += 1
    # roots of the quartic (stationary points of d) on each interval
    lo_v = _horner(c, 5, 0.0)
    hi_v = lo_v
    fa = _horner(q, 4, pts[0])
    for m in range(npt):
        v = _horner(c, 5, pts[m])
        lo_v = min(lo_v, v)
        hi_v = max(hi_v, v)
        if m + 1 < npt:
            fb = _horner(q, 4, pts[m + 1])
            if fa * fb < 0.0:
                x = _monotone_root(q, 4, r, pts[m], pts[m + 1], fa, fb, tol)
                v = _horner(c, 5, x)
                lo_v = min(lo_v, v)
                hi_v = max(hi_v, v)
            fa = fb
    return lo_v, hi_v


@_jit
def _bernstein(c, T, b):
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


@_jit
def _bernstein_decide(b, lo, hi, stack, max_depth):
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


@_jit
def _axis_position_coeffs(c, p0, v0, a0, al, be, ga):
    c[0] = p0
    c[1] = v0
    c[2] = a0 / 2.0
    c[3] = ga / 6.0
    c[4] = be / 24.0
    c[5] = al / 120.0


# ------------------------------------------------------------------ position tests (P1 §4.2)
@_jit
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
        ip, iv, ia = _row(p0, i), _row(v0, i), _row(a0, i)
        n0, n1, n2 = normal[0], normal[1], normal[2]
        c[0] = n0 * p0[ip, 0] + n1 * p0[ip, 1] + n2 * p0[ip, 2] - offset
        c[1] = n0 * v0[iv, 0] + n1 * v0[iv, 1] + n2 * v0[iv, 2]
        c[2] = (n0 * a0[ia, 0] + n1 * a0[ia, 1] + n2 * a0[ia, 2]) / 2.0
        c[3] = (n0 * gamma[i, 0] + n1 * gamma[i, 1] + n2 * gamma[i, 2]) / 6.0
        c[4] = (n0 * beta[i, 0] + n1 * beta[i, 1] + n2 * beta[i, 2]) / 24.0
        c[5] = (n0 * alpha[i, 0] + n1 * alpha[i, 1] + n2 * alpha[i, 2]) / 120.0
        t = T[i]
        _bernstein(c, t, b)
        verdict = _bernstein_decide(b, 0.0, math.inf, stack, _SUBDIVISIONS)
        if verdict < 0:
            dmin, _ = quintic_range(c, t, work)
            out[i] = dmin >= 0.0
        else:
            out[i] = verdict == 1


@_jit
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
        ip, iv, ia = _row(p0, i), _row(v0, i), _row(a0, i)
        for k in range(3):
            lo, hi = lower[k], upper[k]
            _axis_position_coeffs(c, p0[ip, k], v0[iv, k], a0[ia, k],
                                  alpha[i, k], beta[i, k], gamma[i, k])
            _bernstein(c, t, b)
            verdict = _bernstein_decide(b, lo, hi, stack, _SUBDIVISIONS)
            if verdict < 0:
                pmin, pmax = quintic_range(c, t, work)      # one root set for both faces
                verdict = 1 if (pmin >= lo and pmax <= hi) else 0
            if verdict == 0:
                ok = False
                break
        out[i] = ok


def plane(P, point, normal, where):
    out = np.empty(len(P), dtype=np.bool_)
    _plane_kernel(compact(P.p0), compact(P.v0), compact(P.a0), P.alpha, P.beta, P.gamma, P.T,
                  compact(point), compact(normal), compact(where), out)
    return out


def box(P, lower, upper, where):
    out = np.empty(len(P), dtype=np.bool_)
    _box_kernel(compact(P.p0), compact(P.v0), compact(P.a0), P.alpha, P.beta, P.gamma, P.T,
                compact(lower), compact(upper), compact(where), out)
    return out


# ------------------------------------------------------------------ input test (P1 §4.1)
@_jit
def _section(t1, t2, A, J, rt, ur, tv, jv2, fmin2, fmax2, wmax2):
    """Thrust and rate tests on [t1, t2]: (verdict, reason flags). A[k] = (A3, A2, A1, A0) of
    u_k = x_k'' - g_k, J[k] = jerk coefficients (J2, J1, J0); roots/values precomputed."""
    smax = 0.0
    smin = 0.0
    sj = 0.0
    f1 = 0.0
    f2 = 0.0
    high = False
    for k in range(3):
        u1 = ((A[k, 0] * t1 + A[k, 1]) * t1 + A[k, 2]) * t1 + A[k, 3]
        u2 = ((A[k, 0] * t2 + A[k, 1]) * t2 + A[k, 2]) * t2 + A[k, 3]
        f1 += u1 * u1
        f2 += u2 * u2
        hi = max(u1, u2)
        lo = min(u1, u2)
        for m in range(2):
            tr = rt[k, m]
            if tr > t1 and tr < t2:
                hi = max(hi, ur[k, m])
                lo = min(lo, ur[k, m])
        mx = max(hi * hi, lo * lo)                             # (1.33)
        if mx > fmax2:                                         # (1.35)
            high = True
        mn = 0.0 if hi * lo < 0.0 else min(hi * hi, lo * lo)   # (1.34)
        smax += mx
        smin += mn
        j1 = (J[k, 0] * t1 + J[k, 1]) * t1 + J[k, 2]
        j2 = (J[k, 0] * t2 + J[k, 1]) * t2 + J[k, 2]
        jm = max(j1 * j1, j2 * j2)
        if tv[k] > t1 and tv[k] < t2:
            jm = max(jm, jv2[k])
        sj += jm
    if f1 > fmax2 or f2 > fmax2:
        high = True
    low = f1 < fmin2 or f2 < fmin2
    if high or low:
        return INFEASIBLE, (THRUST_HIGH if high else 0) | (THRUST_LOW if low else 0)
    flags = 0
    if smax > fmax2:                                           # (1.36)
        flags |= THRUST_HIGH
    if smin < fmin2:                                           # (1.37)
        flags |= THRUST_LOW
    if not (smin > 0.0 and sj <= wmax2 * smin):                # (1.40)
        flags |= BODY_RATE
    return (FEASIBLE if flags == 0 else _UNDECIDED), flags


@_jit
def _input_kernel(alpha, beta, gamma, a0, T, g, fmin2, fmax2, wmax2, dt_min, breadth,
                  depth, codes, reasons):
    A = np.empty((3, 4))
    J = np.empty((3, 3))
    rt = np.empty((3, 2))
    ur = np.empty((3, 2))
    tv = np.empty(3)
    jv2 = np.empty(3)
    s1 = np.empty(depth + 2)
    s2 = np.empty(depth + 2)
    for i in range(T.shape[0]):
        ia = _row(a0, i)
        for k in range(3):
            al, be, ga = alpha[i, k], beta[i, k], gamma[i, k]
            A[k, 0] = al / 6.0
            A[k, 1] = be / 2.0
            A[k, 2] = ga
            A[k, 3] = a0[ia, k] - g[k]
            J[k, 0] = 0.5 * al
            J[k, 1] = be
            J[k, 2] = ga
            r1, r2 = quadratic_roots(J[k, 0], be, ga)
            rt[k, 0] = r1
            rt[k, 1] = r2
            for m in range(2):
                x = rt[k, m]
                ur[k, m] = ((A[k, 0] * x + A[k, 1]) * x + A[k, 2]) * x + A[k, 3]
            if al != 0.0:
                x = -be / al
                jv = (J[k, 0] * x + be) * x + ga
                tv[k] = x
                jv2[k] = jv * jv
            else:
                tv[k] = math.nan
                jv2[k] = 0.0
        top = 1
        s1[0] = 0.0
        s2[0] = T[i]
        verdict = FEASIBLE
        flags = 0
        ind_flags = -1
        while top > 0:
            top -= 1
            t1 = s1[top]
            t2 = s2[top]
            res, fl = _section(t1, t2, A, J, rt, ur, tv, jv2, fmin2, fmax2, wmax2)
            if res == FEASIBLE:
                continue
            if res == INFEASIBLE:
                verdict = INFEASIBLE
                flags = fl
                break
            half = 0.5 * (t1 + t2)                                 # (1.41)
            if half - t1 < dt_min:
                if not breadth:
                    verdict = INDETERMINABLE
                    flags = fl
                    break
                if ind_flags < 0:
                    ind_flags = fl
                continue
            s1[top] = half                                         # right half, later
            s2[top] = t2
            s1[top + 1] = t1                                       # left half first (1.42)
            s2[top + 1] = half
            top += 2
        if verdict == FEASIBLE and ind_flags >= 0:
            verdict = INDETERMINABLE
            flags = ind_flags
        codes[i] = verdict
        reasons[i] = flags


def input_test(P, f_min, f_max, w_max, dt_min, breadth):
    n = len(P)
    codes = np.empty(n, dtype=np.int8)
    reasons = np.empty(n, dtype=np.int8)
    if n == 0:
        return codes, reasons
    depth = int(math.ceil(math.log2(max(float(P.T.max()) / dt_min, 1.0)))) + 2
    _input_kernel(P.alpha, P.beta, P.gamma, compact(P.a0), P.T, P.gravity, f_min * f_min,
                  f_max * f_max, w_max * w_max, dt_min, breadth, depth, codes, reasons)
    return codes, reasons
