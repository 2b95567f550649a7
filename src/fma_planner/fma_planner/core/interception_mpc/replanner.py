"""Shrinking-horizon MPC loop of P2 §4, without ROS.

Every controller period the planner solves again from the current state towards the
interception target. The horizon counts down to the target time: N = Round((t_f - now)/dt)
(P2 §3.1) and the plan's grid is aligned on t_f, so the plan starts at t_f - N dt (within
dt/2 of now). Start state: position and velocity from the state estimate (P2 §4: re-solve
from the estimate; ``start_source='plan'`` takes them from the previous plan instead, which
leaves the feedback to the tracking controller), acceleration from the previous plan (the
estimate carries none; the plan's is what the controller was told to fly), or zero
without one. When the solver finds no solution, or answers later than ``timeout``, the
previous plan stays in force (P2 §4). A new target (the catcher may move the catch time
between cycles) only replaces the end state: the plan being flown still gives the start
acceleration, as long as the new start lies inside it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.dataclass_params import param
from fma_msgs_py.records import InterceptionTarget, Trajectory

from .limits import InterceptionLimits
from .planner import (DEFAULT_DT, InterceptionPlan, plan_interception, plan_to_trajectory,
                      target_end_state)
from .solvers import AxisBackend, SolveStatus

START_SOURCES = ('estimate', 'plan')


@dataclass(frozen=True)
class ReplanConfig:
    limits: InterceptionLimits
    dt: float = param(DEFAULT_DT, 'discretisation step (s), P2: 0.02', minimum=1e-3, maximum=1.0)
    max_steps: int = param(200, 'longest horizon N (P2: 200)', minimum=1, maximum=2000)
    timeout: float = param(0.015, 'a solve slower than this (s) is discarded and the previous '
                           'plan kept', minimum=1e-4)
    start_source: str = param('estimate', "start position/velocity: 'estimate' (P2) or 'plan'")

    def __post_init__(self) -> None:
        if not self.dt > 0.0:
            raise ValueError(f'dt must be > 0, got {self.dt}')
        if self.max_steps < 1:
            raise ValueError(f'max_steps must be >= 1, got {self.max_steps}')
        if not self.timeout > 0.0:
            raise ValueError(f'timeout must be > 0, got {self.timeout}')
        if self.start_source not in START_SOURCES:
            raise ValueError(f'start_source {self.start_source!r} unknown '
                             f'(known: {", ".join(START_SOURCES)})')


@dataclass(frozen=True)
class ReplanResult:
    """What one tick did. ``trajectory`` is set only when a new plan should be published."""

    outcome: str                         # solved | infeasible | failed | timeout | done | idle | too_far
    steps: int = 0
    solve_time: float = math.nan
    cost: float = math.nan
    trajectory: Trajectory | None = None
    has_fallback: bool = False           # a previous plan of this target is in force
    message: str = ''


class Replanner:
    """Holds the target and the last solved plan; :meth:`step` is one MPC cycle."""

    def __init__(self, config: ReplanConfig, backend: AxisBackend) -> None:
        self.config = config
        self.backend = backend
        self.target: InterceptionTarget | None = None
        self.plan: InterceptionPlan | None = None
        self.plan_start = math.nan
        self.yaw = 0.0

    def warm_up(self, masks: tuple[tuple[bool, bool, bool], ...] = ((True, True, True),)
                ) -> float:
        """Set up the solver for every horizon 1..max_steps and end mask (a rest-to-rest
        problem each) so the first cycles of a catch pay no setup; returns wall seconds."""
        import time

        t0 = time.perf_counter()
        lim = self.config.limits.axes[0]
        for fixed in masks:
            end = np.where(fixed, 0.0, np.nan)
            for n in range(1, self.config.max_steps + 1):
                self.backend.solve(n, self.config.dt, np.zeros(3), end, lim)
        return time.perf_counter() - t0

    def set_target(self, target: InterceptionTarget, yaw: float = 0.0) -> None:
        """A new or updated target; ``yaw`` (held along the plans) is taken from the first."""
        if self.target is None and self.plan is None:
            self.yaw = yaw
        self.target = target

    def clear(self) -> None:
        self.target, self.plan, self.plan_start = None, None, math.nan

    def _previous_state(self, t: float) -> NDArray[np.float64] | None:
        """The plan in force at time t, or None when there is none or it has ended."""
        if self.plan is None or t - self.plan_start > self.plan.n * self.plan.dt:
            return None
        return self.plan.state_at(t - self.plan_start)

    def step(self, now: float, position: ArrayLike, velocity: ArrayLike) -> ReplanResult:
        """One cycle at sim time ``now`` with the estimated position/velocity (world, SI)."""
        cfg = self.config
        target = self.target
        has_plan = self._previous_state(now) is not None
        if target is None:
            return ReplanResult('idle')
        remaining = target.time - now
        n = int(round(remaining / cfg.dt))
        if n < 1:
            return ReplanResult('done', has_fallback=has_plan,
                                message=f'interception time {target.time:.3f} s reached')
        if n > cfg.max_steps:
            return ReplanResult('too_far', steps=n, has_fallback=has_plan,
                                message=f'target {remaining:.2f} s ahead needs N={n} > '
                                        f'max_steps={cfg.max_steps}')
        t0 = target.time - n * cfg.dt
        start = np.zeros((3, 3))
        previous = self._previous_state(t0)
        pos = np.asarray(position, dtype=float)
        vel = np.asarray(velocity, dtype=float)
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))):
            return ReplanResult('failed', steps=n, has_fallback=has_plan,
                                message='non-finite start state')
        if cfg.start_source == 'plan' and previous is not None:
            start[:] = previous
        else:
            if previous is not None:
                start[2] = previous[2]
            tau = t0 - now                       # |tau| <= dt / 2: move the estimate onto the grid
            start[0] = pos + vel * tau + start[2] * tau * tau / 2.0
            start[1] = vel + start[2] * tau
        plan = plan_interception(start, target_end_state(target), n, cfg.limits, self.backend,
                                 cfg.dt)
        elapsed = plan.solve_time
        if not plan.solved:
            return ReplanResult(plan.status.value, steps=n, solve_time=elapsed,
                                has_fallback=has_plan, message=plan.describe())
        if elapsed > cfg.timeout:
            return ReplanResult('timeout', steps=n, solve_time=elapsed, has_fallback=has_plan,
                                message=f'solved in {1e3 * elapsed:.1f} ms > timeout '
                                        f'{1e3 * cfg.timeout:.1f} ms: discarded')
        self.plan, self.plan_start = plan, t0
        return ReplanResult(SolveStatus.SOLVED.value, steps=n, solve_time=elapsed, cost=plan.cost,
                            trajectory=plan_to_trajectory(plan, t0, self.yaw), has_fallback=True,
                            message=plan.describe())
