"""Vehicle-vehicle contacts in MuJoCo (fma_sim.core.vehicle_contacts) and the separation metric."""
from __future__ import annotations

import numpy as np
import pytest

from fma_msgs_py.config import load_world
from fma_sim.cli.fleet_metrics import pair_separations, tracking
from fma_sim.core.simulation import ArenaSimulation


@pytest.fixture
def pair(repo_root):
    return ArenaSimulation(load_world(repo_root / 'config/worlds/fleet2.yaml'))


def _fly(sim, steps):
    events = []
    for _ in range(steps):
        sim.step(1)
        events += sim.contacts.pop_events()
    return events


def test_two_frames_meeting_give_one_collision_with_their_relative_speed(pair):
    pair.set_state('cf1', [0.3, 0.0, 1.0], [0, 0, 0, 1], velocity=[2.0, 0.0, 0.0])
    pair.set_state('cf2', [1.0, 0.0, 1.0], [0, 0, 0, 1], velocity=[-1.0, 0.0, 0.0])
    events = _fly(pair, 200)                  # 0.25 s: they meet after ~0.1 s, once
    assert len(events) == 1
    c = events[0]
    assert c.vehicles == ('cf1', 'cf2')
    assert c.relative_speed == pytest.approx(3.0, abs=0.05)
    assert c.normal_speed == pytest.approx(3.0, abs=0.05)
    assert 0.3 < c.position[0] < 1.0 and c.position[2] == pytest.approx(1.0, abs=0.1)
    assert c.time == pytest.approx(0.3 / 3.0, abs=0.02)     # 0.7 m apart, frames 0.4 m wide
    assert c.as_values()['vehicles'] == 'cf1,cf2'


def test_vehicles_apart_or_on_the_floor_never_collide(pair, repo_root):
    assert _fly(pair, 400) == []                     # parked 2 m apart
    pair.set_state('cf1', [0.0, 0.0, 1.0], [0, 0, 0, 1], velocity=[1.0, 0.0, 0.0])
    pair.set_state('cf2', [1.0, 0.8, 1.0], [0, 0, 0, 1], velocity=[-1.0, 0.0, 0.0])
    assert _fly(pair, 400) == []                     # pass 0.8 m apart side by side
    single = ArenaSimulation(load_world(repo_root / 'config/worlds/single.yaml'))
    assert not single.contacts.active


def test_pair_separations_find_the_closest_approach():
    t = np.linspace(0.0, 2.0, 201)
    a = np.column_stack([t, np.zeros_like(t), np.ones_like(t)])           # 0 -> 2 m along x
    b = np.column_stack([2.0 - t, 0.3 * np.ones_like(t), np.ones_like(t)])  # 2 -> 0 m, 0.3 m off
    pairs = pair_separations({'cf1': t, 'cf2': t[::2]}, {'cf1': a, 'cf2': b[::2]})
    r = pairs[('cf1', 'cf2')]
    assert r['min_m'] == pytest.approx(0.3, abs=1e-9) and r['at_s'] == pytest.approx(1.0)
    assert tracking(t, a, t, a + [0.0, 0.0, 0.01])['rms_m'] == pytest.approx(0.01)
