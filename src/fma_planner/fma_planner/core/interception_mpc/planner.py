"""Three decoupled axis problems -> one interception plan (P2 §3.1, §4).

The cost (2.18)/(2.25) and the conservative limits (2.12)-(2.17) separate by axis, so the
3-D plan is three independent 1-D solves. The plan is "solved" only when all three are.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.records import InterceptionTarget, Trajectory, TrajectoryPoint

from .formulation import simulate
from .limits import InterceptionLimits
from .solvers import AxisBackend, AxisSolution, SolveStatus

DEFAULT_DT = 0.02          # P2: 50 Hz, the controller period


@dataclass(frozen=True)
class InterceptionPlan:
    """Result of one planning call; states are only present when ``status`` is SOLVED."""

    status: SolveStatus
    n: int
    dt: float
    axes: tuple[AxisSolution, ...]
    states: NDArray[np.float64]        # (N+1, 3 quantities p/v/a, 3 axes); empty if unsolved
    jerk: NDArray[np.float64]          # (N, 3)

    @property
    def solved(self) -> bool:
        return self.status is SolveStatus.SOLVED

    @property
    def solve_time(self) -> float:
        """Wall seconds of the three axis solves, one after the other."""
        return float(sum(a.solve_time for a in self.axes))

    @property
    def cost(self) -> float:
        """J = sum_k sum_axes j[k]^2 (2.25) (the j[N] term is zero)."""
        return float(np.sum(self.jerk**2)) if self.solved else math.nan

    @property
    def times(self) -> NDArray[np.float64]:
        return np.arange(self.n + 1) * self.dt

    def failed_axes(self) -> list[int]:
        return [i for i, a in enumerate(self.axes) if not a.solved]

    def describe(self) -> str:
        if self.solved:
            return f'solved N={self.n} in {1e3 * self.solve_time:.2f} ms'
        bad = ', '.join(f'{"xyz"[i]}: {self.axes[i].status.value}' for i in self.failed_axes())
        return f'no solution for N={self.n} ({bad})'

    def state_at(self, t: float) -> NDArray[np.float64]:
        """(3 quantities, 3 axes) at t seconds after the plan start (exact under ZOH jerk,
        clamped to [0, N dt])."""
        if not self.solved:
            raise ValueError('the plan has no solution')
        t = min(max(t, 0.0), self.n * self.dt)
        k = min(int(t / self.dt), self.n - 1)
        tau = t - k * self.dt
        p, v, a = self.states[k]
        j = self.jerk[k]
        return np.array([p + v * tau + a * tau**2 / 2 + j * tau**3 / 6,
                         v + a * tau + j * tau**2 / 2, a + j * tau])


def horizon_steps(duration: float, dt: float = DEFAULT_DT) -> int:
    """N = Round(T / dt) (P2 §3.1)."""
    return int(round(duration / dt))


def target_end_state(target: InterceptionTarget) -> NDArray[np.float64]:
    """(3 quantities, 3 axes) end state, NaN = free."""
    return np.array([target.position, target.velocity, target.acceleration], dtype=float)


def plan_interception(start: ArrayLike, end: ArrayLike, n: int, limits: InterceptionLimits,
                      backend: AxisBackend, dt: float = DEFAULT_DT) -> InterceptionPlan:
    """Solve the three axis problems from ``start`` to ``end`` in ``n`` steps of ``dt``.

    ``start``: (3, 3) rows position, velocity, acceleration; columns x, y, z. ``end``: the
    same shape with NaN for free components.
    """
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    if start.shape != (3, 3) or end.shape != (3, 3):
        raise ValueError(f'start and end must be 3x3 (p, v, a rows), got {start.shape}, {end.shape}')
    if not np.all(np.isfinite(start)):
        raise ValueError(f'start state has non-finite entries: {start.tolist()}')
    if np.any(np.isinf(end)):
        raise ValueError(f'end state has infinite entries: {end.tolist()}')
    if n < 1:
        raise ValueError(f'horizon must have at least one step, got N={n}')
    sols = tuple(backend.solve(n, dt, start[:, k], end[:, k], limits.axes[k]) for k in range(3))
    statuses = [s.status for s in sols]
    if all(s is SolveStatus.SOLVED for s in statuses):
        jerk = np.column_stack([s.jerk for s in sols])
        states = np.stack([simulate(start[:, k], jerk[:, k], dt) for k in range(3)], axis=2)
        return InterceptionPlan(SolveStatus.SOLVED, n, dt, sols, states, jerk)
    status = (SolveStatus.INFEASIBLE if SolveStatus.INFEASIBLE in statuses else SolveStatus.FAILED)
    return InterceptionPlan(status, n, dt, sols, np.empty((0, 3, 3)), np.empty((0, 3)))


def plan_to_trajectory(plan: InterceptionPlan, start_time: float, yaw: float = 0.0,
                       skip_first: bool = False) -> Trajectory:
    """The plan's knots (every dt) as a :class:`Trajectory` starting at ``start_time``."""
    if not plan.solved:
        raise ValueError('cannot convert an unsolved plan to a trajectory')
    first = 1 if skip_first and plan.n > 1 else 0
    points = tuple(TrajectoryPoint(time=float(k * plan.dt),
                                   position=tuple(float(x) for x in plan.states[k, 0]),
                                   velocity=tuple(float(x) for x in plan.states[k, 1]),
                                   acceleration=tuple(float(x) for x in plan.states[k, 2]),
                                   yaw=yaw)
                   for k in range(first, plan.n + 1))
    return Trajectory(start=start_time, points=points)
