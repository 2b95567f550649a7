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
from enum import IntEnum, IntFlag

import numpy as np
from numpy.typing import NDArray

from fma_planner.core.primitives import kernels
from fma_planner.core.primitives.primitive import Primitives


class InputFeasibility(IntEnum):
    """Verdict of the input test; INDETERMINABLE must be treated like INFEASIBLE."""

    FEASIBLE = kernels.FEASIBLE
    INDETERMINABLE = kernels.INDETERMINABLE
    INFEASIBLE = kernels.INFEASIBLE


class InfeasibilityReason(IntFlag):
    """Why a primitive is not feasible: for INFEASIBLE the violated limit(s), for
    INDETERMINABLE the bounds that could not be proven on the deciding section."""

    NONE = 0
    THRUST_HIGH = kernels.THRUST_HIGH
    THRUST_LOW = kernels.THRUST_LOW
    BODY_RATE = kernels.BODY_RATE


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
    if kernels.use_numba(backend):
        codes, flags = kernels.input_test(P, f_min, f_max, w_max, dt_min, order == 'breadth')
    else:
        codes, flags = _input_numpy(P, f_min, f_max, w_max, dt_min, order == 'breadth')
    return (codes, flags) if reasons else codes


# ------------------------------------------------------------------ numpy reference
def _quadratic_roots(a: NDArray, b: NDArray, c: NDArray) -> tuple[NDArray, NDArray]:
    """Vectorised :func:`kernels.quadratic_roots` (same arithmetic, NaN where missing)."""
    with np.errstate(divide='ignore', invalid='ignore'):
        disc = b * b - 4.0 * a * c
        q = -0.5 * (b + np.copysign(np.sqrt(np.maximum(disc, 0.0)), b))
        r1 = np.where(q == 0.0, 0.0, q / a)
        r2 = np.where(q == 0.0, 0.0, c / q)
        quad = a != 0.0
        r1 = np.where(quad, np.where(disc < 0.0, np.nan, r1), np.where(b != 0.0, -c / b, np.nan))
        r2 = np.where(quad & (disc >= 0.0), r2, np.nan)
    return r1, r2


class _Precomputed:
    """Section-independent values of every primitive (per axis)."""

    def __init__(self, P: Primitives):
        al, be, ga = P.alpha, P.beta, P.gamma
        self.A = [al / 6.0, be / 2.0, ga, P.a0 - P.gravity]      # u = x'' - g, highest first
        self.J = [0.5 * al, be, ga]
        r1, r2 = _quadratic_roots(self.J[0], be, ga)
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
    """Vectorised :func:`kernels._section`: verdicts (FEASIBLE/INFEASIBLE/undecided), flags."""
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
    flags = np.where(infeasible, kernels.THRUST_HIGH * high + kernels.THRUST_LOW * low,
                     kernels.THRUST_HIGH * (smax > fmax2) + kernels.THRUST_LOW * (smin < fmin2)
                     + kernels.BODY_RATE * ~((smin > 0.0) & (sj <= wmax2 * smin)))
    verdict = np.where(infeasible, kernels.INFEASIBLE,
                       np.where(flags == 0, kernels.FEASIBLE, kernels._UNDECIDED))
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
        bad = verdict == kernels.INFEASIBLE
        _record_leftmost(t_inf, f_inf, idx[bad], t1[bad], flags[bad])
        half = 0.5 * (t1 + t2)
        undecided = verdict == kernels._UNDECIDED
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
    codes = np.where(infeasible, kernels.INFEASIBLE,
                     np.where(has_ind, kernels.INDETERMINABLE, kernels.FEASIBLE)).astype(np.int8)
    flags = np.where(infeasible, f_inf, np.where(has_ind, f_ind, 0)).astype(np.int8)
    return codes, flags
