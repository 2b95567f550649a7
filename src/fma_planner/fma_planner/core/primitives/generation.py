"""Generation of jerk-minimal primitives in batches (P1 §3, Appendix A): :func:`generate`, the
numpy closed forms (1.61)-(1.67) beside their numba kernel (same arithmetic, plus the cost
(1.26) in the same pass). The model and the :class:`~.primitive.Primitives` it returns are in
:mod:`.primitive`.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_planner.core.primitives.jit import compact, jit, row, use_numba
from fma_planner.core.primitives.primitive import DEFAULT_GRAVITY, Primitives

# bit code of the fixed end components of one axis: 4 position, 2 velocity, 1 acceleration
_POS, _VEL, _ACC = 4, 2, 1


def _as_batch3(name: str, value: ArrayLike | None, n: int | None, allow_nan: bool) -> NDArray:
    """``value`` as a float (n, 3) array (a (3,) vector is repeated); NaN only if allowed."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f'{name}: expected shape (3,) or (N, 3), got {np.shape(value)}')
    if n is not None and arr.shape[0] not in (1, n):
        raise ValueError(f'{name}: has {arr.shape[0]} rows, the batch has {n}')
    bad = np.isinf(arr) if allow_nan else ~np.isfinite(arr)
    if bad.any():
        row = int(np.argwhere(bad)[0][0])
        what = 'infinite' if allow_nan else 'not finite'
        raise ValueError(f'{name}: row {row} is {what}: {arr[row].tolist()}'
                         + (' (NaN marks a free component)' if allow_nan else ''))
    return arr


def _batch_size(*arrays: NDArray) -> int:
    sizes = {a.shape[0] for a in arrays if a.shape[0] != 1}
    if len(sizes) > 1:
        raise ValueError(f'inconsistent batch sizes {sorted(sizes)}')
    return sizes.pop() if sizes else 1


def solve_coefficients(p0: NDArray, v0: NDArray, a0: NDArray, T: NDArray,
                       pf: NDArray, vf: NDArray, af: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """alpha, beta, gamma for arrays of equal shape (T broadcast to it); NaN end values are
    free. Appendix A, (1.61)-(1.67); nothing fixed gives zero jerk."""
    fp, fv, fa = ~np.isnan(pf), ~np.isnan(vf), ~np.isnan(af)
    dp = np.where(fp, pf, 0.0) - p0 - v0 * T - 0.5 * a0 * T * T
    dv = np.where(fv, vf, 0.0) - v0 - a0 * T
    da = np.where(fa, af, 0.0) - a0
    T = np.broadcast_to(T, dp.shape)
    code = _POS * fp + _VEL * fv + _ACC * fa
    alpha, beta, gamma = np.zeros_like(dp), np.zeros_like(dp), np.zeros_like(dp)
    present = np.unique(code)
    for c in present:
        if c == 0:
            continue
        if len(present) == 1:
            sel = slice(None)
            t, p, v, a = T, dp, dv, da
        else:
            sel = code == c
            t, p, v, a = T[sel], dp[sel], dv[sel], da[sel]
        alpha[sel], beta[sel], gamma[sel] = _case(int(c), t, p, v, a)
    return alpha, beta, gamma


def _case(code: int, T: NDArray, dp: NDArray, dv: NDArray, da: NDArray
          ) -> tuple[NDArray, NDArray, NDArray]:
    """The closed form of one end-constraint combination (Appendix A)."""
    T2 = T * T
    T3 = T2 * T
    if code == _POS | _VEL | _ACC:                       # (1.25)/(1.61)
        T5 = T3 * T2
        return ((720.0 * dp - 360.0 * T * dv + 60.0 * T2 * da) / T5,
                (-360.0 * T * dp + 168.0 * T2 * dv - 24.0 * T3 * da) / T5,
                (60.0 * T2 * dp - 24.0 * T3 * dv + 3.0 * T2 * T2 * da) / T5)
    if code == _POS | _VEL:                              # (1.62)
        T5 = T3 * T2
        return ((320.0 * dp - 120.0 * T * dv) / T5,
                (-200.0 * T * dp + 72.0 * T2 * dv) / T5,
                (40.0 * T2 * dp - 12.0 * T3 * dv) / T5)
    if code == _POS | _ACC:                              # (1.63)
        T5 = T3 * T2
        return ((90.0 * dp - 15.0 * T2 * da) / (2.0 * T5),
                (-90.0 * T * dp + 15.0 * T3 * da) / (2.0 * T5),
                (30.0 * T2 * dp - 3.0 * T2 * T2 * da) / (2.0 * T5))
    if code == _VEL | _ACC:                              # (1.64)
        return (np.zeros_like(dv), (-12.0 * dv + 6.0 * T * da) / T3,
                (6.0 * T * dv - 2.0 * T2 * da) / T3)
    if code == _POS:                                     # (1.65)
        T5 = T3 * T2
        return 20.0 * dp / T5, -20.0 * dp / (T2 * T2), 10.0 * dp / T3
    if code == _VEL:                                     # (1.66)
        return np.zeros_like(dv), -3.0 * dv / T3, 3.0 * dv / T2
    if code == _ACC:                                     # (1.67)
        return np.zeros_like(da), np.zeros_like(da), da / T
    raise ValueError(f'unknown end-constraint code {code}')


# ------------------------------------------------------------------ numba kernel
@jit
def _generate_kernel(p0, v0, a0, T, pf, vf, af, alpha, beta, gamma, cost):
    for i in range(T.shape[0]):
        ip, iv, ia = row(p0, i), row(v0, i), row(a0, i)
        jp, jv, ja = row(pf, i), row(vf, i), row(af, i)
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


def generate_numba(p0, v0, a0, T, pf, vf, af):
    n = T.shape[0]
    alpha, beta, gamma = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    cost = np.empty(n)
    _generate_kernel(p0, v0, a0, T, pf, vf, af, alpha, beta, gamma, cost)
    return alpha, beta, gamma, cost


# ------------------------------------------------------------------ entry point
def generate(p0: ArrayLike, v0: ArrayLike, a0: ArrayLike, T: ArrayLike,
             pos: ArrayLike | None = None, vel: ArrayLike | None = None,
             acc: ArrayLike | None = None, gravity: ArrayLike = DEFAULT_GRAVITY,
             backend: str | None = None) -> Primitives:
    """N jerk-minimal primitives from (p0, v0, a0) to the end components ``pos``/``vel``/``acc``
    in time T (P1 §3). Each state argument is (3,) or (N, 3); ``T`` is a scalar or (N,);
    an end argument of None or a NaN component leaves that component free.
    ``backend``: 'numba', 'numpy' or None (numba when installed)."""
    p0a = _as_batch3('p0', p0, None, False)
    v0a = _as_batch3('v0', v0, None, False)
    a0a = _as_batch3('a0', a0, None, False)
    Ta = np.atleast_1d(np.asarray(T, dtype=float))
    if Ta.ndim != 1:
        raise ValueError(f'T: expected a scalar or (N,), got shape {np.shape(T)}')
    ends = [np.full((1, 3), np.nan) if e is None else _as_batch3(name, e, None, True)
            for name, e in (('pos', pos), ('vel', vel), ('acc', acc))]
    n = _batch_size(p0a, v0a, a0a, Ta[:, None], *ends)
    if not np.all(np.isfinite(Ta) & (Ta > 0.0)):
        bad = int(np.argmax(~(np.isfinite(Ta) & (Ta > 0.0))))
        raise ValueError(f'T: must be finite and > 0, got {Ta[bad]} (index {bad})')
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise ValueError(f'gravity: expected 3 finite values, got {gravity!r}')
    # own read-only copies (the result must not change when the caller's arrays do); a start
    # state shared by the batch stays one row (a stride-0 view of it is stored)
    starts = [compact(np.array(a, dtype=float, order='C')) for a in (p0a, v0a, a0a)]
    Tn = compact(np.array(np.broadcast_to(Ta, (n,)), dtype=float, order='C'))
    if use_numba(backend):
        alpha, beta, gamma, cost = generate_numba(*starts, Tn,
                                                     *(compact(e, False) for e in ends))
    else:
        full = [np.broadcast_to(a, (n, 3)) for a in (*starts, *ends)]
        alpha, beta, gamma = solve_coefficients(*full[:3], Tn[:, None], *full[3:])
        cost = None
    p0f, v0f, a0f = (np.broadcast_to(a, (n, 3)) for a in starts)
    return Primitives(p0f, v0f, a0f, Tn, alpha, beta, gamma, g, cost)
