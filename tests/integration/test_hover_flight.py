"""Acceptance: the real node graph (arena, mocap, radio, estimator, controller as separate
processes over DDS) takes off to 1 m, holds hover on mocap feedback for 10 s of sim time with
a position error RMS of at most 2 cm, then lands and switches the motors off. The graph comes
from the installed ROS 2 launch file (share/fma_sim/launch/hover.launch.yaml, the one
``ros2 launch fma_sim hover.launch.yaml`` runs), started outside the repository."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from std_srvs.srv import Trigger

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, odometry_to_state, setpoint_msg
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = pytest.mark.integration
NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller']
TARGET = np.array([0.0, 0.0, 1.0])
HOVER_LAUNCH = Path(sys.prefix) / 'share/fma_sim/launch/hover.launch.yaml'


def _truth(probe: Probe, topic: str) -> list:
    return [odometry_to_state(m) for m in probe.messages(topic)]


def test_takeoff_hover_ten_seconds_and_land(tmp_path):
    assert HOVER_LAUNCH.is_file()
    with NodeGraph.from_launch_file(HOVER_LAUNCH, NODES, workdir=tmp_path) as graph:
        probe = Probe('hover_test_probe')
        try:
            truth = probe.record(topics.TRUTH_ODOM, body='cf1')
            rotors = probe.record(topics.ROTORS, vehicle='cf1')
            estimate = probe.record(topics.ESTIMATE_ODOM, vehicle='cf1')
            events = probe.record(topics.EVENTS)
            setpoint = probe.publisher(topics.SETPOINT, vehicle='cf1')
            probe.wait_for(lambda: len(probe.messages(estimate)) > 20, 30, 'mocap estimates')

            def flying() -> bool:
                return any(e.source == 'controller' and e.values.get('to', '').upper() == 'FLYING'
                           for m in probe.messages(events) for e in msg_to_events(m))

            def publish_until_flying() -> bool:
                setpoint.publish(setpoint_msg(0.0, TARGET))
                return flying()
            probe.wait_for(publish_until_flying, 20, 'the controller to arm', poll=0.5)

            def settled() -> bool:
                states = _truth(probe, truth)[-100:]
                return len(states) == 100 and all(
                    np.linalg.norm(s.position - TARGET) < 0.05 for s in states)
            probe.wait_for(settled, 40, 'the vehicle to settle at 1 m')
            t_start = _truth(probe, truth)[-1].stamp
            probe.wait_for(lambda: _truth(probe, truth)[-1].stamp > t_start + 10.0, 60,
                           '10 s of sim time in hover')
            hover = [s for s in _truth(probe, truth) if t_start <= s.stamp <= t_start + 10.0]
            errors = np.array([s.position - TARGET for s in hover])
            rms = float(np.sqrt((errors ** 2).sum(axis=1).mean()))
            print(f'hover: {len(hover)} truth samples over 10 s, position RMS {rms * 1e3:.2f} mm, '
                  f'max {np.abs(errors).max() * 1e3:.2f} mm')
            assert len(hover) > 1000     # 200 Hz truth (best effort: a loaded probe may drop some)
            assert rms <= 0.02

            reply = probe.call(Trigger, '/controller/land', Trigger.Request())
            assert reply.success, reply.message
            probe.wait_for(lambda: _truth(probe, truth)[-1].position[2] < 0.08, 40,
                           'touchdown')
            probe.wait_for(lambda: all(abs(w) < 1.0 for w in probe.messages(rotors)[-1].velocity),
                           20, 'motors off after landing')
            landed = _truth(probe, truth)[-1]
            assert np.linalg.norm(landed.position[:2]) < 0.1
        finally:
            probe.close()
        assert 'Traceback' not in graph.output()
