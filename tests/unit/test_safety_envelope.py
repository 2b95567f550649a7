"""The vehicle's safety envelope: box, speed, tilt and the P1 segment tests."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fma_msgs_py.records import Trajectory, TrajectoryPoint
from fma_planner.core.primitives import generate, to_trajectory
from fma_planner.core.safety_envelope import SafetyEnvelope

ENV = SafetyEnvelope()


@pytest.mark.parametrize('position', [(0, 0, -3), (50, 0, 1), (0, 4.6, 1), (0, 0, 9.8)])
def test_setpoints_outside_the_box_are_refused(position):
    assert 'outside the safety envelope' in ENV.check_setpoint(position)


@pytest.mark.parametrize('position', [(0, 0, 1), (4.4, -4.4, 0.0), (0, 0, 9.4)])
def test_setpoints_inside_are_accepted(position):
    assert ENV.check_setpoint(position) == ''


def _traj(points) -> Trajectory:
    return Trajectory(start=1.0, points=tuple(points))


def test_a_10_m_jump_in_20_ms_is_not_flyable():
    problem = ENV.check_trajectory(_traj([TrajectoryPoint(0.0, (0, 0, 1)),
                                          TrajectoryPoint(0.02, (3, 0, 1))]))
    assert 'not flyable' in problem and 'P1 input test' in problem
    assert 'outside' in ENV.check_trajectory(_traj([TrajectoryPoint(0.0, (0, 0, 1)),
                                                    TrajectoryPoint(0.02, (10, 0, 1))]))


def test_speed_and_tilt_limits():
    fast = _traj([TrajectoryPoint(0.0, (0, 0, 1), (20, 0, 0))])
    assert 'speed' in ENV.check_trajectory(fast)
    tilted = _traj([TrajectoryPoint(0.0, (0, 0, 1), (0, 0, 0), (40, 0, 0))])
    assert 'tilt' in ENV.check_trajectory(tilted)


def test_a_segment_leaving_the_box_between_samples_is_refused():
    # both samples inside, but the velocity at each sample swings the path over the wall
    traj = _traj([TrajectoryPoint(0.0, (4.3, 0, 1), (6, 0, 0)),
                  TrajectoryPoint(0.5, (4.3, 0, 1), (-6, 0, 0))])
    assert 'between its samples' in ENV.check_trajectory(traj)


def test_a_p1_primitive_sampled_by_the_project_is_accepted():
    P = generate(p0=(0, 0, 1), v0=(0, 0, 0), a0=(0, 0, 0), T=2.0, pos=(1, 0.5, 1.5),
                 vel=(0, 0, 0), acc=(0, 0, 0))
    traj = to_trajectory(P[0], start=3.0, rate_hz=50.0)
    assert ENV.check_trajectory(traj) == ''


def test_envelope_for_an_arena_and_bad_limits():
    env = SafetyEnvelope.for_arena((20, 10, 5), margin=1.0)
    assert env.lower[:2] == (-9.0, -4.0) and env.upper == (9.0, 4.0, 4.0)
    with pytest.raises(ValueError):
        SafetyEnvelope(lower=(0, 0, 0), upper=(0, 1, 1))
    with pytest.raises(ValueError):
        SafetyEnvelope(max_speed=math.nan)
    with pytest.raises(ValueError):
        SafetyEnvelope(max_tilt=np.radians(95))
