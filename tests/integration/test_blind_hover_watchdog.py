"""The blind-hover watchdog as a real process in the vehicle's command path (arena
command_input: onboard): a short mocap outage in hover ends in a hand-back, a long one in a
crash landing below 2.5 m/s vertical speed; no node dies.

Robust under CPU load: every wait is on a condition with a generous wall-clock limit, and the
timing checks use the sim-time stamps of the events (the mocap node announces when it went
out and came back, the watchdog stamps its transitions with its onboard clock), so a slow
machine changes when things happen in wall time but not what is checked in sim time."""
from __future__ import annotations

import numpy as np
import pytest

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, seconds, setpoint_msg
from fma_msgs_py.quaternion import rotate_xyzw
from fma_sim.graph import NodeGraph
from probe import Probe
from test_faults import set_param

pytestmark = pytest.mark.integration

NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'blind_hover_watchdog']
OVERRIDES = {'arena': {'command_input': 'onboard', 'world_file': 'config/worlds/single_p4.yaml'},
             'blind_hover_watchdog': {'world_file': 'config/worlds/single_p4.yaml'}}
HEIGHT = 1.5
HOVER_DURATION = 2.0          # s, switching.hover_duration (config/params default)
CYCLE = 1.25e-3               # s, one onboard cycle


def _events(probe: Probe, source: str, kind: str, after: float = -1.0) -> list:
    return [e for m in probe.messages('/fma/events') for e in msg_to_events(m)
            if e.source == source and e.kind == kind and e.stamp >= after]


def _mocap_outage(probe: Probe, value: bool, after: float):
    """Switch the mocap outage; the mocap node's announcement (its sim-time stamp)."""
    assert set_param(probe, 'mocap', 'outage', value)[0]
    text = str(value).lower()
    probe.wait_for(lambda: [e for e in _events(probe, 'mocap', 'outage', after)
                            if e.values.get('outage') == text], 30, f'mocap outage = {text}')
    return [e for e in _events(probe, 'mocap', 'outage', after)
            if e.values.get('outage') == text][0]


def test_mocap_outage_recovery_then_crash_landing(repo_root):
    with NodeGraph(NODES, overrides=OVERRIDES, workdir=repo_root) as graph:
        probe = Probe('blind_hover_probe')
        try:
            probe.record(topics.TRUTH_ODOM, body='cf1')
            probe.record(topics.EVENTS)
            state = probe.record(topics.FAILSAFE_STATE, vehicle='cf1')
            setpoints = probe.publisher(topics.SETPOINT, vehicle='cf1')

            def truth() -> tuple[float, float]:
                msgs = probe.messages('/cf1/truth/odom')
                if not msgs:
                    return 0.0, 0.0
                return seconds(msgs[-1].header.stamp), msgs[-1].pose.pose.position.z
            probe.wait_for(lambda: probe.messages(state), 60, 'failsafe state')
            settled: list[float] = []

            def hovering() -> bool:       # 1 s of sim time within 5 cm of the setpoint
                setpoints.publish(setpoint_msg(0.0, [0.0, 0.0, HEIGHT]))
                t, z = truth()
                if abs(z - HEIGHT) >= 0.05:
                    settled.clear()
                    return False
                settled.append(t)
                return t - settled[0] > 1.0
            probe.wait_for(hovering, 180, 'take-off through the watchdog', poll=0.2)
            assert not _events(probe, 'blind_hover', 'emergency_hover'), \
                'emergency before any fault (spurious command timeout?)'

            # short outage: emergency hover, then hand-back when mocap returns
            out = _mocap_outage(probe, True, 0.0)
            probe.wait_for(lambda: _events(probe, 'blind_hover', 'emergency_hover', out.stamp),
                           60, 'emergency hover')
            entry = _events(probe, 'blind_hover', 'emergency_hover', out.stamp)[0]
            assert entry.values['reason'] == 'mocap_lost'
            back = _mocap_outage(probe, False, entry.stamp)
            try:
                probe.wait_for(lambda: _events(probe, 'blind_hover', 'normal', back.stamp),
                               60, 'hand-back')
            except AssertionError:
                print(graph.output()[-4000:])
                raise
            handback = _events(probe, 'blind_hover', 'normal', back.stamp)[0]
            assert handback.values['reason'] == 'mocap back'
            # mocap -> estimator -> controller -> radio (50 Hz slots) -> watchdog, in sim time
            assert handback.stamp - back.stamp < 0.2
            # no other transition in between; the crash landing only if mocap came back later
            # than the emergency hover lasts (a slow service call on a loaded machine)
            between = [e for e in _events(probe, 'blind_hover', 'crash_landing', entry.stamp)
                       if e.stamp < handback.stamp]
            if back.stamp < entry.stamp + HOVER_DURATION - 0.05:
                assert not between, (entry.stamp, back.stamp, between)
            else:
                assert all(e.stamp >= entry.stamp + HOVER_DURATION - CYCLE for e in between)
            assert not _events(probe, 'blind_hover', 'motors_off')
            probe.wait_for(lambda: abs(truth()[1] - HEIGHT) < 0.1, 60, 'back at the setpoint')

            # long outage: emergency hover 2 s, crash landing, motors off
            out = _mocap_outage(probe, True, handback.stamp)
            probe.wait_for(lambda: _events(probe, 'blind_hover', 'idle', out.stamp), 120,
                           'crash landing complete')
            hover = _events(probe, 'blind_hover', 'emergency_hover', out.stamp)[0]
            landing = _events(probe, 'blind_hover', 'crash_landing', out.stamp)[0]
            idle = _events(probe, 'blind_hover', 'idle', out.stamp)[0]
            assert landing.stamp - hover.stamp == pytest.approx(HOVER_DURATION, abs=2 * CYCLE)
            assert idle.stamp > landing.stamp
            probe.wait_for(lambda: truth()[1] < 0.1, 60, 'on the floor')
            # vertical speed from each sample's own twist (body frame -> world), so a probe
            # that drops best-effort samples under load thins the data but does not bias it
            rows = []
            for m in probe.messages('/cf1/truth/odom'):
                q, v = m.pose.pose.orientation, m.twist.twist.linear
                world = rotate_xyzw(np.array([q.x, q.y, q.z, q.w]), np.array([v.x, v.y, v.z]))
                rows.append((seconds(m.header.stamp), m.pose.pose.position.z, world[2]))
            arr = np.array(rows)
            landing_rows = arr[(arr[:, 0] > landing.stamp) & (arr[:, 1] > 0.06)]
            assert np.any(landing_rows[:, 1] < 0.35), 'no truth sample just before touchdown'
            touchdown_speed = float(np.max(-landing_rows[:, 2]))
            assert 0.5 < touchdown_speed < 2.5
            assert graph.proc.poll() is None, graph.output()[-2000:]
            probe.wait_for(lambda: probe.messages(state)[-1].status[0].message in
                           ('IDLE', 'MOTORS_OFF'), 30, 'final state')
        finally:
            probe.close()
    assert 'died' not in graph.output()
