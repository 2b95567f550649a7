"""Jerk-minimal motion primitives in batches (P1 §3, Appendix A).

Every axis is a triple integrator driven by the jerk ``j(t) = alpha t^2/2 + beta t + gamma``
(1.21); the state along the primitive is (1.22)::

    a(t) = alpha t^3/6 + beta t^2/2 + gamma t + a0
    v(t) = alpha t^4/24 + beta t^3/6 + gamma t^2/2 + a0 t + v0
    p(t) = alpha t^5/120 + beta t^4/24 + gamma t^3/6 + a0 t^2/2 + v0 t + p0

The coefficients solve the end conditions of each axis on its own, with the residuals
(1.24) ``dp = pf - p0 - v0 T - a0 T^2/2``, ``dv = vf - v0 - a0 T``, ``da = af - a0``. Which
end components are fixed is chosen per axis and per primitive (NaN = free); a free component
sets its costate to zero at T (free position: alpha = 0, free velocity: snap(T) = 0, free
acceleration: jerk(T) = 0), giving the eight closed forms (1.61)-(1.67) plus "nothing fixed"
(zero jerk). The cost is (1.26), summed over the axes.

:func:`generate` is the batch entry point: it returns an immutable :class:`Primitives` of N
primitives; the single primitive is N = 1. Nothing is cached between calls.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)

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


def axis_cost(alpha: NDArray, beta: NDArray, gamma: NDArray, T: NDArray) -> NDArray:
    """(1/T) * integral of j^2 over [0, T] for one axis, (1.26)."""
    return (gamma * gamma + beta * gamma * T + beta * beta * T * T / 3.0
            + alpha * gamma * T * T / 3.0 + alpha * beta * T * T * T / 4.0
            + alpha * alpha * T * T * T * T / 20.0)


class Primitives:
    """N motion primitives (immutable). Arrays: ``p0, v0, a0, alpha, beta, gamma`` (N, 3),
    ``T, cost`` (N,), ``gravity`` (3,).

    Evaluation methods take times ``t`` as a scalar (result (N, 3)), a (M,) array shared by
    every primitive (result (N, M, 3)) or an (N, M) array of per-primitive times.
    """

    __slots__ = ('p0', 'v0', 'a0', 'T', 'alpha', 'beta', 'gamma', 'gravity', 'cost')

    def __init__(self, p0: NDArray, v0: NDArray, a0: NDArray, T: NDArray, alpha: NDArray,
                 beta: NDArray, gamma: NDArray, gravity: NDArray, cost: NDArray | None = None):
        values = dict(p0=p0, v0=v0, a0=a0, T=T, alpha=alpha, beta=beta, gamma=gamma,
                      gravity=gravity)
        if cost is None:
            cost = axis_cost(alpha, beta, gamma, T[:, None]).sum(axis=1)
        values['cost'] = cost
        for name, arr in values.items():
            arr = np.asarray(arr, dtype=float)
            if arr.strides and arr.strides[0] != 0:     # stride 0: a start shared by the batch
                arr = np.ascontiguousarray(arr)
            arr = arr.view()                           # a view: the caller's array stays
            arr.flags.writeable = False                # writeable
            object.__setattr__(self, name, arr)

    def __setattr__(self, name, value):
        raise AttributeError('Primitives is immutable; call generate() again')

    def __len__(self) -> int:
        return self.T.shape[0]

    def __getitem__(self, index) -> 'Primitives':
        """A sub-batch (index: int, slice, bool mask or index array)."""
        idx = np.arange(len(self))[index]
        idx = np.atleast_1d(idx)
        return Primitives(self.p0[idx], self.v0[idx], self.a0[idx], self.T[idx],
                          self.alpha[idx], self.beta[idx], self.gamma[idx], self.gravity,
                          self.cost[idx])

    def __repr__(self) -> str:
        return f'Primitives(N={len(self)}, T in [{self.T.min():.3g}, {self.T.max():.3g}] s)'

    # ---------------------------------------------------------------- evaluation (1.22)
    def _times(self, t: ArrayLike) -> tuple[NDArray, bool]:
        t = np.asarray(t, dtype=float)
        n = len(self)
        if t.ndim == 0:
            return np.broadcast_to(t, (n, 1))[..., None], True
        if t.ndim == 1:
            return t[None, :, None], False
        if t.ndim == 2 and t.shape[0] == n:
            return t[..., None], False
        raise ValueError(f't: expected a scalar, (M,) or ({n}, M) times, got shape {t.shape}')

    def _eval(self, t: ArrayLike, coeffs: list[NDArray]) -> NDArray:
        """Horner evaluation of sum_k coeffs[k] t^k with (N, 3) coefficients."""
        tt, scalar = self._times(t)
        out = np.zeros(np.broadcast_shapes(tt.shape, (len(self), 1, 3)))
        for c in reversed(coeffs):
            out = out * tt + c[:, None, :]
        return out[:, 0, :] if scalar else out

    def position(self, t: ArrayLike) -> NDArray:
        return self._eval(t, [self.p0, self.v0, self.a0 / 2.0, self.gamma / 6.0,
                              self.beta / 24.0, self.alpha / 120.0])

    def velocity(self, t: ArrayLike) -> NDArray:
        return self._eval(t, [self.v0, self.a0, self.gamma / 2.0, self.beta / 6.0,
                              self.alpha / 24.0])

    def acceleration(self, t: ArrayLike) -> NDArray:
        return self._eval(t, [self.a0, self.gamma, self.beta / 2.0, self.alpha / 6.0])

    def jerk(self, t: ArrayLike) -> NDArray:
        return self._eval(t, [self.gamma, self.beta, self.alpha / 2.0])

    def snap(self, t: ArrayLike) -> NDArray:
        return self._eval(t, [self.beta, self.alpha])

    def thrust(self, t: ArrayLike) -> NDArray:
        """Mass-normalised thrust f = |x'' - g| (1.9), shape (N,) / (N, M)."""
        return np.linalg.norm(self.acceleration(t) - self.gravity, axis=-1)

    def thrust_direction(self, t: ArrayLike) -> NDArray:
        """Unit thrust axis n = R e3 = (x'' - g)/f, from (1.1)."""
        u = self.acceleration(t) - self.gravity
        return u / np.linalg.norm(u, axis=-1, keepdims=True)

    def body_rates(self, t: ArrayLike, attitude: ArrayLike | None = None) -> NDArray:
        """Body rates with omega_3 = 0 (1.12): the angular velocity ``n x j / f``, which is
        perpendicular to the thrust axis. Without ``attitude`` it is given in the world frame
        (= R omega); with rotation matrices R (..., 3, 3) (body to world, R e3 = n) it is
        rotated into the body frame: (omega_1, omega_2, ~0)."""
        u = self.acceleration(t) - self.gravity
        f2 = np.sum(u * u, axis=-1, keepdims=True)
        w_world = np.cross(u, self.jerk(t)) / f2
        if attitude is None:
            return w_world
        R = np.asarray(attitude, dtype=float)
        return np.einsum('...ji,...j->...i', R, w_world)

    def body_rate_norm(self, t: ArrayLike) -> NDArray:
        """|omega| with omega_3 = 0: |j - (n.j) n| / f, independent of yaw."""
        return np.linalg.norm(self.body_rates(t), axis=-1)

    def end_state(self) -> tuple[NDArray, NDArray, NDArray]:
        """Position, velocity, acceleration at each primitive's own T, each (N, 3)."""
        T = self.T[:, None]
        return (self.position(T)[:, 0], self.velocity(T)[:, 0], self.acceleration(T)[:, 0])

    # ---------------------------------------------------------------- feasibility
    def input_feasibility(self, f_min: float, f_max: float, w_max: float,
                          dt_min: float = 0.02, order: str = 'depth', reasons: bool = False,
                          backend: str | None = None):
        """Three-valued input verdicts of P1 §4.1 as int codes (see
        :class:`~fma_planner.core.primitives.input_feasibility.InputFeasibility`);
        ``reasons=True`` also returns the reason flags."""
        from fma_planner.core.primitives.input_feasibility import input_feasibility
        return input_feasibility(self, f_min, f_max, w_max, dt_min, order=order,
                                 reasons=reasons, backend=backend)

    def plane_feasible(self, point: ArrayLike, normal: ArrayLike, where: ArrayLike | None = None,
                       backend: str | None = None) -> NDArray:
        """True where the position stays on the side of the plane that ``normal`` points to
        over [0, T] (P1 §4.2, exact); rows excluded by ``where`` are False."""
        from fma_planner.core.primitives.position_feasibility import plane_feasible
        return plane_feasible(self, point, normal, where=where, backend=backend)

    def box_feasible(self, lower: ArrayLike, upper: ArrayLike, where: ArrayLike | None = None,
                     backend: str | None = None) -> NDArray:
        """True where the position stays in the axis-aligned box [lower, upper] over [0, T]."""
        from fma_planner.core.primitives.position_feasibility import box_feasible
        return box_feasible(self, lower, upper, where=where, backend=backend)


def generate(p0: ArrayLike, v0: ArrayLike, a0: ArrayLike, T: ArrayLike,
             pos: ArrayLike | None = None, vel: ArrayLike | None = None,
             acc: ArrayLike | None = None, gravity: ArrayLike = DEFAULT_GRAVITY,
             backend: str | None = None) -> Primitives:
    """N jerk-minimal primitives from (p0, v0, a0) to the end components ``pos``/``vel``/``acc``
    in time T (P1 §3). Each state argument is (3,) or (N, 3); ``T`` is a scalar or (N,);
    an end argument of None or a NaN component leaves that component free.
    ``backend``: 'numba', 'numpy' or None (numba when installed)."""
    from fma_planner.core.primitives import kernels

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
    starts = [kernels.compact(np.array(a, dtype=float, order='C')) for a in (p0a, v0a, a0a)]
    Tn = kernels.compact(np.array(np.broadcast_to(Ta, (n,)), dtype=float, order='C'))
    if kernels.use_numba(backend):
        alpha, beta, gamma, cost = kernels.generate(*starts, Tn,
                                                     *(kernels.compact(e, False) for e in ends))
    else:
        full = [np.broadcast_to(a, (n, 3)) for a in (*starts, *ends)]
        alpha, beta, gamma = solve_coefficients(*full[:3], Tn[:, None], *full[3:])
        cost = None
    p0f, v0f, a0f = (np.broadcast_to(a, (n, 3)) for a in starts)
    return Primitives(p0f, v0f, a0f, Tn, alpha, beta, gamma, g, cost)
