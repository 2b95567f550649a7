"""The thrower's default throw distribution (fma_sim/core/throws.py) and explicit throws."""
from __future__ import annotations

import numpy as np
import pytest

from fma_sim.core.balls import integrate_flight
from fma_sim.core.throws import ThrowDistribution, aim, explicit_throw, plan_throw

K = 1.1e-3 / 0.03          # drag per mass of the catch world's ball (1/m)
HOVER = np.array([0.0, 0.0, 1.0])


def draws(n: int, vehicle=HOVER, dist: ThrowDistribution | None = None):
    dist = dist or ThrowDistribution()
    return [dist.draw(vehicle, np.random.default_rng(s), K, seed=s) for s in range(n)]


def test_same_seed_same_throw_other_seed_other_throw():
    a = plan_throw('random', HOVER, K, seed=11)
    b = plan_throw('random', HOVER, K, seed=11)
    c = plan_throw('random', HOVER, K, seed=12)
    assert a == b and a.seed == 11
    assert a.velocity != c.velocity


def test_seed_sequence_reports_the_seed_it_used():
    seq = np.random.default_rng(1)
    t = plan_throw('random', HOVER, K, next_seed=seq)
    assert t.seed is not None and t == plan_throw('random', HOVER, K, seed=t.seed)


def test_default_distribution_launches_from_a_few_metres_and_passes_within_reach():
    dist = ThrowDistribution()
    net = HOVER + [0.0, 0.0, 0.18]
    speeds, arrivals = [], []
    for t in draws(200):
        p, v, target = np.array(t.position), np.array(t.velocity), np.array(t.target)
        horizontal = np.linalg.norm(p[:2] - target[:2])
        assert 3.0 <= horizontal <= 4.0
        assert 1.0 <= p[2] <= 1.6
        assert np.all(np.abs(p[:2]) <= 4.5)                      # inside the walls
        assert np.linalg.norm(target[:2] - net[:2]) <= dist.target_radius + 1e-9
        assert -0.2 <= target[2] - net[2] <= 0.3
        # the drag flight (independent integration) passes through the aim point on time
        flight = integrate_flight(p, v, K, t_max=t.time_to_target + 1.0, floor_z=0.035)
        assert flight.duration > t.time_to_target
        assert np.linalg.norm(flight.at(t.time_to_target) - target) < 2e-3
        # so it comes within 0.7 m (+ the vertical spread) of the hovering vehicle's net
        assert np.min(np.linalg.norm(flight.positions - net, axis=1)) < 0.8
        speeds.append(np.linalg.norm(v))
        i = np.searchsorted(flight.times, t.time_to_target)
        arrivals.append(flight.velocities[i])
    speeds = np.array(speeds)
    arrivals = np.array(arrivals)
    assert 5.0 < speeds.min() and speeds.max() < 8.5                # documented 5.5-8 m/s
    assert np.all(arrivals[:, 2] < 0)                                # falling at the net
    assert 3.5 < np.linalg.norm(arrivals, axis=1).min()
    assert np.linalg.norm(arrivals, axis=1).max() < 7.5
    # directions spread all around the vehicle
    az = np.arctan2(*(np.array([t.position for t in draws(200)])[:, 1::-1].T))
    assert np.histogram(az, bins=4, range=(-np.pi, np.pi))[0].min() > 25


def test_vehicle_near_a_wall_gets_throws_from_inside_the_arena():
    for t in draws(50, vehicle=np.array([4.0, -4.0, 1.0])):
        assert np.all(np.abs(np.array(t.position)[:2]) <= 4.5)


def test_vehicle_on_the_floor_is_aimed_at_its_hover_height():
    t = draws(1, vehicle=np.array([0.0, 0.0, 0.0]))[0]
    assert 1.18 - 0.2 <= t.target[2] <= 1.18 + 0.3


def test_aim_hits_the_target_with_drag():
    launch, target = np.array([3.0, 0.0, 1.2]), np.array([0.0, 0.5, 1.3])
    v = aim(launch, target, 1.1, K)
    end = integrate_flight(launch, v, K, t_max=1.1, floor_z=-np.inf).positions[-1]
    assert np.linalg.norm(end - target) < 1e-4
    v_free = aim(launch, target, 1.1, 0.0)
    assert np.linalg.norm(v - v_free) > 0.1        # drag needs a harder throw


def test_explicit_throw_is_checked():
    t = plan_throw('explicit', HOVER, K, position=[4, 0, 1.2], velocity=[-4, 0, 4])
    assert t.position == (4.0, 0.0, 1.2) and t.velocity == (-4.0, 0.0, 4.0) and t.seed is None
    with pytest.raises(ValueError, match='outside the arena'):
        explicit_throw([6.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match='finite'):
        explicit_throw([1.0, 0.0, 1.0], [0.0, float('nan'), 0.0])
    with pytest.raises(ValueError, match='3 numbers'):
        explicit_throw([1.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match='beyond a throw'):
        explicit_throw([1.0, 0.0, 1.0], [40.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="'lob' is not one of random, explicit"):
        plan_throw('lob', HOVER, K)
    with pytest.raises(ValueError, match='vehicle position'):
        ThrowDistribution().draw([0.0, float('nan'), 1.0], np.random.default_rng(0), K)


def test_impossible_launch_region_is_refused():
    dist = ThrowDistribution(launch_distance=(20.0, 30.0))
    with pytest.raises(ValueError, match='fits inside the arena'):
        dist.draw(HOVER, np.random.default_rng(0), K)


def _scenario(tmp_path, event: str):
    from fma_sim.cli.scenario_file import load_scenario
    (tmp_path / 'l.yaml').write_text('nodes: []\n')
    path = tmp_path / 's.yaml'
    path.write_text(f'launch: l.yaml\nduration: 5\nevents:\n  - {event}\n')
    return load_scenario(path)


def test_scenario_throw_events_parse(tmp_path):
    s = _scenario(tmp_path, '{at: 1.0, throw: {vehicle: cf1, seed: 3}}')
    e, = s.events
    assert (e.kind, e.spec, e.label()) == ('throw', {'vehicle': 'cf1', 'seed': 3},
                                           'throw ball at cf1')
    s = _scenario(tmp_path, '{at: 2.0, throw: {vehicle: cf1, ball: ball1, position: [4, 0, 1], '
                            'velocity: [-4, 0, 4]}}')
    assert s.events[0].label() == 'throw ball1 at cf1'


@pytest.mark.parametrize('event, message', [
    ('{at: 1, throw: {seed: 3}}', r'events\[0\]\.throw: missing vehicle'),
    ('{at: 1, throw: {vehicle: cf1, seed: -2}}', r'throw\.seed: must be an integer >= 0'),
    ('{at: 1, throw: {vehicle: cf1, position: [1, 2, 3]}}', 'position and velocity go together'),
    ('{at: 1, throw: {vehicle: cf1, position: [1, 2], velocity: [0, 0, 1]}}',
     r'throw\.position: must be \[x, y, z\]'),
    ('{at: 1, throw: {vehicle: cf1, speed: 3}}', r"unknown key\(s\) \['speed'\]"),
    ('{at: 1, throw: {vehicle: cf1, seed: 1, position: [1, 0, 1], velocity: [0, 0, 1]}}',
     'explicit throw has none'),
])
def test_bad_scenario_throw_events_are_refused(tmp_path, event, message):
    from fma_msgs_py.config import ConfigError
    with pytest.raises(ConfigError, match=message):
        _scenario(tmp_path, event)


@pytest.mark.parametrize('values, message', [
    ({'throw_ball': 'ball7'}, "throw_ball: unknown ball 'ball7' (the arena has: ball1)"),
    ({'throw_vehicle': 'cf9'}, "throw_vehicle: unknown vehicle 'cf9' (the arena has: cf1)"),
    ({'throw_mode': 'lob'}, "throw_mode: 'lob' is not one of random, explicit"),
    ({'throw_position': [1.0, float('nan'), 1.0]}, 'throw_position: must be 3 finite numbers'),
    ({'throw_velocity': [1.0, 2.0]}, 'throw_velocity: must be 3 finite numbers'),
    ({'throw_seed': -5}, 'throw_seed: must be an integer in [-1, '),
    ({'throw_seed': 2 ** 62}, 'throw_seed: must be an integer in [-1, '),
    ({'throw_position': [1.0, 0.0, -1.0]}, 'throw_position: [1.0, 0.0, -1.0] is outside the arena'),
    ({'throw_position': [1e300, 0.0, 1.0]}, 'is outside the arena'),
    ({'throw_velocity': [1e300, 0.0, 1.0]}, 'throw_velocity: [1e+300, 0.0, 1.0] exceeds 30 m/s'),
    ({'throw_launch_distance': [4.0, 3.0]}, 'throw_launch_distance: must be [min, max]'),
    ({'throw_launch_height': [0.0, 1.0]}, 'with 0 < min <= max'),
    ({'throw_target_radius': -0.1}, 'throw_target_radius: must be in [0, 5) m'),
])
def test_thrower_settings_are_checked_with_the_parameter_named(values, message):
    from fma_sim.core.throws import check_thrower_settings
    with pytest.raises(ValueError) as exc:
        check_thrower_settings(values, ['ball1'], ['cf1'])
    assert message in str(exc.value)
    check_thrower_settings({'throw_ball': '', 'throw_vehicle': 'cf1', 'throw_mode': 'explicit',
                            'throw_launch_distance': [2.0, 2.0]}, ['ball1'], ['cf1'])


def test_thrower_launches_a_ball_or_says_why_not(repo_root):
    """The arena's ~/throw work (fma_sim.core.thrower): a seeded random throw, a refused setting."""
    import json

    from fma_msgs_py.config import load_world
    from fma_sim.core.simulation import ArenaSimulation
    from fma_sim.core.thrower import Thrower
    world = load_world(repo_root / 'config/worlds/catch.yaml')
    thrower = Thrower(ArenaSimulation(world, seed=0), world, 'catch.yaml', seed=0)
    settings = {'throw_ball': '', 'throw_vehicle': '', 'throw_mode': 'random',
                'throw_position': [4.0, 0.0, 1.2], 'throw_velocity': [-4.0, 0.0, 4.0],
                'throw_seed': 7, 'throw_launch_distance': [3.0, 4.0],
                'throw_launch_height': [1.0, 1.6], 'throw_target_radius': 0.7}
    ok, message = thrower.throw(settings)
    assert ok and json.loads(message)['seed'] == 7 and thrower.last == ('ball1', 'cf1')
    ok, message = thrower.throw(settings | {'throw_mode': 'sideways'})
    assert not ok and message.startswith('throw refused: throw_mode')
