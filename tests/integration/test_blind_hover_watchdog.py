"""The blind-hover watchdog as a real process in the vehicle's command path (arena
command_input: onboard): a short mocap outage in hover ends in a hand-back, a long one in a
crash landing below 2.5 m/s vertical speed; no node dies."""
from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, seconds, setpoint_msg
from fma_sim.graph import NodeGraph
from probe import Probe
from test_faults import set_param

pytestmark = pytest.mark.integration

NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'blind_hover_watchdog']
OVERRIDES = {'arena': {'command_input': 'onboard', 'world_file': 'config/worlds/single_p4.yaml'},
             'blind_hover_watchdog': {'world_file': 'config/worlds/single_p4.yaml'}}
HEIGHT = 1.5


def _events(probe: Probe, kind: str) -> list:
    return [e for m in probe.messages('/fma/events') for e in msg_to_events(m)
            if e.source == 'blind_hover' and e.kind == kind]


def _truth(probe: Probe) -> np.ndarray:
    """Rows of (t, z, vz) of the ground truth."""
    rows = []
    for m in probe.messages('/cf1/truth/odom'):
        rows.append((seconds(m.header.stamp), m.pose.pose.position.z, 0.0))
    return np.array(rows)


def test_mocap_outage_recovery_then_crash_landing(repo_root):
    with NodeGraph(NODES, overrides=OVERRIDES, workdir=repo_root) as graph:
        probe = Probe('blind_hover_probe')
        try:
            probe.record(topics.TRUTH_ODOM, body='cf1')
            probe.record(topics.EVENTS)
            state = probe.record(topics.FAILSAFE_STATE, vehicle='cf1')
            setpoints = probe.publisher(topics.SETPOINT, vehicle='cf1')

            def z() -> float:
                msgs = probe.messages('/cf1/truth/odom')
                return msgs[-1].pose.pose.position.z if msgs else 0.0
            probe.wait_for(lambda: probe.messages(state), 30, 'failsafe state')

            def hovering() -> bool:
                setpoints.publish(setpoint_msg(0.0, [0.0, 0.0, HEIGHT]))
                return abs(z() - HEIGHT) < 0.05
            probe.wait_for(hovering, 60, 'take-off through the watchdog', poll=0.5)
            # short outage: emergency hover, then hand-back when mocap returns
            assert set_param(probe, 'mocap', 'outage', True)[0]
            probe.wait_for(lambda: _events(probe, 'emergency_hover'), 20, 'emergency hover')
            assert set_param(probe, 'mocap', 'outage', False)[0]
            try:
                probe.wait_for(lambda: _events(probe, 'normal'), 20, 'hand-back')
            except AssertionError:
                print(graph.output()[-4000:])
                raise
            assert _events(probe, 'normal')[0].values['reason'] == 'mocap back'
            assert not _events(probe, 'crash_landing')
            probe.wait_for(lambda: abs(z() - HEIGHT) < 0.1, 30, 'back at the setpoint')
            # long outage: emergency hover 2 s, crash landing, motors off
            assert set_param(probe, 'mocap', 'outage', True)[0]
            probe.wait_for(lambda: _events(probe, 'idle'), 60, 'crash landing complete')
            probe.wait_for(lambda: z() < 0.1, 20, 'on the floor')
            odom = probe.messages('/cf1/truth/odom')
            t = np.array([seconds(m.header.stamp) for m in odom])
            zs = np.array([m.pose.pose.position.z for m in odom])
            landing_start = _events(probe, 'crash_landing')[-1].stamp
            sel = t > landing_start
            vz = np.gradient(zs[sel], t[sel])
            before_contact = zs[sel] > 0.06
            touchdown_speed = float(np.max(-vz[before_contact]))
            assert 0.5 < touchdown_speed < 2.5
            assert graph.proc.poll() is None, graph.output()[-2000:]
            last = probe.messages(state)[-1].status[0]
            assert last.message in ('IDLE', 'MOTORS_OFF', 'CRASH_LANDING')
        finally:
            probe.close()
    assert 'died' not in graph.output()
