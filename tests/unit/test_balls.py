"""Balls in the MuJoCo arena: quadratic drag, parking, throws, landing (P1 §9 ball model).

The MuJoCo flight is checked against two independent integrations of dp/dt = v,
dv/dt = g - k|v|v: the same semi-implicit Euler scheme written out in numpy (must agree to
round-off: proves the drag force is applied exactly once per step, with the right sign and
size) and scipy's adaptive RK45 (agrees to the first-order error of 800 Hz Euler steps)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fma_msgs_py.config import ConfigError, load_world
from fma_sim.core.balls import BallPhase, drag_acceleration, integrate_flight
from fma_sim.core.simulation import ArenaSimulation
from fma_sim.core.throws import Throw

ROOT = Path(__file__).resolve().parents[2]
CATCH = ROOT / 'config/worlds/catch.yaml'


@pytest.fixture
def sim() -> ArenaSimulation:
    return ArenaSimulation(load_world(CATCH), seed=0)


def fly(sim: ArenaSimulation, throw: Throw, steps: int):
    sim.balls.throw('ball1', throw)
    out = []
    for _ in range(steps):
        sim.step(1)
        out.append(sim.balls.truth('ball1').position)
        if sim.balls.phase('ball1') is not BallPhase.FLYING:
            break
    return np.array(out)


def test_drag_opposes_velocity_and_grows_with_its_square():
    v = np.array([[3.0, 0.0, 4.0], [0.0, -10.0, 0.0], [0.0, 0.0, 0.0]])
    a = drag_acceleration(v, 0.02)
    assert a.shape == (3, 3)
    np.testing.assert_allclose(a[0], -0.02 * 5.0 * v[0])
    np.testing.assert_allclose(a[1], [0.0, 2.0, 0.0])
    np.testing.assert_allclose(a[2], 0.0)


def test_catch_world_has_the_ball_and_the_net():
    world = load_world(CATCH)
    ball = world.ball('ball1')
    assert (ball.mass, ball.radius) == (0.03, 0.035)
    assert ball.drag_per_mass == pytest.approx(0.0367, abs=1e-4)
    # the documented default: 1/2 rho C_d A with rho 1.2 kg/m^3, C_d 0.47, r 35 mm
    assert ball.drag_coefficient == pytest.approx(0.5 * 1.2 * 0.47 * np.pi * 0.035 ** 2, rel=0.02)
    net = world.vehicle('cf1').model.net
    assert net.offset == 0.18                      # P1 §9
    with pytest.raises(ConfigError, match="unknown ball 'ball9'"):
        world.ball('ball9')


def test_mujoco_flight_matches_the_euler_scheme_and_the_ode(sim):
    throw = Throw(position=(3.0, 1.0, 1.2), velocity=(-4.0, -1.0, 5.0))
    k, dt, g = sim.world.ball('ball1').drag_per_mass, sim.dt, sim.world.gravity
    path = fly(sim, throw, 800)                   # 1 s, still in the air
    assert len(path) == 800
    # the semi-implicit Euler scheme of MuJoCo, by hand
    p, v = np.array(throw.position), np.array(throw.velocity)
    euler = []
    for _ in range(800):
        v = v + dt * (np.array([0.0, 0.0, -g]) - k * np.linalg.norm(v) * v)
        p = p + dt * v
        euler.append(p)
    np.testing.assert_allclose(path, np.array(euler), atol=1e-9)
    # the continuous model (RK45): Euler's position error grows like g t dt / 2
    flight = integrate_flight(throw.position, throw.velocity, k, g, t_max=1.0)
    t = dt * np.arange(1, 801)
    err = np.linalg.norm(path - flight.at(t), axis=1)
    assert np.all(err <= 0.5 * g * t * dt * 1.2 + 1e-4)
    # and the drag matters: without it the ball would be far off
    no_drag = integrate_flight(throw.position, throw.velocity, 0.0, g, t_max=1.0)
    assert np.linalg.norm(path[-1] - no_drag.at(1.0)) > 0.05


def test_ball_is_parked_out_of_play_until_thrown(sim):
    start = sim.balls.truth('ball1').position
    assert sim.balls.phase('ball1') is BallPhase.PARKED
    assert start[0] > sim.world.size[0] / 2                # outside the +x wall
    sim.step(400)
    np.testing.assert_allclose(sim.balls.truth('ball1').position, start)
    np.testing.assert_allclose(sim.balls.truth('ball1').velocity, 0.0)
    assert sim.balls.pop_events() == []


def test_ball_lands_on_the_floor_when_the_ode_says(sim):
    throw = Throw(position=(2.0, -2.0, 1.5), velocity=(1.0, 2.0, 3.0))
    path = fly(sim, throw, 3000)
    events = sim.balls.pop_events()
    assert [e.kind for e in events] == ['throw', 'ball_landed']
    landed = events[1]
    radius = sim.world.ball('ball1').radius
    flight = integrate_flight(throw.position, throw.velocity,
                              sim.world.ball('ball1').drag_per_mass, floor_z=radius)
    assert landed.time == pytest.approx(flight.duration, abs=0.01)
    assert sim.balls.phase('ball1') is BallPhase.LANDED
    assert path[-1][2] == pytest.approx(radius, abs=0.01)
    # it rests on the floor afterwards (contact, rolling friction) and is not caught later
    sim.step(2400)
    assert 0.9 * radius < sim.balls.truth('ball1').position[2] < radius + 0.005
    assert sim.balls.pop_events() == []


def test_ball_bounces_off_a_wall_net(sim):
    fly(sim, Throw(position=(4.0, 0.0, 2.0), velocity=(6.0, 0.0, 1.0)), 800)
    p = sim.balls.truth('ball1').position
    assert p[0] < sim.world.size[0] / 2             # stayed inside the arena


def test_a_thrown_ball_can_be_thrown_again_and_parked(sim):
    fly(sim, Throw(position=(1.0, 0.0, 1.0), velocity=(0.0, 0.0, 0.0)), 2000)
    assert sim.balls.phase('ball1') is BallPhase.LANDED
    fly(sim, Throw(position=(-1.0, 0.0, 2.0), velocity=(0.0, 0.0, 1.0)), 10)
    assert sim.balls.phase('ball1') is BallPhase.FLYING
    sim.balls.park('ball1')
    sim.step(10)
    assert sim.balls.phase('ball1') is BallPhase.PARKED
    assert sim.balls.truth('ball1').position[0] > 5.0


def test_unknown_ball_is_named(sim):
    with pytest.raises(ConfigError, match=r"unknown ball 'ball7' \(the arena has: ball1\)"):
        sim.balls.truth('ball7')


def _world(tmp_path: Path, balls_yaml: str) -> Path:
    (tmp_path / 'vehicles').mkdir(exist_ok=True)
    (tmp_path / 'vehicles' / 'hummingbird.yaml').write_text(
        (ROOT / 'config/vehicles/hummingbird.yaml').read_text())
    path = tmp_path / 'w.yaml'
    path.write_text('vehicles:\n  - {name: cf1, model: hummingbird}\n' + balls_yaml)
    return path


@pytest.mark.parametrize('balls, message', [
    ('balls:\n  - {name: ball1, mass: -0.1}\n', r'balls\[0\]\.mass: must be > 0, got -0\.1'),
    ('balls:\n  - {name: ball1, radus: 0.03}\n',
     r"balls\[0\]\.radus: unknown key \(did you mean 'radius'\?\)"),
    ('balls:\n  - {name: ball1}\n  - {name: ball1}\n', 'duplicate body names: ball1'),
    ('balls:\n  - {name: cf1}\n', 'duplicate body names: cf1'),
    ('balls:\n  - {name: Ball}\n', "'Ball' is not a valid name"),
    ('balls:\n  - {name: ball1, drag_coefficient: .nan}\n', 'must be finite'),
    ('balls: 3\n', 'balls: must be a non-empty list, got 3'),
])
def test_bad_ball_entries_are_refused_with_file_and_key(tmp_path, balls, message):
    path = _world(tmp_path, balls)
    with pytest.raises(ConfigError, match=message) as exc:
        load_world(path)
    assert str(path) in str(exc.value)


def test_world_without_balls_has_none_and_no_overhead(tmp_path):
    world = load_world(_world(tmp_path, 'balls: []\n'))
    sim = ArenaSimulation(world)
    assert world.balls == () and not sim.balls.active and sim.balls.names == []
