"""A flood of refused commands into the radio while the vehicle hovers: the radio refuses and
counts every one it reads (on /diagnostics, by kind), the controller's good commands still
get through (the radio's deeper command queue), and the vehicle stays at its hover point."""
from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest
from sensor_msgs.msg import Joy

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, odometry_to_state, setpoint_msg
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = [pytest.mark.integration, pytest.mark.timeout(300)]
NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller']
TARGET = np.array([0.0, 0.0, 1.0])


def flood_hover(repo_root, flood_wall_s: float = 3.0, burst: int = 300, pause: float = 0.03,
                overrides: dict | None = None) -> dict:
    """Hover at 1 m, flood /cf1/cmd with NaN-thrust commands for ``flood_wall_s`` wall seconds
    (bursts of ``burst`` back to back, ``pause`` s apart: the hardening campaign's flood, about
    6-10 k msg/s); the figures of the flood window (sim time) and the radio's refusal counts."""
    with NodeGraph(NODES, workdir=repo_root, overrides=overrides) as graph:
        probe = Probe('radio_flood_probe')
        try:
            truth = probe.record(topics.TRUTH_ODOM, body='cf1')
            events = probe.record(topics.EVENTS)
            diagnostics = probe.record(topics.DIAGNOSTICS)
            setpoint = probe.publisher(topics.SETPOINT, vehicle='cf1')
            command = probe.publisher(topics.COMMAND, vehicle='cf1')

            def flying() -> bool:
                setpoint.publish(setpoint_msg(0.0, TARGET))
                return any(e.source == 'controller' and e.values.get('to', '').upper() == 'FLYING'
                           for m in probe.messages(events) for e in msg_to_events(m))
            probe.wait_for(flying, 60, 'the controller to arm', poll=0.5)

            def states():
                return [odometry_to_state(m) for m in probe.messages(truth)]

            def settled() -> bool:
                last = states()[-100:]
                return len(last) == 100 and all(
                    np.linalg.norm(s.position - TARGET) < 0.05 for s in last)
            probe.wait_for(settled, 60, 'the vehicle to settle at 1 m')
            t0 = states()[-1].stamp
            sent, stop = [0], threading.Event()

            def flood() -> None:
                bad = Joy(axes=[math.nan, 0.0, 0.0, 0.0], buttons=[1, 0])
                while not stop.is_set():
                    for _ in range(burst):
                        command.publish(bad)
                    sent[0] += burst
                    time.sleep(pause)
            thread = threading.Thread(target=flood, daemon=True)
            thread.start()
            time.sleep(flood_wall_s)
            stop.set()
            thread.join()
            t1 = states()[-1].stamp
            probe.wait_for(lambda: states()[-1].stamp > t1 + 2.5, 60, 'the radio diagnostics')
            during = [s for s in states() if t0 <= s.stamp <= t1 + 0.5]
            refused: dict[str, int] = {}
            for m in probe.messages(diagnostics):
                for st in m.status:
                    if st.name == 'radio':
                        for kv in st.values:
                            if kv.key.startswith('refused_'):
                                refused[kv.key] = max(refused.get(kv.key, 0), int(kv.value))
            emergencies = [e for m in probe.messages(events) for e in msg_to_events(m)
                           if e.level >= 2]
        finally:
            probe.close()
        output = graph.output()
    dist = np.array([np.linalg.norm(s.position - TARGET) for s in during])
    return {'sent': sent[0], 'flood_sim_s': t1 - t0, 'refused': refused,
            'max_distance_m': float(dist.max()), 'min_height_m': float(min(
                s.position[2] for s in during)), 'errors': emergencies, 'output': output}


def test_a_flood_of_refused_commands_does_not_displace_the_good_one(repo_root):
    r = flood_hover(repo_root)
    print({k: v for k, v in r.items() if k != 'output'})
    assert 'Traceback' not in r['output']
    assert r['sent'] > 1000 and r['flood_sim_s'] > 0.5
    counted = r['refused'].get('refused_command_thrust_non_finite', 0)
    assert counted > 0 and set(r['refused']) == {'refused_command_thrust_non_finite'}
    # the hover holds: the controller's commands are never pushed out of the radio's queue
    assert r['max_distance_m'] < 0.05 and r['min_height_m'] > 0.95
    assert not r['errors'], r['errors']
