"""Interception MPC core (P2): constraints, end state, reference solver, infeasibility."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fma_msgs_py.records import InterceptionTarget
from fma_planner.core.interception_mpc import (AxisLimits, InterceptionLimits, PiqpBackend,
                                               QuadprogBackend, SolveStatus, condensed_axis,
                                               horizon_steps, make_backend, plan_interception,
                                               plan_to_trajectory, plan_violations, simulate,
                                               step_matrices, target_end_state, terminal_map)
from fma_planner.core.interception_mpc.problem_sets import (PAPER_AXIS_LIMITS, PAPER_HORIZONS,
                                                            completeness_grid,
                                                            primitive_box_feasible,
                                                            solve_time_ends, sweep)

PAPER = InterceptionLimits.symmetric(7.0, 70.0)
TOL = 1e-6


@pytest.fixture(scope='module')
def piqp() -> PiqpBackend:
    return PiqpBackend()


@pytest.fixture(scope='module')
def quadprog() -> QuadprogBackend:
    return QuadprogBackend()


def test_limits_from_vehicle_match_p2_numbers() -> None:
    lim = InterceptionLimits.from_vehicle(f_min=5.0, f_max=20.0, omega_max=25.0)
    x, _, z = lim.axes
    assert x.acc_max == pytest.approx(7.3105, abs=1e-4)                      # (2.33)
    assert x.jerk_max == pytest.approx(5.0 * 25.0 / math.sqrt(3.0))         # (2.17): 72.17
    assert z.acc_min == pytest.approx(5.0 - 9.81)                            # (2.14)
    assert 2 * x.acc_max**2 + (z.acc_max + 9.81) ** 2 == pytest.approx(400.0)  # (2.15)
    boxed = InterceptionLimits.from_vehicle(8.81, 20.0, 25.0, horizontal_acc=1.0)
    assert boxed.axes[2].acc_max + 9.81 == pytest.approx(math.sqrt(398.0))
    with pytest.raises(ValueError, match='f_min'):
        InterceptionLimits.from_vehicle(12.0, 20.0, 25.0)
    with pytest.raises(ValueError, match='acc_min'):
        AxisLimits(1.0, -1.0, 5.0)


def test_condensed_terminal_map_equals_stepping() -> None:
    dt, n = 0.02, 37
    a, b = step_matrices(dt)
    phi, gamma = terminal_map(n, dt)
    rng = np.random.default_rng(3)
    z0, jerk = rng.normal(size=3), rng.normal(size=n)
    z = z0.copy()
    for jk in jerk:
        z = a @ z + b * jk
    np.testing.assert_allclose(phi @ z0 + gamma @ jerk, z, atol=1e-12)
    np.testing.assert_allclose(simulate(z0, jerk, dt)[-1], z, atol=1e-12)
    ax = condensed_axis(n, dt, (True, True, True))
    y = z0[2] + ax.cumulative @ jerk                                # accelerations a[1..N]
    np.testing.assert_allclose(ax.end_acc @ y - ax.gamma[:, 0] * z0[2] / dt, gamma @ jerk,
                               atol=1e-9)


@pytest.mark.parametrize('name', ['piqp', 'quadprog'])
def test_fig_2_3_example_hits_every_limit(name: str) -> None:
    """Rest -> rest 1.25 m in 1 s: acceleration and jerk limits both active (Fig. 2.3)."""
    start = np.zeros((3, 3))
    end = np.zeros((3, 3))
    end[0, 0] = 1.25
    plan = plan_interception(start, end, 50, PAPER, make_backend(name))
    assert plan.solved
    v = plan_violations(plan, start, end, PAPER)
    assert v.worst() < TOL, v
    acc, jerk = plan.states[:, 2, 0], plan.jerk[:, 0]
    assert acc.max() == pytest.approx(7.0, abs=1e-4) and acc.min() == pytest.approx(-7.0, abs=1e-4)
    assert np.abs(jerk).max() == pytest.approx(70.0, abs=1e-3)
    assert np.abs(plan.jerk[:, 1:]).max() < 1e-6                     # other axes stay put


def test_subsample_of_paper_set_matches_reference_solver(piqp, quadprog) -> None:
    """CI-sized subsample of the P2 §3.2 set: same verdicts, same optimum, constraints hold."""
    rng = np.random.default_rng(11)
    horizons = np.repeat(np.array(PAPER_HORIZONS[::10]), 15)
    ends = solve_time_ends(rng, len(horizons))
    solved = 0
    for n, e in zip(horizons, ends):
        a = piqp.solve(int(n), 0.02, np.zeros(3), e, PAPER_AXIS_LIMITS)
        b = quadprog.solve(int(n), 0.02, np.zeros(3), e, PAPER_AXIS_LIMITS)
        assert a.solved == b.solved, (n, e, a.status, b.status)
        if not a.solved:
            continue
        solved += 1
        ca, cb = float(a.jerk @ a.jerk), float(b.jerk @ b.jerk)
        assert ca == pytest.approx(cb, rel=1e-6, abs=1e-6)
        assert np.abs(a.jerk - b.jerk).max() < 1e-2 * PAPER_AXIS_LIMITS.jerk_max
        for sol in (a, b):
            z = simulate(np.zeros(3), sol.jerk, 0.02)
            assert np.abs(z[-1] - e).max() < TOL
            assert np.abs(z[1:, 2]).max() <= 7.0 + TOL
            assert np.abs(sol.jerk).max() <= 70.0 + TOL
    assert 0.4 * len(ends) < solved < len(ends)       # both feasible and infeasible ones


def test_infeasible_targets_are_reported(piqp, quadprog) -> None:
    start = np.zeros((3, 3))
    far = np.zeros((3, 3))
    far[0, 0] = 3.0                                   # 3 m in 0.2 s
    for backend in (piqp, quadprog):
        plan = plan_interception(start, far, 10, PAPER, backend)
        assert plan.status is SolveStatus.INFEASIBLE
        assert plan.failed_axes() == [0] and 'x: infeasible' in plan.describe()
        assert not plan.solved and math.isnan(plan.cost)
        with pytest.raises(ValueError):
            plan_to_trajectory(plan, 0.0)
    steep = np.full((3, 3), np.nan)
    steep[2, 1] = 8.0                                 # end acceleration outside the box
    assert plan_interception(start, steep, 100, PAPER, piqp).status is SolveStatus.INFEASIBLE
    assert plan_interception(start, steep, 100, PAPER, quadprog).status is SolveStatus.INFEASIBLE


def test_partial_end_state_leaves_free_components_free(piqp, quadprog) -> None:
    """Mixed end masks (position + acceleration fixed, velocity free on x; ...) in 3-D."""
    lim = InterceptionLimits.from_vehicle(5.0, 20.0, 25.0)
    start = np.array([[0.2, -0.1, 1.0], [0.3, 0.0, -0.2], [0.5, -0.4, 0.1]])
    end = np.array([[1.5, 0.5, 1.4], [np.nan, 0.0, np.nan], [0.0, np.nan, 0.0]])
    a = plan_interception(start, end, 60, lim, piqp)
    b = plan_interception(start, end, 60, lim, quadprog)
    assert a.solved and b.solved
    assert plan_violations(a, start, end, lim).worst() < TOL
    assert a.cost == pytest.approx(b.cost, rel=1e-6)
    full = np.nan_to_num(end) + np.where(np.isnan(end), a.states[-1], 0.0)
    fixed_all = plan_interception(start, full, 60, lim, piqp)
    assert fixed_all.cost == pytest.approx(a.cost, rel=1e-5)   # the free optimum is kept
    more = full.copy()
    more[1, 0] += 0.5                                  # fixing x velocity elsewhere costs more
    assert plan_interception(start, more, 60, lim, piqp).cost > a.cost
    free = np.full((3, 3), np.nan)                     # nothing fixed: stay on the start jerk 0
    assert plan_interception(np.zeros((3, 3)), free, 20, lim, piqp).cost == pytest.approx(0.0)


def test_plan_from_target_record_and_trajectory(piqp) -> None:
    target = InterceptionTarget(stamp=1.0, time=2.0, position=(1.0, 0.0, 1.5),
                                velocity=(1.0, math.nan, 0.0))
    end = target_end_state(target)
    assert np.isnan(end[1, 1]) and np.isnan(end[2]).all()
    n = horizon_steps(target.time - target.stamp)
    start = np.zeros((3, 3))
    start[0, 2] = 1.5
    plan = plan_interception(start, end, n, PAPER, piqp)
    assert n == 50 and plan.solved
    traj = plan_to_trajectory(plan, start_time=1.0, yaw=0.3)
    assert len(traj.points) == 51 and traj.points[-1].time == pytest.approx(1.0)
    np.testing.assert_allclose(traj.points[-1].position, [1.0, traj.points[-1].position[1], 1.5],
                               atol=1e-6)
    # state_at is continuous across knots and matches them
    k = 17
    np.testing.assert_allclose(plan.state_at(k * 0.02), plan.states[k], atol=1e-9)
    np.testing.assert_allclose(plan.state_at(k * 0.02 - 1e-9), plan.states[k], atol=1e-6)
    assert len(plan_to_trajectory(plan, 1.0, skip_first=True).points) == 50


def test_bad_input_is_refused_with_a_reason(piqp) -> None:
    start = np.zeros((3, 3))
    start[1, 0] = np.nan
    with pytest.raises(ValueError, match='start state'):
        plan_interception(start, np.zeros((3, 3)), 10, PAPER, piqp)
    with pytest.raises(ValueError, match='at least one step'):
        plan_interception(np.zeros((3, 3)), np.zeros((3, 3)), 0, PAPER, piqp)
    with pytest.raises(ValueError, match='3x3'):
        plan_interception(np.zeros(3), np.zeros((3, 3)), 10, PAPER, piqp)
    with pytest.raises(ValueError, match='known: piqp, quadprog'):
        make_backend('forces')


def test_completeness_subset_finds_every_feasible_end_state(piqp, quadprog) -> None:
    """P2 §3.3 on a 20 x 20 grid: PIQP finds every end state quadprog proves feasible, and
    the P1 primitive (same limits, continuous time) reaches only a subset of them."""
    grid = completeness_grid(20)
    n = np.full(len(grid), 50)
    ref = sweep(quadprog, n, grid)
    got = sweep(piqp, n, grid)
    assert 0.3 * len(grid) < ref.solved.sum() < 0.8 * len(grid)
    np.testing.assert_array_equal(got.solved, ref.solved)
    prim = primitive_box_feasible(grid, 1.0)
    assert not np.any(prim & ~ref.solved)        # the primitive is one feasible solution
    assert prim.sum() < ref.solved.sum()


def test_p2_hard_flight_initial_plan_is_feasible(piqp, quadprog) -> None:
    """P2 §4 'hard' flight: rest -> x (3, -3, 2) m, v (5, 0, 0) m/s, a (0, 4.9, 0) m/s^2 in
    1.5 s with the FMA limits (f 5..20 m/s^2, 25 rad/s): the first plan exists."""
    lim = InterceptionLimits.from_vehicle(5.0, 20.0, 25.0)
    start = np.zeros((3, 3))
    end = np.array([[3.0, -3.0, 2.0], [5.0, 0.0, 0.0], [0.0, 4.9, 0.0]])
    a = plan_interception(start, end, horizon_steps(1.5), lim, piqp)
    b = plan_interception(start, end, horizon_steps(1.5), lim, quadprog)
    assert a.solved and b.solved
    assert plan_violations(a, start, end, lim).worst() < TOL
    assert a.cost == pytest.approx(b.cost, rel=1e-6)
    # the same flight in 0.5 s is out of reach
    assert plan_interception(start, end, horizon_steps(0.5), lim, piqp).status is SolveStatus.INFEASIBLE
