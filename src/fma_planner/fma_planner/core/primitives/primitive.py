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

:func:`~.generation.generate` is the batch entry point: it returns an immutable
:class:`Primitives` of N primitives (evaluation here; the input and position tests in
:mod:`.input_feasibility` and :mod:`.position_feasibility`); the single primitive is N = 1.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_planner.core.primitives.input_feasibility import input_feasibility
from fma_planner.core.primitives.position_feasibility import box_feasible, plane_feasible

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)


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
        return input_feasibility(self, f_min, f_max, w_max, dt_min, order=order,
                                 reasons=reasons, backend=backend)

    def plane_feasible(self, point: ArrayLike, normal: ArrayLike, where: ArrayLike | None = None,
                       backend: str | None = None) -> NDArray:
        """True where the position stays on the side of the plane that ``normal`` points to
        over [0, T] (P1 §4.2, exact); rows excluded by ``where`` are False."""
        return plane_feasible(self, point, normal, where=where, backend=backend)

    def box_feasible(self, lower: ArrayLike, upper: ArrayLike, where: ArrayLike | None = None,
                     backend: str | None = None) -> NDArray:
        """True where the position stays in the axis-aligned box [lower, upper] over [0, T]."""
        return box_feasible(self, lower, upper, where=where, backend=backend)
