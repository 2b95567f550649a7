"""Faults are parameters of the nodes that own them: mocap outage/occlusion and radio channel
loss take effect while running, are announced on /fma/events, and bad values are refused."""
from __future__ import annotations

import time

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import Joy

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, seconds
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = pytest.mark.integration


def _value(v) -> ParameterValue:
    if isinstance(v, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
    if isinstance(v, float):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)
    return ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=list(v))


def set_param(probe: Probe, node: str, name: str, value) -> tuple[bool, str]:
    reply = probe.call(SetParameters, f'/{node}/set_parameters', SetParameters.Request(
        parameters=[Parameter(name=name, value=_value(value))]))
    return reply.results[0].successful, reply.results[0].reason


def sim_now(probe: Probe) -> float:
    return seconds(probe.messages('/clock')[-1].clock)


def count_during(probe: Probe, topic: str, seconds_: float) -> int:
    n = len(probe.messages(topic))
    time.sleep(seconds_)
    return len(probe.messages(topic)) - n


def rate_during(probe: Probe, topic: str, seconds_: float,
                action=lambda s: time.sleep(s)) -> float:
    """Messages per second of SIM time (the arena slows down when the CPU is busy)."""
    n, t0 = len(probe.messages(topic)), sim_now(probe)
    action(seconds_)
    return (len(probe.messages(topic)) - n) / (sim_now(probe) - t0)


def events_named(probe: Probe, topic: str, name: str) -> list:
    return [e for m in probe.messages(topic) for e in msg_to_events(m)
            if f'{e.source}/{e.kind}' == name]


def test_mocap_and_radio_faults_while_running(repo_root):
    # this test is the offboard controller, publishing at wall-clock rates: lockstep at <= 1x
    with NodeGraph(['arena', 'mocap', 'radio'], workdir=repo_root, rate=1.0,
                   overrides={'arena': {'start_delay': 0.0}}):
        probe = Probe('fault_probe')
        try:
            poses = probe.record(topics.MOCAP_POSE, vehicle='cf1')
            radio_cmd = probe.record(topics.RADIO_COMMAND, vehicle='cf1')
            radio_data = probe.record(topics.RADIO_DATA, vehicle='cf1')
            events = probe.record(topics.EVENTS)
            probe.record(topics.CLOCK)
            cmd = probe.publisher(topics.COMMAND, vehicle='cf1')
            estimate = probe.publisher(topics.ESTIMATE_ODOM, vehicle='cf1')
            probe.wait_for(lambda: len(probe.messages(poses)) > 50, 30, 'mocap poses')
            # 200 Hz: consecutive capture stamps 5 ms apart (a busy probe may drop a few
            # best-effort frames, which only makes some gaps longer)
            stamps = np.array([seconds(m.header.stamp) for m in probe.messages(poses)])
            assert np.median(np.diff(stamps)) == pytest.approx(0.005, abs=1e-6)

            assert set_param(probe, 'mocap', 'outage', True) == (True, '')
            time.sleep(0.1)                                 # frames already in the latency line
            assert count_during(probe, poses, 0.5) == 0
            assert set_param(probe, 'mocap', 'outage', False)[0]
            probe.wait_for(lambda: count_during(probe, poses, 0.2) > 10, 5, 'mocap back')
            assert set_param(probe, 'mocap', 'occluded', ['cf1'])[0]
            time.sleep(0.1)
            assert count_during(probe, poses, 0.5) == 0
            assert set_param(probe, 'mocap', 'occluded', [''])[0]     # '' = nobody
            probe.wait_for(lambda: count_during(probe, poses, 0.2) > 10, 5, 'cf1 visible again')
            ok, reason = set_param(probe, 'mocap', 'dropout_probability', 1.5)
            assert not ok and 'dropout_probability' in reason
            assert events_named(probe, events, 'mocap/outage')
            assert events_named(probe, events, 'mocap/occluded')

            # commands at 200 Hz into the radio come out at its 50 Hz slots
            def offer(duration: float) -> None:
                end = time.monotonic() + duration
                while time.monotonic() < end:
                    cmd.publish(Joy(axes=[0.0, 0.0, 0.0, 0.0], buttons=[0, 0]))
                    odom = Odometry()
                    odom.pose.pose.orientation.w = 1.0
                    estimate.publish(odom)
                    time.sleep(0.005)
            offer(1.0)
            n_data, t0 = len(probe.messages(radio_data)), sim_now(probe)
            # 200 Hz offered, one per 50 Hz slot out (the lower bounds are loose: with reliable
            # depth-1 QoS a probe starved of CPU keeps only the newest command)
            assert 20 < rate_during(probe, radio_cmd, 2.0, offer) <= 51
            data_rate = (len(probe.messages(radio_data)) - n_data) / (sim_now(probe) - t0)
            assert 4 < data_rate <= 10.5                                    # 10 Hz
            stamps = [seconds(m.header.stamp) for m in probe.messages(radio_cmd)]
            assert stamps == sorted(stamps)

            assert set_param(probe, 'radio', 'command_down', True)[0]
            time.sleep(0.1)
            n = len(probe.messages(radio_cmd))
            offer(0.5)
            assert len(probe.messages(radio_cmd)) == n
            ok, reason = set_param(probe, 'radio', 'command_loss_probability', -0.2)
            assert not ok and 'command_loss_probability' in reason
            assert events_named(probe, events, 'radio/command_down')

            # propeller failures are the arena's parameter (what `fma inject` sets)
            assert set_param(probe, 'arena', 'propeller_failures', ['cf1:2']) == (True, '')
            ok, reason = set_param(probe, 'arena', 'propeller_failures', ['cf9:1'])
            assert not ok and "unknown vehicle 'cf9'" in reason
            probe.wait_for(lambda: events_named(probe, events, 'arena/propeller_failure'), 5,
                           'the propeller failure event')
            event = events_named(probe, events, 'arena/propeller_failure')[-1]
            assert event.body == 'cf1' and event.values['failed'] == '2'
            assert set_param(probe, 'arena', 'propeller_failures', [''])[0]
        finally:
            probe.close()
