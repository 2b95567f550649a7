"""Catch detection (P1 §9 net 0.18 m above the CoM along body z): the net region's geometry,
its velocity, the relative-speed limit, and catches in the MuJoCo arena."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fma_msgs_py.config import NetConfig, load_world
from fma_sim.core.balls import BallPhase
from fma_sim.core.catch_detection import (could_reach, inside_net, net_centre, net_contact,
                                          net_velocity)
from fma_sim.core.simulation import ArenaSimulation
from fma_sim.core.throws import Throw
from fma_sim.core.world_model import vehicle_body_height

ROOT = Path(__file__).resolve().parents[2]
NET = NetConfig(offset=0.18, radius=0.2, depth=0.1, catch_speed_limit=10.0)


def test_net_centre_is_offset_along_body_z_for_any_attitude():
    p = np.array([1.0, 2.0, 1.0])
    assert np.allclose(net_centre(p, np.eye(3), NET), [1.0, 2.0, 1.18])
    tilt = Rotation.from_euler('y', 90, degrees=True).as_matrix()   # body z -> world x
    assert np.allclose(net_centre(p, tilt, NET), [1.18, 2.0, 1.0])
    rot = Rotation.random(random_state=3).as_matrix()
    assert np.linalg.norm(net_centre(p, rot, NET) - p) == pytest.approx(0.18)


def test_net_region_is_a_cylinder_about_body_z():
    pts = np.array([[0.0, 0.0, 0.0], [0.19, 0.0, 0.0], [0.0, -0.21, 0.0], [0.14, 0.14, 0.04],
                    [0.0, 0.0, 0.051], [0.0, 0.0, -0.049], [0.15, 0.15, 0.0]])
    assert inside_net(pts, NET).tolist() == [True, True, False, True, False, True, False]


def test_net_velocity_includes_the_rotation_of_the_lever_arm():
    # rolling at p = 2 rad/s about body x moves a point 0.18 m up along body z towards -y
    v = net_velocity([0.5, 0.0, 0.0], np.eye(3), [2.0, 0.0, 0.0], NET)
    assert np.allclose(v, [0.5, -0.36, 0.0])
    w = np.array([0.3, -1.2, 0.7])
    rot = Rotation.random(random_state=5).as_matrix()
    expected = rot @ np.cross(w, [0, 0, 0.18])
    assert np.allclose(net_velocity([0, 0, 0], rot, w, NET), expected)


def test_contact_relative_speed_and_limit():
    rot = Rotation.from_euler('x', 30, degrees=True).as_matrix()
    p = np.array([0.0, 0.0, 1.0])
    centre = net_centre(p, rot, NET)
    c = net_contact(centre + rot @ [0.1, 0.0, 0.02], [0.0, 0.0, -6.0], p, rot, [0.0, 1.0, 0.0],
                    [0.0, 0.0, 0.0], NET)
    assert c.inside and np.allclose(c.local_position, [0.1, 0.0, 0.02])
    assert c.relative_speed == pytest.approx(np.hypot(6.0, 1.0))
    assert c.caught(NET)
    fast = net_contact(centre, [0.0, 0.0, -11.0], p, rot, [0, 0, 0], [0, 0, 0], NET)
    assert fast.inside and not fast.caught(NET)
    outside = net_contact(centre + rot @ [0.0, 0.0, 0.2], [0, 0, 0], p, rot, [0, 0, 0],
                          [0, 0, 0], NET)
    assert not outside.inside and not outside.caught(NET)
    assert could_reach(centre, p, NET) and not could_reach(p + [0.5, 0, 0], p, NET)


@pytest.fixture
def sim() -> ArenaSimulation:
    return ArenaSimulation(load_world(ROOT / 'config/worlds/catch.yaml'), seed=0)


def _net_height(sim: ArenaSimulation) -> float:
    model = sim.world.vehicle('cf1').model
    return vehicle_body_height(model) + model.net.offset


def test_dropped_ball_is_caught_by_the_net_of_a_landed_vehicle_and_rides_with_it(sim):
    sim.balls.throw('ball1', Throw(position=(0.05, 0.0, 1.0), velocity=(0.0, 0.0, 0.0)))
    for _ in range(800):
        sim.step(1)
        if sim.balls.phase('ball1') is BallPhase.CAUGHT:
            break
    throw, catch = sim.balls.pop_events()
    assert (catch.kind, catch.body, catch.ball) == ('catch', 'cf1', 'ball1')
    # caught on entering the top of the region, at the free-fall speed to there
    top = _net_height(sim) + 0.05
    fall = 1.0 - top
    assert float(catch.values['relative_speed']) == pytest.approx(np.sqrt(2 * 9.81 * fall),
                                                                   abs=0.05)
    assert float(catch.time) == pytest.approx(np.sqrt(2 * fall / 9.81), abs=0.005)
    assert sim.balls.caught_by('ball1') == 'cf1'
    # the ball moves with the vehicle: teleport the vehicle, the ball follows
    offset = sim.balls.truth('ball1').position - sim.truth('cf1').position
    sim.set_pose('cf1', [2.0, 1.0, 0.0], yaw=0.5)
    sim.step(5)
    new_offset = sim.balls.truth('ball1').position - sim.truth('cf1').position
    assert np.linalg.norm(new_offset) == pytest.approx(np.linalg.norm(offset), abs=1e-6)
    assert sim.balls.phase('ball1') is BallPhase.CAUGHT
    assert sim.balls.pop_events() == []          # no landing while it sits in the net


def test_too_fast_ball_is_not_caught_and_reported_once(sim):
    top = _net_height(sim) + 0.05
    sim.balls.throw('ball1', Throw(position=(0.0, 0.05, top + 0.3), velocity=(0.0, 0.0, -14.0)))
    kinds = []
    for _ in range(800):
        sim.step(1)
        kinds += [e.kind for e in sim.balls.pop_events()]
    assert 'catch' not in kinds
    assert kinds.count('net_too_fast') == 1
    assert sim.balls.phase('ball1') is not BallPhase.CAUGHT


def test_ball_passing_beside_the_net_is_not_caught(sim):
    h = _net_height(sim)
    sim.balls.throw('ball1', Throw(position=(0.3, -1.0, h), velocity=(0.0, 4.0, 1.0)))
    for _ in range(400):
        sim.step(1)
    kinds = [e.kind for e in sim.balls.pop_events()]
    assert 'catch' not in kinds and 'net_too_fast' not in kinds


def test_catch_pushes_the_vehicle_with_the_ball_momentum(sim):
    """A free-floating vehicle (motors off, gravity compensated by holding z) gets the
    ball's relative momentum times m_v / (m_v + m_b) as a push along the ball's path."""
    h = _net_height(sim)
    sim.set_pose('cf1', [0.0, 0.0, 2.0])
    z_net = 2.0 + h - vehicle_body_height(sim.world.vehicle('cf1').model)
    sim.balls.throw('ball1', Throw(position=(-0.5, 0.0, z_net), velocity=(5.0, 0.0, 0.0)))
    v_before = None
    for _ in range(200):
        state = sim.truth('cf1')
        sim.set_state('cf1', state.position * [1, 1, 0] + [0, 0, 2.0], state.quaternion,
                      velocity=state.velocity * [1, 1, 0], angular_velocity=(0, 0, 0))
        sim.step(1)
        if sim.balls.phase('ball1') is BallPhase.CAUGHT and v_before is None:
            v_before = sim.truth('cf1').velocity.copy()
    catch = [e for e in sim.balls.pop_events() if e.kind == 'catch'][0]
    m_b, m_v = sim.world.ball('ball1').mass, sim.world.vehicle('cf1').model.mass
    rel = float(catch.values['relative_speed'])
    dv = sim.truth('cf1').velocity[0] - v_before[0]
    assert dv == pytest.approx(m_b * rel / (m_b + m_v), rel=0.1)
