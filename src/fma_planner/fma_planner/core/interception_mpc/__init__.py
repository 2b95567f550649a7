"""Interception MPC of P2 (Mueller & D'Andrea, ECC 2013; thesis ch. 2).

Per-axis jerk inputs over a discretised horizon, conservative convex thrust/rate limits,
a partially specified end state; condensed QPs solved by PIQP (sparse interior point) with
quadprog (dense active set) as the reference solver.

    limits = InterceptionLimits.from_vehicle(f_min=5, f_max=20, omega_max=25)
    plan = plan_interception(start, end, n=50, limits=limits, backend=PiqpBackend())
"""
from .feasibility import Violations, plan_violations
from .formulation import condensed_axis, simulate, step_matrices, terminal_map
from .limits import GRAVITY, AxisLimits, InterceptionLimits
from .planner import (DEFAULT_DT, InterceptionPlan, horizon_steps, plan_interception,
                      plan_to_trajectory, target_end_state)
from .solvers import (BACKENDS, AxisSolution, PiqpBackend, QuadprogBackend, SolveStatus,
                      make_backend)

__all__ = ['AxisLimits', 'AxisSolution', 'BACKENDS', 'DEFAULT_DT', 'GRAVITY',
           'InterceptionLimits', 'InterceptionPlan', 'PiqpBackend', 'QuadprogBackend',
           'SolveStatus', 'Violations', 'condensed_axis', 'horizon_steps', 'make_backend',
           'plan_interception', 'plan_to_trajectory', 'plan_violations', 'simulate',
           'step_matrices', 'target_end_state', 'terminal_map']
