"""`fma throw` against the real arena and mocap processes (catch world): the ball's truth
and mocap points arrive at 200 Hz while it flies, mocap matches the truth, the flight
matches the drag model integrated independently from the reported throw, a `ball_landed`
event comes; bad throws are refused with a reason and the arena keeps running."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fma_msgs_py import topics
from fma_msgs_py.config import load_world
from fma_msgs_py.conversions import msg_to_events, odometry_to_state, seconds
from fma_sim.core.balls import integrate_flight
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = [pytest.mark.integration, pytest.mark.timeout(180)]
FMA = str(Path(sys.executable).parent / 'fma')


def fma(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([FMA, *args], capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ))


def test_thrown_ball_is_tracked_by_mocap_and_lands(repo_root):
    world = load_world(repo_root / 'config/worlds/catch.yaml')
    ball = world.ball('ball1')
    overrides = {'arena': {'world_file': 'config/worlds/catch.yaml', 'start_delay': 0.0},
                 'mocap': {'vehicles': ['cf1'], 'points': ['ball1']}}
    with NodeGraph(['arena', 'mocap'], workdir=repo_root, overrides=overrides):
        probe = Probe('throw_probe')
        try:
            points = probe.record(topics.MOCAP_POINT, body='ball1')
            truth = probe.record(topics.TRUTH_ODOM, body='ball1')
            events = probe.record(topics.EVENTS)
            clock = probe.record(topics.CLOCK)
            probe.wait_for(lambda: len(probe.messages(clock)) > 10, 30, '/clock')
            assert probe.messages(points) == []            # parked: out of the cameras' view

            r = fma('throw', '--vehicle', 'cf1', '--seed', '3', '--wait', '5')
            assert r.returncode == 0, r.stdout + r.stderr
            thrown = json.loads(r.stdout.splitlines()[0])
            assert (thrown['ball'], thrown['vehicle'], thrown['seed']) == ('ball1', 'cf1', 3)
            assert 'ball_landed' in r.stdout.splitlines()[1]

            def arena_events(kind: str):
                return [e for m in probe.messages(events) for e in msg_to_events(m)
                        if e.source == 'arena' and e.kind == kind]
            probe.wait_for(lambda: arena_events('ball_landed'), 10, 'ball_landed event')
            throw_event, = arena_events('throw')
            landed, = arena_events('ball_landed')
            assert throw_event.body == 'ball1' and throw_event.values['seed'] == '3'
            t0 = thrown['time']
            assert landed.body == 'ball1' and landed.stamp > t0

            # the flight matches the drag model integrated from the reported throw
            flight = integrate_flight(thrown['position'], thrown['velocity'],
                                      ball.drag_per_mass, world.gravity, t_max=5.0,
                                      floor_z=ball.radius)
            assert landed.stamp - t0 == pytest.approx(flight.duration, abs=0.02)
            states = [odometry_to_state(m) for m in probe.messages(truth)]
            in_air = [s for s in states if t0 < s.stamp < landed.stamp]
            assert len(in_air) > 0.8 * 200 * flight.duration          # 200 Hz truth
            t = np.array([s.stamp - t0 for s in in_air])
            p = np.array([s.position for s in in_air])
            err = np.linalg.norm(p - flight.at(t), axis=1)
            assert err.max() < 0.5 * world.gravity * t.max() / world.physics_rate_hz * 1.2 + 2e-3
            v = np.array([s.velocity for s in in_air])     # odometry twist rotated back: world
            assert np.linalg.norm(v[0] - thrown['velocity']) < 0.1

            # mocap points: 200 Hz capture stamps during the flight, matching the truth
            probe.wait_for(lambda: seconds(probe.messages(points)[-1].header.stamp)
                           > landed.stamp, 10, 'mocap points after the landing')
            msgs = [m for m in probe.messages(points)
                    if t0 < seconds(m.header.stamp) < landed.stamp]
            assert len(msgs) > 0.8 * 200 * flight.duration
            by_stamp = {round(s.stamp, 4): s.position for s in states}
            matched = [(np.array([m.point.x, m.point.y, m.point.z]),
                        by_stamp.get(round(seconds(m.header.stamp), 4))) for m in msgs]
            diffs = [np.linalg.norm(a - b) for a, b in matched if b is not None]
            assert len(diffs) > 0.8 * len(msgs)
            assert max(diffs) < 1e-3                       # mocap noise 0.1 mm per axis
            assert msgs[0].header.frame_id == 'map'
        finally:
            probe.close()

        # bad throws: a reason, an exit status, and the arena still throws afterwards
        r = fma('throw', '--vehicle', 'cf9')
        assert r.returncode == 1 and "unknown vehicle 'cf9'" in r.stderr
        r = fma('throw', '--ball', 'ball7')
        assert r.returncode == 1 and "unknown ball 'ball7' (the arena has: ball1)" in r.stderr
        r = fma('throw', '--position', '9', '0', '1', '--velocity', '0', '0', '1')
        assert r.returncode == 2 and 'outside the arena' in r.stderr     # refused before ROS
        r = fma('throw', '--position', '1', '0', '1')
        assert r.returncode == 2 and '--position and --velocity go together' in r.stderr
        r = fma('throw', '--position', '3', '0', '1.5', '--velocity', '-2', '0', '3',
                '--wait', '5')
        assert r.returncode == 0, r.stderr
        assert json.loads(r.stdout.splitlines()[0])['mode'] == 'explicit'
        assert 'ball_landed' in r.stdout


def test_scenario_throw_events_throw_and_land_in_the_bag(repo_root, tmp_path):
    params = [str(repo_root / 'config/params/sim.yaml'),
              str(repo_root / 'config/params/catch_sim.yaml')]
    (tmp_path / 'launch.yaml').write_text(json.dumps({
        'params': params, 'nodes': [{'package': 'fma_sim', 'executable': 'arena'},
                                    {'package': 'fma_sim', 'executable': 'mocap'}]}))
    scenario = tmp_path / 'throws.yaml'
    scenario.write_text(
        'launch: launch.yaml\nduration: 5.0\n'
        "record: {topics: [/fma/events, /mocap/ball1/point, /ball1/truth/odom]}\n"
        'events:\n'
        '  - {at: 0.5, throw: {vehicle: cf1, seed: 5}}\n'
        '  - {at: 3.0, throw: {vehicle: cf1, ball: ball1, position: [3, 0, 1.5], '
        'velocity: [-2, 0, 3]}}\n')
    bag = tmp_path / 'run'
    r = subprocess.run([FMA, 'scenario', 'run', str(scenario), '-o', str(bag), '--quiet'],
                       cwd=repo_root, capture_output=True, text=True, timeout=170,
                       env=dict(os.environ))
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    summary = json.loads((tmp_path / 'run-summary.json').read_text())
    assert [e['event'] for e in summary['events']] == ['throw ball at cf1', 'throw ball1 at cf1']
    assert all(e['ok'] for e in summary['events'])
    assert summary['events'][0]['reply']['seed'] == 5
    from fma_sim.bag import read_messages
    msgs = read_messages(bag, ['/fma/events', '/mocap/ball1/point'])
    arena = [e for _, m in msgs['/fma/events'] for e in msg_to_events(m) if e.source == 'arena']
    kinds = [e.kind for e in arena if e.kind in ('throw', 'ball_landed')]
    assert kinds == ['throw', 'ball_landed', 'throw', 'ball_landed']
    assert len(msgs['/mocap/ball1/point']) > 200 * 2.0       # two flights of 1-1.5 s
