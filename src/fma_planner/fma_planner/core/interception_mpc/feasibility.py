"""Independent checks of a plan against the P2 constraints (2.22)-(2.29) and the end state.

The solvers return jerk inputs; these checks re-simulate the dynamics and measure every
violation, so a test can assert the solution holds "to solver tolerance".
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .formulation import simulate
from .limits import InterceptionLimits
from .planner import InterceptionPlan


@dataclass(frozen=True)
class Violations:
    """Largest violation of each constraint group (0 = satisfied); units of the quantity."""

    acceleration: float     # m/s^2 beyond the box (2.28), stages 1..N
    jerk: float             # m/s^3 beyond |j| <= j_max (2.29)
    end_position: float     # m, fixed components only (2.27)
    end_velocity: float     # m/s
    end_acceleration: float  # m/s^2
    dynamics: float         # state mismatch between the plan and a re-simulation

    def worst(self) -> float:
        return max(self.acceleration, self.jerk, self.end_position, self.end_velocity,
                   self.end_acceleration, self.dynamics)


def plan_violations(plan: InterceptionPlan, start: ArrayLike, end: ArrayLike,
                    limits: InterceptionLimits) -> Violations:
    """Measure every constraint of a solved plan (start/end as for ``plan_interception``)."""
    if not plan.solved:
        raise ValueError('plan has no solution to check')
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    lo, hi = limits.acc_bounds()
    jmax = np.array([a.jerk_max for a in limits.axes])
    sim = np.stack([simulate(start[:, k], plan.jerk[:, k], plan.dt) for k in range(3)], axis=2)
    acc = sim[1:, 2, :]
    acc_v = float(np.max(np.maximum(acc - hi, lo - acc).clip(min=0.0)))
    jerk_v = float(np.max((np.abs(plan.jerk) - jmax).clip(min=0.0)))
    err = np.where(np.isnan(end), 0.0, sim[-1] - np.nan_to_num(end))
    return Violations(acceleration=acc_v, jerk=jerk_v,
                      end_position=float(np.max(np.abs(err[0]))),
                      end_velocity=float(np.max(np.abs(err[1]))),
                      end_acceleration=float(np.max(np.abs(err[2]))),
                      dynamics=float(np.max(np.abs(sim - plan.states))))
