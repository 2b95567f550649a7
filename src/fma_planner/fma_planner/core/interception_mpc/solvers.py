"""QP backends for one condensed axis problem (P2 §3.1; FORCES is not available in Python).

* ``piqp``: PIQP's sparse proximal interior-point solver on the banded acceleration form.
  One solver object per (N, dt, end mask) is set up once; later solves only update the
  vectors (start state, end state, limits). This is the MPC's solver.
* ``quadprog``: the Goldfarb-Idnani dual active-set method on the dense jerk form
  (identity Hessian, so no factorisation). Exact to rounding, reports inconsistent
  constraints reliably: the reference / ground-truth solver.

Both report a :class:`SolveStatus`; ``INFEASIBLE`` means the solver proved the decoupled
conservative problem has no solution, ``FAILED`` that it stopped without an answer
(iteration limit, numerical trouble) - the MPC treats both as "no solution" (P2 §3.1).
"""
from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from .formulation import (CondensedAxis, acceleration_vectors, condensed_axis, end_residual,
                          jerk_from_acceleration)
from .limits import AxisLimits


class SolveStatus(enum.Enum):
    SOLVED = 'solved'
    INFEASIBLE = 'infeasible'
    FAILED = 'failed'


@dataclass(frozen=True)
class AxisSolution:
    """Result of one axis problem: jerk j[0..N-1] (empty unless solved), status, timing."""

    status: SolveStatus
    jerk: NDArray[np.float64]
    solve_time: float                   # wall seconds in the backend call, vectors included
    iterations: int = 0
    detail: str = ''

    @property
    def solved(self) -> bool:
        return self.status is SolveStatus.SOLVED


class AxisBackend(Protocol):
    name: str

    def solve(self, n: int, dt: float, z0: NDArray[np.float64], end: NDArray[np.float64],
              limits: AxisLimits) -> AxisSolution: ...


def obviously_infeasible(z0: NDArray[np.float64], end: NDArray[np.float64],
                         limits: AxisLimits) -> str:
    """A reason when a fixed end acceleration lies outside the box (2.28), else ''.

    Interior-point methods can spend their whole iteration budget on such a problem instead
    of proving it infeasible, so it is decided before any solver runs.
    """
    a_f = float(end[2])
    if not np.isnan(a_f) and not limits.acc_min <= a_f <= limits.acc_max:
        return (f'end acceleration {a_f:.3f} m/s^2 outside [{limits.acc_min:.3f}, '
                f'{limits.acc_max:.3f}]')
    return ''


def _fixed_mask(end: NDArray[np.float64]) -> tuple[bool, bool, bool]:
    m = ~np.isnan(np.asarray(end, dtype=float))
    return (bool(m[0]), bool(m[1]), bool(m[2]))


@dataclass
class PiqpBackend:
    """PIQP sparse interior point on the acceleration form, set up once per problem shape.

    With ``fallback`` a PIQP run that ends without a verdict (iteration limit, numerics) is
    decided by the quadprog reference backend instead (the time is counted in the result).
    """

    fallback: bool = True
    eps_abs: float = 1e-8
    eps_rel: float = 1e-9
    max_iter: int = 100
    name: str = 'piqp'
    _solvers: dict[tuple[int, float, tuple[bool, bool, bool]], object] = field(
        default_factory=dict, repr=False)
    _reference: object = field(default_factory=lambda: QuadprogBackend(), repr=False)

    def _settings(self, solver: object) -> None:
        s = solver.settings                     # type: ignore[attr-defined]
        s.eps_abs = self.eps_abs
        s.eps_rel = self.eps_rel
        s.max_iter = self.max_iter
        s.verbose = False

    def solve(self, n: int, dt: float, z0: NDArray[np.float64], end: NDArray[np.float64],
              limits: AxisLimits) -> AxisSolution:
        import piqp

        t0 = time.perf_counter()
        reason = obviously_infeasible(z0, end, limits)
        if reason:
            return AxisSolution(SolveStatus.INFEASIBLE, np.empty(0), time.perf_counter() - t0,
                                0, reason)
        fixed = _fixed_mask(end)
        axis = condensed_axis(n, dt, fixed)
        vec = acceleration_vectors(axis, z0, end, limits)
        key = (n, dt, fixed)
        solver = self._solvers.get(key)
        if solver is None:
            solver = piqp.SparseSolver()
            self._settings(solver)
            solver.setup(axis.hessian_acc, vec.c, axis.end_acc if len(vec.b) else None,
                         vec.b if len(vec.b) else None, axis.difference, vec.h_l, vec.h_u,
                         vec.x_l, vec.x_u)
            self._solvers[key] = solver
        else:
            solver.update(c=vec.c, b=vec.b if len(vec.b) else None, h_l=vec.h_l, h_u=vec.h_u,
                          x_l=vec.x_l, x_u=vec.x_u)
        status = solver.solve()
        iters = int(solver.result.info.iter)
        if status == piqp.PIQP_SOLVED:
            jerk = jerk_from_acceleration(axis, float(z0[2]), np.array(solver.result.x))
            return AxisSolution(SolveStatus.SOLVED, jerk, time.perf_counter() - t0, iters)
        if status == piqp.PIQP_PRIMAL_INFEASIBLE:
            return AxisSolution(SolveStatus.INFEASIBLE, np.empty(0), time.perf_counter() - t0,
                                iters, str(status))
        if self.fallback:
            ref = self._reference.solve(  # type: ignore[attr-defined]
                n, dt, z0, end, limits)
            return AxisSolution(ref.status, ref.jerk, time.perf_counter() - t0, iters,
                                f'piqp: {status}; quadprog: {ref.status.value} {ref.detail}'.strip())
        return AxisSolution(SolveStatus.FAILED, np.empty(0), time.perf_counter() - t0, iters,
                            str(status))


@dataclass
class QuadprogBackend:
    """Goldfarb-Idnani active set (quadprog) on the dense jerk form: the reference solver."""

    name: str = 'quadprog'
    _constraints: dict[tuple[int, float, tuple[bool, bool, bool]], NDArray[np.float64]] = field(
        default_factory=dict, repr=False)

    def _matrix(self, axis: CondensedAxis) -> NDArray[np.float64]:
        key = (axis.n, axis.dt, axis.fixed)
        c = self._constraints.get(key)
        if c is None:
            eye = np.eye(axis.n)
            c = np.ascontiguousarray(np.vstack([axis.end_jerk, axis.cumulative, -axis.cumulative,
                                                eye, -eye]).T)
            self._constraints[key] = c
        return c

    def solve(self, n: int, dt: float, z0: NDArray[np.float64], end: NDArray[np.float64],
              limits: AxisLimits) -> AxisSolution:
        import quadprog

        t0 = time.perf_counter()
        reason = obviously_infeasible(z0, end, limits)
        if reason:
            return AxisSolution(SolveStatus.INFEASIBLE, np.empty(0), time.perf_counter() - t0,
                                0, reason)
        axis = condensed_axis(n, dt, _fixed_mask(end))
        cmat = self._matrix(axis)
        a0 = float(z0[2])
        jm = np.full(n, -limits.jerk_max)
        rhs = np.concatenate([end_residual(axis, z0, end), np.full(n, limits.acc_min - a0),
                              np.full(n, a0 - limits.acc_max), jm, jm])
        try:
            x, _, _, (iters, _), _, _ = quadprog.solve_qp(
                np.eye(n), np.zeros(n), cmat, rhs, meq=len(axis.rows))
        except ValueError as exc:
            kind = (SolveStatus.INFEASIBLE if 'inconsistent' in str(exc) else SolveStatus.FAILED)
            return AxisSolution(kind, np.empty(0), time.perf_counter() - t0, 0, str(exc))
        return AxisSolution(SolveStatus.SOLVED, np.asarray(x), time.perf_counter() - t0,
                            int(iters))


BACKENDS = {'piqp': PiqpBackend, 'quadprog': QuadprogBackend}


def make_backend(name: str) -> AxisBackend:
    """A backend by name (``piqp`` or ``quadprog``); unknown names list the known ones."""
    try:
        return BACKENDS[name]()
    except KeyError:
        raise ValueError(f'unknown QP backend {name!r} (known: {", ".join(BACKENDS)})') from None
