"""The shrinking-horizon MPC loop (P2 §4) without ROS: replans, keeps the previous plan."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fma_msgs_py.records import InterceptionTarget
from fma_planner.core.interception_mpc import InterceptionLimits, PiqpBackend
from fma_planner.core.interception_mpc.replanner import ReplanConfig, Replanner

LIMITS = InterceptionLimits.from_vehicle(5.0, 20.0, 25.0)
# No wall-clock deadline in the unit tests: a busy machine must not turn a correct solve into a
# discarded one. The 15 ms budget is measured in bench/mpc.py; the deadline logic is tested with
# the solve times injected (TimedBackend), never with the machine's own clock.
NO_DEADLINE = math.inf


class TimedBackend(PiqpBackend):
    """The real solver, reporting ``seconds`` per axis as its solve time (the injected clock)."""

    def __init__(self, seconds: float) -> None:
        super().__init__()
        self.seconds = seconds

    def solve(self, *args, **kwargs):
        return dataclasses.replace(super().solve(*args, **kwargs), solve_time=self.seconds)


def _target(t_f: float, pos=(1.0, 0.0, 1.0)) -> InterceptionTarget:
    return InterceptionTarget(stamp=0.0, time=t_f, position=pos, velocity=(0.0, 0.0, 0.0),
                              acceleration=(0.0, 0.0, 0.0))


def test_ideal_tracking_reaches_the_target_with_a_shrinking_horizon() -> None:
    r = Replanner(ReplanConfig(LIMITS, timeout=NO_DEADLINE), PiqpBackend())
    assert r.step(0.0, np.zeros(3), np.zeros(3)).outcome == 'idle'
    r.set_target(_target(1.5), yaw=0.4)
    p, v = np.array([0.0, 0.0, 1.0]), np.zeros(3)
    steps, prev_acc = [], None
    for k in range(80):
        res = r.step(0.02 * k + 0.003, p, v)            # off-grid clock: grid stays on t_f
        if res.outcome == 'done':
            break
        if res.steps <= 2:       # 3 end equalities, <= 2 inputs: only the exact state reaches
            assert res.outcome == 'solved' or (res.outcome == 'infeasible' and res.has_fallback)
            s = r.plan.state_at(0.02 * (k + 1) + 0.003 - r.plan_start)
            p, v = s[0], s[1]
            continue
        assert res.outcome == 'solved', res.message
        steps.append(res.steps)
        tr = res.trajectory
        assert tr.start + tr.points[-1].time == pytest.approx(1.5)
        assert tr.points[0].yaw == 0.4
        if prev_acc is not None:                         # start acceleration = previous plan's
            np.testing.assert_allclose(tr.points[0].acceleration, prev_acc, atol=1e-6)
        s = r.plan.state_at(0.02 * (k + 1) + 0.003 - r.plan_start)
        prev_acc = r.plan.state_at(0.02 * (k + 1) - r.plan_start + 0.0)[2]
        p, v = s[0], s[1]
    assert steps == list(range(75, 2, -1))
    np.testing.assert_allclose(p, [1.0, 0.0, 1.0], atol=1e-3)


def test_previous_plan_kept_when_infeasible_or_late() -> None:
    r = Replanner(ReplanConfig(LIMITS, timeout=NO_DEADLINE), PiqpBackend())
    r.set_target(_target(2.0))
    first = r.step(0.0, np.array([0.0, 0.0, 1.0]), np.zeros(3))
    assert first.outcome == 'solved' and first.trajectory is not None
    # a disturbance 2 m away with 0.5 s left: no solution, the plan in force stays
    bad = r.step(1.5, np.array([3.0, 0.0, 1.0]), np.zeros(3))
    assert bad.outcome == 'infeasible' and bad.trajectory is None and bad.has_fallback
    assert r.plan is not None and r.plan.n == 100                  # still the first plan
    # the default 15 ms deadline: 3 axes x 6 ms = 18 ms is late and discarded, 3 x 4 ms is not
    late = Replanner(ReplanConfig(LIMITS), TimedBackend(0.006))
    late.set_target(_target(2.0))
    res = late.step(0.0, np.array([0.0, 0.0, 1.0]), np.zeros(3))
    assert res.outcome == 'timeout' and res.trajectory is None and not res.has_fallback
    assert res.message == 'solved in 18.0 ms > timeout 15.0 ms: discarded'
    on_time = Replanner(ReplanConfig(LIMITS), TimedBackend(0.004))
    on_time.set_target(_target(2.0))
    res = on_time.step(0.0, np.array([0.0, 0.0, 1.0]), np.zeros(3))
    assert res.outcome == 'solved' and res.solve_time == pytest.approx(0.012)


def test_edges_and_bad_input() -> None:
    r = Replanner(ReplanConfig(LIMITS, max_steps=100, timeout=NO_DEADLINE), PiqpBackend())
    r.set_target(_target(5.0))
    far = r.step(0.0, np.zeros(3), np.zeros(3))
    assert far.outcome == 'too_far' and far.steps == 250 and 'max_steps=100' in far.message
    nan = r.step(3.5, np.array([math.nan, 0.0, 1.0]), np.zeros(3))
    assert nan.outcome == 'failed' and 'non-finite' in nan.message
    assert r.step(4.995, np.zeros(3), np.zeros(3)).outcome == 'done'
    with pytest.raises(ValueError, match="start_source 'mocap'"):
        ReplanConfig(LIMITS, start_source='mocap')
    with pytest.raises(ValueError, match='timeout'):
        ReplanConfig(LIMITS, timeout=0.0)


def test_start_from_plan_ignores_the_estimate() -> None:
    r = Replanner(ReplanConfig(LIMITS, start_source='plan', timeout=NO_DEADLINE), PiqpBackend())
    r.set_target(_target(1.0))
    r.step(0.0, np.array([0.0, 0.0, 1.0]), np.zeros(3))
    res = r.step(0.2, np.array([0.3, 0.3, 1.3]), np.ones(3))     # estimate off the plan
    assert res.outcome == 'solved'
    first = res.trajectory.points[0]
    assert abs(first.position[1]) < 1e-9 and abs(first.velocity[2]) < 1e-9
    assert r.warm_up() > 0.0
