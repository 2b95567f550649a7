"""Acceptance (issue 8): a propeller is cut while the vehicle hovers, every node a process over
DDS (config/launch/relaxed_hover.yaml: arena, mocap, radio, estimator, controller behind the
relaxed_hover failsafe). The failsafe detects the loss, takes over the command stream, and the
vehicle keeps flying: it spins up to its relaxed hover and holds position on the onboard
attitude loop."""
from __future__ import annotations


import numpy as np
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, odometry_to_state, setpoint_msg
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = pytest.mark.integration
NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'relaxed_hover']
TARGET = np.array([0.0, 0.0, 2.5])


def _events(probe: Probe, topic: str, name: str) -> list:
    return [e for m in probe.messages(topic) for e in msg_to_events(m)
            if f'{e.source}/{e.kind}' == name]


@pytest.mark.timeout(400)
def test_propeller_cut_during_hover_keeps_flying(repo_root):
    with NodeGraph.from_launch_file('config/launch/relaxed_hover.yaml', NODES,
                                    ready_timeout=120, workdir=repo_root) as graph:
        probe = Probe('relaxed_hover_probe')
        try:
            truth = probe.record(topics.TRUTH_ODOM, body='cf1')
            events = probe.record(topics.EVENTS)
            state = probe.record(topics.FAILSAFE_STATE, vehicle='cf1')
            radio = probe.record(topics.RADIO_COMMAND, vehicle='cf1')
            setpoint = probe.publisher(topics.SETPOINT, vehicle='cf1')

            def states(n: int | None = None) -> list:
                msgs = probe.messages(truth)
                return [odometry_to_state(m) for m in (msgs[-n:] if n else msgs)]

            probe.wait_for(lambda: len(probe.messages(truth)) > 20, 30, 'ground truth')
            probe.wait_for(lambda: 'solutions ready for all' in graph.output(), 120,
                           'the failsafe to solve its hover solutions')

            def flying() -> bool:
                setpoint.publish(setpoint_msg(0.0, TARGET))
                return bool(_events(probe, events, 'controller/mode'))
            probe.wait_for(flying, 30, 'the controller to take off', poll=0.5)
            probe.wait_for(lambda: len(states(200)) == 200 and all(
                np.linalg.norm(s.position - TARGET) < 0.05 for s in states(200)), 60,
                'hover at 2.5 m under the normal controller')
            # the normal controller's commands reach the radio through the failsafe's mux
            assert probe.messages(radio) and len(probe.messages(radio)[-1].axes) == 4

            reply = probe.call(SetParameters, '/arena/set_parameters', SetParameters.Request(
                parameters=[Parameter(name='propeller_failures', value=ParameterValue(
                    type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=['cf1:4']))]))
            assert reply.results[0].successful, reply.results[0].reason
            probe.wait_for(lambda: _events(probe, events, 'arena/propeller_failure'), 10,
                           'the arena to cut the propeller')
            t_cut = _events(probe, events, 'arena/propeller_failure')[0].stamp
            probe.wait_for(lambda: _events(probe, events, 'relaxed_hover/engaged'), 10,
                           'the failsafe to detect the loss')
            engaged = _events(probe, events, 'relaxed_hover/engaged')[0]
            assert engaged.values['failed'] == '4' and engaged.values['entry'] == '2,4'
            print(f'detected {engaged.stamp - t_cut:.3f} s (sim) after the cut')
            probe.wait_for(lambda: _events(probe, events, 'relaxed_hover/entry_done'), 30,
                           'the spin-up through the two-opposing hover')
            probe.wait_for(lambda: states(1)[0].stamp > t_cut + 15.0, 120, '15 s after the cut')

            after = [s for s in states() if s.stamp >= t_cut]
            z_min = min(s.position[2] for s in after)
            late = [s for s in after if s.stamp >= t_cut + 10.0]
            mean_pos = np.mean([s.position for s in late], axis=0)
            errors = [np.linalg.norm(s.position - TARGET) for s in late]
            yaw_rate = np.mean([s.angular_velocity[2] for s in late])
            print(f'after the cut: lowest z {z_min:.3f} m, last 5 s mean position '
                  f'{np.round(mean_pos, 3).tolist()}, max error {max(errors):.3f} m, '
                  f'mean yaw rate {yaw_rate:.2f} rad/s')
            assert z_min > 0.3                             # never came near the floor
            assert max(errors) < 0.3                       # holds position after settling
            assert 15.0 < yaw_rate < 24.0                  # spinning at its relaxed hover (19.4)
            # relaxed-hover commands (8 axes, mode button) reach the vehicle
            last = probe.messages(radio)[-1]
            assert len(last.axes) == 8 and last.buttons[2] == 1 and last.buttons[3] == 0b1000
            diag = probe.messages(state)[-1].status[0]
            assert {kv.key: kv.value for kv in diag.values}['mode'] == 'relaxed_hover'
        finally:
            probe.close()
        assert 'Traceback' not in graph.output()
