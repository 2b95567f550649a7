"""Acceptance of the fleet: four vehicles from one launch file (config/launch/fleet_hover.yaml:
arena, mocap, radio + per vehicle /<v>/mocap_estimator and /<v>/controller, 15 processes) take
off, hover 10 s of sim time each with a position RMS of at most 2 cm, and land; a parameter set
on one vehicle's controller (through the project's param client, as `ros2 param set` does)
leaves the other three unchanged."""
from __future__ import annotations

import numpy as np
import pytest
from std_srvs.srv import Trigger

from fma_msgs_py import topics
from fma_msgs_py.config import load_world
from fma_msgs_py.conversions import msg_to_events, odometry_to_state, setpoint_msg
from fma_sim.cli.param_client import GraphClient
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = pytest.mark.integration
HOVER_HEIGHT = 1.0


def _truth(probe: Probe, topic: str) -> list:
    return [odometry_to_state(m) for m in probe.messages(topic)]


def test_four_vehicles_hover_ten_seconds_and_land(repo_root):
    world = load_world(repo_root / 'config/worlds/fleet4.yaml')
    targets = {v.name: np.array([v.position[0], v.position[1], HOVER_HEIGHT])
               for v in world.vehicles}
    graph = NodeGraph.from_launch_file('config/launch/fleet_hover.yaml',
                                       ['arena', 'mocap', 'radio', 'mocap_estimator',
                                        'controller'], ready_timeout=180.0, workdir=repo_root)
    with graph:
        probe = Probe('fleet_test_probe')
        try:
            truth = {v: probe.record(topics.TRUTH_ODOM, body=v) for v in targets}
            rotors = {v: probe.record(topics.ROTORS, vehicle=v) for v in targets}
            estimate = {v: probe.record(topics.ESTIMATE_ODOM, vehicle=v) for v in targets}
            events = probe.record(topics.EVENTS)
            setpoint = {v: probe.publisher(topics.SETPOINT, vehicle=v) for v in targets}
            probe.wait_for(lambda: all(len(probe.messages(estimate[v])) > 20 for v in targets),
                           60, 'mocap estimates of every vehicle')

            # one parameter file for all: each node has its namespace's vehicle and the
            # control.yaml section; a change on /cf2/controller stays there
            with GraphClient('fleet_test_params', service_timeout=20.0) as client:
                names = ('vehicle', 'use_sim_time', 'natural_frequency', 'land_speed')
                before = {v: client.get_parameters(f'/{v}/controller', names) for v in targets}
                for v, values in before.items():
                    assert values == {'vehicle': v, 'use_sim_time': True,
                                      'natural_frequency': 2.0, 'land_speed': 0.4}, v
                assert client.get_parameters('cf3/mocap_estimator', ['vehicle']) == {
                    'vehicle': 'cf3'}
                client.set_parameters('/cf2/controller', {'land_speed': 0.3})
                after = {v: client.get_parameters(f'/{v}/controller', names) for v in targets}
            assert after['cf2'] == {**before['cf2'], 'land_speed': 0.3}
            assert all(after[v] == before[v] for v in targets if v != 'cf2')

            def flying() -> set[str]:
                return {e.body for m in probe.messages(events) for e in msg_to_events(m)
                        if e.source == 'controller' and e.values.get('to', '').upper() == 'FLYING'}

            def publish_until_flying() -> bool:
                for v, pub in setpoint.items():
                    pub.publish(setpoint_msg(0.0, targets[v]))
                return flying() >= set(targets)
            probe.wait_for(publish_until_flying, 40, 'every controller to arm', poll=0.5)

            def settled() -> bool:
                for v in targets:
                    states = _truth(probe, truth[v])[-100:]
                    if len(states) < 100 or any(np.linalg.norm(s.position - targets[v]) >= 0.05
                                                for s in states):
                        return False
                return True
            probe.wait_for(settled, 120, 'every vehicle to settle at 1 m')
            t_start = max(_truth(probe, truth[v])[-1].stamp for v in targets)
            probe.wait_for(lambda: min(_truth(probe, truth[v])[-1].stamp for v in targets)
                           > t_start + 10.0, 180, '10 s of sim time in hover')
            for v in targets:
                hover = [s for s in _truth(probe, truth[v]) if t_start <= s.stamp <= t_start + 10]
                errors = np.array([s.position - targets[v] for s in hover])
                rms = float(np.sqrt((errors ** 2).sum(axis=1).mean()))
                print(f'{v}: {len(hover)} truth samples over 10 s, position RMS '
                      f'{rms * 1e3:.2f} mm, max {np.abs(errors).max() * 1e3:.2f} mm')
                assert len(hover) > 1000, v
                assert rms <= 0.02, v

            for v in targets:
                reply = probe.call(Trigger, f'/{v}/controller/land', Trigger.Request())
                assert reply.success, (v, reply.message)
            probe.wait_for(lambda: all(_truth(probe, truth[v])[-1].position[2] < 0.08
                                       for v in targets), 60, 'touchdown of every vehicle')
            probe.wait_for(lambda: all(all(abs(w) < 1.0 for w in probe.messages(rotors[v])[-1].velocity)
                                       for v in targets), 30, 'motors off after landing')
            for v in targets:
                landed = _truth(probe, truth[v])[-1]
                assert np.linalg.norm(landed.position[:2] - targets[v][:2]) < 0.1, v
            assert not [e for m in probe.messages(events) for e in msg_to_events(m)
                        if e.source == 'arena' and e.kind == 'collision']
        finally:
            probe.close()
        assert 'Traceback' not in graph.output()
