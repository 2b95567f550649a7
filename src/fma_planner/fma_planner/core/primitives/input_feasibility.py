"""Input feasibility of primitives: the recursive, three-valued test of P1 §4.1.

On a section [t1, t2] each axis gives the extrema of ``u_k = x_k'' - g_k`` (a cubic: its
ends and the jerk roots inside) and of ``j_k^2`` (ends and the jerk vertex). With
f^2 = sum u_k^2 (1.29) (comparisons against the squared limits, see the errata of the notes):

* infeasible if some ``max u_k^2 > f_max^2`` (1.35), or if the exact thrust at a section end is
  above f_max or below f_min (reason THRUST_HIGH / THRUST_LOW);
* feasible if ``sum max u_k^2 <= f_max^2`` (1.36), ``sum min u_k^2 >= f_min^2`` (1.37) and
  ``sum max j_k^2 <= w_max^2 sum min u_k^2`` (the rate bound (1.40), omega_3 = 0);
* otherwise the section is halved (1.41)-(1.42); when a half would be shorter than ``dt_min``
  the section is an indeterminable leaf (reasons: the bounds that failed).

Order: ``'depth'`` is the paper's, first half first, stopping at the first section that is not
feasible (the leftmost undecided/infeasible leaf decides); ``'breadth'`` looks at every section
of a level before splitting (as a batch would), so an infeasible section anywhere makes the
primitive infeasible. Both prove the same primitives feasible. Verdicts are monotone: a
smaller ``dt_min`` or wider limits never turn a feasible primitive into anything else.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fma_planner.core.primitives.jit import compact, jit, row, use_numba
from fma_planner.core.primitives.polynomials import quadratic_roots, quadratic_roots_scalar
from fma_planner.core.primitives.verdicts import (BODY_RATE, FEASIBLE, INDETERMINABLE, INFEASIBLE,
                                                  THRUST_HIGH, THRUST_LOW, UNDECIDED,
                                                  InfeasibilityReason, InputFeasibility)

if TYPE_CHECKING:
    from fma_planner.core.primitives.primitive import Primitives

__all__ = ['InfeasibilityReason', 'InputFeasibility', 'input_feasibility']


ORDERS = ('depth', 'breadth')


def _check_limits(f_min: float, f_max: float, w_max: float, dt_min: float, order: str) -> None:
    for name, v in (('f_min', f_min), ('f_max', f_max), ('w_max', w_max), ('dt_min', dt_min)):
        if not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
            raise ValueError(f'{name}: expected a finite number, got {v!r}')
    if f_min < 0.0:
        raise ValueError(f'f_min: must be >= 0, got {f_min}')
    if f_max <= f_min:
        raise ValueError(f'f_max: must be > f_min ({f_min}), got {f_max}')
    if w_max <= 0.0:
        raise ValueError(f'w_max: must be > 0, got {w_max}')
    if dt_min <= 0.0:
        raise ValueError(f'dt_min: must be > 0, got {dt_min}')
    if order not in ORDERS:
        raise ValueError(f'order: expected one of {ORDERS}, got {order!r}')


def input_feasibility(P: Primitives, f_min: float, f_max: float, w_max: float,
                      dt_min: float = 0.02, order: str = 'depth', reasons: bool = False,
                      backend: str | None = None):
    """Verdict codes (N,) int8 (:class:`InputFeasibility` values) for every primitive; with
    ``reasons=True`` a tuple (codes, reason flags (N,) int8)."""
    _check_limits(f_min, f_max, w_max, dt_min, order)
    f_min, f_max, w_max, dt_min = float(f_min), float(f_max), float(w_max), float(dt_min)
    if use_numba(backend):
        codes, flags = input_test_numba(P, f_min, f_max, w_max, dt_min, order == 'breadth')
    else:
        codes, flags = _input_numpy(P, f_min, f_max, w_max, dt_min, order == 'breadth')
    return (codes, flags) if reasons else codes


# ------------------------------------------------------------------ numpy reference
class _Precomputed:
    """Section-independent values of every primitive (per axis)."""

    def __init__(self, P: Primitives):
        al, be, ga = P.alpha, P.beta, P.gamma
        self.A = [al / 6.0, be / 2.0, ga, P.a0 - P.gravity]      # u = x'' - g, highest first
        self.J = [0.5 * al, be, ga]
        r1, r2 = quadratic_roots(self.J[0], be, ga)
        self.rt = [r1, r2]
        self.ur = [self._u(r) for r in self.rt]
        with np.errstate(divide='ignore', invalid='ignore'):
            tv = np.where(al != 0.0, -be / al, np.nan)
            jv = (self.J[0] * tv + be) * tv + ga
        self.tv = tv
        self.jv2 = np.where(al != 0.0, jv * jv, 0.0)

    def _u(self, t: NDArray) -> NDArray:
        A3, A2, A1, A0 = self.A
        return ((A3 * t + A2) * t + A1) * t + A0


def _sections(pre: _Precomputed, idx: NDArray, t1: NDArray, t2: NDArray, fmin2: float,
              fmax2: float, wmax2: float) -> tuple[NDArray, NDArray]:
    """Vectorised :func:`_section`: verdicts (FEASIBLE/INFEASIBLE/undecided), flags."""
    n = idx.shape[0]
    smax, smin, sj, f1, f2 = (np.zeros(n) for _ in range(5))
    high = np.zeros(n, dtype=bool)
    for k in range(3):
        A3, A2, A1, A0 = (a[idx, k] for a in pre.A)
        u1 = ((A3 * t1 + A2) * t1 + A1) * t1 + A0
        u2 = ((A3 * t2 + A2) * t2 + A1) * t2 + A0
        f1 += u1 * u1
        f2 += u2 * u2
        hi = np.maximum(u1, u2)
        lo = np.minimum(u1, u2)
        for m in range(2):
            tr = pre.rt[m][idx, k]
            inside = (tr > t1) & (tr < t2)
            v = pre.ur[m][idx, k]
            hi = np.where(inside, np.maximum(hi, v), hi)
            lo = np.where(inside, np.minimum(lo, v), lo)
        mx = np.maximum(hi * hi, lo * lo)
        high |= mx > fmax2
        mn = np.where(hi * lo < 0.0, 0.0, np.minimum(hi * hi, lo * lo))
        smax += mx
        smin += mn
        J2, J1, J0 = (a[idx, k] for a in pre.J)
        j1 = (J2 * t1 + J1) * t1 + J0
        j2 = (J2 * t2 + J1) * t2 + J0
        jm = np.maximum(j1 * j1, j2 * j2)
        tv = pre.tv[idx, k]
        jm = np.where((tv > t1) & (tv < t2), np.maximum(jm, pre.jv2[idx, k]), jm)
        sj += jm
    high |= (f1 > fmax2) | (f2 > fmax2)
    low = (f1 < fmin2) | (f2 < fmin2)
    infeasible = high | low
    flags = np.where(infeasible, THRUST_HIGH * high + THRUST_LOW * low,
                     THRUST_HIGH * (smax > fmax2) + THRUST_LOW * (smin < fmin2)
                     + BODY_RATE * ~((smin > 0.0) & (sj <= wmax2 * smin)))
    verdict = np.where(infeasible, INFEASIBLE,
                       np.where(flags == 0, FEASIBLE, UNDECIDED))
    return verdict, flags.astype(np.int8)


def _record_leftmost(t_first: NDArray, f_first: NDArray, idx: NDArray, t1: NDArray,
                     flags: NDArray) -> None:
    """Per primitive, keep the start time and flags of its leftmost leaf seen so far."""
    if idx.size == 0:
        return
    np.minimum.at(t_first, idx, t1)
    won = t_first[idx] == t1
    f_first[idx[won]] = flags[won]


def _input_numpy(P: Primitives, f_min: float, f_max: float, w_max: float, dt_min: float,
                 breadth: bool) -> tuple[NDArray, NDArray]:
    """Level by level over all primitives; the leaves found give both orders' verdicts."""
    n = len(P)
    fmin2, fmax2, wmax2 = f_min * f_min, f_max * f_max, w_max * w_max
    pre = _Precomputed(P)
    t_inf, t_ind = np.full(n, np.inf), np.full(n, np.inf)
    f_inf, f_ind = np.zeros(n, dtype=np.int8), np.zeros(n, dtype=np.int8)
    idx, t1, t2 = np.arange(n), np.zeros(n), P.T.copy()
    while idx.size:
        verdict, flags = _sections(pre, idx, t1, t2, fmin2, fmax2, wmax2)
        bad = verdict == INFEASIBLE
        _record_leftmost(t_inf, f_inf, idx[bad], t1[bad], flags[bad])
        half = 0.5 * (t1 + t2)
        undecided = verdict == UNDECIDED
        leaf = undecided & (half - t1 < dt_min)
        _record_leftmost(t_ind, f_ind, idx[leaf], t1[leaf], flags[leaf])
        split = undecided & ~leaf
        i2, a, h, b = idx[split], t1[split], half[split], t2[split]
        idx, t1, t2 = np.concatenate([i2, i2]), np.concatenate([a, h]), np.concatenate([h, b])
        limit = t_inf if breadth else np.minimum(t_inf, t_ind)
        keep = t1 < limit[idx]                  # sections right of the deciding leaf are moot
        idx, t1, t2 = idx[keep], t1[keep], t2[keep]
    has_inf, has_ind = np.isfinite(t_inf), np.isfinite(t_ind)
    infeasible = has_inf if breadth else has_inf & (t_inf < t_ind)
    codes = np.where(infeasible, INFEASIBLE,
                     np.where(has_ind, INDETERMINABLE, FEASIBLE)).astype(np.int8)
    flags = np.where(infeasible, f_inf, np.where(has_ind, f_ind, 0)).astype(np.int8)
    return codes, flags


# ------------------------------------------------------------------ numba kernel
@jit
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
    return (FEASIBLE if flags == 0 else UNDECIDED), flags


@jit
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
        ia = row(a0, i)
        for k in range(3):
            al, be, ga = alpha[i, k], beta[i, k], gamma[i, k]
            A[k, 0] = al / 6.0
            A[k, 1] = be / 2.0
            A[k, 2] = ga
            A[k, 3] = a0[ia, k] - g[k]
            J[k, 0] = 0.5 * al
            J[k, 1] = be
            J[k, 2] = ga
            r1, r2 = quadratic_roots_scalar(J[k, 0], be, ga)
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


def input_test_numba(P, f_min, f_max, w_max, dt_min, breadth):
    n = len(P)
    codes = np.empty(n, dtype=np.int8)
    reasons = np.empty(n, dtype=np.int8)
    if n == 0:
        return codes, reasons
    depth = int(math.ceil(math.log2(max(float(P.T.max()) / dt_min, 1.0)))) + 2
    _input_kernel(P.alpha, P.beta, P.gamma, compact(P.a0), P.T, P.gravity, f_min * f_min,
                  f_max * f_max, w_max * w_max, dt_min, breadth, depth, codes, reasons)
    return codes, reasons
