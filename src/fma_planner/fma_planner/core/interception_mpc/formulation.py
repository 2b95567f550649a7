"""The decoupled per-axis interception QP of P2 §3.1, condensed (2.22)-(2.29).

Per axis the state is z = (position, velocity, acceleration) and the input is the jerk,
held constant over each step of length dt (2.22)-(2.24). The states are eliminated
(condensing): every z[k] is affine in z[0] and the inputs, so only N variables remain.
Two equivalent condensed forms are built, both once per (N, dt, end mask) and shared by
every start/end state (only vectors change):

* **acceleration form** (sparse, banded): variables y = a[1..N]; jerk j[k] = (y[k]-y[k-1])/dt,
  so the cost sum j^2 (2.25) is tridiagonal, the acceleration limits (2.28) are plain bounds
  and the jerk limits (2.29) one band. Used by the interior-point backend.
* **jerk form** (dense): variables j[0..N-1]; cost j^T j (identity Hessian), the
  accelerations a = a0 + dt * cumsum(j) are a dense lower-triangular map. Used by the
  active-set reference backend.

The end constraint (2.26)/(2.27) keeps only the fixed components (partially specified end
state, P1 §2.2 / P2 §2): j[N] of (2.25) has no effect on the dynamics and is left out (it is
zero at the optimum). The limits (2.28)/(2.29) use the corrected signs of the notes' errata.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .limits import AxisLimits

END_NAMES = ('position', 'velocity', 'acceleration')


def step_matrices(dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Zero-order-hold triple integrator A_d, B_d (2.22)-(2.24)."""
    a = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt**3 / 6.0, dt * dt / 2.0, dt])
    return a, b


def power_matrix(m: int, dt: float) -> NDArray[np.float64]:
    """A_d^m in closed form (a triple integrator over m dt)."""
    t = m * dt
    return np.array([[1.0, t, t * t / 2.0], [0.0, 1.0, t], [0.0, 0.0, 1.0]])


def terminal_map(n: int, dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(Phi, Gamma) with z[N] = Phi z[0] + Gamma j[0..N-1]; Gamma column i = A^(N-1-i) B."""
    phi = power_matrix(n, dt)
    s = (n - 1 - np.arange(n)) * dt            # time left after step i
    gamma = np.vstack([dt**3 / 6.0 + s * dt * dt / 2.0 + s * s * dt / 2.0,
                       dt * dt / 2.0 + s * dt,
                       np.full(n, dt)])
    return phi, gamma


def simulate(z0: NDArray[np.float64], jerk: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
    """States z[0..N] (N+1, 3) of one axis under piecewise-constant jerk (2.22), exact."""
    a, b = step_matrices(dt)
    z = np.empty((len(jerk) + 1, 3))
    z[0] = z0
    for k, jk in enumerate(jerk):
        z[k + 1] = a @ z[k] + b * jk
    return z


@dataclass(frozen=True)
class CondensedAxis:
    """Matrices of one axis problem that depend only on (N, dt, which end components are fixed)."""

    n: int
    dt: float
    fixed: tuple[bool, bool, bool]              # end position, velocity, acceleration fixed
    phi: NDArray[np.float64]                    # (3, 3)
    gamma: NDArray[np.float64]                  # (3, N)
    # acceleration form
    hessian_acc: sp.csc_matrix                  # D^T D (cost scaled by dt^2 / 2)
    difference: sp.csc_matrix                   # D: (D y)[k] = y[k] - y[k-1], y[-1] = a0
    end_acc: sp.csc_matrix                      # fixed rows of Gamma D / dt
    # jerk form
    cumulative: NDArray[np.float64]             # (N, N) a[1..N] = a0 + cumulative @ j
    end_jerk: NDArray[np.float64]               # fixed rows of Gamma

    @property
    def rows(self) -> NDArray[np.int64]:
        return np.flatnonzero(self.fixed)


@lru_cache(maxsize=1024)
def condensed_axis(n: int, dt: float, fixed: tuple[bool, bool, bool]) -> CondensedAxis:
    """Build (and cache) the condensed matrices of one axis; n >= 1 steps of dt seconds."""
    if n < 1:
        raise ValueError(f'horizon needs at least one step, got N={n}')
    if not dt > 0.0:
        raise ValueError(f'step dt must be > 0, got {dt}')
    phi, gamma = terminal_map(n, dt)
    rows = np.flatnonzero(fixed)
    diff = sp.diags([np.ones(n), -np.ones(n - 1)], [0, -1], shape=(n, n), format='csc')
    hess = (diff.T @ diff).tocsc()
    end_acc = sp.csc_matrix(gamma[rows] @ diff.toarray() / dt) if len(rows) else sp.csc_matrix((0, n))
    end_acc.eliminate_zeros()
    cumulative = np.tril(np.full((n, n), dt))
    return CondensedAxis(n=n, dt=dt, fixed=tuple(bool(f) for f in fixed), phi=phi, gamma=gamma,
                         hessian_acc=hess, difference=diff, end_acc=end_acc,
                         cumulative=cumulative, end_jerk=gamma[rows].copy())


@dataclass(frozen=True)
class AxisVectors:
    """The start/end-state dependent vectors of one axis problem (acceleration form)."""

    c: NDArray[np.float64]          # linear cost
    b: NDArray[np.float64]          # end equality right-hand side
    h_l: NDArray[np.float64]        # jerk band lower bound (on D y)
    h_u: NDArray[np.float64]
    x_l: NDArray[np.float64]        # acceleration bounds
    x_u: NDArray[np.float64]


def end_residual(axis: CondensedAxis, z0: NDArray[np.float64], end: NDArray[np.float64]
                 ) -> NDArray[np.float64]:
    """Fixed end components minus the zero-input response: what Gamma j must reach."""
    return (np.asarray(end, dtype=float) - axis.phi @ z0)[axis.rows]


def acceleration_vectors(axis: CondensedAxis, z0: NDArray[np.float64],
                         end: NDArray[np.float64], limits: AxisLimits) -> AxisVectors:
    """Vectors of the acceleration form for start z0 and end state ``end`` (NaN where free)."""
    n, dt, a0 = axis.n, axis.dt, float(z0[2])
    c = np.zeros(n)
    c[0] = -a0
    b = end_residual(axis, z0, end) + axis.gamma[axis.rows, 0] * a0 / dt
    band = limits.jerk_max * dt
    h_l = np.full(n, -band)
    h_u = np.full(n, band)
    h_l[0] += a0
    h_u[0] += a0
    return AxisVectors(c=c, b=b, h_l=h_l, h_u=h_u, x_l=np.full(n, limits.acc_min),
                       x_u=np.full(n, limits.acc_max))


def jerk_from_acceleration(axis: CondensedAxis, a0: float, y: NDArray[np.float64]
                           ) -> NDArray[np.float64]:
    """Jerk inputs j[0..N-1] of an acceleration-form solution y = a[1..N]."""
    return np.diff(np.concatenate(([a0], y))) / axis.dt
